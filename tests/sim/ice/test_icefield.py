"""Initial ice field generator: counts, no overlaps, exclusion, spread, jitter, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.contact.broadphase import min_image_xy
from sim.ice.icefield import (
    HEX_PACKING_LIMIT,
    floe_orientations_level,
    generate_ice_field,
    max_concentration,
    points_outside_polygon,
    polygon_distance,
)
from sim.polygon import polygon_area

L, W, R = 200.0, 70.0, 2.5
MARGIN = 0.5
# 55 m x 25 m hull stand-in at the domain centre, counter-clockwise
HULL = np.array([[72.5, 22.5], [127.5, 22.5], [127.5, 47.5], [72.5, 47.5]])
CONCENTRATIONS = (0.3, 0.5, 0.7, 0.8, 0.85)


def min_image_distances(p: np.ndarray, length: float, width: float) -> np.ndarray:
    """(n, n) brute-force centre distances with the periodic minimum image (inf on diagonal)."""
    d = p[:, None, :] - p[None, :, :]
    d = min_image_xy(d, length, width)
    r = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(r, np.inf)
    return r


def rect_distance(p: np.ndarray, x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    """Independent distance of points to an axis-aligned rectangle (0 inside)."""
    dx = np.maximum.reduce([x0 - p[:, 0], np.zeros(len(p)), p[:, 0] - x1])
    dy = np.maximum.reduce([y0 - p[:, 1], np.zeros(len(p)), p[:, 1] - y1])
    return np.hypot(dx, dy)


def open_area(exclude: np.ndarray | None) -> float:
    return L * W - (0.0 if exclude is None else 55.0 * 25.0)


def field(c: float, exclude: np.ndarray | None, seed: int = 0) -> np.ndarray:
    return generate_ice_field(
        np.random.default_rng(seed), L, W, R, concentration=c, exclude=exclude,
        exclude_margin=MARGIN,
    )  # fmt: skip


@pytest.fixture(scope="module")
def fields() -> dict[tuple[float, bool], np.ndarray]:
    return {(c, ex): field(c, HULL if ex else None) for c in CONCENTRATIONS for ex in (False, True)}


@pytest.mark.parametrize("with_hull", [False, True])
@pytest.mark.parametrize("c", CONCENTRATIONS)
def test_count_overlap_exclusion(fields, c, with_hull):
    p = fields[(c, with_hull)]
    exclude = HULL if with_hull else None
    assert p.shape[1] == 2 and p.dtype == np.float64
    # count: n = round(C (L W - A) / (pi R^2)), i.e. within one floe of the target
    target = c * open_area(exclude) / (math.pi * R * R)
    assert abs(len(p) - target) <= 0.5 + 1e-9
    # inside the periodic box
    assert np.all((p >= 0.0) & (p < (L, W)))
    # no overlap, across the periodic boundary too
    assert min_image_distances(p, L, W).min() >= 2.0 * R
    # nothing within the margin of the hull (the whole circle stays out)
    if with_hull:
        assert rect_distance(p, 72.5, 127.5, 22.5, 47.5).min() >= R + MARGIN
        assert points_outside_polygon(p, HULL, R + MARGIN).all()


@pytest.mark.parametrize("with_hull", [False, True])
@pytest.mark.parametrize("c", CONCENTRATIONS)
def test_spread_evenly(fields, c, with_hull):
    # counts in 4 x 2 equal sub-rectangles of 50 m x 35 m; with the hull only the outer column
    # pairs (x < 50 m, x >= 150 m) are free of it. Tolerance: 10 % of the mean plus two floes
    # (partial lattice rows); a Poisson field would have a standard deviation of ~ sqrt(mean).
    p = fields[(c, with_hull)]
    cx = np.floor(p[:, 0] / 50.0).astype(int)
    cy = np.floor(p[:, 1] / 35.0).astype(int)
    cnt = np.bincount(2 * cx + cy, minlength=8).reshape(4, 2)
    sel = cnt[[0, 3]] if with_hull else cnt
    mean = sel.mean()
    assert mean == pytest.approx(c * 50.0 * 35.0 / (math.pi * R * R), rel=0.1)
    assert np.abs(sel - mean).max() <= 0.1 * mean + 2.0, cnt


@pytest.mark.parametrize("with_hull", [False, True])
@pytest.mark.parametrize("c", CONCENTRATIONS)
def test_jittered(fields, c, with_hull):
    # a perfect lattice has few distinct coordinates and nearest-neighbour distances
    p = fields[(c, with_hull)]
    n = len(p)
    assert np.unique(np.round(p[:, 0], 9)).size > 0.9 * n
    assert np.unique(np.round(p[:, 1], 9)).size > 0.9 * n
    nn = min_image_distances(p, L, W).min(axis=1)
    assert np.unique(np.round(nn, 9)).size > 0.5 * n
    if c <= 0.5:  # plenty of room: the jitter is visible, not rounding noise
        assert np.std(nn) > 0.05 * R


def test_max_concentration_values():
    c_free = max_concentration(L, W, R)
    c_hull = max_concentration(L, W, R, HULL, MARGIN)
    assert 0.85 < c_hull < c_free < HEX_PACKING_LIMIT
    # measured: 632 floes free, 549 around the hull
    assert c_free == pytest.approx(632 * math.pi * R * R / (L * W))
    assert c_hull == pytest.approx(549 * math.pi * R * R / open_area(HULL))


@pytest.mark.parametrize("exclude", [None, HULL])
def test_at_and_above_max_concentration(exclude):
    c_max = max_concentration(L, W, R, exclude, MARGIN)
    n_max = round(c_max * open_area(exclude) / (math.pi * R * R))
    p = field(c_max, exclude)
    assert len(p) == n_max
    assert min_image_distances(p, L, W).min() >= 2.0 * R
    for c in (c_max + 0.01, HEX_PACKING_LIMIT, 0.95):
        with pytest.raises(ValueError, match="concentration") as info:
            field(c, exclude)
        assert f"{c_max:.4f}" in str(info.value)
    with pytest.raises(ValueError, match="n_floes"):
        generate_ice_field(
            np.random.default_rng(0), L, W, R, n_floes=n_max + 1, exclude=exclude,
            exclude_margin=MARGIN,
        )  # fmt: skip


def test_deterministic():
    a = field(0.7, HULL, seed=42)
    b = field(0.7, HULL, seed=42)
    c = field(0.7, HULL, seed=43)
    assert np.array_equal(a, b)
    assert a.shape == c.shape and not np.array_equal(a, c)
    a = field(0.5, None, seed=1)
    assert np.array_equal(a, field(0.5, None, seed=1))
    assert not np.array_equal(a, field(0.5, None, seed=2))


def test_n_floes_exact_and_zero():
    rng = np.random.default_rng(0)
    p = generate_ice_field(rng, L, W, R, n_floes=123, exclude=HULL, exclude_margin=MARGIN)
    assert p.shape == (123, 2)
    assert generate_ice_field(rng, L, W, R, n_floes=0).shape == (0, 2)
    assert generate_ice_field(rng, L, W, R, n_floes=1).shape == (1, 2)


def test_table_variant_1600_floes():
    length, width = 600.0, 250.0
    p = generate_ice_field(np.random.default_rng(7), length, width, R, n_floes=1600)
    assert p.shape == (1600, 2)
    assert np.all((p >= 0.0) & (p < (length, width)))
    assert min_image_distances(p, length, width).min() >= 2.0 * R
    cnt = np.histogram2d(p[:, 0], p[:, 1], bins=(4, 2), range=((0, length), (0, width)))[0]
    assert np.abs(cnt - 200.0).max() <= 0.1 * 200.0 + 2.0


def test_exclusion_across_periodic_boundary():
    # a rectangle sticking out of the box corner: its periodic images are excluded too
    poly = np.array([[185.0, 60.0], [215.0, 60.0], [215.0, 80.0], [185.0, 80.0]])
    p = generate_ice_field(
        np.random.default_rng(3), L, W, R, concentration=0.6, exclude=poly, exclude_margin=1.0
    )
    assert len(p) == round(0.6 * (L * W - 600.0) / (math.pi * R * R))
    assert min_image_distances(p, L, W).min() >= 2.0 * R
    for sx in (-L, 0.0, L):
        for sy in (-W, 0.0, W):
            d = rect_distance(p, 185.0 + sx, 215.0 + sx, 60.0 + sy, 80.0 + sy)
            assert d.min() >= R + 1.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"length": 0.0}, "length"),
        ({"length": -5.0}, "length"),
        ({"length": float("nan")}, "length"),
        ({"width": 0.0}, "width"),
        ({"width": -1.0}, "width"),
        ({"floe_radius": 0.0}, "floe_radius"),
        ({"floe_radius": -2.5}, "floe_radius"),
        ({"concentration": 0.5, "n_floes": 10}, "n_floes"),
        ({"concentration": None}, "concentration"),
        ({"concentration": 0.0}, "concentration"),
        ({"concentration": -0.3}, "concentration"),
        ({"concentration": None, "n_floes": -1}, "n_floes"),
        ({"concentration": None, "n_floes": 2.5}, "n_floes"),
        ({"exclude_margin": -0.1}, "exclude_margin"),
        ({"exclude": np.zeros((2, 2))}, "exclude"),
        ({"exclude": np.zeros((4, 3))}, "exclude"),
        ({"exclude": HULL[::-1]}, "exclude"),  # clockwise
        ({"rng": 0}, "rng"),
    ],
)
def test_bad_inputs(kwargs, name):
    args = {
        "rng": np.random.default_rng(0),
        "length": L,
        "width": W,
        "floe_radius": R,
        "concentration": 0.5,
        "n_floes": None,
        "exclude": HULL,
        "exclude_margin": MARGIN,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        generate_ice_field(**args)


def test_bad_inputs_max_concentration():
    for kwargs, name in (
        ({"length": 0.0}, "length"),
        ({"width": -1.0}, "width"),
        ({"floe_radius": 0.0}, "floe_radius"),
        ({"exclude_margin": -1.0}, "exclude_margin"),
    ):
        args = {"length": L, "width": W, "floe_radius": R, "exclude": HULL, "exclude_margin": 0.0}
        args.update(kwargs)
        with pytest.raises(ValueError, match=name):
            max_concentration(**args)


def test_polygon_helpers():
    assert polygon_area(HULL) == pytest.approx(55.0 * 25.0)
    assert polygon_area(HULL[::-1]) == pytest.approx(-55.0 * 25.0)
    pts = np.random.default_rng(0).uniform((0.0, 0.0), (L, W), (4000, 2))
    exact = rect_distance(pts, 72.5, 127.5, 22.5, 47.5)
    inside = (pts[:, 0] > 72.5) & (pts[:, 0] < 127.5) & (pts[:, 1] > 22.5) & (pts[:, 1] < 47.5)
    sd = polygon_distance(pts, HULL)
    assert np.all((sd < 0) == inside)
    assert np.allclose(np.where(inside, 0.0, sd), exact)
    for margin in (0.0, 3.0):
        assert np.array_equal(
            points_outside_polygon(pts, HULL, margin), ~inside & (exact >= margin)
        )


def test_polygon_helpers_concave():
    # L-shaped polygon: the notch (1, 1)-(2, 2) is outside
    poly = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    assert polygon_area(poly) == pytest.approx(3.0)
    pts = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [3.0, 1.0], [1.5, 1.2]])
    sd = polygon_distance(pts, poly)
    assert np.array_equal(sd < 0, [True, True, True, False, False, False])
    assert sd[3] == pytest.approx(0.5)  # to the notch corner edges
    assert sd[4] == pytest.approx(1.0)
    assert sd[5] == pytest.approx(0.2)
    assert np.array_equal(points_outside_polygon(pts, poly, 0.3), [0, 0, 0, 1, 1, 0])


def test_floe_orientations_level():
    q = floe_orientations_level(5)
    assert q.shape == (5, 4)
    assert np.array_equal(q, np.tile([1.0, 0.0, 0.0, 0.0], (5, 1)))
    assert floe_orientations_level(0).shape == (0, 4)
    with pytest.raises(ValueError, match="n"):
        floe_orientations_level(-1)
