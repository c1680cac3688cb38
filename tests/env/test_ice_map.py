"""The ego-centric ice map: exact disk-cell areas against a brute-force count of points."""

import math

import numpy as np
import pytest

from iceship_env.ice_map import IceMapParams, disk_cell_areas, disk_corner_area, ice_map


def brute_force_map(params, xy_ship, radius, thickness, h=0.02):
    """Area and volume per cell by counting the points of an h-grid inside each disk."""
    ex, ey = params.x_edges, params.y_edges
    area = np.zeros((params.rows, params.cols))
    vol = np.zeros_like(area)
    for (cx, cy), r, t in zip(xy_ship, radius, thickness, strict=True):
        gx = np.arange(math.floor((cx - r) / h), math.ceil((cx + r) / h) + 1) * h + 0.5 * h
        gy = np.arange(math.floor((cy - r) / h), math.ceil((cy + r) / h) + 1) * h + 0.5 * h
        px, py = np.meshgrid(gx, gy, indexing="ij")
        inside = (px - cx) ** 2 + (py - cy) ** 2 <= r * r
        inside &= (px >= ex[0]) & (px < ex[-1]) & (py >= ey[0]) & (py < ey[-1])
        i = np.searchsorted(ex, px[inside], side="right") - 1
        j = np.searchsorted(ey, py[inside], side="right") - 1
        n = np.zeros_like(area)
        np.add.at(n, (i, j), 1.0)
        area += n * h * h
        vol += n * h * h * t
    conc = np.clip(area / params.cell_area, 0.0, 1.0)
    mean_h = np.where(area > 0, vol / np.where(area > 0, area, 1.0), 0.0)
    return conc, mean_h / params.thickness_scale, area


def test_corner_area_limits_and_quadrants():
    r = np.array(2.0)
    full = math.pi * 4.0
    assert disk_corner_area(np.array(5.0), np.array(5.0), r) == pytest.approx(full)
    assert disk_corner_area(np.array(0.0), np.array(0.0), r) == pytest.approx(full / 4)
    assert disk_corner_area(np.array(0.0), np.array(9.0), r) == pytest.approx(full / 2)
    assert disk_corner_area(np.array(-2.0), np.array(9.0), r) == pytest.approx(0.0, abs=1e-12)
    assert disk_corner_area(np.array(9.0), np.array(-2.0), r) == pytest.approx(0.0, abs=1e-12)
    # a chord at y = 1: the segment below it, R^2 acos(-1/R) + 1 sqrt(R^2 - 1)
    seg = 4.0 * math.acos(-0.5) + math.sqrt(3.0)
    assert disk_corner_area(np.array(9.0), np.array(1.0), r) == pytest.approx(seg)


def test_a_disk_splits_over_the_cells_it_covers():
    cells = disk_cell_areas(
        np.array([0.3]), np.array([-0.4]), np.array([3.0]),
        np.array([-5.0, 0.0, 5.0]), np.array([-5.0, -1.0, 2.0, 5.0]),
    )  # fmt: skip
    assert cells.shape == (1, 2, 3) and np.all(cells >= 0)
    assert cells.sum() == pytest.approx(math.pi * 9.0, rel=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_map_matches_a_brute_force_area_count(seed):
    p = IceMapParams(x_min=-10.0, x_max=30.0, half_width=10.0, rows=4, cols=5,
                     thickness_scale=1.5)  # fmt: skip
    rng = np.random.default_rng(seed)
    n = 14
    xy = np.column_stack([rng.uniform(-14, 34, n), rng.uniform(-14, 14, n)])
    radius = rng.uniform(0.8, 4.5, n)
    thick = rng.choice([0.4, 0.8, 1.2], n)
    got = ice_map(p, xy, radius, thick, np.zeros(2), 0.0)
    conc, mean_h, area = brute_force_map(p, xy, radius, thick)
    assert got.shape == (2, 4, 5) and got.dtype == np.float32
    # the h-grid count errs by about the perimeter times h in a cell
    np.testing.assert_allclose(got[0], conc, atol=2 * 2 * math.pi * 4.5 * 0.02 / p.cell_area)
    covered = area > 1.0  # the mean thickness is well measured where there is some ice
    np.testing.assert_allclose(got[1][covered], mean_h[covered], rtol=0, atol=0.01)
    assert np.all(got[1][got[0] == 0] == 0.0) and np.any(got[0] == 0)
    assert got[0].max() > 0.05 and np.ptp(got[1][covered]) > 0


def test_the_map_is_ego_centric():
    """A floe ahead of the bow lands in the centre columns of its row, whatever the heading."""
    p = IceMapParams(x_min=0.0, x_max=100.0, half_width=20.0, rows=5, cols=4)
    ref = np.array([300.0, -40.0])
    for psi in (0.0, 1.0, -2.5, math.pi):
        ahead = ref + 50.0 * np.array([math.cos(psi), math.sin(psi)])  # x = 50: row 2
        port = (
            ref
            + 50.0 * np.array([math.cos(psi), math.sin(psi)])
            + 15.0 * np.array([-math.sin(psi), math.cos(psi)])
        )  # y = +15: column 3 (port)
        m = ice_map(p, np.array([ahead, port]), np.array([4.0, 4.0]), np.array([0.5, 1.0]),
                    ref, psi)  # fmt: skip
        area = m[0] * p.cell_area
        assert area[2, 1] + area[2, 2] == pytest.approx(math.pi * 16.0, rel=1e-6)
        assert area[2, 3] == pytest.approx(math.pi * 16.0, rel=1e-6)
        assert m[1, 2, 3] == pytest.approx(1.0 / p.thickness_scale, rel=1e-6)
        assert m[0].sum() * p.cell_area == pytest.approx(2 * math.pi * 16.0, rel=1e-6)


def test_open_water_and_the_periodic_image():
    p = IceMapParams(x_min=0.0, x_max=40.0, half_width=10.0, rows=2, cols=2)
    assert np.all(ice_map(p, np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(2), 0.0) == 0)
    # a floe at x = 95 in a 100 m periodic domain is 5 m behind: not on a map ahead
    far = ice_map(p, np.array([[95.0, 0.0]]), np.array([2.0]), np.array([1.0]), np.zeros(2), 0.0)
    assert np.all(far == 0.0)
    # ... but 15 m ahead of a ship at x = 80
    near = ice_map(p, np.array([[95.0, 0.0]]), np.array([2.0]), np.array([1.0]),
                   np.array([180.0, 0.0]), 0.0, period=(100.0, 50.0))  # fmt: skip
    assert near[0].sum() * p.cell_area == pytest.approx(math.pi * 4.0, rel=1e-9)


@pytest.mark.parametrize(
    "kw, name",
    [({"rows": 0}, "rows"), ({"x_max": -1.0}, "x_max"), ({"half_width": 0.0}, "half_width"),
     ({"thickness_scale": -1.0}, "thickness_scale")],
)  # fmt: skip
def test_bad_map_parameters_are_refused(kw, name):
    with pytest.raises(ValueError, match=name):
        IceMapParams(**kw)
