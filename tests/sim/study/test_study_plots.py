"""The study's pictures draw on Figure objects: written, and the caller's backend left alone."""

import matplotlib
import numpy as np

from sim.ship.hull import HullParams, build_hull
from sim.step.driver import LoadHistory
from sim.study import plots


def _history(m: int = 50) -> LoadHistory:
    h = {f: np.zeros((m, 3)) for f in LoadHistory._fields}
    h["t"] = np.arange(1, m + 1) * 0.1
    h["force"] = np.column_stack([np.sin(h["t"]), np.cos(h["t"]), 0.1 * h["t"]]) * 1e5
    return LoadHistory(**h)


def _sweep_rows():
    return [
        {"value": v, "seed": s, "F_max_x_kN": 100.0 + v + s, "F_window_peak_mean_x_kN": 50.0 + v,
         "bow_angle_deg": 52.0, "bow_form": "wedge"}
        for v in (0.4, 0.6) for s in (0, 1)
    ]  # fmt: skip


def test_plots_keep_the_backend(other_backend, tmp_path):
    plots.plot_force_history(tmp_path / "f.png", _history(), title="t")
    plots.plot_sweep(tmp_path / "s.png", "thickness", _sweep_rows())
    plots.plot_hull(build_hull(HullParams()), tmp_path / "h.png")
    assert matplotlib.get_backend() == other_backend
    for name in ("f.png", "s.png", "h.png"):
        head = (tmp_path / name).read_bytes()[:8]
        assert head == b"\x89PNG\r\n\x1a\n", name  # a PNG whatever the backend


def test_the_snapshot_keeps_the_backend(other_backend, tmp_path):
    from sim.params import DomainParams, Scenario
    from sim.step.driver import Simulation

    sc = Scenario.paper_reference().replace(domain=DomainParams(120.0, 50.0))
    plots.plot_snapshot(tmp_path / "snap.png", Simulation(sc, seed=0))
    assert matplotlib.get_backend() == other_backend
    assert (tmp_path / "snap.png").read_bytes()[:4] == b"\x89PNG"
