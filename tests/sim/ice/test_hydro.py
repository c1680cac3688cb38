"""Hydrodynamic tables and kernel (sim.ice.hydro) against independent references.

References used here never call the module's integrators:
* V and M by a body-frame column integral: for each (rho', phi) of the core plan the body
  column z' in [-t, t] is wet below z' = (rho' cos(phi) sin(alpha) - h) / cos(alpha); nested
  adaptive scipy quad;
* A by surface integration with the wet psi set found numerically (minimize_scalar + brentq);
* level V(draft) by the 1-D slice integral of pi (R + sqrt(r^2 - z'^2))^2;
* heave and roll periods from the linearised hydrostatics (waterplane area / metacentric
  height), drag relaxation from the analytic solution of u' = -k u |u|.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy import integrate, optimize

from sim.ice.floe import floe_inertia, floe_mass, floe_volume, floe_wetted_area_level
from sim.ice.hydro import (
    build_hydro_table,
    floe_surface_area,
    hydro_loads,
    hydro_loads_table,
    hydro_lookup,
    hydro_point,
    level_draft,
    stack_hydro_tables,
)

R, r = 2.2, 0.3
RHO_I, RHO_W, G, C_M, C_D = 970.0, 1025.0, 9.81, 0.15, 0.6


@pytest.fixture(scope="module")
def table():
    return build_hydro_table(R, r)


# ---------------------------------------------------------------------------------------------
# independent references
# ---------------------------------------------------------------------------------------------


def _quad(f, a, b, points=None, tol=1e-12):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        return integrate.quad(f, a, b, points=points, epsabs=tol, epsrel=tol, limit=400)[0]


def ref_volume_moment(h, alpha):
    """(V, M) by body-frame column integration (alpha < pi/2)."""
    sa, ca = math.sin(alpha), math.cos(alpha)

    def inner(phi, which):
        cphi = math.cos(phi)

        def f(rho):
            t = r if rho <= R else math.sqrt(max(r * r - (rho - R) ** 2, 0.0))
            z2 = min(max((rho * cphi * sa - h) / ca, -t), t)
            if which == 0:
                return (z2 + t) * rho
            return (ca * rho * cphi * (z2 + t) + 0.5 * sa * (z2 * z2 - t * t)) * rho

        pts = [R]
        if abs(cphi * sa) > 1e-14:
            for sgn in (1.0, -1.0):
                p = (h + sgn * r * ca) / (cphi * sa)
                if 0.0 < p < R:
                    pts.append(p)
        return _quad(f, 0.0, R + r, points=sorted(pts), tol=1e-11)

    v = 2.0 * _quad(lambda p: inner(p, 0), 0.0, math.pi, tol=1e-10)
    m = 2.0 * _quad(lambda p: inner(p, 1), 0.0, math.pi, tol=1e-10)
    return v, m


def ref_area(h, alpha):
    """Wetted area: faces by chord integrals, rim with numerically found wet psi intervals."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    area = 0.0
    for hh in (h + r * ca, h - r * ca):  # face wet where x' sin(alpha) > hh
        if sa == 0.0:
            area += math.pi * R * R if hh < 0.0 else 0.0
        elif hh / sa < R:
            lo = max(hh / sa, -R)
            area += _quad(lambda x: 2.0 * math.sqrt(max(R * R - x * x, 0.0)), lo, R)

    def wet_psi(phi):
        """Wet psi intervals of the meridian phi, from numerical roots of z(psi)."""
        cphi = math.cos(phi)

        def z(psi):
            return h - (R + r * math.cos(psi)) * cphi * sa + r * math.sin(psi) * ca

        a, b = -0.5 * math.pi, 0.5 * math.pi
        cuts = [a, b]
        for sgn in (1.0, -1.0):  # the interior extremum, if any
            res = optimize.minimize_scalar(
                lambda p, s=sgn: s * z(p), bounds=(a, b), method="bounded", options={"xatol": 1e-12}
            )
            cuts.append(float(res.x))
        cuts = sorted(cuts)
        pts = list(cuts)
        for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
            if hi - lo > 0.0 and z(lo) * z(hi) < 0.0:
                pts.append(optimize.brentq(z, lo, hi, xtol=1e-15))
        pts = sorted(pts)
        out = []
        for lo, hi in zip(pts[:-1], pts[1:], strict=True):
            if hi > lo and z(0.5 * (lo + hi)) < 0.0:
                if out and out[-1][1] == lo:
                    out[-1] = (out[-1][0], hi)
                else:
                    out.append((lo, hi))
        return out

    def rim(phi):
        return sum(r * (R * (b - a) + r * (math.sin(b) - math.sin(a))) for a, b in wet_psi(phi))

    def signature(phi):
        iv = wet_psi(phi)
        return (
            len(iv),
            any(a == -0.5 * math.pi for a, _ in iv),
            any(b == 0.5 * math.pi for _, b in iv),
        )

    # breakpoints in phi (where the wet set changes topology) by scanning and bisection
    grid = np.linspace(0.0, math.pi, 361)
    sig = [signature(p) for p in grid]
    breaks = []
    for k in range(grid.size - 1):
        if sig[k] != sig[k + 1]:
            lo, hi = grid[k], grid[k + 1]
            while hi - lo > 1e-13:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if signature(mid) == sig[k] else (lo, mid)
            breaks.append(0.5 * (lo + hi))
    return area + 2.0 * _quad(rim, 0.0, math.pi, points=breaks or None, tol=1e-11)


def slice_area(zp):
    return math.pi * (R + math.sqrt(max(r * r - zp * zp, 0.0))) ** 2


def ref_level_volume(h):
    top = min(r, -h)
    return _quad(slice_area, -r, top) if top > -r else 0.0


def ref_level_eq():
    """Level equilibrium centre height by Archimedes (brentq on the slice integral)."""
    target = RHO_I / RHO_W * floe_volume(R, r)
    return optimize.brentq(lambda h: ref_level_volume(h) - target, -r, r, xtol=1e-14)


def _node(tab, h, alpha):
    i = int(round((h - tab.h0[0]) / tab.dh[0]))
    j = int(round(alpha / tab.dalpha))
    return i, j, tab.h0[0] + tab.dh[0] * i, tab.dalpha * j


def _loads(tab, h, normal, vel=(0, 0, 0), omega=(0, 0, 0), current=(0, 0, 0), c_d=0.0):
    f, t, v, tot = hydro_loads_table(
        tab,
        np.array([[0.0, 0.0, h]]),
        np.array([normal], float),
        np.array([vel], float),
        np.array([omega], float),
        np.array(current, float),
        RHO_W,
        G,
        c_d,
    )
    return f[0], t[0], v[0], tot


# ---------------------------------------------------------------------------------------------
# tables
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "h, alpha",
    [
        (-0.264, math.radians(1.0)),
        (-0.1, math.radians(10.0)),
        (0.2, math.radians(40.0)),
        (-1.0, math.radians(70.0)),
        (0.5, math.radians(80.0)),
    ],
)
def test_table_nodes_vs_column_integration(table, h, alpha):
    i, j, hn, an = _node(table, h, alpha)
    v_ref, m_ref = ref_volume_moment(hn, an)
    a_ref = ref_area(hn, an)
    assert table.vol[0, i, j] == pytest.approx(v_ref, rel=1e-7)
    assert table.offset[0, i, j] == pytest.approx(m_ref / v_ref, rel=1e-7)
    assert table.moment[0, i, j] == pytest.approx(m_ref, rel=1e-7)
    assert table.area[0, i, j] == pytest.approx(a_ref, rel=1e-7)
    # the single-pose helper is the same integrator
    v, s, a = hydro_point(R, r, hn, an)
    assert (v, s, a) == pytest.approx((v_ref, m_ref / v_ref, a_ref), rel=1e-7)


def test_level_column_vs_slice_integral(table):
    for h in (-0.29, -0.264, -0.1, 0.0, 0.15, 0.295):
        i, j, hn, _ = _node(table, h, 0.0)
        assert table.vol[0, i, 0] == pytest.approx(ref_level_volume(hn), rel=1e-9, abs=1e-12)
        assert table.moment[0, i, 0] == 0.0
        if abs(hn) < r:
            assert table.area[0, i, 0] == pytest.approx(
                floe_wetted_area_level(R, r, r - hn), rel=1e-9
            )


def test_mirror_symmetry(table):
    """Dry part at h is the point reflection of the wet part at -h."""
    hs = table.h0[0] + table.dh[0] * np.arange(table.n_h)
    for j in (0, 5, 60, 120, table.n_alpha - 1):
        v = table.vol[0, :, j]
        np.testing.assert_allclose(v + v[::-1], table.vol_total[0], rtol=0, atol=1e-9)
        a = table.area[0, :, j]
        ok = np.abs(np.abs(hs) - r) > 1e-9 if j == 0 else slice(None)  # level flooding step
        np.testing.assert_allclose((a + a[::-1])[ok], table.area_total[0], rtol=0, atol=1e-7)
        m = table.moment[0, :, j]
        np.testing.assert_allclose(m, m[::-1], rtol=0, atol=1e-9)


def test_full_submersion_and_dry(table):
    v_tot, a_tot = floe_volume(R, r), floe_surface_area(R, r)
    assert a_tot == pytest.approx(2 * math.pi * R**2 + 2 * math.pi**2 * R * r + 4 * math.pi * r**2)
    for alpha in (0.0, 0.3, 1.0, 0.5 * math.pi):
        ext = R * math.sin(alpha) + r
        for h in (-ext - 0.2, -R - r - 1.0):
            v, s, a = hydro_lookup(table, h, alpha)
            assert v == pytest.approx(v_tot, rel=1e-9)
            assert a == pytest.approx(a_tot, rel=1e-9)
            assert abs(s) < 1e-9
        for h in (ext + 0.2, R + r + 1.0):
            assert hydro_lookup(table, h, alpha) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
        # exact integrator just past the kinks
        v2, s2, a2 = hydro_point(R, r, -ext - 1e-9, alpha)
        assert (v2, s2, a2) == pytest.approx((v_tot, 0.0, a_tot), rel=1e-12, abs=1e-12)
        v2, s2, a2 = hydro_point(R, r, -ext + 1e-9, alpha)
        assert v2 == pytest.approx(v_tot, abs=1e-7)
        if alpha > 0.0:  # (a level floe's top face floods at once: A jumps by pi R^2)
            assert a2 == pytest.approx(a_tot, rel=1e-7)
        else:
            assert a2 == pytest.approx(a_tot - math.pi * R * R, abs=1e-3)  # rim cap 3e-4 dry
        assert hydro_point(R, r, ext + 1e-9, alpha) == (0.0, 0.0, 0.0)
    # exactly at the first submerged nodes of a level floe
    i, _, hn, _ = _node(table, -0.35, 0.0)
    assert table.vol[0, i, 0] == pytest.approx(v_tot, rel=1e-12)
    assert table.area[0, i, 0] == pytest.approx(a_tot, rel=1e-12)


def test_level_draft_vs_archimedes(table):
    h_ref = ref_level_eq()
    draft = level_draft(R, r, RHO_I, RHO_W, table)
    assert abs(draft - (r - h_ref)) < 1e-3
    assert abs(draft - (r - h_ref)) < 1e-6  # in fact
    assert 2 * r - draft == pytest.approx(0.036, abs=1e-3)  # freeboard ~3.6 cm
    _, _, a = hydro_lookup(table, r - draft, 0.0)
    assert a == pytest.approx(floe_wetted_area_level(R, r, r - h_ref), rel=1e-5)  # interpolated
    assert 26.5 < a < 27.5
    # without a table (a level-only table is built)
    assert level_draft(R, r, RHO_I, RHO_W) == pytest.approx(r - h_ref, abs=1e-6)


# ---------------------------------------------------------------------------------------------
# free decay and drag relaxation
# ---------------------------------------------------------------------------------------------


def _period(sol):
    """Mean period from the upward zero crossings recorded as events."""
    tc = sol.t_events[0]
    assert tc.size >= 3
    return float(np.mean(np.diff(tc)))


def test_heave_period(table):
    h_eq = ref_level_eq()
    m = floe_mass(R, r, RHO_I)
    a_wp = slice_area(-h_eq)
    v_eq = m / RHO_W
    t_lin = 2 * math.pi * math.sqrt((m + C_M * RHO_W * v_eq) / (RHO_W * G * a_wp))

    def rhs(t, y):
        f, _, v, _ = _loads(table, y[0], (0.0, 0.0, 1.0))
        return [y[1], (f[2] - m * G) / (m + C_M * RHO_W * v)]

    def up(t, y):
        return y[0] - h_eq

    up.direction = 1.0
    sol = integrate.solve_ivp(
        rhs, (0, 5 * t_lin), [h_eq - 0.003, 0.0], events=up, rtol=1e-10, atol=1e-12
    )
    t_meas = _period(sol)
    assert t_meas == pytest.approx(t_lin, rel=0.01)
    assert abs(t_meas / t_lin - 1) < 3e-3


def test_roll_period(table):
    h_eq = ref_level_eq()
    zw = -h_eq  # waterline in body coordinates
    v_eq = ref_level_volume(h_eq)
    z_b = _quad(lambda z: z * slice_area(z), -r, zw) / v_eq  # centre of buoyancy, body z'
    a = R + math.sqrt(r * r - zw * zw)
    i_wp = math.pi * a**4 / 4.0
    gm = i_wp / v_eq + z_b - 0.0  # BM + z_B - z_G, z_G = 0 (the centre)
    i_xx, _ = floe_inertia(R, r, RHO_I)
    t_lin = 2 * math.pi * math.sqrt(i_xx / (RHO_W * G * v_eq * gm))

    def rhs(t, y):
        _, tq, _, _ = _loads(table, h_eq, (math.sin(y[0]), 0.0, math.cos(y[0])))
        return [y[1], tq[1] / i_xx]

    def up(t, y):
        return y[0]

    up.direction = 1.0
    amp = math.radians(0.2)
    sol = integrate.solve_ivp(rhs, (0, 5 * t_lin), [amp, 0.0], events=up, rtol=1e-10, atol=1e-14)
    t_meas = _period(sol)
    assert t_meas == pytest.approx(t_lin, rel=0.01)
    assert abs(t_meas / t_lin - 1) < 1e-3
    # the decay is free: amplitude conserved
    assert np.max(np.abs(sol.y[0])) == pytest.approx(amp, rel=1e-3)


def test_drag_relaxation(table):
    h_eq = ref_level_eq()
    m = floe_mass(R, r, RHO_I)
    m_eff = (1.0 + C_M) * m  # m + C_m rho_w V_sub at equilibrium, V_sub = m / rho_w
    area = floe_wetted_area_level(R, r, r - h_eq)
    k = 0.5 * C_D * RHO_W * area / m_eff
    cur = np.array([0.4, 0.0, 0.0])

    def rhs(t, y):
        f, _, _, tot = _loads(table, h_eq, (0.0, 0.0, 1.0), vel=(y[0], 0, 0), current=cur, c_d=C_D)
        assert tot[0] == f[0]
        return [f[0] / m_eff]

    ts = np.linspace(0.0, 60.0, 7)
    sol = integrate.solve_ivp(rhs, (0, 60.0), [0.0], t_eval=ts, rtol=1e-11, atol=1e-13)
    w0 = cur[0]
    w_ana = w0 / (1.0 + k * w0 * ts)
    np.testing.assert_allclose(cur[0] - sol.y[0], w_ana, rtol=1e-5)  # A interpolated: ~2e-6
    # the drag force is horizontal and the buoyancy balances gravity
    f, _, _, _ = _loads(table, h_eq, (0, 0, 1), vel=(0.1, 0, 0), current=cur, c_d=C_D)
    assert f[2] == pytest.approx(m * G, rel=1e-6)


# ---------------------------------------------------------------------------------------------
# kernel properties
# ---------------------------------------------------------------------------------------------


def _max_jump(values):
    return np.max(np.abs(np.diff(values, axis=0)), axis=0)


def _sweep(tab, hs, normals, current=(0, 0, 0), c_d=0.0):
    n = len(hs)
    pos = np.zeros((n, 3))
    pos[:, 2] = hs
    f, t, v, _ = hydro_loads_table(
        tab,
        pos,
        normals,
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.array(current, float),
        RHO_W,
        G,
        c_d,
    )
    return np.hstack([f, t, v[:, None]])


def _lipschitz_ratio(fun, n):
    """max step change at n steps / max step change at 2 n steps (~0.5 if continuous)."""
    j1 = _max_jump(fun(n))
    j2 = _max_jump(fun(2 * n))
    mask = j1 > 1e-9 * (1 + np.abs(fun(n)).max(axis=0))
    return j2[mask] / j1[mask]


@pytest.mark.parametrize("alpha", [0.0, 0.01, 0.3])
def test_continuity_across_submersion(table, alpha):
    nrm = (math.sin(alpha), 0.0, math.cos(alpha))
    for h_kink in (-(R * math.sin(alpha) + r), R * math.sin(alpha) + r, -r * math.cos(alpha)):

        def fun(n, hk=h_kink):
            hs = np.linspace(hk - 0.03, hk + 0.03, n + 1)
            return _sweep(table, hs, np.tile(nrm, (n + 1, 1)), current=(0.3, 0.1, 0), c_d=C_D)

        ratio = _lipschitz_ratio(fun, 4000)
        assert np.all(ratio < 0.6), ratio


def test_continuity_through_level_and_vertical(table):
    h_eq = ref_level_eq()
    for a_mid, h in ((0.0, h_eq), (0.0, -0.29), (0.5 * math.pi, 0.4)):

        def fun(n, am=a_mid, hh=h):
            a = np.linspace(am - 0.02, am + 0.02, n + 1)
            nrm = np.stack([np.sin(a) * 0.6, np.sin(a) * 0.8, np.cos(a)], axis=1)
            return _sweep(table, np.full(n + 1, hh), nrm, current=(0.3, 0, 0), c_d=C_D)

        ratio = _lipschitz_ratio(fun, 4000)
        assert np.all(ratio < 0.6), ratio
    # restoring moment odd in the tilt, zero when level, about the horizontal axis
    for a in (1e-9, 1e-4, 0.003, 0.05):
        _, tp, _, _ = _loads(table, h_eq, (math.sin(a), 0.0, math.cos(a)))
        _, tm, _, _ = _loads(table, h_eq, (-math.sin(a), 0.0, math.cos(a)))
        assert tp[1] < 0.0 and tp[0] == 0.0 and tp[2] == 0.0
        assert tm[1] == pytest.approx(-tp[1], rel=1e-12)
    _, t0, _, _ = _loads(table, h_eq, (0.0, 0.0, 1.0))
    assert np.all(t0 == 0.0)
    # an upside-down floe is the same floe
    f1, t1, v1, _ = _loads(table, h_eq, (0.1, 0.2, math.sqrt(0.95)))
    f2, t2, v2, _ = _loads(table, h_eq, (-0.1, -0.2, -math.sqrt(0.95)))
    np.testing.assert_allclose(np.r_[f1, t1, v1], np.r_[f2, t2, v2], rtol=1e-13)


def test_jit_equals_py_func_and_stacked_kinds(table):
    small = [
        build_hydro_table(R, r, n_h=101, n_alpha=19),
        build_hydro_table(1.2, 0.2, n_h=101, n_alpha=19),
    ]
    tab = stack_hydro_tables(small)
    rng = np.random.default_rng(7)
    n = 40
    kind = rng.integers(0, 2, n)
    pos = rng.normal(size=(n, 3))
    pos[:, 2] = rng.uniform(-1.5, 1.5, n)
    nrm = rng.normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    vel, om = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    cur = np.array([0.4, -0.1, 0.0])
    outs = []
    for fn in (hydro_loads, hydro_loads.py_func):
        f, t, v = np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
        tot = fn(
            pos,
            nrm,
            vel,
            om,
            kind,
            cur,
            tab.h0,
            tab.dh,
            tab.dalpha,
            tab.vma,
            tab.rot_len,
            RHO_W,
            G,
            C_D,
            f,
            t,
            v,
        )
        outs.append(np.concatenate([f.ravel(), t.ravel(), v, tot]))
    np.testing.assert_allclose(outs[0], outs[1], rtol=1e-13, atol=1e-12)
    # each kind as its own single table
    for k in (0, 1):
        sel = kind == k
        f, t, v, _ = hydro_loads_table(
            small[k], pos[sel], nrm[sel], vel[sel], om[sel], cur, RHO_W, G, C_D
        )
        np.testing.assert_allclose(f.ravel(), outs[0][: 3 * n].reshape(n, 3)[sel].ravel())
        np.testing.assert_allclose(v, outs[0][6 * n : 7 * n][sel])
    # total drag = sum of the per-floe drag (force minus buoyancy)
    f = outs[0][: 3 * n].reshape(n, 3).copy()
    f[:, 2] -= RHO_W * G * outs[0][6 * n : 7 * n]
    np.testing.assert_allclose(outs[0][7 * n :], f.sum(axis=0), rtol=1e-12, atol=1e-9)


def test_rotational_drag_opposes_omega(table):
    h_eq = ref_level_eq()
    _, _, a = hydro_lookup(table, h_eq, 0.0)
    rng = np.random.default_rng(3)
    for _ in range(5):
        om = rng.normal(size=3)
        _, tq, _, _ = _loads(table, h_eq, (0, 0, 1), omega=om, c_d=C_D)
        k = 0.2 * C_D * RHO_W * a * (R + r) ** 3
        np.testing.assert_allclose(tq, -k * np.linalg.norm(om) * om, rtol=1e-12)
        assert np.dot(tq, om) < 0.0


def test_level_floe_path_is_bitwise_the_bicubic_form(table):
    """Level floes take the 1-D h interpolation: the same V and A bits as the 2-D form."""
    h = np.concatenate([np.linspace(-1.2, 1.2, 4001), [-50.0, 50.0]])  # incl. dry, sunk
    n = h.size
    pos = np.column_stack([np.zeros(n), np.zeros(n), h])
    nrm = np.zeros((n, 3))
    nrm[:, 2] = 1.0
    f, t, v = np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
    z3 = np.zeros((n, 3))
    hydro_loads(
        pos, nrm, z3 + [0.1, 0.0, 0.0], z3, np.zeros(n, np.int64), np.array([0.4, 0.0, 0.0]),
        table.h0, table.dh, table.dalpha, table.vma, table.rot_len,
        RHO_W, G, C_D, f, t, v,
    )  # fmt: skip
    for k in range(n):
        vk, _, ak = hydro_lookup(table, h[k], 0.0)
        assert v[k] == max(vk, 0.0)
        u = 0.4 - 0.1  # the kernel's own operations, in its order
        assert f[k, 0] == 0.5 * C_D * RHO_W * max(ak, 0.0) * math.sqrt(u * u) * u
    assert np.all(t == 0.0)
    assert v[-2] > 0.0 and v[-1] == 0.0  # sunk; dry (a zero V takes the full form)


def test_vol_moment_area_are_views_of_the_interleaved_table(table):
    small = [
        build_hydro_table(R, r, n_h=11, n_alpha=5),
        build_hydro_table(1.2, 0.2, n_h=11, n_alpha=5),
    ]
    for tab in (table, stack_hydro_tables(small)):
        assert tab.vma.shape == (*tab.vol.shape, 3) and tab.vma.flags.c_contiguous
        for c, arr in enumerate((tab.vol, tab.moment, tab.area)):
            assert np.shares_memory(arr, tab.vma)  # one copy of the data
            np.testing.assert_array_equal(arr, tab.vma[..., c])
    st = stack_hydro_tables(small)
    for k, t in enumerate(small):
        np.testing.assert_array_equal(st.vma[k], t.vma[0])
