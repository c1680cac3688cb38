"""The agents' pictures draw on Figure objects: written, and the caller's backend left alone."""

import matplotlib
import numpy as np

from agents.evaluate import plot_histories
from agents.train import EVAL_KEYS, plot_learning_curve, plot_learning_curves


def _history(n: int = 30) -> dict:
    t = np.arange(1, n + 1, dtype=float)
    return {
        "t": t, "dx": 0.1 * np.sin(t), "dy": 0.1 * np.cos(t), "offset": 0.1 * np.ones(n),
        "ice_force": 1e4 * t, "tension_max": 2e5 * np.ones(n), "watch_circle": np.array([5.0]),
    }  # fmt: skip


def _run(path, steps=(100, 200, 300)):
    (path / "eval").mkdir(parents=True)
    (path / "monitor").mkdir()
    e = len(steps)
    rec = {
        "timesteps": np.asarray(steps), "wall_s": 10.0 * np.arange(1, e + 1),
        "results": np.arange(2 * e, dtype=float).reshape(e, 2), "ep_lengths": np.ones((e, 2)),
        "survived": np.ones((e, 2), dtype=bool), "max_offset_m": np.ones((e, 2)),
    }  # fmt: skip
    assert set(rec) == set(EVAL_KEYS)
    np.savez(path / "eval" / "evaluations.npz", **rec)
    return path


def test_agent_plots_keep_the_backend(other_backend, tmp_path):
    plot_histories(tmp_path, [_history(), _history(20)], "baseline")
    runs = [_run(tmp_path / "a"), _run(tmp_path / "b")]
    plot_learning_curve(runs[0])
    plot_learning_curves({"sac": runs}, tmp_path / "curves.png", reference={"baseline": 1.0})
    assert matplotlib.get_backend() == other_backend
    for p in (
        tmp_path / "trajectory.png",
        tmp_path / "loads.png",
        runs[0] / "learning_curve.png",
        tmp_path / "curves.png",
    ):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", p
