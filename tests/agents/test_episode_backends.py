"""evaluate and benchmark on the process pool and on local Ray: the same files, every field.

The Ray runs need Ray (``.ci/run``'s second venv has it); without it they skip, and the
process-pool checks still run.
"""

import importlib.util
import json

import pytest

from agents.cli import EPISODE_BACKENDS, main
from agents.episode_backends import EPISODE_BACKENDS as BACKENDS_HERE
from agents.episode_backends import run_logged
from agents.episode_log import EpisodeLog
from sim.study.backends import BACKENDS, CasesFailed

HAS_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(
    not HAS_RAY, reason="Ray is not installed (pip install -e .[ray]); .ci/run installs it"
)

BENCH = ["benchmark", "--agent", "baseline", "passive", "--preset", "calm", "--episodes", "2",
         "--duration", "8", "--jobs", "2", "--quiet"]  # fmt: skip
EVAL = ["evaluate", "--agent", "baseline", "--episodes", "2", "--max-steps", "6",
        "--domain", "100", "60", "--no-plots", "--quiet"]  # fmt: skip


def test_backend_names_agree():
    assert EPISODE_BACKENDS == BACKENDS_HERE == BACKENDS


def _square(x):
    if x == 3:
        raise ArithmeticError("three")
    return {"y": x * x}


def test_run_logged_logs_each_result_and_returns_failures_as_text(tmp_path):
    log = EpisodeLog(tmp_path / "episodes.jsonl")
    keys = [{"x": x} for x in range(5)]
    with pytest.raises(CasesFailed) as e:
        run_logged(_square, list(range(5)), keys, log, workers=2, quiet=True, warm=None)
    assert [f.index for f in e.value.failures] == [3] and "ArithmeticError: three" in str(e.value)
    again = EpisodeLog(tmp_path / "episodes.jsonl")  # the four others were written
    assert [again.get(k) for k in keys] == [{"y": 0}, {"y": 1}, {"y": 4}, None, {"y": 16}]


def test_address_needs_ray(tmp_path, capsys):
    for argv in (BENCH, EVAL):
        rc = main([*argv, "--address", "127.0.0.1:6379", "--out", str(tmp_path / argv[0])])
        assert rc == 2 and "--address needs --backend ray" in capsys.readouterr().err


def test_evaluate_in_a_pool_equals_in_this_process(tmp_path):
    here, pool = tmp_path / "here", tmp_path / "pool"
    assert main([*EVAL, "--out", str(here)]) == 0
    assert main([*EVAL, "--jobs", "2", "--out", str(pool)]) == 0
    assert (here / "metrics.json").read_text() == (pool / "metrics.json").read_text()
    assert len((pool / "episodes.jsonl").read_text().splitlines()) == 2


@needs_ray
def test_benchmark_and_evaluate_on_local_ray_equal_the_process_pool(tmp_path):
    import ray

    for argv, name in ((BENCH, "benchmark.json"), (EVAL, "metrics.json")):
        proc, on_ray = tmp_path / f"{argv[0]}-process", tmp_path / f"{argv[0]}-ray"
        assert main([*argv, "--out", str(proc)]) == 0
        assert main([*argv, "--backend", "ray", "--jobs", "2", "--out", str(on_ray)]) == 0
        assert not ray.is_initialized()  # the local instance was stopped
        a = json.loads((proc / name).read_text())
        b = json.loads((on_ray / name).read_text())
        assert a == b  # every field (neither file holds a wall time)
        assert (proc / name).read_text() == (on_ray / name).read_text()
        logged = (on_ray / "episodes.jsonl").read_text().splitlines()
        assert len(logged) == (4 if argv is BENCH else 2)
    # a resumed run on Ray takes the logged episodes and runs none
    assert main([*BENCH, "--backend", "ray", "--resume", str(tmp_path / "benchmark-ray")]) == 0
    assert len((tmp_path / "benchmark-ray" / "episodes.jsonl").read_text().splitlines()) == 4


@needs_ray
def test_a_failed_episode_on_ray_comes_back_as_text(tmp_path, capsys):
    out = tmp_path / "bad"
    rc = main(["benchmark", "--agent", str(tmp_path / "missing.zip"), "--preset", "calm",
               "--episodes", "1", "--duration", "2", "--backend", "ray", "--jobs", "1",
               "--out", str(out), "--quiet"])  # fmt: skip
    err = capsys.readouterr().err
    assert rc != 0 and "1 of 1 cases failed" in err and "no model at" in err


def test_a_model_path_goes_to_the_workers_absolute(tmp_path, monkeypatch):
    from agents.episode_backends import worker_agent

    (tmp_path / "model.zip").write_bytes(b"")
    monkeypatch.chdir(tmp_path)
    assert worker_agent("model.zip") == str(tmp_path / "model.zip")
    assert worker_agent("baseline") == "baseline"  # a name, not a file here
    assert worker_agent("/elsewhere/model.zip") == "/elsewhere/model.zip"
