"""Hydrodynamic loads on floes: buoyancy, drag, rotational drag (Ji et al. 2013, eqs. 4-6).

Frame: world z up, calm water surface z = 0. A floe is a dilated disk (core radius R, dilation
radius r, centre c, unit core normal n; see :mod:`sim.ice.floe`). The body is axisymmetric and
mirror-symmetric (z' -> -z'), so its immersed part depends only on the centre height h = c_z
and the tilt alpha = acos(|n_z|) in [0, pi/2]. In the tilt frame the body axes are
e1' = (cos alpha, 0, -sin alpha), e2' = (0, 1, 0), e3' = n = (sin alpha, 0, cos alpha), X is the
world horizontal coordinate along the tilt direction u = n_h / |n_h| (n_h the horizontal part of
the normal flipped to n_z >= 0), relative to the floe centre.

Tables (built once per floe size by :func:`build_hydro_table`) over h in [-(R+r), R+r] and
alpha in [0, pi/2] hold, per node:

* the immersed volume V(h, alpha) [m^3],
* the first moment M(h, alpha) = int_immersed X dV [m^4] and the centre-of-buoyancy offset
  s = M / V [m] along u,
* the wetted area A(h, alpha) [m^2]: the part of the floe's surface below z = 0 (bottom face,
  immersed rim and, once submerged, the top face; ~27 m^2 for the level floating reference floe).

They are computed exactly by surface integrals over the wetted surface S_w (divergence theorem
on the immersed solid; the waterplane section z = 0 contributes nothing):

    V = int_{S_w} z n_z dS,    M = int_{S_w} X z n_z dS,    A = int_{S_w} dS.

The faces (z' = +-r, flat disks) are wet on a circular segment x' > d (x' along e1'): closed-form
segment moments. The rim (half torus, point ((R + r cos psi) cos phi, (R + r cos psi) sin phi,
r sin psi), psi in [-pi/2, pi/2], dS = r (R + r cos psi) dpsi dphi) is wet, for each phi, on the
exact psi set {A cos psi + B sin psi < C} (one or two intervals, from atan2/acos), integrated by
Gauss-Legendre; then Gauss-Legendre in phi over [0, pi] (symmetry phi -> -phi) split at every phi
where the wet psi set changes topology (waterline through a rim/face junction or tangent to the
rim tube), each piece mapped by phi = a + (b - a) sin^2(pi u / 2) to absorb the square-root
behaviour at tangency. For h < 0 the dry part is integrated instead (point reflection through
the centre: V(h) = V_floe - V(-h), M(h) = M(-h), A(h) = A_floe - A(-h)). Accuracy at the nodes
against independent quadratures (tests/sim/test_hydro.py): V and s ~1e-10 relative or better,
A ~1e-8.

Interpolation: bicubic Catmull-Rom (C1) in (h, alpha). The h grid is padded by two nodes of
constant value beyond each end, so V, M, A are C1 also into the dry / submerged regions; the alpha
grid uses the exact symmetries V(-alpha) = V(alpha), M(-alpha) = -M(alpha) and the same about
alpha = pi/2 (a flipped floe), so the restoring moment vanishes smoothly at alpha = 0 and pi/2.
The kernel interpolates M (not s), so the moment stays continuous where V -> 0.

Note: for an exactly level floe the wetted area jumps by pi R^2 when the top face floods
(h = -r); a tilted floe floods it gradually. The tabulated A is continuous (interpolated over one
h step), so the drag is continuous in pose but steep there.

Several floe sizes: tables of one (n_h, n_alpha) shape are stacked by
:func:`stack_hydro_tables` into (n_kinds, n_h, n_alpha) arrays (``vma``: (n_kinds, n_h, n_alpha,
3), V, M, A interleaved per node); the kernel takes a per-floe kind index (n,) int. A
single-size table is the n_kinds = 1 case (kind = zeros).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .floe import floe_volume

_N_PAD = 2  # constant-valued padding nodes beyond each end of the h grid
_N_PHI = 16  # Gauss-Legendre points per phi sub-interval (after the sin^2 map)
_N_PSI = 16  # Gauss-Legendre points per wet psi interval of the rim


class HydroTable(NamedTuple):
    """Tabulated immersed volume, first moment and wetted area of n_kinds floe sizes.

    Node (k, i, j) is at h = h0[k] + i dh[k], alpha = j dalpha. The h grid covers
    [-(R + r), R + r] plus ``_N_PAD`` constant-valued nodes beyond each end.

    Attributes:
        h0: (n_kinds,) height of the first h node [m].
        dh: (n_kinds,) h step [m].
        dalpha: alpha step [rad], alpha in [0, pi/2].
        n_h: number of h nodes (padding included).
        n_alpha: number of alpha nodes.
        R: (n_kinds,) core radius [m].
        r: (n_kinds,) dilation radius [m].
        vma: (n_kinds, n_h, n_alpha, 3) per node the immersed volume V [m^3], the first
            moment M = int X dV along the tilt direction about the floe centre [m^4] and the
            wetted area A [m^2], interleaved so that an interpolation stencil reads
            contiguous memory (the properties ``vol``, ``moment``, ``area`` are views).
        offset: (n_kinds, n_h, n_alpha) centre-of-buoyancy offset s = M / V [m] (0 where dry).
        vol_total: (n_kinds,) floe volume [m^3].
        area_total: (n_kinds,) total surface area [m^2].
        rot_len: (n_kinds,) rotational-drag length R_o = R + r [m].
    """

    h0: np.ndarray
    dh: np.ndarray
    dalpha: float
    n_h: int
    n_alpha: int
    R: np.ndarray
    r: np.ndarray
    vma: np.ndarray
    offset: np.ndarray
    vol_total: np.ndarray
    area_total: np.ndarray
    rot_len: np.ndarray

    @property
    def vol(self) -> np.ndarray:
        """(n_kinds, n_h, n_alpha) immersed volume V [m^3] (a view of ``vma``)."""
        return self.vma[..., 0]

    @property
    def moment(self) -> np.ndarray:
        """(n_kinds, n_h, n_alpha) first moment M [m^4] (a view of ``vma``)."""
        return self.vma[..., 1]

    @property
    def area(self) -> np.ndarray:
        """(n_kinds, n_h, n_alpha) wetted area A [m^2] (a view of ``vma``)."""
        return self.vma[..., 2]


def floe_surface_area(R: float, r: float) -> float:
    """Total surface area of a dilated disk [m^2]: two faces plus the half-torus rim.

    A = 2 pi R^2 + 2 pi r (pi R + 2 r) (rim by Pappus: int r (R + r cos psi) dpsi dphi).
    """
    return 2.0 * math.pi * R * R + 2.0 * math.pi * r * (math.pi * R + 2.0 * r)


# ---------------------------------------------------------------------------------------------
# exact node integrals
# ---------------------------------------------------------------------------------------------


@njit(cache=True)
def _segment_moments(R, num, sa):
    """Moments G0, G1, G2 = int x'^k dS over the part x' sa > num of a disk of radius R.

    G0 = R^2 acos(d/R) - d w, G1 = 2/3 w^3, G2 = R^4/4 acos(d/R) - d (2 d^2 - R^2) w / 4 with
    d = num / sa clipped to [-R, R], w = sqrt(R^2 - d^2) (circular segment x' > d).
    """
    if sa <= 0.0:
        if num < 0.0:
            return math.pi * R * R, 0.0, 0.25 * math.pi * R**4
        return 0.0, 0.0, 0.0
    d = num / sa
    if d >= R:
        return 0.0, 0.0, 0.0
    if d <= -R:
        return math.pi * R * R, 0.0, 0.25 * math.pi * R**4
    w = math.sqrt(R * R - d * d)
    ac = math.acos(d / R)
    g0 = R * R * ac - d * w
    g1 = 2.0 / 3.0 * w * w * w
    g2 = 0.25 * R**4 * ac - 0.25 * d * (2.0 * d * d - R * R) * w
    return g0, g1, g2


@njit(cache=True)
def _rim_interval(R, r, h, sa, ca, cphi, a, b, xg, wg):
    """Rim integrals (z n_z, X z n_z, 1) r (R + r cos psi) over psi in [a, b] of one meridian.

    z n_z and X z n_z by Gauss-Legendre (trigonometric polynomials of degree <= 4), the area in
    closed form: r (R (b - a) + r (sin b - sin a)).
    """
    ar = r * (R * (b - a) + r * (math.sin(b) - math.sin(a)))
    mid = 0.5 * (a + b)
    hw = 0.5 * (b - a)
    v = 0.0
    m = 0.0
    for k in range(xg.size):
        psi = mid + hw * xg[k]
        cp = math.cos(psi)
        sp = math.sin(psi)
        p = R + r * cp
        z = h - p * cphi * sa + r * sp * ca
        nz = -cp * cphi * sa + sp * ca
        x = p * cphi * ca + r * sp * sa
        wz = wg[k] * hw * r * p * z * nz
        v += wz
        m += wz * x
    return v, m, ar


@njit(cache=True)
def _rim_meridian(R, r, h, sa, ca, cphi, xg, wg):
    """Wet-rim integrals of one meridian phi (per unit phi): (z n_z, X z n_z, 1) dS / dphi.

    The rim point at psi is wet when A cos psi + B sin psi < C with A = -r cos(phi) sin(alpha),
    B = r cos(alpha), C = -h + R cos(phi) sin(alpha): with rho = hypot(A, B), theta = atan2(B, A)
    the dry set is |psi - theta| <= acos(C / rho) (mod 2 pi); the wet set is its complement
    intersected with [-pi/2, pi/2] (at most two intervals).
    """
    a_c = -r * cphi * sa
    b_c = r * ca
    c_c = -h + R * cphi * sa
    rho = math.hypot(a_c, b_c)
    half = 0.5 * math.pi
    if c_c >= rho or (rho <= 1e-300 and c_c > 0.0):  # the whole meridian is wet
        return _rim_interval(R, r, h, sa, ca, cphi, -half, half, xg, wg)
    v = 0.0
    m = 0.0
    ar = 0.0
    if c_c <= -rho:  # dry
        return v, m, ar
    beta = math.acos(c_c / rho)
    theta = math.atan2(b_c, a_c)
    for k in range(-2, 2):
        a = theta + beta + 2.0 * math.pi * k
        b = theta + 2.0 * math.pi - beta + 2.0 * math.pi * k
        if a < -half:
            a = -half
        if b > half:
            b = half
        if b > a:
            dv, dm, da = _rim_interval(R, r, h, sa, ca, cphi, a, b, xg, wg)
            v += dv
            m += dm
            ar += da
    return v, m, ar


@njit(cache=True)
def _node_direct(R, r, h, alpha, xg_phi, wg_phi, xg_psi, wg_psi):
    """Wetted-surface integrals (V, M, A) at (h, alpha), evaluated directly."""
    sa = math.sin(alpha)
    ca = math.cos(alpha)
    if h >= R * sa + r:  # above the vertical half-extent R sin(alpha) + r: dry
        return 0.0, 0.0, 0.0
    # top face z' = r: z = h + r ca - x' sa, n_z = ca, X = x' ca + r sa
    ht = h + r * ca
    g0, g1, g2 = _segment_moments(R, ht, sa)
    v = ca * (ht * g0 - sa * g1)
    m = ca * (ht * (ca * g1 + r * sa * g0) - sa * (ca * g2 + r * sa * g1))
    ar = g0
    # bottom face z' = -r: z = h - r ca - x' sa, n_z = -ca, X = x' ca - r sa
    hb = h - r * ca
    g0, g1, g2 = _segment_moments(R, hb, sa)
    v -= ca * (hb * g0 - sa * g1)
    m -= ca * (hb * (ca * g1 - r * sa * g0) - sa * (ca * g2 - r * sa * g1))
    ar += g0
    # rim: breakpoints in cos(phi)
    cs = np.empty(6)
    nc = 0
    if sa > 1e-12:
        cs[nc] = (h + r * ca) / (R * sa)  # waterline through the top junction psi = pi/2
        nc += 1
        cs[nc] = (h - r * ca) / (R * sa)  # ... through the bottom junction psi = -pi/2
        nc += 1
        # waterline tangent to the tube: (C)^2 = A^2 + B^2, quadratic in c = cos(phi)
        q2 = (R * R - r * r) * sa * sa
        q1 = -2.0 * h * R * sa
        q0 = h * h - r * r * ca * ca
        if abs(q2) > 1e-14 * (R * R + r * r):
            disc = q1 * q1 - 4.0 * q2 * q0
            if disc >= 0.0:
                sq = math.sqrt(disc)
                cs[nc] = (-q1 + sq) / (2.0 * q2)
                nc += 1
                cs[nc] = (-q1 - sq) / (2.0 * q2)
                nc += 1
        elif abs(q1) > 0.0:
            cs[nc] = -q0 / q1
            nc += 1
    bps = np.empty(nc + 2)
    bps[0] = 0.0
    nb = 1
    for k in range(nc):
        if -1.0 < cs[k] < 1.0:
            bps[nb] = math.acos(cs[k])
            nb += 1
    bps[nb] = math.pi
    nb += 1
    bps = np.sort(bps[:nb])
    for k in range(nb - 1):
        a = bps[k]
        b = bps[k + 1]
        if b - a <= 1e-15:
            continue
        for q in range(xg_phi.size):
            u = 0.5 * (xg_phi[q] + 1.0)
            sn = math.sin(0.5 * math.pi * u)
            phi = a + (b - a) * sn * sn
            wq = 0.5 * wg_phi[q] * (b - a) * 0.5 * math.pi * math.sin(math.pi * u)
            dv, dm, da = _rim_meridian(R, r, h, sa, ca, math.cos(phi), xg_psi, wg_psi)
            v += 2.0 * wq * dv
            m += 2.0 * wq * dm
            ar += 2.0 * wq * da
    return v, m, ar


@njit(cache=True)
def _node_integrals(R, r, h, alpha, xg_phi, wg_phi, xg_psi, wg_psi):
    """Exact immersed volume V [m^3], first moment M [m^4] and wetted area A [m^2] at (h, alpha).

    Faces by closed-form segment moments, the rim by exact-interval Gauss-Legendre (see the
    module docstring). For h < 0 (more than half immersed) the dry part at h is the point
    reflection (through the centre) of the wet part at -h: V(h) = V_floe - V(-h),
    M(h) = M(-h), A(h) = A_floe - A(-h); this keeps small dry caps accurate (no cancellation)
    and the table exactly mirror-symmetric.
    """
    if h >= 0.0:
        return _node_direct(R, r, h, alpha, xg_phi, wg_phi, xg_psi, wg_psi)
    v, m, a = _node_direct(R, r, -h, alpha, xg_phi, wg_phi, xg_psi, wg_psi)
    v_tot = 2.0 * math.pi * R * R * r + math.pi**2 * R * r * r + 4.0 / 3.0 * math.pi * r**3
    a_tot = 2.0 * math.pi * R * R + 2.0 * math.pi * r * (math.pi * R + 2.0 * r)
    return v_tot - v, m, a_tot - a


@njit(cache=True)
def _fill_table(R, r, hs, alphas, xg_phi, wg_phi, xg_psi, wg_psi, vol, mom, area):
    for i in range(hs.size):
        for j in range(alphas.size):
            v, m, a = _node_integrals(R, r, hs[i], alphas[j], xg_phi, wg_phi, xg_psi, wg_psi)
            vol[i, j] = v
            mom[i, j] = m
            area[i, j] = a


def _gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return np.ascontiguousarray(x), np.ascontiguousarray(w)


def hydro_point(R: float, r: float, h: float, alpha: float) -> tuple[float, float, float]:
    """Exact (not interpolated) immersed volume, buoyancy offset and wetted area at one pose.

    Args:
        R: core radius [m].
        r: dilation radius [m].
        h: centre height above the water surface [m].
        alpha: tilt [rad], in [0, pi/2].

    Returns:
        (V [m^3], s [m], A [m^2]); s = M / V along the tilt direction (0 when dry).
    """
    xp, wp = _gauss(_N_PHI)
    xs, ws = _gauss(_N_PSI)
    v, m, a = _node_integrals(float(R), float(r), float(h), float(alpha), xp, wp, xs, ws)
    return v, (m / v if v > 0.0 else 0.0), a


def default_n_h(outer_radius: float, dh_max: float = 0.005) -> int:
    """The h node count of a floe's table: the fewest with a step <= ``dh_max`` [m].

    The nodes span [-(R + r), R + r] with ``outer_radius`` = R + r [m].
    """
    return int(math.ceil(2.0 * outer_radius / dh_max - 1e-9)) + 1


def build_hydro_table(
    R: float, r: float, n_h: int | None = None, n_alpha: int = 181, dh_max: float = 0.005
) -> HydroTable:
    """Tabulate V, M, s, A of one floe size (n_kinds = 1).

    Args:
        R: core radius [m].
        r: dilation radius [m].
        n_h: number of h nodes over [-(R + r), R + r] (padding not included); default: the
            smallest count with an h step <= ``dh_max``.
        n_alpha: number of alpha nodes over [0, pi/2] (default 181: 0.5 degree).
        dh_max: largest h step when ``n_h`` is None [m].

    Returns:
        The table; its arrays have a leading kind axis of length 1.
    """
    if not (R > 0.0 and r > 0.0):
        raise ValueError(f"R and r must be > 0, got R = {R!r}, r = {r!r}")
    ext = R + r
    if n_h is None:
        n_h = default_n_h(ext, dh_max)
    if n_h < 3 or n_alpha < 2:
        raise ValueError(f"need n_h >= 3 and n_alpha >= 2, got {n_h}, {n_alpha}")
    dh = 2.0 * ext / (n_h - 1)
    h0 = -ext - _N_PAD * dh
    n_tot = n_h + 2 * _N_PAD
    hs = h0 + dh * np.arange(n_tot)
    hs[:_N_PAD] = -ext  # padding: the exact end values
    hs[-_N_PAD:] = ext
    dalpha = 0.5 * math.pi / (n_alpha - 1)
    alphas = dalpha * np.arange(n_alpha)
    alphas[-1] = 0.5 * math.pi
    vol = np.empty((n_tot, n_alpha))
    mom = np.empty((n_tot, n_alpha))
    area = np.empty((n_tot, n_alpha))
    xp, wp = _gauss(_N_PHI)
    xs, ws = _gauss(_N_PSI)
    _fill_table(float(R), float(r), hs, alphas, xp, wp, xs, ws, vol, mom, area)
    mom[:, 0] = 0.0  # exact symmetries: no offset when level or vertical
    mom[:, -1] = 0.0
    off = np.where(vol > 0.0, mom / np.where(vol > 0.0, vol, 1.0), 0.0)
    return HydroTable(
        h0=np.array([h0]),
        dh=np.array([dh]),
        dalpha=dalpha,
        n_h=n_tot,
        n_alpha=n_alpha,
        R=np.array([float(R)]),
        r=np.array([float(r)]),
        vma=np.ascontiguousarray(np.stack([vol, mom, area], axis=-1)[None]),
        offset=off[None],
        vol_total=np.array([floe_volume(R, r)]),
        area_total=np.array([floe_surface_area(R, r)]),
        rot_len=np.array([float(R + r)]),
    )


def stack_hydro_tables(tables: list[HydroTable]) -> HydroTable:
    """Stack tables of several floe sizes (same n_h, n_alpha) along the kind axis."""
    if not tables:
        raise ValueError("need at least one table")
    t0 = tables[0]
    for t in tables:
        if t.n_h != t0.n_h or t.n_alpha != t0.n_alpha:
            raise ValueError("tables must share n_h and n_alpha to be stacked")
    scalars = ("dalpha", "n_h", "n_alpha")
    cat = {
        f: getattr(t0, f) if f in scalars else np.concatenate([getattr(t, f) for t in tables])
        for f in HydroTable._fields
    }
    return HydroTable(**cat)


# ---------------------------------------------------------------------------------------------
# interpolation and the per-step kernel
# ---------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _cr_weights(t):
    """Catmull-Rom weights of the nodes -1, 0, 1, 2 at 0 <= t <= 1."""
    t2 = t * t
    t3 = t2 * t
    return (
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    )


@njit(cache=True, inline="always")
def _col(vma, k, i, j, c, w0, w1, w2, w3):
    """Catmull-Rom sum over the h stencil i-1 .. i+2 of column j of quantity c (V, M, A)."""
    return (
        w0 * vma[k, i - 1, j, c]
        + w1 * vma[k, i, j, c]
        + w2 * vma[k, i + 1, j, c]
        + w3 * vma[k, i + 2, j, c]
    )


@njit(cache=True, inline="always")
def _h_stencil(k, h, h0, dh, n_h):
    """First node i and Catmull-Rom weights of the h stencil i-1 .. i+2 (h clamped)."""
    th = (h - h0[k]) / dh[k]
    if th < 1.0:
        th = 1.0
    elif th > n_h - 2.0:
        th = n_h - 2.0
    i = int(th)
    if i > n_h - 3:
        i = n_h - 3
    wh0, wh1, wh2, wh3 = _cr_weights(th - i)
    return i, wh0, wh1, wh2, wh3


@njit(cache=True, inline="always")
def _interp(k, h, alpha, h0, dh, dalpha, vma):
    """Bicubic Catmull-Rom (V, M, A) of kind k at (h, alpha), alpha in [0, pi/2].

    h is clamped into the padded grid (constant values beyond it); the alpha stencil is
    completed by the symmetries V, A even and M odd about alpha = 0 and alpha = pi/2.
    """
    n_a = vma.shape[2]
    i, wh0, wh1, wh2, wh3 = _h_stencil(k, h, h0, dh, vma.shape[1])
    ta = alpha / dalpha
    if ta < 0.0:
        ta = 0.0
    elif ta > n_a - 1.0:
        ta = n_a - 1.0
    j = int(ta)
    if j > n_a - 2:
        j = n_a - 2
    wa0, wa1, wa2, wa3 = _cr_weights(ta - j)
    # alpha stencil j-1 .. j+2 completed by symmetry (sign -1 for the odd M)
    j0, s0 = j - 1, 1.0
    if j0 < 0:
        j0, s0 = 1, -1.0
    j3, s3 = j + 2, 1.0
    if j3 > n_a - 1:
        j3, s3 = 2 * (n_a - 1) - j3, -1.0
    v = (
        wa0 * _col(vma, k, i, j0, 0, wh0, wh1, wh2, wh3)
        + wa1 * _col(vma, k, i, j, 0, wh0, wh1, wh2, wh3)
        + wa2 * _col(vma, k, i, j + 1, 0, wh0, wh1, wh2, wh3)
        + wa3 * _col(vma, k, i, j3, 0, wh0, wh1, wh2, wh3)
    )
    m = (
        s0 * wa0 * _col(vma, k, i, j0, 1, wh0, wh1, wh2, wh3)
        + wa1 * _col(vma, k, i, j, 1, wh0, wh1, wh2, wh3)
        + wa2 * _col(vma, k, i, j + 1, 1, wh0, wh1, wh2, wh3)
        + s3 * wa3 * _col(vma, k, i, j3, 1, wh0, wh1, wh2, wh3)
    )
    ar = (
        wa0 * _col(vma, k, i, j0, 2, wh0, wh1, wh2, wh3)
        + wa1 * _col(vma, k, i, j, 2, wh0, wh1, wh2, wh3)
        + wa2 * _col(vma, k, i, j + 1, 2, wh0, wh1, wh2, wh3)
        + wa3 * _col(vma, k, i, j3, 2, wh0, wh1, wh2, wh3)
    )
    return v, m, ar


def hydro_lookup(
    table: HydroTable, h: float, alpha: float, kind: int = 0
) -> tuple[float, float, float]:
    """Interpolated (V [m^3], s [m], A [m^2]) of floe kind ``kind`` at (h, alpha).

    Args:
        table: the hydrostatic table.
        h: centre height [m].
        alpha: tilt [rad], in [0, pi/2].
        kind: floe-size index into the stacked table.
    """
    v, m, a = _interp(
        int(kind),
        float(h),
        float(alpha),
        table.h0,
        table.dh,
        table.dalpha,
        table.vma,
    )
    return v, (m / v if v > 0.0 else 0.0), a


@njit(cache=True)
def hydro_span(
    lo, hi, pos, normal, vel, omega, kind, current, h0, dh, dalpha, vma, rot_len, rho_w,
    g, c_d, force, torque, v_sub, drag,
):  # fmt: skip
    """Loads of floes lo .. hi - 1 (see :func:`hydro_loads`); ``drag`` (n, 3) their drag [N].

    The loop lives here (not in a per-floe helper) so that the arrays cross one call,
    not one per floe; the threaded step calls it on blocks of floes.
    """
    for p in range(lo, hi):
        k = kind[p]
        nx = normal[p, 0]
        ny = normal[p, 1]
        nz = normal[p, 2]
        if nz < 0.0:
            nx = -nx
            ny = -ny
            nz = -nz
        sa = math.sqrt(nx * nx + ny * ny)  # sin(alpha) for a unit normal
        if sa == 0.0:
            # level floe: the alpha weights are exactly (0, 1, 0, 0), so V and A are the
            # alpha = 0 column's h interpolation bitwise (the other terms are signed
            # zeros, which leave a non-zero sum unchanged; a zero takes the full form).
            # M is not needed: the buoyancy moment of a level floe vanishes.
            i, wh0, wh1, wh2, wh3 = _h_stencil(k, pos[p, 2], h0, dh, vma.shape[1])
            v = _col(vma, k, i, 0, 0, wh0, wh1, wh2, wh3)
            a = _col(vma, k, i, 0, 2, wh0, wh1, wh2, wh3)
            m = 0.0
            if v == 0.0 or a == 0.0:
                v, m, a = _interp(k, pos[p, 2], 0.0, h0, dh, dalpha, vma)
        else:
            if sa <= nz:
                alpha = math.atan(sa / nz)
            else:
                alpha = 0.5 * math.pi - math.atan(nz / sa)
            v, m, a = _interp(k, pos[p, 2], alpha, h0, dh, dalpha, vma)
        if v < 0.0:
            v = 0.0
        if a < 0.0:
            a = 0.0
        v_sub[p] = v
        fb = rho_w * g * v
        # drag
        ux = current[0] - vel[p, 0]
        uy = current[1] - vel[p, 1]
        uz = current[2] - vel[p, 2]
        un = math.sqrt(ux * ux + uy * uy + uz * uz)
        kd = 0.5 * c_d * rho_w * a * un
        fx = kd * ux
        fy = kd * uy
        fz = kd * uz
        force[p, 0] = fx
        force[p, 1] = fy
        force[p, 2] = fz + fb
        # buoyancy moment
        if sa > 1e-300:
            mb = rho_w * g * m / sa
            tx = mb * ny
            ty = -mb * nx
        else:
            tx = 0.0
            ty = 0.0
        # rotational drag
        wx = omega[p, 0]
        wy = omega[p, 1]
        wz = omega[p, 2]
        wn = math.sqrt(wx * wx + wy * wy + wz * wz)
        ro = rot_len[k]
        kr = 0.2 * c_d * rho_w * a * ro * ro * ro * wn
        torque[p, 0] = tx - kr * wx
        torque[p, 1] = ty - kr * wy
        torque[p, 2] = -kr * wz
        drag[p, 0] = fx
        drag[p, 1] = fy
        drag[p, 2] = fz


@njit(cache=True)
def drag_total(drag: np.ndarray, n: int) -> np.ndarray:
    """Sum (3,) [N] of the first n rows of ``drag`` (n, 3), in index order."""
    total = np.empty(3)
    drag_total_into(drag, n, total)
    return total


@njit(cache=True)
def drag_total_into(drag: np.ndarray, n: int, total: np.ndarray) -> None:
    """:func:`drag_total` into ``total`` (3,) [N] (overwritten; no allocation)."""
    total[0] = 0.0
    total[1] = 0.0
    total[2] = 0.0
    for p in range(n):
        total[0] += drag[p, 0]
        total[1] += drag[p, 1]
        total[2] += drag[p, 2]


@njit(cache=True)
def hydro_loads(
    pos,
    normal,
    vel,
    omega,
    kind,
    current,
    h0,
    dh,
    dalpha,
    vma,
    rot_len,
    rho_w,
    g,
    c_d,
    force,
    torque,
    v_sub,
):
    """Buoyancy, drag and rotational drag of all floes (paper items 4-6).

    Laws, per floe (c the centre, n the core normal, alpha = atan2(|n_h|, |n_z|), u the
    horizontal tilt direction of the normal flipped to n_z >= 0, V, M, A interpolated from the
    table at (c_z, alpha)):

    * buoyancy (Archimedes; Ji et al. 2013 item 4): F_b = rho_w g V e_z at the centre of
      buoyancy c_b, horizontal offset s u, s = M / V; moment (c_b - c) x F_b
      = rho_w g M (u_y, -u_x, 0). Written as rho_w g (M / sin alpha) (n_hy, -n_hx, 0), with
      M / sin alpha bounded, so it is continuous through alpha = 0.
    * drag (eq. 4): F_d = 1/2 C_d rho_w A (U - v) |U - v|, U the current, v the centre
      velocity (full 3-D relative velocity), A the wetted area, applied at the centre.
    * rotational drag (eq. 5): the printed M_d = -1/2 C_d r^2 rho_w A omega |omega| is not a
      moment dimensionally. It is read as eq. 4 applied locally (local speed omega rho) on a
      disk of radius R_o = R + r spinning about its axis, int_0^R_o rho * 1/2 C_d rho_w
      (omega rho)^2 dA with the disk area pi R_o^2 replaced by the wetted area A:
      M_d = -(1/5) C_d rho_w A R_o^3 |omega| omega, applied on the vector omega (rotation
      invariant, any axis).

    Gravity and the added mass (m_a = C_m rho_w V_sub, eq. 6) are left to the caller.

    Args:
        pos: (n, 3) floe centres [m].
        normal: (n, 3) unit core normals R(q) e_z'.
        vel: (n, 3) centre velocities [m/s].
        omega: (n, 3) angular velocities, world frame [rad/s].
        kind: (n,) int floe-size index into the stacked table (zeros for one size).
        current: (3,) water velocity U [m/s] (z component 0).
        h0: (n_kinds,) table ``h0`` [m].
        dh: (n_kinds,) table ``dh`` [m].
        dalpha: table ``dalpha`` [rad].
        vma: (n_kinds, n_h, n_alpha, 3) table ``vma``: V [m^3], M [m^4], A [m^2] per node.
        rot_len: (n_kinds,) rotational-drag length R_o [m] (table ``rot_len`` = R + r).
        rho_w: water density [kg/m^3].
        g: gravitational acceleration [m/s^2].
        c_d: drag coefficient C_d.
        force: (n, 3) output, buoyancy + drag [N] (overwritten).
        torque: (n, 3) output, moment about the centre [N m] (overwritten).
        v_sub: (n,) output, immersed volume [m^3] (overwritten).

    Returns:
        (3,) total drag force over all floes [N] (summed in index order).
    """
    drag = np.empty((pos.shape[0], 3))
    hydro_span(
        0, pos.shape[0], pos, normal, vel, omega, kind, current, h0, dh, dalpha, vma,
        rot_len, rho_w, g, c_d, force, torque, v_sub, drag,
    )  # fmt: skip
    return drag_total(drag, pos.shape[0])


def hydro_loads_table(
    table: HydroTable,
    pos: np.ndarray,
    normal: np.ndarray,
    vel: np.ndarray,
    omega: np.ndarray,
    current: np.ndarray,
    rho_w: float,
    g: float,
    c_d: float,
    kind: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Allocate the outputs and call :func:`hydro_loads` (convenience, not for the hot loop).

    Returns:
        (force (n, 3) [N], torque (n, 3) [N m], v_sub (n,) [m^3], total drag (3,) [N]).
    """
    pos = np.ascontiguousarray(pos, dtype=np.float64).reshape(-1, 3)
    n = pos.shape[0]
    if kind is None:
        kind = np.zeros(n, dtype=np.int64)
    force = np.empty((n, 3))
    torque = np.empty((n, 3))
    v_sub = np.empty(n)
    total = hydro_loads(
        pos,
        np.ascontiguousarray(normal, dtype=np.float64).reshape(-1, 3),
        np.ascontiguousarray(vel, dtype=np.float64).reshape(-1, 3),
        np.ascontiguousarray(omega, dtype=np.float64).reshape(-1, 3),
        np.ascontiguousarray(kind, dtype=np.int64),
        np.ascontiguousarray(current, dtype=np.float64),
        table.h0,
        table.dh,
        float(table.dalpha),
        table.vma,
        table.rot_len,
        float(rho_w),
        float(g),
        float(c_d),
        force,
        torque,
        v_sub,
    )
    return force, torque, v_sub, total


def level_draft(
    R: float, r: float, rho_i: float, rho_w: float, table: HydroTable | None = None, kind: int = 0
) -> float:
    """Floating draft of a level floe [m]: depth of its bottom face below the water surface.

    Solves V(h, 0) = (rho_i / rho_w) V_floe (Archimedes) on the table interpolant by bisection
    (V decreases monotonically in h); the draft is r - h.

    Args:
        R: core radius [m].
        r: dilation radius [m].
        rho_i: ice density [kg/m^3].
        rho_w: water density [kg/m^3], > rho_i.
        table: a table of this floe size (built with n_alpha = 2 if None).
        kind: index of this size in ``table``.
    """
    if not 0.0 < rho_i < rho_w:
        raise ValueError(f"need 0 < rho_i < rho_w for a floating floe, got {rho_i}, {rho_w}")
    if table is None:
        table = build_hydro_table(R, r, n_alpha=2)
        kind = 0
    target = rho_i / rho_w * floe_volume(R, r)
    lo, hi = -r, r  # V(lo) = V_floe > target > 0 = V(hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if hydro_lookup(table, mid, 0.0, kind)[0] > target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-13:
            break
    return r - 0.5 * (lo + hi)


if __name__ == "__main__":  # pragma: no cover - timing of the build and the kernel
    import time

    R0, r0 = 2.2, 0.3
    build_hydro_table(R0, r0, n_h=11, n_alpha=3)  # compile
    t0 = time.process_time()
    tab = build_hydro_table(R0, r0)
    t_build = time.process_time() - t0
    print(
        f"table {tab.vol.shape}, dh = {tab.dh[0] * 1e3:.3f} mm, "
        f"dalpha = {math.degrees(tab.dalpha):.3f} deg, build {t_build:.2f} s"
    )
    print(f"level draft {level_draft(R0, r0, 970.0, 1025.0, tab):.6f} m")
    rng = np.random.default_rng(0)
    n = 2000
    pos_ = np.zeros((n, 3))
    pos_[:, 2] = rng.uniform(-0.4, 0.1, n)
    nrm = rng.normal(size=(n, 3)) * [0.05, 0.05, 1.0]
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    vel_ = rng.normal(size=(n, 3)) * 0.1
    om_ = rng.normal(size=(n, 3)) * 0.1
    cur = np.array([0.4, 0.0, 0.0])
    kind_ = np.zeros(n, dtype=np.int64)
    f_, t_, vs_ = np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
    args = (
        pos_,
        nrm,
        vel_,
        om_,
        kind_,
        cur,
        tab.h0,
        tab.dh,
        tab.dalpha,
        tab.vma,
        tab.rot_len,
        1025.0,
        9.81,
        0.6,
        f_,
        t_,
        vs_,
    )
    hydro_loads(*args)
    reps = 2000
    t0 = time.process_time()
    for _ in range(reps):
        hydro_loads(*args)
    dt_ = time.process_time() - t0
    print(f"kernel: {dt_ / reps / n * 1e9:.1f} ns per floe (n = {n})")
