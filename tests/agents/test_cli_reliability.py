"""The CLI loses nothing and mixes nothing: interrupts, resumes, refusals, safe loading."""

import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from agents.cli import main
from agents.episode_log import EpisodeLog, agent_dirs

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "1"}
CLI = [sys.executable, "-m", "agents.cli"]


def test_agents_with_one_file_name_get_distinct_directories():
    assert agent_dirs(["baseline"]) == ["baseline"]
    assert agent_dirs(["baseline", "runs/a/model.zip"]) == ["baseline", "model"]
    names = agent_dirs(["runs/a/model.zip", "runs/b/model.zip", "pid"])
    assert names == ["a-model", "b-model", "pid"]
    assert len(set(agent_dirs(["x/model.zip", "x/model.zip"]))) == 2


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["evaluate", "--gif-every", "2"], "--gif-every does nothing without --out"),
        (["evaluate", "--no-plots"], "--no-plots does nothing without --out"),
        (["train", "--residual-scale", "1.0", "--out", "{tmp}/t"],
         "--residual-scale does nothing without --residual"),
    ],
)  # fmt: skip
def test_flags_that_do_nothing_alone_are_refused(argv, flag, capsys, tmp_path):
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    assert flag in capsys.readouterr().err


def test_train_refuses_a_directory_holding_another_run(tmp_path, capsys):
    (tmp_path / "config.json").write_text("{}")
    assert main(["train", "--out", str(tmp_path), "--timesteps", "1"]) == 2
    err = capsys.readouterr().err
    assert "is not empty" in err and "--resume" in err


def test_errors_name_the_file_or_the_flag(tmp_path, capsys):
    d = tmp_path / "run"
    d.mkdir()
    (d / "model.zip").write_bytes(b"not a zip")
    (d / "config.json").write_text('{"algo": "ppo",')
    assert main(["evaluate", "--agent", str(d / "model.zip"), "--episodes", "1"]) == 2
    assert f"{d / 'config.json'} is not valid JSON" in capsys.readouterr().err
    pytest.importorskip("stable_baselines3")
    argv = ["train", "--hyperparams", '{"no_such_setting": 1}', "--timesteps", "8",
            "--n-envs", "1", "--out", str(tmp_path / "t"), "--no-progress-bar"]  # fmt: skip
    assert main(argv) == 2
    assert "--hyperparams" in capsys.readouterr().err


def test_curves_out_in_a_missing_or_bad_directory_is_an_error(tmp_path, capsys):
    (tmp_path / "f").write_text("a file")
    assert main(["curves", "--group", f"a={tmp_path}", "--out", str(tmp_path / "f/c.png")]) == 2
    assert "--out" in capsys.readouterr().err


def test_a_failed_sweep_case_is_reported_and_the_others_kept(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--param", "speed", "--values", "0.4", "100", "--duration", "0.5",
            "--jobs", "1", "--out", str(out), "--quiet"]  # fmt: skip
    assert main(argv) == 3
    err = capsys.readouterr().err
    assert "1 of 2 cases failed" in err and "value=100.0" in err
    assert "SimulationError: kinetic energy blow-up" in err
    rows = (out / "sweep.csv").read_text().splitlines()
    assert len(rows) == 2 and rows[1].startswith("speed,0.4,0,")


def test_a_failed_benchmark_episode_is_reported_and_the_others_kept(tmp_path, capsys):
    missing = tmp_path / "gone" / "model.zip"
    argv = ["benchmark", "--agent", "baseline", str(missing), "--preset", "calm", "--episodes",
            "2", "--duration", "1", "--jobs", "1", "--out", str(tmp_path / "b"),
            "--quiet"]  # fmt: skip
    assert main(argv) == 3
    err = capsys.readouterr().err
    assert "2 of 4 cases failed" in err and f"ValueError: no model at {missing}" in err
    assert "seed=" in err and "preset='calm'" in err
    log = EpisodeLog(tmp_path / "b" / "episodes.jsonl")
    assert len(log.records) == 2 and all('"baseline"' in k for k in log.records)


def _group_alive(sid):
    """Processes (not zombies) whose SID is ``sid`` (the setsid() group the command started)."""
    alive = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(") ", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] != "Z":  # fields[3]: the SID (proc(5))
            alive.append(int(stat.parent.name))
    return alive


def _interrupt_after_first_episode(argv, log, signals, cwd):
    p = subprocess.Popen([*CLI, *argv], env=ENV, cwd=cwd, start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        end = time.monotonic() + 600
        while not (log.exists() and log.read_text().count("\n") >= 1):
            assert p.poll() is None, p.stderr.read()
            assert time.monotonic() < end
            time.sleep(0.05)
        t0 = time.monotonic()
        for s in signals:
            p.send_signal(s)
            time.sleep(0.5)
        rc = p.wait(20)
        took = time.monotonic() - t0
        err = p.stderr.read()
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    return rc, took, err, p.pid


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")
def test_benchmark_stops_on_two_ctrl_c_and_resumes_to_the_same_results(tmp_path):
    flags = ["--agent", "baseline", "--preset", "calm", "--episodes", "3", "--duration", "3",
             "--jobs", "1", "--quiet"]  # fmt: skip
    full, part = tmp_path / "full", tmp_path / "part"
    assert main(["benchmark", *flags, "--out", str(full)]) == 0
    rc, took, err, sid = _interrupt_after_first_episode(
        ["benchmark", *flags, "--out", str(part)], part / "episodes.jsonl",
        [signal.SIGINT, signal.SIGINT], tmp_path,
    )  # fmt: skip
    assert rc == 130 and "stopped by SIGINT" in err, err
    assert took < 8.0
    assert _group_alive(sid) == [], "a worker was left behind"
    assert not (part / "benchmark.json").exists()
    n_done = len(EpisodeLog(part / "episodes.jsonl").records)
    assert 1 <= n_done < 3
    assert main(["benchmark", "--resume", str(part), "--quiet"]) == 0
    assert json.loads((part / "benchmark.json").read_text()) == json.loads(
        (full / "benchmark.json").read_text()
    )
    assert (part / "benchmark.md").read_text() == (full / "benchmark.md").read_text()


def test_benchmark_refuses_an_out_of_other_settings(tmp_path, capsys):
    flags = ["--agent", "passive", "--preset", "calm", "--duration", "1", "--jobs", "1",
             "--quiet", "--out", str(tmp_path)]  # fmt: skip
    assert main(["benchmark", "--episodes", "1", *flags]) == 0
    before = (tmp_path / "benchmark.json").read_text()
    assert main(["benchmark", "--episodes", "2", *flags]) == 2
    assert "holds results of other settings" in capsys.readouterr().err
    assert main(["benchmark", "--episodes", "1", *flags]) == 2
    assert f"--resume '{tmp_path}'" in capsys.readouterr().err
    assert main(["benchmark", "--resume", str(tmp_path), "--episodes", "2", "--quiet"]) == 2
    assert "drop --episodes" in capsys.readouterr().err
    assert (tmp_path / "benchmark.json").read_text() == before


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")
def test_evaluate_stops_on_sigterm_and_resumes_to_the_same_results(tmp_path):
    flags = ["--episodes", "3", "--max-steps", "15", "--domain", "100", "50", "--quiet"]
    full, part = tmp_path / "full", tmp_path / "part"
    assert main(["evaluate", *flags, "--out", str(full)]) == 0
    rc, took, err, sid = _interrupt_after_first_episode(
        ["evaluate", *flags, "--out", str(part)],
        part / "episodes.jsonl",
        [signal.SIGTERM],
        tmp_path,
    )
    assert rc == 143 and "stopped by SIGTERM" in err, err
    assert took < 8.0 and _group_alive(sid) == []
    assert not (part / "metrics.json").exists()
    assert 1 <= len(EpisodeLog(part / "episodes.jsonl").records) < 3
    assert main(["evaluate", "--resume", str(part), "--quiet"]) == 0
    a = json.loads((full / "metrics.json").read_text())
    b = json.loads((part / "metrics.json").read_text())
    assert a == b
    assert (part / "metrics.csv").read_text() == (full / "metrics.csv").read_text()


def test_an_episode_log_drops_a_line_cut_short(tmp_path):
    log = EpisodeLog(tmp_path / "episodes.jsonl")
    rec = log.append({"seed": 1, "k": (0, 1)}, {"metrics": {"x": np.float64(0.1)}})
    assert rec == {"metrics": {"x": 0.1}}
    with open(log.path, "a") as f:
        f.write('{"key": {"seed": 2}, "metr')  # a write cut short
    again = EpisodeLog(log.path)
    assert again.get({"k": [0, 1], "seed": 1}) == rec and again.get({"seed": 2}) is None
    assert log.path.read_text().endswith("}\n")


FSIZE_SCRIPT = textwrap.dedent(
    """
    import resource, signal, sys
    from pathlib import Path
    from agents.evaluate import METRIC_KEYS, write_outputs

    out = Path(sys.argv[1])
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
    ep = {"seed": 0, **{k: 1.0 for k in METRIC_KEYS}, "termination_reason": None,
          "conditions": {"pad": "x" * 30000}}
    res = {"agent": "a", "episodes": [ep], "mean": {k: 1.0 for k in METRIC_KEYS}}
    try:
        write_outputs(out, res, [], plots=False)
    except OSError as e:
        print("ERROR", e)
        sys.exit(3)
    """
)


def test_a_file_size_limit_leaves_no_half_written_metrics(tmp_path):
    (tmp_path / "metrics.json").write_text('{"old": 1}\n')
    script = tmp_path.parent / f"{tmp_path.name}_fsize.py"
    script.write_text(FSIZE_SCRIPT)
    r = subprocess.run([sys.executable, str(script), str(tmp_path)], env=ENV,
                       capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 3, r.stderr
    assert "metrics.json could not be written: File too large" in r.stdout
    assert (tmp_path / "metrics.json").read_text() == '{"old": 1}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.json"]


# --- safe loading of the normalisation statistics --------------------------------------

needs_sb3 = pytest.mark.skipif(
    importlib.util.find_spec("stable_baselines3") is None, reason="needs stable-baselines3"
)


def _vecnormalize(seed=0):
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    vn = VecNormalize(DummyVecEnv([lambda: gym.make("Pendulum-v1")]), clip_obs=5.0, gamma=0.9)
    rng = np.random.default_rng(seed)
    vn.obs_rms.mean = rng.normal(size=3)
    vn.obs_rms.var = rng.uniform(0.1, 3.0, size=3)
    vn.obs_rms.count = 123.5
    vn.ret_rms.var = np.float64(2.5)
    return vn


@needs_sb3
def test_statistics_round_trip_through_json_bitwise(tmp_path):
    from agents.normalization import ObsNormalizer, load_vecnormalize, save_stats

    vn = _vecnormalize()
    p = save_stats(vn, tmp_path / "vecnormalize.json")
    obs = np.random.default_rng(1).normal(size=(50, 3)).astype(np.float32) * 4
    assert np.array_equal(ObsNormalizer(p).normalize_obs(obs), vn.normalize_obs(obs))
    back = load_vecnormalize(p, vn.venv)
    for k in ("mean", "var", "count"):
        assert np.array_equal(getattr(back.obs_rms, k), getattr(vn.obs_rms, k))
        assert np.array_equal(getattr(back.ret_rms, k), getattr(vn.ret_rms, k))
    assert (back.clip_obs, back.gamma, back.epsilon) == (5.0, 0.9, vn.epsilon)
    assert np.array_equal(back.normalize_obs(obs), vn.normalize_obs(obs))


class _Marker:
    """A pickle that runs code when it is loaded: it makes a file."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (Path.touch, (Path(self.path),))


@needs_sb3
def test_a_pickled_vecnormalize_is_not_loaded(tmp_path):
    import pickle

    from agents.evaluate import SB3Agent

    shutil.copyfile(ROOT / "agents/pretrained/model.zip", tmp_path / "model.zip")
    marker = tmp_path / "code_ran"
    (tmp_path / "vecnormalize.pkl").write_bytes(pickle.dumps(_Marker(marker)))
    with pytest.raises(ValueError, match="is a pickle, and loading a pickle can run any code"):
        SB3Agent(tmp_path / "model.zip")
    assert not marker.exists()


@needs_sb3
def test_a_model_trained_with_statistics_needs_them(tmp_path):
    from agents.evaluate import SB3Agent

    shutil.copyfile(ROOT / "agents/pretrained/model.zip", tmp_path / "model.zip")
    shutil.copyfile(ROOT / "agents/pretrained/config.json", tmp_path / "config.json")
    with pytest.raises(ValueError, match="trained on normalised observations"):
        SB3Agent(tmp_path / "model.zip")


@needs_sb3
def test_the_shipped_statistics_give_the_actions_of_the_pickle_they_replace():
    from agents.evaluate import PRETRAINED_DIR, load_sb3_model
    from agents.normalization import ObsNormalizer

    model = load_sb3_model(PRETRAINED_DIR / "model.zip")
    norm = ObsNormalizer(PRETRAINED_DIR / "vecnormalize.json")
    n = model.observation_space.shape[0]
    obs = (np.random.default_rng(0).normal(size=(32, n)) * 3).astype(np.float32)
    a, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    want = json.loads((ROOT / "tests/agents/data/pretrained_actions.json").read_text())
    assert np.array_equal(np.asarray(a, dtype=np.float64), np.asarray(want["actions"]))


def _file_size_limit(limit):
    def apply():
        import resource

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # an error from write(), not a kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


def test_the_cli_under_a_file_size_limit_says_so_and_leaves_no_file(tmp_path):
    out = tmp_path / "hull"
    r = subprocess.run([*CLI, "hull", "--out", str(out)], env=ENV, capture_output=True,
                       text=True, timeout=300, preexec_fn=_file_size_limit(5000))  # fmt: skip
    assert r.returncode == 1, r.stderr
    assert "iceship hull: error:" in r.stderr and "could not be written: File too large" in r.stderr
    assert "Traceback" not in r.stderr
    assert list(out.iterdir()) == []
