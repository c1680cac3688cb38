"""iceship benchmark: the fixed protocol's episodes, statistics and files."""

import json

import pytest

from agents.benchmark import BENCHMARK_STAT_KEYS, summarise
from agents.cli import PRESETS, main
from iceship_env.presets import PRESETS as ENV_PRESETS
from iceship_env.seeds import benchmark_seeds

CELL_KEYS = {"score_mean", "score_se", "survival_rate", *BENCHMARK_STAT_KEYS, "episodes"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for jobs in ("1", "2"):
        d = tmp_path_factory.mktemp(f"bench{jobs}")
        argv = ["benchmark", "--agent", "passive", "baseline", "--preset", "calm", "--mooring",
                "spread", "--episodes", "2", "--duration", "20", "--jobs", jobs, "--out",
                str(d), "--quiet"]  # fmt: skip
        assert main(argv) == 0
        out[jobs] = d
    return out


def test_benchmark_json_has_every_key_and_the_seeds(runs):
    assert PRESETS == tuple(ENV_PRESETS)
    table = json.loads((runs["1"] / "benchmark.json").read_text())
    assert set(table) == {"spread"} and set(table["spread"]) == {"passive", "baseline"}
    for agent in ("passive", "baseline"):
        cell = table["spread"][agent]["calm"]
        assert CELL_KEYS <= set(cell)
        eps = cell["episodes"]
        assert [e["seed"] for e in eps] == benchmark_seeds("calm", 2)
        assert all(e["length_s"] == 20.0 for e in eps)
        assert cell["score_mean"] == pytest.approx(sum(e["episode_return"] for e in eps) / 2)
    assert table["spread"]["passive"]["calm"]["mean_thrust_utilisation"] == 0.0
    md = (runs["1"] / "benchmark.md").read_text()
    assert "| baseline | calm |" in md and "### mooring: spread" in md


def test_benchmark_is_deterministic_for_any_job_count(runs):
    a = (runs["1"] / "benchmark.json").read_text()
    b = (runs["2"] / "benchmark.json").read_text()
    assert a == b


def test_summary_statistics_on_hand_made_episodes():
    eps = [
        {"score": 10.0, "survived": True, "max_offset_m": 1.0, "peak_line_tension_kN": 200.0,
         "peak_ice_force_kN": 50.0, "mean_thrust_utilisation": 0.5, "max_thrust_utilisation": 1},
        {"score": 20.0, "survived": False, "max_offset_m": 3.0, "peak_line_tension_kN": 300.0,
         "peak_ice_force_kN": 70.0, "mean_thrust_utilisation": 0.7, "max_thrust_utilisation": 1},
    ]  # fmt: skip
    s = summarise(eps)
    assert s["score_mean"] == 15.0 and s["score_se"] == pytest.approx(5.0)  # sd 7.07 / sqrt 2
    assert s["survival_rate"] == 0.5 and s["max_offset_m"] == 2.0
    assert s["peak_line_tension_kN"] == 250.0 and s["mean_thrust_utilisation"] == pytest.approx(0.6)


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["--episodes", "21"], "episodes"),
        (["--episodes", "0"], "--episodes"),
        (["--preset", "stormy"], "--preset"),
        (["--mooring", "rigid"], "--mooring"),
        (["--duration", "0"], "--duration"),
    ],
)
def test_benchmark_refuses(argv, flag, tmp_path, capsys):
    assert main(["benchmark", *argv, "--out", str(tmp_path / "b"), "--quiet"]) == 2
    assert flag in capsys.readouterr().err
