"""The window's quiet updates passed in the kernel (sim.step.window_run) against Python's."""

import dataclasses

import numpy as np
import pytest

import sim
from sim.errors import SimulationError
from sim.ship.hull import HullParams
from sim.step import window_run

DT = 0.01


def _towed(dt: float = DT, parallel: bool = False) -> sim.Simulation:
    """A size distribution drifting in y past a hull towed at 2 m/s (window following)."""
    sc = sim.Scenario(
        ice=sim.IceParams(distribution=sim.FloeDistribution(d_max=15.0), concentration=0.5),
        water=sim.WaterParams(current=(0.1, 0.02)),
        domain=sim.DomainParams(100.0, 60.0, ice_inflow="fresh", window="follow"),
        solver=sim.SolverParams(dt=dt, parallel=parallel),
        hull=HullParams(),
        hull_heading=0.0,
    )
    s = sim.Simulation(sc, seed=3)
    s.set_hull_motion(velocity=(2.0, 0.0))
    return s


def _moored() -> sim.Simulation:
    """One floe size drifting at 1 m/s past the moored hull (the fixed window)."""
    sc = sim.Scenario.paper_reference(dt=DT, speed=1.0)
    sc = sc.replace(domain=dataclasses.replace(sc.domain, ice_inflow="fresh"))
    return sim.Simulation(sc, seed=2)


def _same(x, y, where: str = "state") -> None:
    """Assert two saved states equal bitwise (arrays by their bytes), nested."""
    assert type(x) is type(y), where
    if isinstance(x, dict):
        assert x.keys() == y.keys(), where
        for k in x:
            _same(x[k], y[k], f"{where}[{k!r}]")
    elif isinstance(x, (list, tuple)):
        assert len(x) == len(y), where
        for i, (u, v) in enumerate(zip(x, y, strict=True)):
            _same(u, v, f"{where}[{i}]")
    elif isinstance(x, np.ndarray):
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), where
    else:
        assert x == y, where


def _run(make, enabled: bool, calls, monkeypatch) -> tuple[sim.Simulation, list, int]:
    """(simulation, load rows of each call, Python window updates) of ``calls`` step calls."""
    monkeypatch.setattr(window_run, "ENABLED", enabled)
    s = make()
    n_py = [0]
    update = type(s)._update_window

    def counted(self):
        n_py[0] += 1
        update(self)

    monkeypatch.setattr(type(s), "_update_window", counted)
    rows = [s.step(k) for k in calls]
    monkeypatch.setattr(type(s), "_update_window", update)
    return s, rows, n_py[0]


@pytest.mark.parametrize("make", [_towed, _moored], ids=["towed", "moored"])
def test_quiet_updates_in_the_kernel_bitwise(make, monkeypatch):
    """Loads, floes, contacts and the window's bookkeeping equal with and without them."""
    calls = [1, 4, 137, 200, 3, 655, 500, 500]  # across updates and the 200-step chunks
    a, ra, na = _run(make, False, calls, monkeypatch)
    b, rb, nb = _run(make, True, calls, monkeypatch)
    for x, y in zip(ra, rb, strict=True):
        assert x.tobytes() == y.tobytes()
    _same(a.get_state(), b.get_state())
    assert a.ice_window == b.ice_window
    assert a._inflow.covered == b._inflow.covered
    assert a._inflow_done == b._inflow_done
    assert a.ice_window["inserted"] > 50 and a.ice_window["dropped"] > 10
    # every update in Python before; now most are passed in the kernel
    assert na == sum(calls) // a._inflow.every - 1  # the last is due at the next call
    print(f"window updates in Python: {na} -> {nb}")
    assert nb < 0.7 * na


def test_the_threaded_step_through_quiet_updates_bitwise(monkeypatch):
    """SolverParams(parallel=True): the kernel's threaded step, with and without them."""
    calls = [7, 200, 93]
    a, ra, _ = _run(lambda: _towed(parallel=True), False, calls, monkeypatch)
    b, rb, nb = _run(lambda: _towed(parallel=True), True, calls, monkeypatch)
    for x, y in zip(ra, rb, strict=True):
        assert x.tobytes() == y.tobytes()
    _same(a.get_state(), b.get_state())
    assert nb < 0.7 * (sum(calls) // b._inflow.every)


def test_a_quiet_update_is_one_the_exact_update_finds_quiet(monkeypatch):
    """At every update of a run: when the kernel's test says quiet, the exact one agrees."""
    monkeypatch.setattr(window_run, "ENABLED", False)
    s = _towed()
    seen = {"quiet": 0, "not": 0}
    update = type(s)._update_window

    def checked(self):
        if self._inflow.covered is None:
            return update(self)
        win, cov, px, pr = window_run._window_args(self)
        w = self._inflow
        ref = float(self._hull.ref[0])
        quiet = window_run.quiet_update(
            ref, w.steps, win, cov, px, pr, self._floes.pos, self._props.outer_radius
        )
        if quiet:
            # what the exact update would leave: covered advanced, nothing dropped or added
            probe = type(w).__new__(type(w))
            probe.__dict__.update(w.__dict__)
            probe.pass_quiet(ref, w.steps, self._current, self._prm.dt)
            keep, new = w.update(self)
            assert keep.all() and new is None
            assert w.covered == probe.covered
            assert abs(cov[0] - w.covered[0]) < 1e-9 and abs(cov[1] - w.covered[1]) < 1e-9
            self._inflow_done = self._step_count
            seen["quiet"] += 1
        else:
            seen["not"] += 1
            update(self)

    monkeypatch.setattr(type(s), "_update_window", checked)
    s.step(1500)
    assert seen["quiet"] > 100 and seen["not"] > 20


def test_a_failure_stops_where_it_did(monkeypatch):
    """A floe made non-finite mid-run fails at the same time with the same reason."""
    out = []
    for enabled in (False, True):
        monkeypatch.setattr(window_run, "ENABLED", enabled)
        s = _towed()
        s.step(303)
        s._floes.vel[3, 0] = np.nan
        with pytest.raises(SimulationError) as e:
            s.step(400)
        out.append((e.value.time, e.value.reason, str(e.value)))
    assert out[0] == out[1]


def test_fused_only_with_the_plain_window(monkeypatch):
    s = sim.Simulation(sim.Scenario.paper_reference(dt=DT), seed=0)  # periodic
    assert not window_run.fused(s)
    t = _towed()
    assert window_run.fused(t)
    xy = dataclasses.replace(t.scenario.domain, window="follow_xy")
    assert not window_run.fused(sim.Simulation(t.scenario.replace(domain=xy), seed=3))
    monkeypatch.setattr(window_run, "ENABLED", False)
    assert not window_run.fused(t)
