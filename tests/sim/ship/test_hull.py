"""The disk-built hull (sim.ship.hull): counts, dimensions, gaps, bow slope, displacement."""

import json
import math

import numpy as np
import pytest

from sim.ship.hull import (
    PIECE_NAMES,
    HullParams,
    build_hull,
    end_slope,
    hull_signed_distance,
    hull_to_world,
    union_vertical_extent,
    waterline_entrance,
)
from sim.study.hull_report import (
    designed_signed_distance,
    designed_surface_samples,
    hull_report,
    surface_deviation,
)
from sim.study.paper import main_hull_report

STEM = HullParams(bow_form="stem")  # the profile reading; the default is the wedge
TOL_GAP = 0.3  # [m] allowed deviation of the union from the designed surface
FLOE_THICKNESS = 0.6  # [m]


@pytest.fixture(scope="module")
def hull():
    return build_hull(STEM)


@pytest.fixture(scope="module")
def band_samples():
    return designed_surface_samples(STEM, z_range=(-3.0, 2.0), spacing=0.25)


def test_default_counts_and_dimensions(hull):
    assert hull.n_disks == 103
    assert hull.centres.shape == (103, 3) and hull.normals.shape == (103, 3)
    np.testing.assert_allclose(np.linalg.norm(hull.normals, axis=1), 1.0, atol=1e-12)
    assert np.all(hull.core_radius == 3.0) and np.all(hull.dilation_radius == 4.0)
    counts = np.bincount(hull.group, minlength=5)
    assert counts.tolist() == [42, 42, 9, 5, 5]  # bottom, top, keel, bow, stern
    assert abs(hull.length - 55.0) <= 0.5
    assert abs(hull.beam - 25.0) <= 0.5
    assert abs(hull.depth - 10.0) <= 0.5  # moulded: keel to deck at midship
    assert abs(hull.draft - 5.0) <= 1e-9  # nothing below the keel
    # the inclined bow/stern disks rise above the deck (documented): 2 (4 + 3 sin 52) - 5
    assert hull.height_overall == pytest.approx(2 * (4 + 3 * math.sin(math.radians(52))))
    assert 0.5 * hull.length <= hull.bounding_radius <= 0.5 * math.hypot(hull.length, hull.beam)


def test_bounding_radius_encloses_union(hull, rng):
    pts = rng.normal(size=(20000, 3))
    pts *= (hull.bounding_radius + 1e-6) / np.linalg.norm(pts, axis=1)[:, None]
    assert np.all(hull_signed_distance(pts, hull) >= -1e-9)


def test_no_gap_in_ice_band(hull, band_samples):
    pts, nrm, piece = band_samples
    assert pts.shape[0] > 5000
    assert set(np.unique(piece)) == set(range(len(PIECE_NAMES)))
    d, _, _ = designed_signed_distance(pts, STEM)
    assert np.max(np.abs(d)) < 1e-9  # on the designed surface
    dev = surface_deviation(pts, nrm, hull)
    assert np.all(np.isfinite(dev))
    assert dev.max() <= 1e-9  # every disk lies inside the designed hull
    assert -dev.min() <= TOL_GAP, f"largest gap {-dev.min():.3f} m"
    # the side scallop at the waterline (two core planes 2 m apart, 1.7 m row spacing)
    side = (piece == 0) & (np.abs(pts[:, 2]) < 1e-6) & (np.abs(pts[:, 0]) < 10)
    assert 0.1 < -dev[side].min() < 0.2


def test_bow_band_is_the_inclined_plane(band_samples):
    pts, nrm, piece = band_samples
    a = math.radians(52.0)
    bow = (piece == 2) & (np.abs(pts[:, 1]) < 5.5) & (pts[:, 2] < 1.2)
    assert bow.sum() > 100
    want = np.broadcast_to([math.sin(a), 0.0, -math.cos(a)], nrm[bow].shape)
    np.testing.assert_allclose(nrm[bow], want, atol=1e-9)


def _without(hull, drop):
    keep = np.ones(hull.n_disks, bool)
    keep[drop] = False
    return hull._replace(
        centres=hull.centres[keep],
        normals=hull.normals[keep],
        core_radius=hull.core_radius[keep],
        dilation_radius=hull.dilation_radius[keep],
        group=hull.group[keep],
    )


@pytest.mark.parametrize(("group", "which"), [(1, [10, 11]), (0, [8, 9]), (3, [1, 2]), (4, [0])])
def test_deviation_detects_missing_disks(hull, band_samples, group, which):
    pts, nrm, _ = band_samples
    holed = _without(hull, np.flatnonzero(hull.group == group)[which])
    assert -surface_deviation(pts, nrm, holed).min() > TOL_GAP


def test_keel_closed(hull):
    # columns over the designed waterplane: one interval from the designed bottom (within
    # the tolerance) up through the waterline: no hole or tunnel a 0.6 m floe could use
    p = hull.params
    xs = np.arange(-30.0, 30.0, 0.25)
    ys = np.arange(-13.0, 13.0, 0.25)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    xy = np.stack([X.ravel(), Y.ravel()], axis=1)
    z0 = np.zeros(len(xy))
    inside = designed_signed_distance(np.column_stack([xy, z0]), p)[0] < -0.5
    xy = xy[inside]
    _, zlo, zhi, nint, wet = union_vertical_extent(xy, hull)
    assert np.all(nint == 1) and np.all(wet)
    # designed bottom of each column: trace upwards from z = -10 m
    zd = np.full(len(xy), -10.0)
    for _ in range(200):
        s = designed_signed_distance(np.column_stack([xy, zd]), p)[0]
        zd += s
        if s.max() < 1e-10:
            break
    gap = zlo - zd
    assert gap.min() >= -1e-9
    assert gap.max() <= TOL_GAP < FLOE_THICKNESS
    # the flat bottom under the midbody (keel row + side rows) is at -5 m within 1 cm
    flat = (np.abs(xy[:, 0]) < 15.0) & (np.abs(xy[:, 1]) < 8.0)
    assert np.max(zlo[flat]) < -5.0 + 0.01 and np.min(zlo[flat]) >= -5.0 - 1e-9


@pytest.mark.parametrize("end", ["bow", "stern"])
def test_end_slope(hull, end):
    target = 52.0
    assert abs(math.degrees(getattr(hull, f"{end}_slope")) - target) <= 3.0
    for y in np.linspace(-5.5, 5.5, 7):
        assert abs(math.degrees(end_slope(hull, end, y)) - target) <= 3.0


def test_bow_slope_follows_parameter():
    g = build_hull(HullParams(bow_form="stem", bow_angle=math.radians(40.0)), grid_spacing=0.2)
    # a 40 deg bow's flat face spans z' = -4.07 .. -0.21 m (it starts on the keel)
    assert abs(math.degrees(end_slope(g, "bow", z_range=(-3.5, -0.5))) - 40.0) <= 1e-6
    assert abs(math.degrees(g.stern_slope) - 52.0) <= 0.5
    assert abs(g.length - 55.0) <= 0.5 and g.n_disks == 103


def test_displacement_vs_monte_carlo(hull, rng):
    ext = np.array([0.5 * hull.length, 0.5 * hull.beam])
    lo = np.array([-ext[0], -ext[1], -hull.draft])
    hi = np.array([ext[0], ext[1], 0.0])
    n = 400_000
    pts = lo + (hi - lo) * rng.random((n, 3))
    frac = np.mean(hull_signed_distance(pts, hull) < 0.0)
    v_mc = frac * np.prod(hi - lo)
    se = math.sqrt(frac * (1 - frac) / n) * np.prod(hi - lo)
    assert se < 0.002 * v_mc
    assert abs(hull.displacement_volume - v_mc) <= 0.01 * v_mc
    mass_t = hull.displacement_volume * 1025.0 / 1000.0
    print(f"displacement {hull.displacement_volume:.1f} m^3 = {mass_t:.0f} t, MC {v_mc:.1f} m^3")
    assert 5000.0 < mass_t < 6500.0  # "about 6 kt"


def test_displacement_quadrature_converges(hull):
    coarse = build_hull(STEM, grid_spacing=0.1)
    assert abs(coarse.displacement_volume - hull.displacement_volume) < 1e-3 * (
        hull.displacement_volume
    )


def test_waterline(hull):
    wl = hull.waterline
    assert wl.ndim == 2 and wl.shape[1] == 2 and 200 < wl.shape[0] < 400  # ~0.5 m apart
    x, y = wl[:, 0], wl[:, 1]
    signed = 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert signed > 0  # counter-clockwise
    assert signed == pytest.approx(hull.waterplane_area, rel=1e-3)
    assert np.max(np.hypot(*np.diff(np.vstack([wl, wl[:1]]), axis=0).T)) < 0.6
    pts = np.column_stack([wl, np.zeros(len(wl))])
    assert np.max(np.abs(hull_signed_distance(pts, hull))) < 1e-8
    # the area from the wet columns of a grid
    h = 0.1
    gx = np.arange(-30.0, 30.0, h) + 0.5 * h
    gy = np.arange(-14.0, 14.0, h) + 0.5 * h
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    wet = union_vertical_extent(np.stack([X.ravel(), Y.ravel()], axis=1), hull)[4]
    assert wet.sum() * h * h == pytest.approx(hull.waterplane_area, rel=3e-3)


def test_signed_distance_exact(hull, rng):
    # a point 1 m below the keel, beside the side, ahead of the bow face (all at midship/centre)
    a = math.radians(52.0)
    bow_face_point = np.array([hull.centres[hull.group == 3][2]]) + 4.0 * np.array(
        [math.sin(a), 0, -math.cos(a)]
    )
    pts = np.array([[0.0, 0.0, -6.0], [0.0, 13.5, 1.0], [0.0, 13.5, -1.0]])
    np.testing.assert_allclose(hull_signed_distance(pts, hull), 1.0, atol=1e-12)
    assert abs(hull_signed_distance(bow_face_point, hull)[0]) < 1e-12
    # brute force: dense samples of every core disk
    q = rng.uniform([-32, -16, -9], [32, 16, 11], size=(60, 3))
    th = np.linspace(0, 2 * np.pi, 181)
    rad = np.linspace(0, 3.0, 21)
    best = np.full(len(q), np.inf)
    for c, n in zip(hull.centres, hull.normals, strict=True):
        e1 = np.cross(n, [0.0, 1.0, 0.0] if abs(n[1]) < 0.9 else [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        disk = (
            c
            + (rad[:, None, None] * np.cos(th)[None, :, None]) * e1
            + (rad[:, None, None] * np.sin(th)[None, :, None]) * e2
        ).reshape(-1, 3)
        d = np.linalg.norm(q[:, None, :] - disk[None], axis=2).min(axis=1) - 4.0
        best = np.minimum(best, d)
    sd, nrm = hull_signed_distance(q, hull, return_normal=True)
    outside = best > 0
    assert np.all(sd <= best + 1e-12)
    assert np.max(best[outside] - sd[outside]) < 0.1  # resolution of the core samples
    far = np.abs(best) > 0.1
    assert np.all(np.sign(sd[far]) == np.sign(best[far]))
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-12)


def test_hull_to_world_heading_pi(hull):
    c, n = hull_to_world(hull, position=(100.0, 35.0), heading=math.pi)
    bow = hull.group == 3
    assert np.all(c[bow, 0] < 100.0)  # the bow faces -x, into ice drifting along +x
    assert np.all(n[bow, 0] < 0.0)
    np.testing.assert_allclose(c[:, 2], hull.centres[:, 2])
    np.testing.assert_allclose(c[:, 1].mean(), 35.0, atol=1e-9)


def test_other_counts():
    g = build_hull(HullParams(bow_form="stem", n_disks=105), grid_spacing=0.2)
    assert g.n_disks == 105
    assert np.bincount(g.group, minlength=5).tolist() == [42, 44, 9, 5, 5]
    g = build_hull(
        HullParams(bow_form="stem", n_disks=93, keel_disks=7, bow_disks=4, stern_disks=4)
    )
    assert g.n_disks == 93


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"length": -1.0}, "hull.length"),
        ({"length": 20.0}, "hull.length"),
        ({"beam": 14.0}, "hull.beam"),
        ({"depth": 7.0}, "hull.depth"),
        ({"draft": 10.0}, "hull.draft"),
        ({"draft": 0.0}, "hull.draft"),
        ({"bow_angle": math.radians(95.0)}, "hull.bow_angle"),
        ({"bow_angle": math.radians(10.0)}, "hull.bow_angle"),
        ({"stern_angle": float("nan")}, "hull.stern_angle"),
        ({"n_disks": 104}, "hull.n_disks"),
        ({"n_disks": 41}, "hull.n_disks"),
        ({"n_disks": 103.0}, "hull.n_disks"),
        ({"disk_core_radius": 0.0}, "hull.disk_core_radius"),
        ({"disk_dilation_radius": -4.0}, "hull.disk_dilation_radius"),
        ({"bow_disks": 1}, "hull.bow_disks"),
        ({"bow_disks": 2, "n_disks": 100}, "hull.bow_disks"),
        ({"keel_disks": 0, "n_disks": 94}, "hull.keel_disks"),
        ({"keel_disks": 3, "n_disks": 97}, "hull.keel_disks"),
    ],
)
def test_bad_parameters(changes, name):
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        HullParams(**{"bow_form": "stem", **changes})


def test_report_and_files(hull, tmp_path):
    rep = hull_report(hull)
    assert rep["n_disks"] == 103
    assert rep["band_max_gap"] <= TOL_GAP and rep["bottom_max_gap"] <= TOL_GAP
    assert rep["bottom_columns_split"] == 0
    assert rep["displacement_t"] == pytest.approx(hull.displacement_volume * 1.025)
    out = main_hull_report(tmp_path / "hull")
    assert (tmp_path / "hull" / "hull.png").stat().st_size > 10_000
    data = json.loads((tmp_path / "hull" / "hull.json").read_text())
    assert data["length"] == pytest.approx(55.0) and data == json.loads(json.dumps(out))


# ---------------------------------------------------------------- the wedge bow (plan reading)
WEDGE = HullParams(bow_form="wedge")


@pytest.fixture(scope="module")
def wedge():
    return build_hull(WEDGE)


def test_wedge_counts_dimensions_and_angles(wedge):
    assert wedge.n_disks == 103
    np.testing.assert_array_equal(wedge.normals, np.tile([0.0, 0.0, 1.0], (103, 1)))
    # side rows (bottom 2 x 23 intervals, top 2 x 24; tips once) split into the parallel
    # body and the bow and stern flanks; no disks across the beam
    counts = np.bincount(wedge.group, minlength=5)
    assert counts.sum() == 103 and counts[2] == 9
    assert counts[0] + counts[1] + counts[3] + counts[4] == 46 + 48
    assert counts[3] == counts[4] > 0
    assert abs(wedge.length - 55.0) <= 1e-9 and abs(wedge.beam - 25.0) <= 1e-9
    assert abs(wedge.depth - 10.0) <= 0.5
    assert wedge.height_overall == pytest.approx(10.0)  # nothing rises above the deck
    assert wedge.draft == pytest.approx(5.0)
    for end in ("bow", "stern"):
        assert math.degrees(waterline_entrance(wedge, end)) == pytest.approx(52.0, abs=0.1)
    assert math.degrees(wedge.bow_slope) > 85.0  # vertical stem (the bilge rounds below -1 m)
    # port/starboard symmetric
    mirrored = wedge.centres * np.array([1.0, -1.0, 1.0])
    key = np.lexsort(wedge.centres.T)
    np.testing.assert_allclose(mirrored[np.lexsort(mirrored.T)], wedge.centres[key], atol=1e-12)


@pytest.mark.parametrize("deg", [30.0, 70.0])
def test_wedge_entrance_follows_parameter(deg):
    a = math.radians(deg)
    g = build_hull(HullParams(bow_form="wedge", bow_angle=a, stern_angle=a), grid_spacing=0.2)
    assert math.degrees(waterline_entrance(g, "bow")) == pytest.approx(deg, abs=0.1)
    assert math.degrees(waterline_entrance(g, "stern")) == pytest.approx(deg, abs=0.1)


def test_wedge_no_gap_in_ice_band(wedge):
    pts, nrm, piece = designed_surface_samples(WEDGE, z_range=(-3.0, 2.0), spacing=0.25)
    assert pts.shape[0] > 5000
    assert set(np.unique(piece)) == {0, 2, 3}  # midbody, bow, stern: one convex piece
    d, _, _ = designed_signed_distance(pts, WEDGE)
    assert np.max(np.abs(d)) < 1e-9
    dev = surface_deviation(pts, nrm, wedge)
    assert np.all(np.isfinite(dev))
    assert dev.max() <= 1e-9
    assert -dev.min() <= TOL_GAP, f"largest gap {-dev.min():.3f} m"
    rep = hull_report(wedge)
    assert rep["bottom_max_gap"] <= TOL_GAP and rep["bottom_columns_split"] == 0
    assert rep["bow_form"] == "wedge" and rep["bow_face_z"] is None
    assert rep["waterline_entrance_deg"]["bow"] == pytest.approx(52.0, abs=0.1)
    # the stem form's bow is flat across the beam in plan
    stem_rep = hull_report(build_hull(STEM))
    assert stem_rep["waterline_entrance_deg"]["bow"] == pytest.approx(90.0, abs=0.01)


def test_wedge_designed_distance_against_point_cloud(rng):
    # brute-force twin: the ideal core (centre hexagon grown by R, z' in [-1, 1]) sampled on
    # a 0.05 m grid in plan; outside, the designed distance + r is the distance to that set
    from scipy.spatial import cKDTree

    d_in, _, _ = designed_signed_distance(np.zeros((1, 3)), WEDGE)
    assert d_in[0] == pytest.approx(-4.0)  # inside the core: -r (exact only outside)
    w, R = WEDGE.row_offset, WEDGE.disk_core_radius
    xt = 27.5 - 7.0
    xs = xt - w / math.tan(WEDGE.bow_angle)
    hexagon = np.array([(xt, 0), (xs, w), (-xs, w), (-xt, 0), (-xs, -w), (xs, -w)], float)
    gx, gy = np.meshgrid(np.arange(-24.0, 24.0, 0.05), np.arange(-9.0, 9.0, 0.05))
    q2 = np.column_stack([gx.ravel(), gy.ravel()])
    dist = np.full(len(q2), np.inf)
    inside = np.ones(len(q2), bool)
    for i in range(6):
        a, b = hexagon[i], hexagon[(i + 1) % 6]
        e = b - a
        t = np.clip((q2 - a) @ e / (e @ e), 0.0, 1.0)
        dist = np.minimum(dist, np.linalg.norm(q2 - (a + t[:, None] * e), axis=1))
        inside &= e[0] * (q2[:, 1] - a[1]) - e[1] * (q2[:, 0] - a[0]) >= 0
    dist[inside] = 0.0
    core = q2[dist <= R]
    pts = rng.uniform([-32.0, -16.0, -4.0], [32.0, 16.0, 4.0], size=(3000, 3))
    d, nrm, _ = designed_signed_distance(pts, WEDGE)
    out = d > 0.2
    assert out.sum() > 500
    # beside the prism (|z'| <= 1) the nearest core point is level with the point; above or
    # below it lies on the top or bottom face
    side, _ = cKDTree(core).query(pts[out, :2])
    face, _ = cKDTree(np.column_stack([core, np.zeros(len(core))])).query(
        np.column_stack([pts[out, :2], np.maximum(np.abs(pts[out, 2]) - 1.0, 0.0)])
    )
    brute = np.where(np.abs(pts[out, 2]) <= 1.0, side, face)
    # the sampled set lies inside the true one by less than a grid diagonal (0.071 m)
    np.testing.assert_allclose(d[out] + 4.0, brute, atol=0.075)
    assert np.all(brute >= d[out] + 4.0 - 1e-9)
    np.testing.assert_allclose(np.linalg.norm(nrm[out], axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"bow_form": "round"}, "hull.bow_form"),
        ({"length": 22.0}, "hull.length"),
        ({"beam": 27.0}, "hull.beam"),
        ({"n_disks": 102}, "hull.n_disks"),
        ({"n_disks": 29}, "hull.n_disks"),  # rows too sparse
        ({"n_disks": 19}, r"hull.n_disks = 19 leaves 10 disks .* even number >= 12"),
        ({"depth": 16.0, "draft": 8.0}, "hull.depth"),  # the two layers would not overlap
        ({"keel_disks": 0, "n_disks": 94}, "hull.keel_disks"),
        ({"keel_disks": 2, "n_disks": 96}, "hull.keel_disks"),
        ({"bow_angle": math.radians(90.0)}, "hull.bow_angle"),
    ],
)
def test_wedge_bad_parameters(changes, name):
    with pytest.raises(ValueError, match=name.replace("hull.", r"hull\.")):
        HullParams(**{"bow_form": "wedge", **changes})


def test_wedge_allows_shallow_angles_and_entrance_of_the_stem(hull):
    # the stem form's 'too shallow to span the layers' limit is not the wedge's
    with pytest.raises(ValueError, match="hull.bow_angle too shallow"):
        HullParams(bow_form="stem", bow_angle=math.radians(17.0), stern_angle=math.radians(17.0))
    HullParams(bow_form="wedge", bow_angle=math.radians(17.0), stern_angle=math.radians(17.0))
    assert waterline_entrance(hull, "bow") == pytest.approx(math.pi / 2, abs=1e-3)
    with pytest.raises(ValueError, match="end"):
        waterline_entrance(hull, "side")


@pytest.mark.parametrize(
    "changes",
    [
        {"stern_angle": math.radians(30.0)},  # each end its own angle
        {"bow_angle": math.radians(20.0), "stern_angle": math.radians(85.0)},
        {"beam": 16.0},  # narrow: w = 1 m, flanks 1.3 m long
        {"beam": 19.0, "keel_disks": 3},  # w = 2.5 m <= R: the rows close the keel themselves
        {"draft": 4.0},
        {"n_disks": 69},  # sparse: scallops deeper, flanks still straight
        # no parallel body (105 disks: an even interval count in both loops)
        {"length": 25.0 + 2 * 5.5 / math.tan(math.radians(52.0)), "n_disks": 105},
    ],
)
def test_wedge_variants_build_and_measure(changes):
    p = HullParams(**{"bow_form": "wedge", **changes})
    g = build_hull(p, grid_spacing=0.2)
    assert g.n_disks == p.n_disks
    assert len(np.unique(g.centres.round(9), axis=0)) == g.n_disks  # no coincident disks
    for end, a in (("bow", p.bow_angle), ("stern", p.stern_angle)):
        assert waterline_entrance(g, end) == pytest.approx(a, abs=math.radians(0.05))
    assert g.length == pytest.approx(p.length) and g.beam == pytest.approx(p.beam)
    rep = hull_report(g, spacing=0.5)
    assert rep["bottom_max_gap"] <= TOL_GAP and rep["bottom_columns_split"] == 0
    assert rep["bottom_samples"] > 0
    if "n_disks" not in changes:
        assert rep["band_max_gap"] <= TOL_GAP
    # equal angles give a fore-aft symmetric layout
    if p.bow_angle == p.stern_angle:
        flipped = (g.centres * np.array([-1.0, 1.0, 1.0])).round(6) + 0.0  # no -0.0
        np.testing.assert_array_equal(
            np.unique(flipped, axis=0), np.unique(g.centres.round(6) + 0.0, axis=0)
        )
