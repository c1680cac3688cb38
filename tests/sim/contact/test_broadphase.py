"""The neighbour list's two-level grid: against brute force, its work per floe, its choice."""

import numpy as np
import pytest

import sim
from sim.contact.broadphase import (
    NeighbourGrid,
    brute_force_pairs,
    build_level_cells,
    floe_pairs,
    footprint,
    grid_shape,
    level_cells,
    min_image_xy,
    neighbour_grid,
)
from sim.ice.floe_distribution import pack_floes

SKIN = 0.5


def _grid(outer, r_split, length, width, margin):
    """The grid with small floes up to ``r_split`` (one level when no floe is larger)."""
    ncx, ncy = grid_shape(length, width, 2 * r_split + margin)
    large = outer[outer > r_split]
    if large.size == 0:
        return NeighbourGrid(float(r_split), ncx, ncy, 0, 0, ncx * ncy, outer.size)
    mcx, mcy = grid_shape(length, width, 2 * outer.max() + margin)
    n_fp = 0
    for r in large:
        reach = float(r) + r_split + margin
        n_fp += (
            footprint(0.0, reach, length / ncx, ncx)[1] * footprint(0.0, reach, width / ncy, ncy)[1]
        )
    cells = level_cells(ncx, ncy, mcx, mcy)
    return NeighbourGrid(float(r_split), ncx, ncy, mcx, mcy, cells, outer.size + n_fp)


def _pairs(pos, outer, length, width, margin, g):
    """(k, 2) pairs of one build on grid ``g`` and its counts [tests, visits]."""
    n = pos.shape[0]
    cell_of = np.zeros(n, np.int64)
    cell_start = np.zeros(g.n_cells + 1, np.int64)
    cell_floes = np.zeros(g.n_entries, np.int64)
    args = (length, width, g.ncx, g.ncy, g.mcx, g.mcy, cell_of, cell_start, cell_floes)
    assert build_level_cells(pos, outer, margin, g.r_split, *args) == g.n_entries
    counts = np.zeros(2, np.int64)
    cap = 8
    while True:
        pi, pj = np.zeros(cap, np.int64), np.zeros(cap, np.int64)
        k = floe_pairs(pos, outer, margin, g.r_split, *args, pi, pj, counts)
        if k >= 0:
            return np.stack([pi[:k], pj[:k]], axis=1), counts.copy()
        cap = -k  # overflow reports the size needed


def _random_field(rng, n, length, width, frac_large, ratio):
    """Uniform centres (overlaps allowed), radii ~1 m and a fraction ``ratio`` times larger."""
    big = rng.uniform(size=n) < frac_large
    outer = np.where(big, ratio, 1.0) * rng.uniform(0.8, 1.0, n)
    pos = np.column_stack(
        [rng.uniform(0, length, n), rng.uniform(0, width, n), rng.normal(0, 0.3, n)]
    )
    return pos, outer


def _check_all_splits(pos, outer, length, width, margin):
    """Every split (the chosen one and forced ones) lists exactly the brute-force pairs."""
    ref = brute_force_pairs(pos, outer + 0.5 * margin, length, width)
    chosen = neighbour_grid(outer, outer.max(), length, width, margin)
    grids = [chosen] + [
        _grid(outer, float(rc), length, width, margin)
        for rc in np.quantile(outer, [0.05, 0.5, 0.9, 0.97, 1.0])
    ]
    assert any(g.mcx > 0 for g in grids)  # two levels were exercised
    for g in grids:
        got, _ = _pairs(pos, outer, length, width, margin, g)
        assert np.array_equal(got, ref), g
    return chosen, ref


@pytest.mark.parametrize(
    "n,length,width,frac,ratio",
    [
        (400, 120.0, 80.0, 0.03, 5.0),  # a few floes 5x larger
        (300, 60.0, 45.0, 0.15, 5.0),  # large floes spanning many fine cells
        (150, 30.0, 200.0, 0.05, 8.0),  # a footprint as wide as the domain along x
        (60, 14.0, 6.0, 0.1, 2.5),  # under 3 fine cells along y, one coarse cell
    ],
)
@pytest.mark.parametrize("margin", [0.0, SKIN])
def test_two_level_pairs_equal_brute_force(n, length, width, frac, ratio, margin):
    rng = np.random.default_rng(n + int(length))
    pos, outer = _random_field(rng, n, length, width, frac, ratio)
    _check_all_splits(pos, outer, length, width, margin)


def test_two_level_pairs_across_the_periodic_edges():
    rng = np.random.default_rng(7)
    length, width = 80.0, 60.0
    # large floes at the corners and on the edges, small ones in bands along all edges
    big = np.array([[0.1, 0.2], [79.95, 59.9], [0.0, 30.0], [40.0, 59.99], [79.99, 0.01]])
    n_small = 400
    u = rng.uniform(0.0, 1.0, (n_small, 2)) * (length, width)
    edge = rng.integers(0, 4, n_small)
    d = rng.uniform(-4.0, 4.0, n_small)
    u[edge == 0, 0] = d[edge == 0] % length
    u[edge == 1, 1] = d[edge == 1] % width
    u[edge == 2, 0] = (length + d[edge == 2]) % length
    u[edge == 3, 1] = (width + d[edge == 3]) % width
    xy = np.concatenate([u[:200], big, u[200:]])  # large floes mid-index: pairs both ways
    n = xy.shape[0]
    pos = np.column_stack([xy, rng.normal(0.0, 0.2, n)])
    outer = rng.uniform(0.8, 1.0, n)
    outer[200:205] = [5.0, 4.5, 5.0, 4.0, 4.8]
    _, ref = _check_all_splits(pos, outer, length, width, SKIN)
    # some listed pairs reach across an edge (their raw and minimum-image offsets differ)
    raw = pos[ref[:, 1], :2] - pos[ref[:, 0], :2]
    wrapped = np.any(np.abs(raw - min_image_xy(raw, length, width)) > 1.0, axis=1)
    big_pair = (outer[ref[:, 0]] > 3.0) | (outer[ref[:, 1]] > 3.0)
    assert np.count_nonzero(wrapped & big_pair) >= 10


def _packed(ratio, n, seed=0):
    """A packed field (concentration 0.6) of 1-m floes with 1 % ``ratio`` times larger."""
    rad = np.ones(n)
    rad[: max(1, n // 100)] = ratio  # largest first
    side = np.sqrt(np.pi * np.sum(rad**2) / 0.6)
    xy = pack_floes(np.random.default_rng(seed), side, side, rad)
    pos = np.column_stack([xy, np.zeros(n)])
    return pos, rad, side


def test_candidates_per_floe_do_not_grow_with_the_largest_floe():
    """Distance tests per floe in one build: bounded with two levels, ~ratio^2 with one."""
    n = 1500
    tests = {}
    for ratio in (1.0, 3.0, 5.0, 8.0):
        pos, rad, side = _packed(ratio, n)
        g2 = neighbour_grid(rad, rad.max(), side, side, SKIN)
        g1 = _grid(rad, float(rad.max()), side, side, SKIN)  # cells from the largest floe
        p2, c2 = _pairs(pos, rad, side, side, SKIN, g2)
        p1, c1 = _pairs(pos, rad, side, side, SKIN, g1)
        assert np.array_equal(p1, p2)
        assert (g2.mcx > 0) == (ratio > 1.0)
        tests[ratio] = (c1[0] / n, c2[0] / n)
    base = tests[1.0][1]  # equal floes: about 4.5 tests per floe
    for ratio in (3.0, 5.0, 8.0):
        one, two = tests[ratio]
        assert two < 1.5 * base, tests
        assert one > 0.5 * ratio**2 * base, tests  # the one-level grid's cost


def test_equal_floes_keep_the_one_level_grid():
    length, width = 200.0, 70.0
    r = np.full(300, 2.5)
    g = neighbour_grid(r, 2.5, length, width, SKIN)
    assert (g.mcx, g.mcy, g.r_split) == (0, 0, 2.5)
    assert (g.ncx, g.ncy) == grid_shape(length, width, 2 * 2.5 + SKIN)
    assert (g.n_cells, g.n_entries) == (g.ncx * g.ncy, 300)
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    p = s._prm
    assert (p.nbx, p.nby, p.nl_split) == (0, 0, p.max_outer_radius)
    assert (p.nlx, p.nly) == grid_shape(p.length, p.width, 2 * p.max_outer_radius + p.skin)


DIST = sim.FloeDistribution(d_min=5.0, d_max=25.0, size_classes=3, thicknesses=(1.0,))


@pytest.fixture(scope="module")
def unequal():
    """A 5-25 m field with the hull, in a current that pushes the floes onto it."""
    from sim.ship.hull import HullParams

    sc = sim.Scenario(
        ice=sim.IceParams(concentration=0.7, distribution=DIST),
        domain=sim.DomainParams(180.0, 140.0),
        solver=sim.SolverParams(dt=0.01, neighbour_skin=0.05),
        water=sim.WaterParams(current=(1.0, 0.2)),
        hull=HullParams(),
    )
    s = sim.Simulation(sc, seed=2)
    return sc, s.get_state()


def _one_level(s):
    p = s._prm
    ncx, ncy = grid_shape(p.length, p.width, 2 * p.max_outer_radius + p.skin)
    s._prm = p._replace(nl_split=p.max_outer_radius, nlx=ncx, nly=ncy, nbx=0, nby=0)
    s._buf.nl_info[0] = 0


def _run(s, steps):
    loads = s.step(steps)
    st = s.get_state()
    return loads, st


def test_two_level_step_is_bitwise_the_one_level_step(unequal):
    sc, state = unequal
    a = sim.Simulation.from_state(sc, state)
    assert a._prm.nbx > 0  # the field took two levels
    b = sim.Simulation.from_state(sc, state)
    _one_level(b)
    la, sa = _run(a, 150)
    lb, sb = _run(b, 150)
    assert a._buf.nl_info[1] >= 2  # rebuilt while the floes moved
    assert a._buf.nl_counts[0] < b._buf.nl_counts[0]
    assert np.array_equal(la, lb)
    for k in ("pos", "quat", "vel", "omega", "contact_i", "contact_j", "contact_ft", "hull_ft"):
        assert np.array_equal(sa[k], sb[k]), k
    assert np.any(sa["hull_ft"] != 0.0)  # the hull search found floes at the hull


def test_cell_entry_overflow_grows_and_repeats_the_step(unequal):
    sc, state = unequal
    a = sim.Simulation.from_state(sc, state)
    b = sim.Simulation.from_state(sc, state)
    need = b._buf.nl_floes.shape[0]
    assert need > b.n_floes  # the large floes' footprints
    b._buf = b._buf._replace(nl_floes=np.zeros(3, np.int64))
    la, _ = _run(a, 20)
    lb, _ = _run(b, 20)
    assert b._buf.nl_floes.shape[0] == need
    assert np.array_equal(la, lb)
