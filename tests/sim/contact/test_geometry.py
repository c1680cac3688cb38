"""Contact geometry of dilated disks against independent brute-force references."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.optimize import minimize, minimize_scalar

from sim.contact.geometry import (
    _region_centroid,
    contact_geometry,
    core_closest_points,
    face_region,
)

R0, r0 = 2.2, 0.3


# ------------------------------------------------------------------------------------------------
# helpers and references
# ------------------------------------------------------------------------------------------------


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _basis(n):
    a = np.cross(n, [1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.cross(n, [0.0, 1.0, 0.0])
    a = _unit(a)
    return a, np.cross(n, a)


def _tilt(n, angle, rng):
    """Rotate the unit vector n by ``angle`` about a random axis perpendicular to it."""
    a, b = _basis(n)
    phi = rng.uniform(0, 2 * np.pi)
    axis = np.cos(phi) * a + np.sin(phi) * b
    return _unit(np.cos(angle) * n + np.sin(angle) * np.cross(axis, n))


def _rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def _point_disk(p, c, n, R):
    """Exact distance of points p (k, 3) to the filled disk (c, n, R)."""
    q = p - c
    h = q @ n
    w = q - h[:, None] * n
    rho = np.linalg.norm(w, axis=1)
    s = np.minimum(1.0, R / np.maximum(rho, 1e-300))
    return np.linalg.norm(p - (c + w * s[:, None]), axis=1)


def _rim_reference(c1, n1, R1, c2, n2, R2, nsamp=720):
    """Min over rim points of each disk of the exact distance to the other, refined by Brent."""
    best = np.inf
    for ci, ni, Ri, cj, nj, Rj in ((c1, n1, R1, c2, n2, R2), (c2, n2, R2, c1, n1, R1)):
        a, b = _basis(ni)
        th = np.linspace(0, 2 * np.pi, nsamp, endpoint=False)

        def rim(t, ci=ci, Ri=Ri, a=a, b=b):
            t = np.atleast_1d(t)
            return ci + Ri * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)

        f = _point_disk(rim(th), cj, nj, Rj)
        locmin = np.flatnonzero((f <= np.roll(f, 1)) & (f <= np.roll(f, -1)))
        for k in locmin[np.argsort(f[locmin])][:3]:
            h = 2 * np.pi / nsamp
            res = minimize_scalar(
                lambda t, cj=cj, nj=nj, Rj=Rj, rim=rim: _point_disk(rim(t), cj, nj, Rj)[0] ** 2,
                bounds=(th[k] - h, th[k] + h),
                method="bounded",
                options={"xatol": 1e-13},
            )
            best = min(best, np.sqrt(res.fun), f[k])
    return best


def _grid_reference(c1, n1, R1, c2, n2, R2, nr=16, nphi=64):
    """Dense polar grids on both disks, then L-BFGS-B over (rho1, phi1, rho2, phi2)."""
    a1, b1 = _basis(n1)
    a2, b2 = _basis(n2)
    rho = np.linspace(0, 1, nr)
    phi = np.linspace(0, 2 * np.pi, nphi, endpoint=False)
    P, F = np.meshgrid(rho, phi, indexing="ij")
    P, F = P.ravel(), F.ravel()
    g1 = c1 + R1 * P[:, None] * (np.cos(F)[:, None] * a1 + np.sin(F)[:, None] * b1)
    g2 = c2 + R2 * P[:, None] * (np.cos(F)[:, None] * a2 + np.sin(F)[:, None] * b2)
    d2 = ((g1[:, None, :] - g2[None, :, :]) ** 2).sum(-1)
    flat = np.argsort(d2, axis=None)[:4]

    def fun(x):
        u1 = np.cos(x[1]) * a1 + np.sin(x[1]) * b1
        u2 = np.cos(x[3]) * a2 + np.sin(x[3]) * b2
        du1 = -np.sin(x[1]) * a1 + np.cos(x[1]) * b1
        du2 = -np.sin(x[3]) * a2 + np.cos(x[3]) * b2
        dlt = c1 + x[0] * u1 - c2 - x[2] * u2
        grad = 2 * np.array([dlt @ u1, x[0] * dlt @ du1, -dlt @ u2, -x[2] * dlt @ du2])
        return dlt @ dlt, grad

    best = np.inf
    for f in flat:
        i, j = np.unravel_index(f, d2.shape)
        x0 = [R1 * P[i], F[i], R2 * P[j], F[j]]
        res = minimize(
            fun,
            x0,
            jac=True,
            method="L-BFGS-B",
            bounds=[(0, R1), (None, None), (0, R2), (None, None)],
            options={"ftol": 1e-16, "gtol": 1e-14, "maxiter": 3000},
        )
        best = min(best, np.sqrt(max(res.fun, 0.0)))
    return best


def _on_core(p, c, n, R, tol=1e-9):
    q = p - c
    h = q @ n
    return abs(h) < tol and np.linalg.norm(q - h * n) <= R + tol


def _configs():
    """(label, c1, n1, R1, c2, n2, R2) covering every configuration class."""
    rng = np.random.default_rng(2024)
    z = np.array([0.0, 0.0, 1.0])
    out = []
    for _ in range(8):  # random
        n1, n2 = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        out.append(("random", rng.normal(size=3), n1, 2.0, rng.normal(size=3) * 2.5, n2, 1.5))
    for tilt in (1e-11, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2):  # near-parallel: side by side, stacked
        n1 = _tilt(z, rng.uniform(0, 0.05), rng)
        n2 = _tilt(n1, tilt, rng)
        phi = rng.uniform(0, 2 * np.pi)
        lat = np.array([np.cos(phi), np.sin(phi), 0.0])
        out.append(("np-side", np.zeros(3), n1, R0, (2 * R0 + 0.1) * lat + 0.01 * z, n2, R0))
        out.append(("np-stack", np.zeros(3), n1, R0, 1.3 * lat + 0.5 * z, n2, R0))
        out.append(("np-stack-off", np.zeros(3), n1, R0, 4.0 * lat + 0.45 * z, n2, 1.7))
    out.append(("par-stack", np.zeros(3), z, R0, np.array([0.7, -0.4, 0.55]), z, R0))
    out.append(("par-stack-flip", np.zeros(3), z, R0, np.array([0.7, -0.4, 0.55]), -z, 1.1))
    out.append(("par-offset", np.zeros(3), z, R0, np.array([5.0, 1.0, 0.3]), z, R0))
    out.append(("coplanar-sep", np.zeros(3), z, R0, np.array([3.0, 3.5, 0.0]), z, R0))
    out.append(("coplanar-sep2", np.ones(3), z, 1.0, np.array([1.0, 4.5, 1.0]), -z, 2.0))
    out.append(("coplanar-ovl", np.zeros(3), z, R0, np.array([3.0, 1.0, 0.0]), z, R0))
    out.append(("coaxial-par", np.zeros(3), z, R0, np.array([0.0, 0.0, 0.8]), z, 1.0))
    n2 = _tilt(z, 0.4, rng)
    out.append(("coaxial-tilt", np.zeros(3), z, R0, np.array([0.0, 0.0, 0.8]), n2, 1.0))
    out.append(("coaxial-tilt2", np.zeros(3), z, 1.0, np.array([0.0, 0.0, 0.8]), n2, R0))
    x = np.array([1.0, 0.0, 0.0])
    out.append(("touch", np.zeros(3), z, R0, np.array([R0 + 1e-9, 0.0, 0.3]), x, 0.3))
    out.append(("touch-rim", np.zeros(3), z, R0, np.array([2 * R0 + 1e-8, 0.0, 0.0]), z, R0))
    out.append(("crossed", np.zeros(3), z, R0, np.array([0.5, 0.2, 0.1]), x, 1.0))
    out.append(("crossed-T", np.zeros(3), z, R0, np.array([0.0, 0.0, 0.9]), x, 1.0))
    y = np.array([0.0, 1.0, 0.0])
    out.append(("crossed-apart", np.zeros(3), z, 1.0, np.array([0.0, 2.5, 0.0]), x, 1.0))
    out.append(("crossed-apart2", np.zeros(3), z, 1.0, np.array([0.3, 0.0, 1.8]), y, 1.0))
    out.append(
        ("crossed-tilt", np.zeros(3), z, R0, np.array([1.0, 0.0, 1.0]), _unit([1, 0, 1]), 1.5)
    )
    return out


CONFIGS = _configs()


@pytest.fixture(scope="module", autouse=True)
def _warm():
    z = np.array([0.0, 0.0, 1.0])
    core_closest_points(np.zeros(3), z, 1.0, np.ones(3), z, 1.0)
    contact_geometry(np.zeros(3), z, 1.0, 0.1, np.ones(3), z, 1.0, 0.1)
    face_region(np.zeros(3), z, 1.0, 0.1, np.ones(3), z, 1.0, 0.1)


# ------------------------------------------------------------------------------------------------
# core distance
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("cfg", CONFIGS, ids=[c[0] for c in CONFIGS])
def test_core_distance_vs_bruteforce(cfg):
    _, c1, n1, R1, c2, n2, R2 = cfg
    d, p1, p2 = core_closest_points(c1, n1, R1, c2, n2, R2)
    assert np.isfinite(d) and np.all(np.isfinite(p1)) and np.all(np.isfinite(p2))
    assert _on_core(p1, c1, n1, R1) and _on_core(p2, c2, n2, R2)
    assert abs(np.linalg.norm(p1 - p2) - d) < 1e-12
    rim = _rim_reference(c1, n1, R1, c2, n2, R2)
    grid = _grid_reference(c1, n1, R1, c2, n2, R2)
    if d == 0.0:  # the cores really intersect: the point lies on both (exact distances)
        assert np.array_equal(p1, p2)
        assert _point_disk(p1[None], c1, n1, R1)[0] < 1e-12
        assert _point_disk(p1[None], c2, n2, R2)[0] < 1e-12
    else:
        assert grid > 1e-9 or d < 1e-8  # not intersecting
        # the exact rim-based minimum is never beaten by the 4-D search
        assert grid >= rim - 1e-9
        assert abs(d - rim) < 1e-9, (d, rim, grid)


def test_intersecting_classes():
    z = np.array([0.0, 0.0, 1.0])
    x = np.array([1.0, 0.0, 0.0])
    # crossing through the centre, coplanar overlapping, identical disks
    for c2, n2 in (
        (np.zeros(3), x),
        (np.array([1.0, 0.0, 0.0]), z),
        (np.zeros(3), z),
        (np.zeros(3), -z),
    ):
        d, p1, p2 = core_closest_points(np.zeros(3), z, R0, c2, n2, R0)
        assert d == 0.0 and np.array_equal(p1, p2) and np.all(np.isfinite(p1))
    # crossed chords: the midpoint of the common segment
    d, p1, _ = core_closest_points(np.zeros(3), z, 1.0, np.array([0.0, 1.5, 0.0]), x, 1.0)
    assert d == 0.0
    assert np.allclose(p1, [0.0, 0.75, 0.0])


def test_swap_symmetry_and_rigid_motion():
    rng = np.random.default_rng(7)
    cases = [c for c in CONFIGS if c[0] not in ("coplanar-ovl",)]
    for _ in range(40):  # plus random near pairs of floes
        n1 = _tilt(np.array([0.0, 0.0, 1.0]), rng.uniform(0, 0.1), rng)
        n2 = _tilt(n1, 10 ** rng.uniform(-6, -1), rng)
        cases.append(("r", np.zeros(3), n1, R0, rng.uniform(-4.5, 4.5, 3) * [1, 1, 0.15], n2, R0))
    for _, c1, n1, R1, c2, n2, R2 in cases:
        delta, nrm, pt, kind = contact_geometry(c1, n1, R1, r0, c2, n2, R2, 0.25)
        assert np.isfinite(delta) and np.all(np.isfinite(nrm)) and np.all(np.isfinite(pt))
        assert abs(np.linalg.norm(nrm) - 1) < 1e-12
        ds, ns, ps, ks = contact_geometry(c2, n2, R2, 0.25, c1, n1, R1, r0)
        assert abs(ds - delta) < 1e-12
        if abs(delta) < 1e-9:
            continue  # just touching: face/rim kind is decided by round-off (no force)
        assert ks == kind
        assert np.allclose(ns, -nrm, atol=1e-9), (nrm, ns)
        assert np.allclose(ps, pt, atol=1e-9), (pt, ps)
        Q = _rotation(rng)
        t = rng.normal(size=3) * 10
        dq, nq, pq, kq = contact_geometry(Q @ c1 + t, Q @ n1, R1, r0, Q @ c2 + t, Q @ n2, R2, 0.25)
        assert abs(dq - delta) < 1e-9 and kq == kind
        assert np.allclose(nq, Q @ nrm, atol=1e-8)
        assert np.allclose(pq, Q @ pt + t, atol=1e-8)
        d, p1, p2 = core_closest_points(c1, n1, R1, c2, n2, R2)
        dq2, _, _ = core_closest_points(Q @ c1 + t, Q @ n1, R1, Q @ c2 + t, Q @ n2, R2)
        assert abs(dq2 - d) < 1e-9


# ------------------------------------------------------------------------------------------------
# contact point
# ------------------------------------------------------------------------------------------------


def _sweep(configs):
    pts, nrms, kinds = [], [], []
    for c1, n1, c2, n2 in configs:
        delta, nrm, pt, kind = contact_geometry(c1, n1, R0, r0, c2, n2, R0, r0)
        assert delta > 0
        pts.append(pt)
        nrms.append(nrm)
        kinds.append(kind)
    return np.array(pts), np.array(nrms), np.array(kinds)


@pytest.mark.parametrize("offset", [0.45, 0.59])
def test_continuity_through_zero_tilt(offset):
    z = np.array([0.0, 0.0, 1.0])
    c2 = np.array([1.2, 0.5, offset])
    tilts = np.linspace(-1e-3, 1e-3, 2001)
    axis = _unit([0.3, 1.0, 0.0])
    cfgs = []
    for a in tilts:
        n2 = np.cos(a) * z + np.sin(a) * np.cross(axis, z)
        cfgs.append((np.zeros(3), z, c2, n2))
    pts, nrms, kinds = _sweep(cfgs)
    assert np.all(kinds == 1)
    step = tilts[1] - tilts[0]
    jp = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    jn = np.linalg.norm(np.diff(nrms, axis=0), axis=1)
    assert jp.max() < 50 * R0 * step
    assert jn.max() < 2 * step
    assert jp.max() < 5 * np.median(jp) + 1e-12


def test_continuity_sliding_off_edge():
    z = np.array([0.0, 0.0, 1.0])
    rng = np.random.default_rng(3)
    for tilt in (0.0, 1e-3, 1e-2):
        n1 = _tilt(z, tilt, rng)
        n2 = _tilt(z, tilt, rng)
        lats = np.linspace(2 * R0 - 0.5, 2 * R0 + 0.2, 3501)
        cfgs = [(np.zeros(3), n1, np.array([x, 0.1, 0.35]), n2) for x in lats]
        pts, nrms, kinds = _sweep(cfgs)
        assert set(kinds) == {0, 1}
        step = lats[1] - lats[0]
        jp = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        jn = np.linalg.norm(np.diff(nrms, axis=0), axis=1)
        assert jp.max() < 30 * step, (tilt, jp.max())
        assert jn.max() < 30 * step, (tilt, jn.max())


@pytest.mark.parametrize("tilt, lat", [(0.05, 1.0), (0.2, 3.0)])
def test_continuity_region_vanishing(tilt, lat):
    """Tilted face-rim contact separating: the gap region shrinks to nothing (Lipschitz)."""
    z = np.array([0.0, 0.0, 1.0])
    n2 = np.array([np.sin(tilt), 0.0, np.cos(tilt)])

    def run(o):
        return contact_geometry(np.zeros(3), z, R0, r0, np.array([lat, 0.7, o]), n2, R0, r0)

    lo, hi = 0.3, 1.0  # face-type at lo, rim-type at hi: bisect the switch
    assert run(lo)[3] == 1 and run(hi)[3] == 0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if run(mid)[3] == 1 else (lo, mid)
    for step in (1e-5, 1e-6):
        res = [run(o) for o in lo + np.arange(-1500, 100) * step]
        kinds = {k for *_, k in res}
        assert kinds == {0, 1}
        pts = np.array([p for _, _, p, _ in res])
        nrms = np.array([n for _, n, _, _ in res])
        jp = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        jn = np.linalg.norm(np.diff(nrms, axis=0), axis=1)
        assert jp.max() < 100 * step and jn.max() < 100 * step, (jp.max(), jn.max())


def _grid_centroid(c1, n1, r1, c2, n2, r2, R1, R2, m, n=1000):
    """Brute-force centroid of {x in mean-plane lens : gap(x) < r1 + r2}, lifted to mid-plane."""
    o = 0.5 * (c1 + c2)
    e1, e2 = _basis(m)
    ext = max(R1, R2) * 1.05
    u = np.linspace(-ext, ext, n)
    U, V = np.meshgrid(u, u, indexing="ij")
    X = o + U[..., None] * e1 + V[..., None] * e2  # points of the mean plane

    def plane_hit(c, nn):  # height t along m of plane (c, nn) above X, and the hit point
        t = ((c - X) @ nn) / (m @ nn)
        return t, X + t[..., None] * m

    t1, h1 = plane_hit(c1, n1)
    t2, h2 = plane_hit(c2, n2)
    inside = (np.linalg.norm(h1 - c1, axis=-1) <= R1) & (np.linalg.norm(h2 - c2, axis=-1) <= R2)
    inside &= (t1 - t2) < r1 + r2
    w = inside.astype(float)
    area = w.sum() * (u[1] - u[0]) ** 2
    xc = (w * U).sum() / w.sum()
    yc = (w * V).sum() / w.sum()
    tc1, tc2 = (w * t1).sum() / w.sum(), (w * t2).sum() / w.sum()
    pt = o + xc * e1 + yc * e2 + (0.5 * (tc1 + tc2) + 0.5 * (r2 - r1)) * m
    return area, pt


@pytest.mark.parametrize(
    "c2, tilt, r2",
    [
        (np.array([1.0, 0.5, 0.5]), 0.0, r0),  # whole lens
        (np.array([1.5, -0.3, 0.55]), 0.03, r0),  # gap threshold cuts the lens
        (np.array([0.2, 0.1, 0.45]), 0.1, r0),  # small offset, strong tilt, cut disk
        (np.array([2.5, 1.2, 0.5]), 0.05, 0.25),  # thin lens, cut, unequal thickness
    ],
)
def test_face_centroid_vs_grid(c2, tilt, r2):
    z = np.array([0.0, 0.0, 1.0])
    n2 = _unit(np.cos(tilt) * z + np.sin(tilt) * _unit([1.0, 0.4, 0.0]))
    c1 = np.zeros(3)
    delta, nrm, pt, kind = contact_geometry(c1, z, R0, r0, c2, n2, 1.9, r2)
    area = face_region(c1, z, R0, r0, c2, n2, 1.9, r2)
    assert kind == 1 and area >= 0.01 * (r0 + r2) ** 2  # no blending
    m = -_unit(z + n2)  # mean normal, from body 2 (above) to body 1
    assert np.allclose(nrm, m, atol=1e-14)
    ref_area, ref_pt = _grid_centroid(c1, z, r0, c2, n2, r2, R0, 1.9, m)
    h = 2 * R0 * 1.05 / 1000  # grid spacing
    # O(R tilt^2): the projections are ellipses, approximated by circles (documented)
    assert abs(area - ref_area) < 2 * h * 2 * np.pi * R0 + 2 * R0 * R0 * tilt**2
    assert np.linalg.norm(pt - ref_pt) < 0.5 * h + 0.5 * R0 * tilt**2, (pt, ref_pt)


def test_region_centroid_vs_grid():
    """Disk & disk & half-plane in 2-D (all arc/segment combinations) against a pixel grid."""
    rng = np.random.default_rng(11)
    n = 1200
    u = np.linspace(-3.0, 3.0, n)
    h = u[1] - u[0]
    X, Y = np.meshgrid(u, u, indexing="ij")
    cases = [
        (0.5, 0.0, 2.0, -0.5, 0.0, 2.0, 0.0, 0.0, 1.0),  # lens, no cut (G = 0)
        (0.5, 0.0, 2.0, -0.5, 0.0, 2.0, 0.0, 0.0, -1.0),  # empty (G = 0)
        (0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 1.0, 0.0, 0.5),  # coincident circles, cut
        (0.2, 0.1, 0.8, 0.0, 0.0, 2.0, 0.0, 1.0, 0.3),  # one disk inside the other, cut
        (0.0, 0.0, 2.0, 0.3, 0.0, 1.6, 0.0, 1.0, 0.0),  # line through both: two-piece arcs
    ]
    for _ in range(12):
        x1, y1, x2, y2 = rng.uniform(-1.0, 1.0, 4)
        g = rng.normal(size=2)
        cases.append((x1, y1, rng.uniform(0.5, 2), x2, y2, rng.uniform(0.5, 2), *g, rng.normal()))
    for x1, y1, r1, x2, y2, r2, gx, gy, k in cases:
        area, xc, yc = _region_centroid(x1, y1, r1, x2, y2, r2, gx, gy, k)
        w = ((X - x1) ** 2 + (Y - y1) ** 2 <= r1 * r1) & ((X - x2) ** 2 + (Y - y2) ** 2 <= r2 * r2)
        w &= gx * X + gy * Y < k
        ref = w.sum() * h * h
        per = 4 * np.pi * max(r1, r2)
        assert abs(area - ref) < 0.2 * h * per, (area, ref)
        if ref > 0.1:
            assert abs(xc - (X * w).sum() / w.sum()) < h
            assert abs(yc - (Y * w).sum() / w.sum()) < h


def test_face_region_cut_vs_area_formula():
    """Exactly parallel, whole lens: area equals the closed-form lens area."""
    z = np.array([0.0, 0.0, 1.0])
    ell = 3.0
    area = face_region(np.zeros(3), z, R0, r0, np.array([ell, 0.0, 0.5]), z, R0, r0)
    lens = 2 * R0**2 * np.arccos(ell / (2 * R0)) - 0.5 * ell * np.sqrt(4 * R0**2 - ell**2)
    assert abs(area - lens) < 1e-12
    # parallel with the gap above r1 + r2: no face region, and no contact
    d, *_ = contact_geometry(np.zeros(3), z, R0, r0, np.array([ell, 0.0, 0.7]), z, R0, r0)
    assert d < 0


# ------------------------------------------------------------------------------------------------
# degenerate inputs and the pure-python fallback
# ------------------------------------------------------------------------------------------------


DEGENERATE = [
    ([0, 0, 0], [0, 0, 1], [0, 0, 0], [0, 0, 1]),  # identical, same place
    ([0, 0, 0], [0, 0, 1], [0, 0, 0], [0, 0, -1]),
    ([0, 0, 0], [0, 0, 1], [0, 0, 0.3], [0, 0, 1]),  # coaxial stacked
    ([0, 0, 0], [0, 0, 1], [0, 0, 0.3], [1, 0, 0]),  # coaxial crossed
    ([0, 0, 0], [0, 0, 1], [0, 0, 0], [1, 0, 0]),  # crossed through the centre
    ([0, 0, 0], [0, 0, 1], [2 * R0, 0, 0], [0, 0, 1]),  # coplanar, rims touching (d = 0)
    ([0, 0, 0], [0, 0, 1], [1e-14, 0, 0.5], [1e-16, 0, 1]),
    ([0, 0, 0], [0, 0, 1], [0, 0, 3 * R0], [0, 1, 0]),
]


@pytest.mark.parametrize("case", DEGENERATE)
def test_degenerate_no_nan(case):
    c1, n1, c2, n2 = (np.array(v, dtype=float) for v in case)
    n1, n2 = _unit(n1), _unit(n2)
    d, p1, p2 = core_closest_points(c1, n1, R0, c2, n2, R0)
    delta, nrm, pt, kind = contact_geometry(c1, n1, R0, r0, c2, n2, R0, r0)
    for v in (d, p1, p2, delta, nrm, pt):
        assert np.all(np.isfinite(v))
    assert abs(np.linalg.norm(nrm) - 1) < 1e-12
    assert d >= 0 and abs(delta - (2 * r0 - d)) < 1e-15


def test_point_disk_no_division_by_zero():
    # a disk of radius 0 (a point) against a tilted disk beside it: the general path's
    # circle-vs-disk Newton must not divide by the zero radius (brute-force distance)
    c1, n1 = np.zeros(3), np.array([0.0, 0.0, 1.0])
    c2, n2 = np.array([6.0, 0.0, 0.01]), _unit(np.array([0.1, 0.0, np.sqrt(0.99)]))
    d, p1, p2 = core_closest_points(c1, n1, 0.0, c2, n2, 5.0)
    assert abs(d - _rim_reference(c1, n1, 0.0, c2, n2, 5.0)) < 1e-9
    assert np.allclose(p1, c1, atol=1e-12)


def test_py_func_matches_jit():
    for _, c1, n1, R1, c2, n2, R2 in CONFIGS[::4]:
        a = core_closest_points(c1, n1, R1, c2, n2, R2)
        b = core_closest_points.py_func(c1, n1, R1, c2, n2, R2)
        assert a[0] == b[0] and np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])
        a = contact_geometry(c1, n1, R1, r0, c2, n2, R2, r0)
        b = contact_geometry.py_func(c1, n1, R1, r0, c2, n2, R2, r0)
        assert a[0] == b[0] and a[3] == b[3]
        assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2])


def test_pure_python_fallback_matches_jit():
    """Everything interpreted (NUMBA_DISABLE_JIT=1) agrees with the compiled kernels."""
    cases = CONFIGS[::3]
    script = textwrap.dedent(
        """
        import sys, numpy as np
        from sim.contact.geometry import contact_geometry, core_closest_points
        data = np.array(eval(sys.stdin.read()))
        out = []
        for row in data:
            c1, n1, R1, c2, n2, R2 = row[0:3], row[3:6], row[6], row[7:10], row[10:13], row[13]
            d, p1, p2 = core_closest_points(c1, n1, R1, c2, n2, R2)
            dl, nr, pt, k = contact_geometry(c1, n1, R1, 0.3, c2, n2, R2, 0.3)
            out.append([d, *p1, *p2, dl, *nr, *pt, k])
        print(repr(np.array(out).tolist()))
        """
    )
    rows = [[*c1, *n1, R1, *c2, *n2, R2] for _, c1, n1, R1, c2, n2, R2 in cases]
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    root = os.path.dirname(
        os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    )
    res = subprocess.run(
        [sys.executable, "-c", script],
        input=repr([[float(v) for v in r] for r in rows]),
        capture_output=True,
        text=True,
        env=env,
        cwd=root,
        check=True,
    )
    py = np.array(eval(res.stdout))
    for row, (_, c1, n1, R1, c2, n2, R2) in zip(py, cases, strict=True):
        d, p1, p2 = core_closest_points(c1, n1, R1, c2, n2, R2)
        dl, nr, pt, k = contact_geometry(c1, n1, R1, 0.3, c2, n2, R2, 0.3)
        jit = np.array([d, *p1, *p2, dl, *nr, *pt, k])
        assert np.allclose(row, jit, rtol=0, atol=1e-12), (row, jit)


def _side_by_side_pairs(rng, k, max_tilt):
    """Random near-coplanar floes side by side (laterally clear), some touching at the rims."""
    out = []
    for _ in range(k):
        n1 = _tilt(np.array([0.0, 0.0, 1.0]), rng.uniform(0, max_tilt), rng)
        n2 = _tilt(np.array([0.0, 0.0, 1.0]), rng.uniform(0, max_tilt), rng)
        R1, R2 = R0, rng.uniform(1.5, 3.0)
        phi = rng.uniform(0, 2 * np.pi)
        lat = R1 + R2 + rng.uniform(0.02, 2 * r0)
        c2 = np.array([lat * np.cos(phi), lat * np.sin(phi), rng.normal(0, 0.05)])
        out.append((np.zeros(3), n1, R1, c2, n2, R2))
    return out


def _on_rim(q, c, n, R):
    v = np.subtract(q, c)
    return abs(v @ n) < 1e-12 and abs(np.linalg.norm(v) - R) < 1e-12


def _assert_rim_pair(f, pts, rim, disk_a, disk_b):
    """A fast path's (F, point on disk a, point on disk b) against the rim reference."""
    assert abs(np.sqrt(f) - rim) < 1e-12
    assert abs(np.linalg.norm(np.subtract(pts[:3], pts[3:])) ** 2 - f) < 1e-12
    assert _on_rim(pts[:3], *disk_a) and _on_rim(pts[3:], *disk_b)


@pytest.mark.parametrize("max_tilt", [1e-9, 0.01, 0.07, 0.3])
def test_side_by_side_newton_paths_vs_bruteforce(max_tilt):
    # both certified Newton paths of laterally clear floes, the 2-D rim-rim one that
    # _closest takes and the circle-disk one of _circle_disk, are taken and agree with the
    # dense rim reference to 1e-12 m with their points on the rims (the last Newton step is
    # applied to first order); the full contact agrees under swap
    from sim.contact.geometry import _circle_disk_apart, _rim_rim_apart

    rng = np.random.default_rng(11)
    taken_cd = taken_rr = 0
    for c1, n1, R1, c2, n2, R2 in _side_by_side_pairs(rng, 25, max_tilt):
        h0 = n1 @ (c2 - c1)  # height of c2 above plane 1
        rim = _rim_reference(c1, n1, R1, c2, n2, R2)
        d, p1, p2 = core_closest_points(c1, n1, R1, c2, n2, R2)
        assert abs(d - rim) < 1e-12, (d, rim)
        # circle 2 against disk 1
        ok, f, *pts = _circle_disk_apart(*c2, *n2, R2, *c1, *n1, R1, h0)
        taken_cd += ok
        if ok:
            _assert_rim_pair(f, pts, rim, (c2, n2, R2), (c1, n1, R1))
        # both rims at once (when each circle is clear of the other disk)
        ok, g, *pts = _rim_rim_apart(*c1, *n1, R1, *c2, *n2, R2, h0)
        taken_rr += ok
        if ok:
            _assert_rim_pair(g, pts, rim, (c1, n1, R1), (c2, n2, R2))
        delta, nrm, pt, kind = contact_geometry(c1, n1, R1, r0, c2, n2, R2, r0)
        ds, ns, ps, ks = contact_geometry(c2, n2, R2, r0, c1, n1, R1, r0)
        assert abs(ds - delta) < 1e-12 and np.allclose(ns, -nrm, atol=1e-9)
        assert np.allclose(ps, pt, atol=1e-9)
    # the fast paths are the common case for floating floes (a few degrees of tilt)
    assert taken_cd >= (20 if max_tilt < 0.1 else 10)
    assert taken_rr >= (20 if max_tilt < 0.1 else 10)


# ------------------------------------------------------------------------------------------------
# trig-free pieces of the circle-disk search and the face region
# ------------------------------------------------------------------------------------------------


def test_turn_small_steps_match_library_and_stay_on_circle():
    from sim.contact.geometry import _turn

    rng = np.random.default_rng(5)
    for _ in range(200):
        th = rng.uniform(-7.0, 7.0)
        d = rng.choice([1e-9, 1e-4, 5e-3, 0.05, 0.1]) * rng.choice([-1.0, 1.0])
        c, s = _turn(np.cos(th), np.sin(th), th + d, d)
        assert abs(c - np.cos(th + d)) < 4e-16 and abs(s - np.sin(th + d)) < 4e-16
    # a step above 0.1 rad takes the library's value of the new angle, bit for bit
    c, s = _turn(1.0, 0.0, 0.3, 0.3)
    assert (c, s) == (np.cos(0.3), np.sin(0.3))
    # 100 chained small turns (the refinement's limit): still on the unit circle, and at
    # the angle reached
    c, s, th = 1.0, 0.0, 0.0
    for d in rng.uniform(-0.1, 0.1, 100):
        c, s = _turn(c, s, th + d, d)
        th += d
    assert abs(np.hypot(c, s) - 1.0) < 1e-14
    assert abs(c - np.cos(th)) < 1e-14 and abs(s - np.sin(th)) < 1e-14


def test_sample_directions_exact():
    from sim.contact.geometry import _sample_dir

    h = np.sqrt(0.5)
    exact = [(1, 0), (h, h), (0, 1), (-h, h), (-1, 0), (-h, -h), (0, -1), (h, -h)]
    for k in range(8):
        assert _sample_dir(k) == exact[k]
        # the library's values of the rounded angles k pi / 4 differ by their rounding only
        c, s = _sample_dir(k)
        assert abs(c - np.cos(k * np.pi / 4)) < 2e-16 * (1 + k)
        assert abs(s - np.sin(k * np.pi / 4)) < 2e-16 * (1 + k)


def _arc_moments_reference(cx, cy, r, s, ln, ox, oy):
    """The fan O -> arc by direct formulas, with the library's trig for every angle."""
    ps = np.array([cx + r * np.cos(s) - ox, cy + r * np.sin(s) - oy])
    pe = np.array([cx + r * np.cos(s + ln) - ox, cy + r * np.sin(s + ln) - oy])
    tri = 0.5 * (ps[0] * pe[1] - ps[1] * pe[0])
    m = tri * (ps + pe) / 3.0
    seg = 0.5 * r * r * (ln - np.sin(ln))
    if seg > 0.0:
        k = 4.0 * r * np.sin(0.5 * ln) ** 3 / (3.0 * (ln - np.sin(ln)))
        mid = s + 0.5 * ln
        m = m + seg * np.array([cx + k * np.cos(mid) - ox, cy + k * np.sin(mid) - oy])
    return tri + seg, m[0], m[1]


def test_arc_moments_match_direct_formulas():
    from sim.contact.geometry import _arc_moments

    rng = np.random.default_rng(8)
    for ln in (1e-6, 1e-3, 0.05, 0.0999, 0.1, 0.1001, 0.7, 2.0, np.pi, 5.0, 2 * np.pi):
        for _ in range(10):
            cx, cy, ox, oy = rng.normal(size=4)
            r = rng.uniform(0.5, 3.0)
            s = rng.uniform(-7.0, 7.0)
            got = _arc_moments(cx, cy, r, s, ln, ox, oy)
            want = _arc_moments_reference(cx, cy, r, s, ln, ox, oy)
            scale = r * r * (r + abs(cx - ox) + abs(cy - oy) + 1.0)
            assert np.allclose(got, want, rtol=0.0, atol=1e-13 * scale), (ln, got, want)
    # the circular segment alone (O at the chord's midpoint, so the fan triangle is 0):
    # continuous through the series switch at ln = 0.1, relative to the segment itself
    for ln in (0.1 - 1e-12, 0.1, 0.1 + 1e-12):
        a, _, _ = _arc_moments(0.0, 0.0, 1.0, -0.5 * ln, ln, np.cos(0.5 * ln), 0.0)
        assert abs(a - 0.5 * (ln - np.sin(ln))) < 1e-12 * a


def test_sampled_circle_disk_search_vs_dense_rim():
    """Stacked and steeply tilted floes (the sampled search, not the certified paths):
    the minimum over the rim of disk i of the squared distance to disk j, against 20 000
    rim samples: never above the samples' minimum, and within their resolution of it."""
    from sim.contact.geometry import _circle_disk

    rng = np.random.default_rng(12)
    z = np.array([0.0, 0.0, 1.0])
    th = np.linspace(0.0, 2 * np.pi, 20000, endpoint=False)
    for _ in range(60):
        ni = _tilt(z, rng.uniform(0.0, 0.3), rng)
        nj = _tilt(ni, rng.uniform(0.2, 0.6), rng)
        phi = rng.uniform(0, 2 * np.pi)
        lat = rng.uniform(0.0, 4.0) * np.array([np.cos(phi), np.sin(phi), 0.0])
        ci = np.zeros(3)
        cj = lat + rng.uniform(0.1, 0.6) * z
        ri, rj = 2.5, rng.uniform(1.5, 3.0)
        f, *pts, _ = _circle_disk(*ci, *ni, ri, *cj, *nj, rj, False, 0.0, 0.0, 0.0)
        a, b = _basis(ni)
        rim = ci + ri * (np.cos(th)[:, None] * a + np.sin(th)[:, None] * b)
        dense = _point_disk(rim, cj, nj, rj) ** 2
        assert f <= dense.min() + 1e-12
        # spacing 3.1e-4 rad: F(theta) within R^2 |F''| dtheta^2 / 8 of its minimum
        assert f >= dense.min() - 1e-6, (f, dense.min())
        assert abs(np.sum((np.array(pts[:3]) - np.array(pts[3:])) ** 2) - f) < 1e-12
