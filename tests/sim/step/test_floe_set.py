"""Floes added to and removed from a running simulation (Simulation.add_floes, remove_floes)."""

import numpy as np
import pytest

import sim

DT = 0.01


def _sim(seed: int = 2, **solver) -> sim.Simulation:
    sc = sim.Scenario(
        ice=sim.IceParams(concentration=0.75),
        domain=sim.DomainParams(60.0, 40.0),
        water=sim.WaterParams(current=(0.3, 0.1)),
        solver=sim.SolverParams(dt=DT, **solver),
    )
    s = sim.Simulation(sc, seed=seed)
    rng = np.random.default_rng(1)
    v = s.velocities + rng.normal(0.0, 0.3, (s.n_floes, 3)) * (1, 1, 0)
    return sim.Simulation(sc, positions=s.positions, velocities=v)


def _edit(s: sim.Simulation) -> None:
    """Remove every fifth floe, then add two into the holes of the first two removed."""
    gone = np.zeros(s.n_floes, dtype=bool)
    gone[::5] = True
    where = s.positions[gone][:2]
    s.remove_floes(gone)
    s.add_floes(where, velocities=np.zeros((2, 3)))


def test_remove_keeps_the_others_in_order():
    s = _sim()
    s.step(100)
    assert s._buf.n_prev[0] > 0  # contacts with histories
    pos, vel = s.positions, s.velocities
    gone = np.zeros(s.n_floes, dtype=bool)
    gone[[0, 3, 10]] = True
    s.remove_floes(gone)
    assert s.n_floes == pos.shape[0] - 3
    assert np.array_equal(s.positions, pos[~gone])
    assert np.array_equal(s.velocities, vel[~gone])
    k = int(s._buf.n_prev[0])
    i, j = s._buf.prev_i[:k], s._buf.prev_j[:k]
    assert np.all(i < j) and np.all(j < s.n_floes)
    assert np.all(np.diff(i * s.n_floes + j) > 0)  # still sorted by (i, j)
    s.step(100)
    assert np.all(np.isfinite(s.positions))


def test_add_appends_floes_with_their_properties():
    s = _sim()
    n = s.n_floes
    gone = np.zeros(n, dtype=bool)
    gone[5] = True
    hole = s.positions[5]
    s.remove_floes(gone)
    s.add_floes(hole[None, :] + (0.0, 0.0, 0.0), velocities=[[0.3, 0.1, 0.0]])
    assert s.n_floes == n
    assert np.array_equal(s.positions[-1], hole)
    assert s.masses[-1] == s.masses[0] and s.floe_classes[-1] == 0
    s.step(50)
    assert np.all(np.isfinite(s.positions))


def test_edits_are_deterministic_and_survive_save_restore():
    a, b = _sim(), _sim()
    for s in (a, b):
        s.step(60)
        _edit(s)
        s.step(60)
    assert a.positions.tobytes() == b.positions.tobytes()
    c = sim.Simulation.from_state(a.scenario, a.get_state())
    a.step(80)
    c.step(80)
    assert a.positions.tobytes() == c.positions.tobytes()


def test_edits_with_a_sorted_storage():
    a = _sim(sort_interval=0.2, sort_min_floes=0)
    a.step(45)  # sorted at step 0 and 20, 40: internal order differs from the public
    assert a._ids is not None
    pos = a.positions
    gone = np.zeros(a.n_floes, dtype=bool)
    gone[[1, 7]] = True
    a.remove_floes(gone)
    assert np.array_equal(a.positions, pos[~gone])
    a.add_floes(pos[[1]])
    assert np.array_equal(a.positions[-1], pos[1])
    a.step(50)
    assert np.all(np.isfinite(a.positions))


def test_bad_input_refused():
    s = _sim()
    with pytest.raises(ValueError, match="mask"):
        s.remove_floes(np.zeros(3, dtype=bool))
    with pytest.raises(ValueError, match="mask"):
        s.remove_floes(np.zeros(s.n_floes))
    with pytest.raises(ValueError, match="positions"):
        s.add_floes(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="floe_classes"):
        s.add_floes(np.zeros((1, 3)), floe_classes=[1])
