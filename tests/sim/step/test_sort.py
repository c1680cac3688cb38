"""Re-sorting the floes' internal storage by grid cell (SolverParams.sort_interval).

The sort keeps neighbours close in memory at large N; it must not change the physics (only
the order of force sums, i.e. round-off), the caller's floe order, the contact histories,
the determinism of a run split into calls, or a save/restore.
"""

import dataclasses

import numpy as np
import pytest

import sim
from sim.step.world_step import LOAD_SLICES as COLS

DT = 0.005


def _scenario(sort_interval: float) -> sim.Scenario:
    ice = sim.IceParams(concentration=0.8)
    return sim.Scenario(
        ice=ice,
        domain=sim.DomainParams(80.0, 60.0),
        water=sim.WaterParams(current=(0.4, 0.1)),
        solver=sim.SolverParams(dt=DT, sort_interval=sort_interval, sort_min_floes=0),
    )


def _field(sc: sim.Scenario):
    """A dense field in shuffled order with random velocities and tilts (many contacts)."""
    base = sim.Simulation(sc, seed=4)
    n = base.n_floes
    rng = np.random.default_rng(5)
    perm = rng.permutation(n)
    pos = base.positions[perm]
    pos[:, 2] = sc.level_floe_height
    vel = rng.normal(0.0, 0.3, (n, 3)) * [1.0, 1.0, 0.0]
    a = rng.uniform(0.0, 0.03, n)
    az = rng.uniform(0.0, 2 * np.pi, n)
    quat = np.column_stack(
        [np.cos(a / 2), np.sin(a / 2) * np.cos(az), np.sin(a / 2) * np.sin(az), np.zeros(n)]
    )
    return {"positions": pos, "velocities": vel, "orientations": quat}


@pytest.fixture(scope="module")
def runs():
    """The same field run 300 steps without sorting and with a sort every 100 steps."""
    plain = sim.Simulation(_scenario(0.0), **_field(_scenario(0.0)))
    srt = sim.Simulation(_scenario(100 * DT), **_field(_scenario(0.0)))
    hp = plain.step(300)
    hs = srt.step(300)
    return plain, srt, hp, hs


def test_sort_reorders_storage_not_the_callers_order(runs):
    plain, srt, hp, hs = runs
    assert srt._ids is not None and not np.array_equal(srt._ids, np.arange(srt.n_floes))
    # the storage is in cell order after a sort: far fewer long index jumps between pairs
    k = int(srt._buf.n_prev[0])
    kp = int(plain._buf.n_prev[0])
    span_s = np.median(np.abs(srt._buf.prev_j[:k] - srt._buf.prev_i[:k]))
    span_p = np.median(np.abs(plain._buf.prev_j[:kp] - plain._buf.prev_i[:kp]))
    assert span_s < 0.2 * span_p
    # physics unchanged up to round-off of the reordered force sums (300 steps, 1.5 s)
    assert np.array_equal(hp[:, COLS["n_contacts"]], hs[:, COLS["n_contacts"]])  # contact counts
    assert np.allclose(srt.positions, plain.positions, rtol=0, atol=1e-9)
    assert np.allclose(srt.velocities, plain.velocities, rtol=0, atol=1e-9)
    assert np.allclose(srt.orientations, plain.orientations, rtol=0, atol=1e-9)
    assert np.allclose(srt.angular_velocities, plain.angular_velocities, rtol=0, atol=1e-9)
    assert np.allclose(
        hs[:, COLS["drag"]], hp[:, COLS["drag"]], rtol=1e-9, atol=1e-6
    )  # floe drag [N]


def test_sort_carries_the_contact_histories(runs):
    plain, srt, _, _ = runs
    # every contact of the plain run, with its tangential force (stored for body i = the
    # lower index), is in the sorted run under the relabelled pair
    k = int(plain._buf.n_prev[0])
    assert k > 30
    ks = int(srt._buf.n_prev[0])
    ids = srt._ids
    bs, bp = srt._buf, plain._buf
    got = {}
    for i, j, ft in zip(bs.prev_i[:ks], bs.prev_j[:ks], bs.prev_ft[:ks], strict=True):
        a, b = int(ids[i]), int(ids[j])
        got[(a, b) if a < b else (b, a)] = ft if a < b else -ft
    moving = 0
    for i, j, ft in zip(bp.prev_i[:k], bp.prev_j[:k], bp.prev_ft[:k], strict=True):
        other = got[(int(i), int(j))]
        assert np.allclose(other, ft, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(ft).max()))
        moving += np.abs(ft).max() > 1.0
    assert moving > 10  # the histories compared are not all zero


def test_sort_is_deterministic_however_split_and_restores_bitwise():
    sc = _scenario(40 * DT)
    a = sim.Simulation(sc, **_field(sc))
    b = sim.Simulation(sc, **_field(sc))
    a.step(150)
    for k in (1, 38, 3, 41, 67):  # crosses the sorts at steps 40, 80, 120
        b.step(k)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.angular_velocities, b.angular_velocities)
    c = sim.Simulation.from_state(sc, a.get_state())
    ha = a.step(90)
    hc = c.step(90)
    assert np.array_equal(ha, hc)
    assert np.array_equal(a.positions, c.positions)
    assert np.array_equal(a.velocities, c.velocities)


def test_sort_maps_the_offending_floe_to_the_callers_index():
    sc = _scenario(10 * DT)
    s = sim.Simulation(sc, **_field(sc))
    s.step(10)
    s.step(1)  # sorted at step 10
    e = 7
    row = int(s._rank[e])
    assert row != e
    s._floes.vel[row, 0] = np.nan
    with pytest.raises(sim.SimulationError, match="non-finite") as ei:
        s.step(20)
    assert ei.value.floe == e


def test_small_fields_are_not_sorted_by_default():
    sc = dataclasses.replace(_scenario(0.0), solver=sim.SolverParams(dt=DT))
    s = sim.Simulation(sc, seed=1)
    s.step(5)
    assert s._ids is None  # under sort_min_floes (10 000): storage in the caller's order
    with pytest.raises(ValueError, match="solver.sort_interval"):
        sim.SolverParams(sort_interval=-1.0)
    with pytest.raises(ValueError, match="solver.sort_min_floes"):
        sim.SolverParams(sort_min_floes=-1)


def test_sort_with_the_hull_keeps_loads_and_hull_histories():
    ref = sim.Scenario.paper_reference()
    srt_sc = dataclasses.replace(
        ref,
        solver=dataclasses.replace(ref.solver, sort_interval=50 * ref.solver.dt, sort_min_floes=0),
    )
    warm = sim.Simulation(ref, seed=0)
    warm.run(30.0)  # the floes have reached the bow
    state = warm.get_state()
    plain = sim.Simulation.from_state(ref, state)
    srt = sim.Simulation.from_state(srt_sc, state)  # sorted at its first step (6000 % 50 = 0)
    srt._sort_by_cell()  # as the first step would; check the hull bookkeeping right after it
    b = srt._buf
    m = int(b.n_hull_prev[0])
    held_rows = np.flatnonzero(np.any(b.hull_ft != 0.0, axis=1))
    assert held_rows.size > 3 and set(held_rows.tolist()) <= set(b.hull_prev[:m].tolist())
    assert np.all(np.diff(b.hull_prev[:m]) > 0)
    hp = plain.step(400)
    hs = srt.step(400)
    assert srt._ids is not None
    assert np.abs(hp[:, COLS["force"]][:, 0]).max() > 1e4  # the floes load the hull
    fm = np.r_[COLS["force"], COLS["moment"]]  # the hull's load columns
    assert np.allclose(hs[:, fm], hp[:, fm], rtol=1e-6, atol=1e-6 * np.abs(hp[:, fm]).max())
    held = np.any(plain._buf.hull_ft != 0.0, axis=1)
    assert held.sum() > 3
    ft_s = srt._buf.hull_ft[srt._rank]  # in the caller's order
    assert np.allclose(ft_s, plain._buf.hull_ft, rtol=1e-6, atol=1e-6 * np.abs(ft_s).max())
