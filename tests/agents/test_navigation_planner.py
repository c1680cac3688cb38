"""The navigation planner's A*: hand-made maps against a brute-force shortest path."""

import itertools
import math

import numpy as np
import pytest

from agents.navigation import map_cost, plan


def brute_force(cost, start, dx, dy, lateral=0.0):
    """The least cost over every path of the lattice (each row: the column moves -1, 0, +1)."""
    rows, cols = cost.shape
    best = math.inf
    diag = math.hypot(dx, dy)
    for moves in itertools.product((-1, 0, 1), repeat=rows - 1):
        j, total = start, 0.0
        for i, m in enumerate(moves, start=1):
            j += m
            if j < 0 or j >= cols or not math.isfinite(cost[i, j]):
                total = math.inf
                break
            total += (diag * cost[i, j] + lateral) if m else dx * cost[i, j]
        best = min(best, total)
    return best


def path_cost(cells, cost, dx, dy):
    diag = math.hypot(dx, dy)
    total = 0.0
    for (i0, j0), (i1, j1) in zip(cells, cells[1:], strict=False):
        assert i1 == i0 + 1 and abs(j1 - j0) <= 1
        total += (diag if j1 != j0 else dx) * cost[i1, j1]
    return total


def nav_map(conc, thick=None, inside=None):
    conc = np.asarray(conc, dtype=np.float32)
    m = np.zeros((3, *conc.shape), np.float32)
    m[0] = conc
    m[1] = (0.5 if thick is None else thick) * (conc > 0)
    m[2] = 1.0 if inside is None else inside
    return m


def test_straight_in_open_water():
    cost = map_cost(nav_map(np.zeros((8, 7))), 4.0, 4.0, 2.0)
    cells, c = plan(cost, 3, 10.0, 10.0)
    assert cells == [(i, 3) for i in range(8)]
    assert c == pytest.approx(70.0)


def test_a_lateral_cost_straightens_the_path():
    conc = np.full((8, 7), 0.5)
    conc[2:, 4] = 0.45  # a little less ice one column to port
    cost = map_cost(nav_map(conc), 4.0, 4.0, 2.0)
    assert plan(cost, 3, 10.0, 10.0)[0][-1][1] == 4  # worth the step aside
    assert plan(cost, 3, 10.0, 10.0, lateral=60.0)[0] == [(i, 3) for i in range(8)]


def test_goes_round_a_band():
    conc = np.full((8, 7), 0.3)
    conc[3:5, :6] = 0.9  # a band across the middle, open at the port edge (column 6)
    cost = map_cost(nav_map(conc), 4.0, 4.0, 2.0)
    cells, c = plan(cost, 3, 10.0, 10.0)
    cols = dict(cells)
    assert cols[3] == 6 and cols[4] == 6  # through the gap beside the band
    assert c == pytest.approx(brute_force(cost, 3, 10.0, 10.0))


def test_follows_a_lead():
    conc = np.full((8, 7), 0.7)
    conc[1:, 1] = 0.0  # a lead along the route, two columns to starboard
    cost = map_cost(nav_map(conc), 4.0, 4.0, 2.0)
    cells, c = plan(cost, 3, 10.0, 10.0)
    assert [j for i, j in cells if i >= 3] == [1] * 5
    assert c == pytest.approx(brute_force(cost, 3, 10.0, 10.0))


def test_the_channel_bounds_the_path():
    inside = np.ones((6, 5))
    inside[:, 0] = 0.0  # the bank: column 0 outside the channel
    conc = np.full((6, 5), 0.8)
    conc[:, 0] = 0.0  # open water beyond the bank is no way
    cost = map_cost(nav_map(conc, inside=inside), 4.0, 4.0, 2.0)
    cells, _ = plan(cost, 1, 10.0, 10.0)
    assert all(j >= 1 for _, j in cells)
    blocked = cost.copy()
    blocked[3, :] = np.inf
    assert plan(blocked, 2, 10.0, 10.0) == ([], math.inf)


def test_thicker_ice_costs_more():
    conc = np.full((2, 3), 0.5)
    thin = map_cost(nav_map(conc, thick=0.25), 4.0, 4.0, 2.0)
    thick = map_cost(nav_map(conc, thick=0.5), 4.0, 4.0, 2.0)
    assert np.all(thick > thin)
    assert thin[0, 0] == pytest.approx(1.0 + 4.0 * 0.5 + 4.0 * 0.5 * 0.5)


@pytest.mark.parametrize("seed", range(12))
def test_random_maps_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    rows, cols = 7, 5
    conc = rng.uniform(0.0, 1.0, (rows, cols))
    inside = (rng.uniform(size=(rows, cols)) > 0.15).astype(float)
    inside[0, 2] = 1.0
    cost = map_cost(nav_map(conc, thick=rng.uniform(0.1, 0.6), inside=inside), 4.0, 4.0, 2.0)
    cells, c = plan(cost, 2, 10.0, 7.0)
    best = brute_force(cost, 2, 10.0, 7.0)
    if math.isinf(best):
        assert cells == []
    else:
        assert c == pytest.approx(best, rel=1e-12)
        assert path_cost(cells, cost, 10.0, 7.0) == pytest.approx(c, rel=1e-12)
        assert cells[0] == (0, 2) and cells[-1][0] == rows - 1
    assert plan(cost, 2, 10.0, 7.0) == (cells, c)  # deterministic
    smooth, cs = plan(cost, 2, 10.0, 7.0, lateral=25.0)
    assert cs == pytest.approx(brute_force(cost, 2, 10.0, 7.0, lateral=25.0), rel=1e-12)
    if smooth:
        turns = sum(a[1] != b[1] for a, b in zip(smooth, smooth[1:], strict=False))
        assert turns <= sum(a[1] != b[1] for a, b in zip(cells, cells[1:], strict=False))


def test_a_replan_on_the_default_map_is_deterministic():
    """The same map plans the same path and cost (its time: benchmarks/bench_navigation.py)."""
    rng = np.random.default_rng(0)
    m = nav_map(rng.uniform(0.0, 0.9, (20, 14)))
    first = plan(map_cost(m, 4.0, 4.0, 2.0), 7, 10.0, 10.0)
    for _ in range(3):
        again = plan(map_cost(m, 4.0, 4.0, 2.0), 7, 10.0, 10.0)
        assert again[0] == first[0] and again[1] == first[1]
