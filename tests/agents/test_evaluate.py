"""The evaluation harness: documented keys, CSV/plots, deterministic for a seed."""

import json

import pytest

from agents.cli import main

KEYS = (
    "max_offset_m",
    "rms_offset_m",
    "p95_offset_m",
    "time_outside_watch_circle_s",
    "max_heading_error_deg",
    "rms_heading_error_deg",
    "peak_line_tension_kN",
    "mean_line_tension_kN",
    "peak_ice_force_kN",
    "mean_thrust_utilisation",
    "max_thrust_utilisation",
    "episode_return",
)
ARGS = [
    "--episodes",
    "2",
    "--seed",
    "5",
    "--max-steps",
    "8",
    "--domain",
    "120",
    "80",
    "--turning-drift",
    "0.001",
    "--quiet",
]


def test_evaluate_writes_metrics_and_is_deterministic(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["evaluate", "--agent", "baseline", "--out", str(a), *ARGS]) == 0
    assert "| baseline |" in capsys.readouterr().out
    assert main(["evaluate", "--agent", "baseline", "--out", str(b), "--no-plots", *ARGS]) == 0
    ta, tb = (a / "metrics.json").read_text(), (b / "metrics.json").read_text()
    assert ta == tb
    m = json.loads(ta)
    assert m["agent"] == "baseline" and len(m["episodes"]) == 2
    for k in KEYS:
        assert k in m["mean"]
        for e in m["episodes"]:
            assert k in e
    assert [e["seed"] for e in m["episodes"]] == [5, 6]
    assert (a / "metrics.csv").read_text().splitlines()[0].startswith("episode,seed,max_offset_m")
    assert (a / "trajectory.png").exists() and (a / "loads.png").exists()


def test_same_episodes_for_every_agent(tmp_path):
    out = tmp_path / "cmp"
    assert (
        main(["evaluate", "--agent", "passive", "pid", "--out", str(out), "--no-plots", *ARGS]) == 0
    )
    p = json.loads((out / "passive" / "metrics.json").read_text())
    q = json.loads((out / "pid" / "metrics.json").read_text())
    for ep, eq in zip(p["episodes"], q["episodes"], strict=True):
        assert ep["conditions"] == eq["conditions"]
        assert eq["mean_thrust_utilisation"] > 0 and ep["max_thrust_utilisation"] == 0
    assert (out / "comparison.md").exists()


def test_unknown_agent(capsys):
    assert main(["evaluate", "--agent", "nobody", *ARGS]) == 2


def test_metric_values_of_a_hand_made_episode():
    import numpy as np

    from agents.evaluate import episode_metrics

    # four 1 s control steps; watch circle 2 m; values chosen so each metric is exact
    h = {
        "offset": np.array([1.0, 3.0, 1.0, 3.0]),
        "heading_error": np.radians([-2.0, 4.0, 0.0, 2.0]),
        "tension_max": np.array([100e3, 300e3, 200e3, 200e3]),
        "ice_force": np.array([10e3, 20e3, 30e3, 40e3]),
        "ice_force_peak": np.array([15e3, 50e3, 35e3, 45e3]),
        "thrust_util": np.array([0.0, 0.5, 1.0, 0.5]),
    }
    m = episode_metrics(h, ret=-2.5, watch=2.0, dt=1.0, terminated=True, reason="excursion")
    assert m["max_offset_m"] == 3.0
    assert m["rms_offset_m"] == pytest.approx(np.sqrt(5.0))  # (1 + 9 + 1 + 9) / 4
    assert m["p95_offset_m"] == pytest.approx(3.0)
    assert m["time_outside_watch_circle_s"] == 2.0  # two steps beyond 2 m
    assert m["max_heading_error_deg"] == pytest.approx(4.0)
    assert m["rms_heading_error_deg"] == pytest.approx(np.sqrt(6.0))  # (4 + 16 + 0 + 4) / 4
    assert m["peak_line_tension_kN"] == pytest.approx(300.0)
    assert m["mean_line_tension_kN"] == pytest.approx(200.0)
    assert m["peak_ice_force_kN"] == pytest.approx(50.0)
    assert m["mean_ice_force_kN"] == pytest.approx(25.0)
    assert m["mean_thrust_utilisation"] == 0.5 and m["max_thrust_utilisation"] == 1.0
    assert m["episode_return"] == -2.5 and m["length_s"] == 4.0
    assert m["terminated"] is True and m["termination_reason"] == "excursion"


@pytest.mark.parametrize(
    "kw, name",
    [({"episodes": 0}, "episodes"), ({"episodes": -1}, "episodes"), ({"seed": 1.5}, "seed"),
     ({"max_steps": 0}, "max_steps"), ({"gif_every": -1}, "gif_every"),
     ({"mooring": "anchor"}, "mooring"), ({"turning_drift": float("nan")}, "turning_drift")],
)  # fmt: skip
def test_eval_config_refuses_bad_values(kw, name):
    from agents.evaluate import EvalConfig

    with pytest.raises(ValueError, match=name):
        EvalConfig(**kw)


def test_trajectory_zooms_to_the_path():
    import numpy as np

    from agents.evaluate import trajectory_half_width

    cm = {"dx": np.array([0.0, 0.02, -0.01]), "dy": np.array([0.0, 0.005, 0.03])}
    assert trajectory_half_width([cm]) == pytest.approx(0.033)  # 3 cm + 10 %, not the 5 m circle
    assert trajectory_half_width([{"dx": np.zeros(2), "dy": np.zeros(2)}]) == 1e-3


def test_evaluate_shows_progress_in_steps(tmp_path, capsys):
    from agents.evaluate import EvalConfig, evaluate

    cfg = EvalConfig(episodes=1, max_steps=3, env_kwargs={"domain": (120.0, 80.0)})
    evaluate("passive", cfg, out=None, quiet=False)
    err = capsys.readouterr().err
    assert "episode 1/1" in err and "3/3" in err and "step" in err
