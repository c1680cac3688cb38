"""iceship benchmark: the fixed protocol's episodes, statistics and files."""

import json

import pytest

from agents.benchmark import BENCHMARK_STAT_KEYS, paired_differences, summarise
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
    paired = table["spread"]["passive"]["calm"]["paired_vs_baseline"]
    d = [x["score"] - y["score"] for x, y in zip(table["spread"]["passive"]["calm"]["episodes"],
         table["spread"]["baseline"]["calm"]["episodes"], strict=True)]  # fmt: skip
    assert paired["score"]["mean"] == pytest.approx(sum(d) / 2)
    assert "paired_vs_baseline" not in table["spread"]["baseline"]["calm"]
    assert "Paired by seed against the baseline" in md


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


def _ep(seed, score, survived=True, off=1.0):
    return {"seed": seed, "score": score, "survived": survived, "max_offset_m": off,
            "peak_line_tension_kN": 200.0, "peak_ice_force_kN": 50.0,
            "mean_thrust_utilisation": 0.5, "max_thrust_utilisation": 1.0}  # fmt: skip


def test_paired_differences_on_hand_made_episodes():
    ref = summarise([_ep(1, 10.0), _ep(2, 20.0), _ep(3, 30.0), _ep(4, 40.0)])
    # +2, +4, +2, +4: mean 3, sd 1.1547, se 0.577 -> beats
    better = summarise([_ep(1, 12.0), _ep(2, 24.0), _ep(3, 32.0), _ep(4, 44.0, off=0.5)])
    d = paired_differences(better, ref)
    assert d["score"]["mean"] == pytest.approx(3.0)
    assert d["score"]["se"] == pytest.approx(2.0 / 3**0.5 / 2)
    assert d["score"]["n_positive"] == 4 and d["beats"]
    assert d["max_offset_m"]["mean"] == pytest.approx(-0.125)
    # a large mean gain from one episode only is not > 2 SE
    lucky = summarise([_ep(1, 10.0), _ep(2, 20.0), _ep(3, 30.0), _ep(4, 140.0)])
    assert not paired_differences(lucky, ref)["beats"]
    # better scores but a lower survival rate do not beat the reference
    died = summarise([_ep(1, 12.0), _ep(2, 24.0, False), _ep(3, 32.0), _ep(4, 44.0)])
    assert not paired_differences(died, ref)["beats"]
    with pytest.raises(ValueError, match="seeds"):
        paired_differences(summarise([_ep(9, 1.0)] * 4), ref)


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
