"""The floe-hull list: against brute force, and a step bitwise that of a search every step."""

import hashlib

import numpy as np
import pytest

import sim
from sim.contact.broadphase import (
    build_cells,
    grid_shape,
    hull_pairs,
    max_displacement,
    min_image,
    min_image_xy,
)
from sim.ship import vessel as V
from sim.ship.mooring import MooringParams


def _brute_pairs(pos, outer, c, core, dil, ref, length, width, margin):
    """{(h, i)}: floe images nearest ``ref`` within R_o + R_h + r_h + margin of disk h."""
    img = ref[:2] + min_image_xy(pos[:, :2] - ref[:2], length, width)
    out = set()
    for h in range(c.shape[0]):
        d2 = ((img - c[h, :2]) ** 2).sum(axis=1) + (pos[:, 2] - c[h, 2]) ** 2
        rr = outer + core[h] + dil[h] + margin
        out |= {(h, int(i)) for i in np.flatnonzero(d2 < rr * rr)}
    return out


@pytest.mark.parametrize("margin", [0.0, 0.5, 3.0])
@pytest.mark.parametrize("ref", [(100.0, 50.0), (4.0, 97.0)])  # mid-domain, at a corner
def test_hull_pairs_equal_brute_force(margin, ref):
    rng = np.random.default_rng(int(margin * 10) + int(ref[0]))
    length, width, n = 200.0, 100.0, 3000
    pos = np.column_stack(
        [rng.uniform(0, length, n), rng.uniform(0, width, n), rng.uniform(-0.5, 0.5, n)]
    )
    outer = rng.uniform(1.5, 3.0, n)
    m = 40
    ref = np.array([*ref, 0.0])
    c = np.column_stack(
        [ref[0] + rng.uniform(-40, 40, m), ref[1] + rng.uniform(-8, 8, m), rng.uniform(-3, 0, m)]
    )
    core, dil = rng.uniform(0.5, 3.0, m), rng.uniform(0.2, 0.8, m)
    r_max = float(outer.max())
    ncx, ncy = grid_shape(length, width, 2 * r_max)
    cell_of, cell_start, cell_floes = (
        np.zeros(n, np.int64),
        np.zeros(ncx * ncy + 1, np.int64),
        np.zeros(n, np.int64),
    )
    build_cells(pos, length, width, ncx, ncy, cell_of, cell_start, cell_floes)
    hp_start, hp_floes = np.zeros(m + 1, np.int64), np.zeros(4, np.int64)
    args = (pos, outer, r_max, margin, length, width, ncx, ncy, cell_start, cell_floes)
    args += (c, core, dil, ref, hp_start)
    k = hull_pairs(*args, hp_floes)
    assert k < 0  # overflow reports the size needed
    hp_floes = np.zeros(-k, np.int64)
    assert hull_pairs(*args, hp_floes) == -k
    got = [(h, int(i)) for h in range(m) for i in hp_floes[hp_start[h] : hp_start[h + 1]]]
    assert len(got) == len(set(got))  # each floe at most once per disk
    want = _brute_pairs(pos, outer, c, core, dil, ref, length, width, margin)
    assert set(got) == want and len(want) > 20


def test_max_displacement_is_the_largest_min_image_displacement():
    rng = np.random.default_rng(3)
    ref = rng.uniform(0, 50, (500, 3))
    d = rng.normal(0, 0.3, (500, 3))
    d[7] = [1.5, -2.0, 0.1]  # the largest
    pos = ref + d
    pos[:, 0] %= 50.0  # across the periodic edges
    pos[:, 1] %= 40.0
    ref[:, 1] %= 40.0
    got = max_displacement(pos, ref, 50.0, 40.0)
    dd = np.column_stack(
        [
            [min_image(a, 50.0) for a in pos[:, 0] - ref[:, 0]],
            [min_image(a, 40.0) for a in pos[:, 1] - ref[:, 1]],
            pos[:, 2] - ref[:, 2],
        ]
    )
    assert got == pytest.approx(np.sqrt((dd**2).sum(axis=1)).max(), rel=1e-15)
    assert got == pytest.approx(np.sqrt(1.5**2 + 2.0**2 + 0.1**2), rel=1e-12)


def _moored(skin, mooring="spread", current=(0.5, 0.15)):
    """The paper's field drifting at an angle onto a free, moored ship (it moves and yaws)."""
    sc = sim.Scenario.paper_reference(dt=0.01).replace(
        vessel=V.VesselParams(mooring=MooringParams(kind=mooring)),
        water=sim.WaterParams(current=current),
        solver=sim.SolverParams(dt=0.01, neighbour_skin=skin),
    )
    return sim.Simulation(sc, seed=4)


def _fingerprint(s, steps):
    h = s.run(steps * s.dt)
    out = hashlib.sha256()
    for a in (h.force, h.moment, h.eta, s.positions, s.velocities):
        out.update(np.ascontiguousarray(a).tobytes())
    return out.hexdigest()


@pytest.mark.parametrize("mooring", ["spread", "turret"])
def test_step_with_the_list_is_bitwise_a_search_every_step(mooring):
    steps = 600
    a, b = _moored(0.5, mooring), _moored(0.0, mooring)
    fa, fb = _fingerprint(a, steps), _fingerprint(b, steps)
    assert int(b._buf.hp_info[1]) == steps  # skin 0: a search every step
    assert 1 < int(a._buf.hp_info[1]) < steps / 5  # the list is kept for many steps
    assert fa == fb
    assert np.abs(a.vessel_state().offset_vector).max() > 0.01  # the ship moved


def test_overflow_grows_the_list_and_repeats_the_step():
    a, b = _moored(0.5), _moored(0.5)
    a._buf = a._buf._replace(hp_floes=np.zeros(1, np.int64))
    assert _fingerprint(a, 300) == _fingerprint(b, 300)
    assert a._buf.hp_floes.size > 1


def test_a_hull_moved_outside_the_step_rebuilds_the_list():
    a, b = _moored(0.5), _moored(0.0)
    for s in (a, b):
        s.run(1.0)
        s.set_hull_motion(position=s.hull_pose[0][:2] + np.array([1.5, -0.7]))
    k = int(a._buf.hp_info[1])
    assert _fingerprint(a, 100) == _fingerprint(b, 100)
    assert int(a._buf.hp_info[1]) > k


def _paper(skin, **solver):
    sc = sim.Scenario.paper_reference(dt=0.01)
    return sim.Simulation(
        sc.replace(solver=sim.SolverParams(dt=0.01, neighbour_skin=skin, **solver)), seed=2
    )


def test_a_fast_turning_prescribed_hull_rebuilds_by_its_own_displacement():
    """The hull sweeps through still ice: the disks' displacement alone triggers rebuilds."""
    a, b = _paper(0.5), _paper(0.0)
    for s in (a, b):
        s.set_current((0.0, 0.0))
        s.set_hull_motion(velocity=np.array([1.5, 0.3]), yaw_rate=0.02)
    steps = 300
    assert _fingerprint(a, steps) == _fingerprint(b, steps)
    # the bow disks move ~1.5 m/s (plus the turn): at least one rebuild per 0.49 m of travel
    assert int(a._buf.hp_info[1]) >= steps * 0.01 * 1.5 / 0.49
    assert int(a._buf.hp_info[1]) < steps / 3


def test_storage_sort_with_a_hull_keeps_the_loads_bitwise():
    a = _paper(0.5, sort_min_floes=0, sort_interval=0.07)
    b = _paper(0.0, sort_min_floes=0, sort_interval=0.07)
    assert _fingerprint(a, 200) == _fingerprint(b, 200)
    assert 1 < int(a._buf.hp_info[1]) < 200


def test_a_copy_mid_run_continues_bitwise():
    import copy

    a = _moored(0.5)
    a.run(1.0)
    assert int(a._buf.hp_info[0]) == 1  # the list is kept at the copy
    b = copy.deepcopy(a)
    assert _fingerprint(a, 200) == _fingerprint(b, 200)
