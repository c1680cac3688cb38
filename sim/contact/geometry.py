"""Exact contact geometry of two dilated disks (numba kernels, one call per contact pair).

A floe is a *dilated disk*: a flat filled core disk (centre ``c``, unit normal ``n``, radius
``R``) dilated by a sphere of radius ``r``. Two floes overlap when the distance ``d`` between
their cores is below ``r1 + r2``; the overlap is ``delta = r1 + r2 - d``.

Core distance (:func:`core_closest_points`), exact for every configuration:

* parallel planes (``|n1 x n2| <= 1e-13``): closed form (vertical offset, lateral gap); level
  floes side by side take it straight to the rim-type contact;
* side by side, each circle laterally clear of the other disk (lateral centre distance from
  the other's axis above ``R1 + R2``; the common near-coplanar rim-rim contact of floating
  floes): the cores cannot intersect and the closest points are rim points of both; a 2-D
  Newton iteration over both rim angles from the facing points, certified as (ii) below
  (:func:`_rim_rim_apart`; no projection onto a disk per iteration), else the general path;
* cores intersecting: for non-parallel planes each disk is cut with the planes' intersection
  line (a chord each) and the chords are tested for overlap; ``d = 0`` and ``p1 = p2 =`` the
  midpoint of the common segment;
* otherwise one point of a closest pair lies on a rim circle, so ``d = min(dist(circle1, disk2),
  dist(circle2, disk1))``. The distance from a point to a filled disk is closed form; along a rim
  circle the squared distance ``F(theta)`` is C^1 with analytic first and (piecewise) second
  derivatives (the gradient of dist^2 to a convex set is ``2 (p - proj(p))``). Per circle: (i) a
  certificate: if the circle stays on one side of the other plane and its point nearest that plane
  (closed form, the height along the circle is ``h0 + a cos t + b sin t``) projects inside the
  other disk, that point is the exact minimum (face-rim; no iteration); (ii) if circle i lies
  laterally clear of disk j (floes side by side, the common near-coplanar rim-rim contact), Newton
  from the facing direction, accepted when a lateral lower bound confines every better point to a
  window narrower than the sample spacing of (iii) (:func:`_circle_disk_apart`); (iii) else ``F``
  is sampled at 8 trig-free angles (relative to the direction towards the other centre) plus that
  analytic candidate, and the (at most two best) sampled local minima are refined by a safeguarded
  Newton iteration (backtracking, monotone, quadratic convergence to round-off). If circle i
  projects entirely outside disk j (lateral centre distance above ``R_i + R_j``), ``dist(circle i,
  disk j) >= dist(circle j, disk i)`` and that half is skipped: two floes side by side need one
  minimisation. No alternating projections, so nearly parallel and nearly coplanar disks are as
  cheap and exact as any.
* warm start (:func:`_closest_warm`, contact persistence): a pair in contact last step brings
  the circle that held its closest rim point and that point; that half runs first, (iii) is
  replaced by one refinement from the point, and any of its results is kept as the closest
  pair of the disks, the other half skipped, when the separation bound certifies it: for
  every unit e, ``|y - x| >= e.(c_j - c_i) - R_i |e_perp,i| - R_j |e_perp,j|`` over the two
  disks (weak duality), equal to the distance along a closest pair's direction only
  (:func:`_pair_certified`, to ``1e-12 (R_i + R_j)``). Uncertified, the search is (iii).

Contact point (:func:`contact_geometry`):

* rim-type (kind 0): the middle of the overlap along the normal,
  ``p2 + normal * (r2 - delta / 2)``, normal ``(p1 - p2) / |p1 - p2|`` (from body 2 to 1);
* face-type (kind 1: the disks' projections onto their mean plane overlap, and the region of
  the overlap where the core gap is below ``r1 + r2`` has positive area; then the closest point
  of one disk is, up to the ``O(tilt^2)`` projection error below, in the interior of the other
  disk's face): the centroid of the region ``{x in lens : gap(x) < r1 + r2}`` in the
  mean plane, lifted to the middle of the overlap between the cores there (the mid-plane,
  shifted by ``(r2 - r1) / 2`` along the normal, zero for equal thickness, so that it meets the
  rim-type point). The normal is the mean normal ``m`` (``n1 +- n2``, normalised, oriented from
  body 2 to body 1): it is continuous as the relative tilt passes through zero, where the exact
  closest-point direction jumps between ``n1`` and ``n2``. Each disk's projection onto the mean
  plane is approximated by a circle of its radius (the true ellipse has semi-axes ``R`` and
  ``R cos(tilt / 2)``: an error ``O(R tilt^2)``, below 1e-4 R for tilts under 1 degree). The gap
  is linear in the mean-plane coordinates, so the region is disk & disk & half-plane; its area
  and centroid are exact (Green's theorem: triangle fans plus circular segments from a boundary
  vertex, well conditioned for slivers). For regions smaller than ``A0 = (0.1 (r1 + r2))^2``
  point and normal are blended (smoothstep in ``area / A0``) into the rim-type ones, so both stay
  continuous when the region shrinks to nothing (a floe sliding off another's edge, a tilted
  face-rim contact). If the region is empty the contact is rim-type. Likewise the face-type
  treatment is blended out between relative tilts of 30 and 60 degrees (smoothstep in
  ``|n1 . n2|``): the circle approximation degrades there and the mean plane is ambiguous for
  perpendicular floes, which are rim-type;
* cores intersecting (kind 2): ``delta = r1 + r2``, the point is the midpoint of the common
  segment, the normal the centre offset perpendicular to the intersection line (fallback: ``n2``
  oriented towards ``c1``). For exactly coincident disks no symmetric choice exists.

All kernels take float64 arrays of shape (3,) and floats in SI units [m]; they are
``numba.njit(cache=True)`` without fastmath and work on scalars internally (the only allocations
are the returned arrays). The helpers on a pair's path, from ``contact_geometry_warm`` down to
the circle-disk evaluation, are inlined into their callers (``inline="always"``): a call with
~15 scalar arguments and a tuple result cost ~20 ns, and inlined, the outputs a caller does not
use (the derivatives, at the samples of the circle-disk search) are not computed. Inlining
changes no floating-point operation, so results are bitwise those of the calls. Each inlined
copy of the path costs its caller's compilation ~20-40 s, so it is inlined once for the
floe-floe pairs (:func:`sim.contact.forces.pair_span`) and once in ``contact_geometry_scalar``,
which the floe-hull pairs call (a few to ~100 pairs a step, each 0.1-1.2 us: the call costs
4-10 ns).
"""

from __future__ import annotations

import math

import numba
import numpy as np

_PARALLEL_SIN = 1e-13  # |n1 x n2| below this: planes treated as parallel (error <= 1e-13 R)
_SQRT_HALF = math.sqrt(0.5)
_TWO_PI = 2.0 * math.pi
_BLEND_AREA_FACTOR = 0.01  # A0 = 0.01 (r1 + r2)^2: face/rim blending below this region area
_FACE_COS_FULL = math.cos(math.pi / 6.0)  # face-type in full up to 30 deg relative tilt
_FACE_COS_OFF = 0.5  # and faded out (smoothstep in cos) to rim-type at 60 deg
_WINDOW_COS = math.cos(math.pi / 8.0)  # side-by-side Newton: certified window < 45 deg wide

KIND_RIM = 0
KIND_FACE = 1
KIND_INTERSECT = 2


# ----------------------------------------------------------------------------------------------
# circle-vs-disk minimisation
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True, inline="always")
def _cd_eval(ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz, cjx, cjy, cjz, njx, njy, njz, rj):
    """Squared distance of a rim point of circle i to disk j and its theta derivatives.

    The rim point is ``c_i + R_i (ct u + st t)`` (``u, t`` orthonormal in plane i,
    ``t = n_i x u``). Returns ``(F, F', F'', p, proj_j(p), k, nt, ws)`` with ``p`` and its
    projection ``b`` onto disk j as 3 scalars each [m^2, m^2, m^2, m, m], and the pieces of
    ``db/dtheta = k R_i (w_t - nt n_j - ws e_w)`` (``w_t = dv/dtheta``, ``e_w = (b - c_j) /
    R_j``; ``k = 1, ws = 0`` when p projects inside disk j) [-].
    """
    vx = ct * ux + st * tx
    vy = ct * uy + st * ty
    vz = ct * uz + st * tz
    wtx = ct * tx - st * ux
    wty = ct * ty - st * uy
    wtz = ct * tz - st * uz
    px = cix + ri * vx
    py = ciy + ri * vy
    pz = ciz + ri * vz
    qx = px - cjx
    qy = py - cjy
    qz = pz - cjz
    h = njx * qx + njy * qy + njz * qz
    wx = qx - h * njx
    wy = qy - h * njy
    wz = qz - h * njz
    rho2 = wx * wx + wy * wy + wz * wz
    nt = njx * wtx + njy * wty + njz * wtz
    if rho2 <= rj * rj:
        f = h * h
        f1 = 2.0 * ri * h * nt
        nv = njx * vx + njy * vy + njz * vz
        f2 = 2.0 * ri * ri * nt * nt - 2.0 * ri * h * nv
        return f, f1, f2, px, py, pz, cjx + wx, cjy + wy, cjz + wz, 1.0, nt, 0.0
    rho = math.sqrt(rho2)
    k = rj / rho
    bx = cjx + k * wx
    by = cjy + k * wy
    bz = cjz + k * wz
    dx = px - bx
    dy = py - by
    dz = pz - bz
    f = dx * dx + dy * dy + dz * dz
    f1 = 2.0 * ri * (dx * wtx + dy * wty + dz * wtz)
    wt = (wx * wtx + wy * wty + wz * wtz) / rho
    rest = 1.0 - nt * nt - wt * wt
    if rest < 0.0:
        rest = 0.0
    f2 = 2.0 * ri * ri * (nt * nt + wt * wt + (1.0 - k) * rest) - 2.0 * ri * (
        dx * vx + dy * vy + dz * vz
    )
    return f, f1, f2, px, py, pz, bx, by, bz, k, nt, wt


@numba.njit(cache=True)
def _turn(ct: float, st: float, th_new: float, d: float) -> tuple[float, float]:
    """(cos, sin) of ``th_new = theta + d`` from those of theta [rad].

    Trig-free by :func:`_rotate_small` for ``|d| <= 0.1`` (the Newton steps near a
    minimum), the library's cos and sin of ``th_new`` otherwise.
    """
    if abs(d) <= 0.1:
        return _rotate_small(ct, st, d)
    return math.cos(th_new), math.sin(th_new)


@numba.njit(cache=True, inline="always")
def _cd_refine(
    th, ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz, cjx, cjy, cjz, njx, njy, njz, rj
):  # fmt: skip
    """Safeguarded Newton minimisation of F(theta) from ``th``; returns ``(F, p, proj_j(p))``.

    ``(ct, st)`` are cos and sin of the start ``th``; each step turns them by its
    angle (:func:`_turn`), so the iteration calls no trig function for steps of 0.1 rad
    or less; the rim point stays on the circle to round-off (|(ct, st)| = 1 within 1e-14
    after the at most 100 accepted steps, each turn within 4e-16 of the library's value).
    Phase 1: monotone Newton descent with backtracking, until a bracket ``a < b`` with
    ``F'(a) < 0 < F'(b)`` is known. Phase 2: Newton on ``F'`` kept inside the bracket, bisection
    otherwise (``F`` is only C^1 where the closest point of disk j leaves its face for its rim,
    so plain Newton can crawl there). Returns the best point evaluated.
    """
    f, f1, f2, px, py, pz, bx, by, bz = _cd_eval(
        ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz, cjx, cjy, cjz, njx, njy, njz, rj,
    )[:9]  # fmt: skip
    fb, qx, qy, qz, ax, ay, az = f, px, py, pz, bx, by, bz  # best so far
    lo = hi = 0.0
    has_lo = f1 < 0.0
    has_hi = f1 > 0.0
    if has_lo:
        lo = th
    if has_hi:
        hi = th
    prev = 1.0
    for _ in range(100):
        if has_lo and has_hi and lo < hi and hi - lo < 1.0:
            # phase 2: bracketed Newton / bisection on F'
            tn = th - f1 / f2 if f2 > 0.0 else lo - 1.0
            if not (lo < tn < hi) or abs(tn - th) > 0.5 * prev:
                tn = 0.5 * (lo + hi)
            prev = abs(tn - th)
            ct, st = _turn(ct, st, tn, tn - th)
            th = tn
            f, f1, f2, px, py, pz, bx, by, bz = _cd_eval(
                ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
                cjx, cjy, cjz, njx, njy, njz, rj,
            )[:9]  # fmt: skip
            if f < fb:
                fb, qx, qy, qz, ax, ay, az = f, px, py, pz, bx, by, bz
            if f1 < 0.0:
                lo = th
            elif f1 > 0.0:
                hi = th
            else:
                break
            if prev < 1e-10 or hi - lo < 1e-11:
                break
            continue
        # phase 1: descent
        if f2 > 0.0:
            step = -f1 / f2
        elif f1 > 0.0:
            step = -0.25
        elif f1 < 0.0:
            step = 0.25
        else:
            break
        if step > 0.5:
            step = 0.5
        elif step < -0.5:
            step = -0.5
        accepted = False
        cn = sn = 0.0
        for _k in range(60):
            tn = th + step
            cn, sn = _turn(ct, st, tn, step)
            fn, g1, g2, rx, ry, rz, sx, sy, sz = _cd_eval(
                cn, sn, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
                cjx, cjy, cjz, njx, njy, njz, rj,
            )[:9]  # fmt: skip
            if g1 < 0.0:
                lo = tn
                has_lo = True
            elif g1 > 0.0:
                hi = tn
                has_hi = True
            # tiny Newton steps are trusted (F is flat to round-off there)
            if fn <= f or abs(step) < 1e-12:
                accepted = True
                break
            step *= 0.5
            if has_lo and has_hi and lo < hi and hi - lo < 1.0:
                break  # bracket found: switch to phase 2 from the current point
        if not accepted:
            if has_lo and has_hi and lo < hi and hi - lo < 1.0:
                continue
            break
        th = tn
        ct, st = cn, sn
        f, f1, f2, px, py, pz, bx, by, bz = fn, g1, g2, rx, ry, rz, sx, sy, sz
        if f < fb:
            fb, qx, qy, qz, ax, ay, az = f, px, py, pz, bx, by, bz
        prev = abs(step)
        if abs(step) < 1e-10:  # quadratic convergence: the angle is exact to round-off
            break
    return fb, qx, qy, qz, ax, ay, az


@numba.njit(cache=True, inline="always")
def _rotate_small(ct: float, st: float, d: float) -> tuple[float, float]:
    """(cos, sin) of ``theta + d`` from those of theta, for ``|d| <= 0.1`` [rad], trig-free.

    sin d and cos d by Taylor series to d^9 and d^8 (errors 3e-19 and 3e-17 at |d| = 0.1,
    below half an ulp), or to
    d^5 and d^4 when ``|d| < 1e-3`` (below 2e-22 relative); constant reciprocals are
    multiplied, since a division is not folded without fastmath and would lengthen the
    serial chain of a Newton iteration.
    """
    d2 = d * d
    if abs(d) < 1e-3:
        sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0)))
        cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0))
    else:
        s4 = 1.0 - d2 * (1.0 / 42.0) * (1.0 - d2 * (1.0 / 72.0))
        sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * s4))
        c4 = 1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))
        cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * c4)
    return ct * cd - st * sd, st * cd + ct * sd


@numba.njit(cache=True, inline="always")
def _facing_frame(
    cix: float,
    ciy: float,
    ciz: float,
    nix: float,
    niy: float,
    niz: float,
    ri: float,
    cjx: float,
    cjy: float,
    cjz: float,
    njx: float,
    njy: float,
    njz: float,
    rj: float,
    h0: float,
) -> tuple[bool, float, float, float, float, float, float, float, float, float, float, float]:
    """Lateral offset and facing frame of circle i beside disk j (the side-by-side paths).

    ``l = c_i - c_j - h0 n_j`` is the lateral offset of c_i from the axis of disk j (in
    plane j), ``ell = |l|``; ``u`` the unit in-plane (plane i) part of ``-l``, the facing
    direction, ``gamma = |that part| / ell``; ``t = n_i x u``.

    Returns:
        (usable: ``ell > R_i + R_j`` and ``gamma > 0.5``, ell [m], gamma, l (3 scalars)
        [m], u (3 scalars), t (3 scalars)); the rest is meaningful only when usable.
    """
    lx = cix - cjx - h0 * njx
    ly = ciy - cjy - h0 * njy
    lz = ciz - cjz - h0 * njz
    ell = math.sqrt(lx * lx + ly * ly + lz * lz)
    if not ell > ri + rj:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    a = lx * nix + ly * niy + lz * niz
    ux = a * nix - lx
    uy = a * niy - ly
    uz = a * niz - lz
    gl = math.sqrt(ux * ux + uy * uy + uz * uz)
    ga = gl / ell
    if not ga > 0.5:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ux /= gl
    uy /= gl
    uz /= gl
    tx = niy * uz - niz * uy
    ty = niz * ux - nix * uz
    tz = nix * uy - niy * ux
    return True, ell, ga, lx, ly, lz, ux, uy, uz, tx, ty, tz


@numba.njit(cache=True, inline="always")
def _window_certified(ell: float, rj: float, f: float, ri: float, ga: float) -> bool:
    """The side-by-side certificate: every better rim angle lies within 22.5 deg of facing.

    ``kappa = (ell - R_j - sqrt(F)) / (R_i gamma) > cos(pi / 8)`` (see
    :func:`_circle_disk_apart`); ``F`` the squared distance found [m^2].
    """
    kappa = (ell - rj - math.sqrt(f)) / (ri * ga)
    return kappa > _WINDOW_COS


@numba.njit(cache=True, inline="always")
def _circle_disk_apart(
    cix: float,
    ciy: float,
    ciz: float,
    nix: float,
    niy: float,
    niz: float,
    ri: float,
    cjx: float,
    cjy: float,
    cjz: float,
    njx: float,
    njy: float,
    njz: float,
    rj: float,
    h0: float,
) -> tuple[bool, float, float, float, float, float, float, float]:
    """Circle i vs disk j when circle i lies laterally clear of disk j: Newton, certified.

    Applies when the lateral distance ``ell`` of c_i from the axis of disk j exceeds
    ``R_i + R_j`` (floes side by side). Then every rim point p(theta) of circle i projects
    outside disk j, F is smooth, and with e the lateral unit vector from c_j to c_i,
    ``lat(theta) >= e.(p - c_j) = ell - R_i gamma cos(theta)`` (theta from the facing
    direction u, the in-plane part of -e; gamma = |that part| <= 1), so ``F >= (ell - R_j -
    R_i gamma cos(theta))^2``. Newton from theta = 0 (trig-free: the angle is advanced by
    rotating (cos, sin) with Taylor series of the small step) finds a local minimum F*;
    every theta with ``F(theta) < F*`` lies in the window ``cos(theta) > kappa``, ``kappa =
    (ell - R_j - sqrt(F*)) / (R_i gamma)``. The result is accepted when that window is
    narrower than the 45-degree spacing of the general path's samples (which could not
    resolve two minima in it either) and every Newton step decreased F with ``F'' > 0``;
    otherwise the caller falls back to the general sampling.

    Convergence is quadratic, so a Newton step ``d`` below ``1e-7`` rad is the last one: it
    is applied to the two points to first order (``p += d dp/dtheta``, ``b += d
    db/dtheta``) instead of being evaluated. Their error is ``O(R d^2) < 1e-14 R``, and the
    angle error left after the step ``~ C d^2`` (measured ``C ~ 1e-3``) is below round-off.

    Args:
        cix, ciy, ciz, nix, niy, niz, ri: centre [m], unit normal and radius [m] of circle i.
        cjx, cjy, cjz, njx, njy, njz, rj: centre [m], unit normal and radius [m] of disk j.
        h0: height of c_i above plane j, ``n_j . (c_i - c_j)`` [m].

    Returns:
        (accepted, F [m^2], rim point of circle i (3 scalars) [m], closest point of disk j
        (3 scalars) [m]); only ``accepted`` is meaningful when it is False.
    """
    ok, ell, ga, _, _, _, ux, uy, uz, tx, ty, tz = _facing_frame(
        cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj, h0
    )
    if not ok:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ct = 1.0
    st = 0.0
    f, f1, f2, px, py, pz, bx, by, bz, k, nt, ws = _cd_eval(
        ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz, cjx, cjy, cjz, njx, njy, njz, rj
    )
    converged = False
    for _ in range(12):
        if not f2 > 0.0:
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        d = -f1 / f2
        if abs(d) < 1e-7:
            # last step, to first order: dp = d R_i w_t, db = d k R_i (w_t - nt n_j - ws e_w)
            wtx = ct * tx - st * ux
            wty = ct * ty - st * uy
            wtz = ct * tz - st * uz
            dr = d * ri
            px += dr * wtx
            py += dr * wty
            pz += dr * wtz
            g = ws / rj if rj > 0.0 else 0.0  # a point disk: b = c_j stays
            dk = dr * k
            bx += dk * (wtx - nt * njx - g * (bx - cjx))
            by += dk * (wty - nt * njy - g * (by - cjy))
            bz += dk * (wtz - nt * njz - g * (bz - cjz))
            ex = px - bx
            ey = py - by
            ez = pz - bz
            f = ex * ex + ey * ey + ez * ez
            converged = True
            break
        if abs(d) > 0.1:
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        cn, sn = _rotate_small(ct, st, d)
        fn, g1, g2, qx, qy, qz, ax, ay, az, kn, ntn, wsn = _cd_eval(
            cn, sn, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz, cjx, cjy, cjz, njx, njy, njz, rj
        )
        if fn > f:  # a step of at least 1e-7 rad that does not decrease F: not convex here
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        ct, st = cn, sn
        f, f1, f2, px, py, pz, bx, by, bz = fn, g1, g2, qx, qy, qz, ax, ay, az
        k, nt, ws = kn, ntn, wsn
    if not converged:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if not _window_certified(ell, rj, f, ri, ga):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return True, f, px, py, pz, bx, by, bz


@numba.njit(cache=True, inline="always")
def _rim_rim_apart(
    c1x: float,
    c1y: float,
    c1z: float,
    n1x: float,
    n1y: float,
    n1z: float,
    R1: float,
    c2x: float,
    c2y: float,
    c2z: float,
    n2x: float,
    n2y: float,
    n2z: float,
    R2: float,
    s2: float,
) -> tuple[bool, float, float, float, float, float, float, float]:
    """Closest rim points of two disks side by side: 2-D Newton over both rim angles, certified.

    Applies when each circle lies laterally clear of the other disk (the lateral distance of
    either centre from the other's axis exceeds ``R1 + R2``); the closest points of the
    disks are then rim points of both. With rim points ``p1(phi) = c1 + R1 v1(phi)`` and
    ``p2(theta) = c2 + R2 v2(theta)`` (``v = cos u + sin t``, ``w = dv/d(angle)``), Newton
    minimises ``G = |D|^2``, ``D = p2 - p1``:

        g = (R2 D.w2, -R1 D.w1),
        H = [[R2^2 - R2 D.v2, -R1 R2 w1.w2], [-R1 R2 w1.w2, R1^2 + R1 D.v1]]   (G/2)

    from the facing points (phi = theta = 0: u1 along the lateral offset l of c2 from the
    axis of disk 1, u2 along the plane-2 part of -l), with trig-free angle updates. Unlike
    circle-vs-disk Newton (:func:`_circle_disk_apart`) no projection onto a disk (a square
    root and a division) is needed per iteration. At the solution ``G* = F2(theta*)``, the
    squared distance of ``p2(theta*)`` to disk 1, and the certificate of
    :func:`_circle_disk_apart` applies to circle 2: every theta with ``F2 < G*`` lies in the
    window ``cos(theta) > kappa = (ell - R1 - sqrt(G*)) / (R2 gamma)``; accepted when the
    window is narrower than 45 degrees, H was positive definite and every step decreased G.
    A step below 1e-7 rad is the last (convergence is quadratic) and is applied to the
    points to first order (error ``O(R d^2) < 1e-14 R``).

    Args:
        c1x, c1y, c1z, n1x, n1y, n1z, R1: centre [m], unit normal and radius [m] of disk 1.
        c2x, c2y, c2z, n2x, n2y, n2z, R2: the same of disk 2.
        s2: height of c2 above plane 1, ``n1 . (c2 - c1)`` [m].

    Returns:
        (accepted, G [m^2], p1 (3 scalars) [m], p2 (3 scalars) [m]); only ``accepted`` is
        meaningful when it is False.
    """
    dcx = c2x - c1x
    dcy = c2y - c1y
    dcz = c2z - c1z
    # circle 2: the facing frame beside disk 1; circle 1: u1 = l / ell (l lies in plane 1)
    ok, ell, ga, lx, ly, lz, u2x, u2y, u2z, t2x, t2y, t2z = _facing_frame(
        c2x, c2y, c2z, n2x, n2y, n2z, R2, c1x, c1y, c1z, n1x, n1y, n1z, R1, s2
    )
    if not ok:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    u1x = lx / ell
    u1y = ly / ell
    u1z = lz / ell
    t1x = n1y * u1z - n1z * u1y
    t1y = n1z * u1x - n1x * u1z
    t1z = n1x * u1y - n1y * u1x
    c1 = 1.0  # cos, sin of phi (circle 1) and theta (circle 2)
    s1 = 0.0
    c2 = 1.0
    s2_ = 0.0
    g_old = np.inf
    converged = False
    v1x = v1y = v1z = v2x = v2y = v2z = 0.0
    w1x = w1y = w1z = w2x = w2y = w2z = 0.0
    dth = dph = 0.0
    for _ in range(12):
        v1x = c1 * u1x + s1 * t1x
        v1y = c1 * u1y + s1 * t1y
        v1z = c1 * u1z + s1 * t1z
        v2x = c2 * u2x + s2_ * t2x
        v2y = c2 * u2y + s2_ * t2y
        v2z = c2 * u2z + s2_ * t2z
        w1x = c1 * t1x - s1 * u1x
        w1y = c1 * t1y - s1 * u1y
        w1z = c1 * t1z - s1 * u1z
        w2x = c2 * t2x - s2_ * u2x
        w2y = c2 * t2y - s2_ * u2y
        w2z = c2 * t2z - s2_ * u2z
        ddx = dcx + R2 * v2x - R1 * v1x
        ddy = dcy + R2 * v2y - R1 * v1y
        ddz = dcz + R2 * v2z - R1 * v1z
        g = ddx * ddx + ddy * ddy + ddz * ddz
        if g > g_old:  # a step of at least 1e-7 rad that does not decrease G
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        g_old = g
        gt = R2 * (ddx * w2x + ddy * w2y + ddz * w2z)
        gp = -R1 * (ddx * w1x + ddy * w1y + ddz * w1z)
        htt = R2 * R2 - R2 * (ddx * v2x + ddy * v2y + ddz * v2z)
        hpp = R1 * R1 + R1 * (ddx * v1x + ddy * v1y + ddz * v1z)
        htp = -R1 * R2 * (w1x * w2x + w1y * w2y + w1z * w2z)
        det = htt * hpp - htp * htp
        if not (htt > 0.0 and det > 0.0):
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        inv = 1.0 / det
        dth = (gp * htp - gt * hpp) * inv
        dph = (gt * htp - gp * htt) * inv
        if abs(dth) < 1e-7 and abs(dph) < 1e-7:
            converged = True
            break
        if abs(dth) > 0.1 or abs(dph) > 0.1:
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        c1, s1 = _rotate_small(c1, s1, dph)
        c2, s2_ = _rotate_small(c2, s2_, dth)
    if not converged:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # the last step to first order: v += d w
    p1x = c1x + R1 * (v1x + dph * w1x)
    p1y = c1y + R1 * (v1y + dph * w1y)
    p1z = c1z + R1 * (v1z + dph * w1z)
    p2x = c2x + R2 * (v2x + dth * w2x)
    p2y = c2y + R2 * (v2y + dth * w2y)
    p2z = c2z + R2 * (v2z + dth * w2z)
    ex = p2x - p1x
    ey = p2y - p1y
    ez = p2z - p1z
    g = ex * ex + ey * ey + ez * ez
    if not _window_certified(ell, R1, g, R2, ga):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return True, g, p1x, p1y, p1z, p2x, p2y, p2z


@numba.njit(cache=True)
def _sample_dir(k: int) -> tuple[float, float]:
    """(cos, sin) of the sample angle k pi / 4, k = 0 .. 7, exact to the last bit."""
    if k == 0:
        return 1.0, 0.0
    if k == 1:
        return _SQRT_HALF, _SQRT_HALF
    if k == 2:
        return 0.0, 1.0
    if k == 3:
        return -_SQRT_HALF, _SQRT_HALF
    if k == 4:
        return -1.0, 0.0
    if k == 5:
        return -_SQRT_HALF, -_SQRT_HALF
    if k == 6:
        return 0.0, -1.0
    return _SQRT_HALF, -_SQRT_HALF


@numba.njit(cache=True, inline="always")
def _in_plane_parts(cix, ciy, ciz, nix, niy, niz, cjx, cjy, cjz, njx, njy, njz):
    """In-plane parts (plane i) of the centre offset c_j - c_i and of n_j.

    Returns ``(w, q, |q|)``, each vector as 3 scalars; two Gram-Schmidt passes keep both in
    plane i to round-off (one pass leaves an eps / |q| normal component in q: 1e-9 at
    tilt 1e-7).
    """
    ex = cjx - cix
    ey = cjy - ciy
    ez = cjz - ciz
    en = ex * nix + ey * niy + ez * niz
    wx = ex - en * nix
    wy = ey - en * niy
    wz = ez - en * niz
    e2 = wx * nix + wy * niy + wz * niz  # second Gram-Schmidt pass: w exactly in plane i
    wx -= e2 * nix
    wy -= e2 * niy
    wz -= e2 * niz
    # in-plane part q of n_j (|q| = sin tilt)
    cn = njx * nix + njy * niy + njz * niz
    qx = njx - cn * nix
    qy = njy - cn * niy
    qz = njz - cn * niz
    cn = qx * nix + qy * niy + qz * niz
    qx -= cn * nix
    qy -= cn * niy
    qz -= cn * niz
    qn = math.sqrt(qx * qx + qy * qy + qz * qz)
    return wx, wy, wz, qx, qy, qz, qn


@numba.njit(cache=True, inline="always")
def _sampled_starts(
    ka, fa, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz, cjx, cjy, cjz, njx, njy, njz, rj
):  # fmt: skip
    """Starts of the circle-disk refinement from 8 trig-free samples, theta_k = k pi / 4.

    The two lowest cyclic local minima of the samples (``kb1``, ``kb2``; -1: none), and
    whether the analytic candidate (F = ``fa`` in sample interval [``ka``, ``ka`` + 1])
    replaces an adjacent sampled minimum, being no higher than both ends: (use_a, kb1, kb2).
    """
    f0 = 0.0
    f1 = 0.0
    fprev2 = 0.0
    fprev = 0.0
    best1 = np.inf
    kb1 = -1
    best2 = np.inf
    kb2 = -1
    fa_lo = np.inf
    fa_hi = np.inf
    for kk in range(10):
        k = kk % 8
        if kk < 8:
            ct, st = _sample_dir(k)
            fk = _cd_eval(
                ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
                cjx, cjy, cjz, njx, njy, njz, rj,
            )[0]  # fmt: skip
            if k == 0:
                f0 = fk
            elif k == 1:
                f1 = fk
            if k == ka:
                fa_lo = fk
            if k == (ka + 1) % 8:
                fa_hi = fk
        elif k == 0:
            fk = f0
        else:
            fk = f1
        if kk >= 2:
            # sample kk - 1 is a local minimum of the cyclic sequence?
            if fprev <= fprev2 and fprev <= fk:
                km = (kk - 1) % 8
                if fprev < best1:
                    best2, kb2 = best1, kb1
                    best1, kb1 = fprev, km
                elif fprev < best2:
                    best2, kb2 = fprev, km
        fprev2 = fprev
        fprev = fk
    # the analytic candidate replaces an adjacent sampled minimum when it is lower
    use_a = fa <= fa_lo and fa <= fa_hi
    if use_a:
        if kb1 == ka or kb1 == (ka + 1) % 8:
            kb1 = -1
        if kb2 == ka or kb2 == (ka + 1) % 8:
            kb2 = -1
    return use_a, kb1, kb2


@numba.njit(cache=True, inline="always")
def _refine_starts(
    use_a, kb1, kb2, tha, cta, sta, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
    cjx, cjy, cjz, njx, njy, njz, rj,
):  # fmt: skip
    """The lowest of up to two refined starts (:func:`_cd_refine`): ``(F, p_i, p_j)``.

    The starts: the analytic candidate at ``tha`` (with ``use_a``), then the samples
    ``kb1`` and ``kb2`` (-1: none).
    """
    fbest = np.inf
    p_x = p_y = p_z = b_x = b_y = b_z = 0.0
    nstart = 0
    for s in range(3):
        if s == 0:
            if not use_a:
                continue
            th, ct, st = tha, cta, sta
        elif s == 1:
            if kb1 < 0:
                continue
            th = kb1 * 0.25 * math.pi
            ct, st = _sample_dir(kb1)
        else:
            if kb2 < 0 or nstart >= 2:
                continue
            th = kb2 * 0.25 * math.pi
            ct, st = _sample_dir(kb2)
        nstart += 1
        fr, qx_, qy_, qz_, ax_, ay_, az_ = _cd_refine(
            th, ct, st, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
            cjx, cjy, cjz, njx, njy, njz, rj,
        )  # fmt: skip
        if fr < fbest:
            fbest = fr
            p_x, p_y, p_z, b_x, b_y, b_z = qx_, qy_, qz_, ax_, ay_, az_
    return fbest, p_x, p_y, p_z, b_x, b_y, b_z


@numba.njit(cache=True, inline="always")
def _separation_bound(
    cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj, ex, ey, ez
):  # fmt: skip
    """Lower bound of the distance between the filled disks i and j along the unit ``e`` [m].

    For every x in disk i and y in disk j, ``|y - x| >= e.(y - x) >= min_j e.y - max_i e.x``
    (weak duality of the distance between convex sets), and the support function of a
    disk is ``max e.x = e.c + R |e - (e.n) n|``; so the bound is ``e.(c_j - c_i) - R_i
    |e_perp,i| - R_j |e_perp,j|``. Along the direction of a closest pair it equals their
    distance (strong duality): the certificate of the warm-started search.
    """
    a = ex * nix + ey * niy + ez * niz
    px = ex - a * nix
    py = ey - a * niy
    pz = ez - a * niz
    b = ex * njx + ey * njy + ez * njz
    qx = ex - b * njx
    qy = ey - b * njy
    qz = ez - b * njz
    return (
        ex * (cjx - cix) + ey * (cjy - ciy) + ez * (cjz - ciz)
        - ri * math.sqrt(px * px + py * py + pz * pz)
        - rj * math.sqrt(qx * qx + qy * qy + qz * qz)
    )  # fmt: skip


@numba.njit(cache=True, inline="always")
def _pair_certified(
    cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj, px, py, pz, bx, by, bz
):  # fmt: skip
    """Whether ``p`` (on disk i) and ``b`` (on disk j) are the closest pair of the disks.

    True when :func:`_separation_bound` along ``b - p`` is within ``1e-12 (R_i + R_j)`` of
    ``|b - p|``: no pair of the disks is closer by more than that (cores apart: ``b != p``).
    """
    ex = bx - px
    ey = by - py
    ez = bz - pz
    d = math.sqrt(ex * ex + ey * ey + ez * ez)
    if not d > 0.0:
        return False
    lb = _separation_bound(
        cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj, ex / d, ey / d, ez / d
    )
    return lb >= d - 1e-12 * (ri + rj)


@numba.njit(cache=True, inline="always")
def _warm_frame(nix, niy, niz, ri, wox, woy, woz):
    """Frame (u, t) of circle i with u along the in-plane part of the warm offset ``wo``.

    ``wo``: last step's rim point of circle i relative to its centre [m] (world frame; the
    floe has turned a little since). Returns ``(usable, u (3 scalars), t (3 scalars))``;
    not usable when the offset has no in-plane part to speak of (below 1e-6 R_i).
    """
    a = wox * nix + woy * niy + woz * niz
    ux = wox - a * nix
    uy = woy - a * niy
    uz = woz - a * niz
    un = math.sqrt(ux * ux + uy * uy + uz * uz)
    if not un > 1e-6 * ri:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ux /= un
    uy /= un
    uz /= un
    return True, ux, uy, uz, niy * uz - niz * uy, niz * ux - nix * uz, nix * uy - niy * ux


@numba.njit(cache=True)
def _circle_disk(
    cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj, warm, wox, woy, woz
):  # fmt: skip
    """Minimal squared distance from the rim circle of disk i to the filled disk j.

    Returns ``(F, p_i, p_j, global)``: F [m^2], the rim point of i and the closest point of
    disk j, and whether the pair is certified the closest pair of the two disks (then the
    other half of :func:`_closest_warm` is not needed). The planes must not be parallel
    (``n_j`` has a component in plane i). With ``warm`` (a pair in contact last step) every
    result is tested with :func:`_pair_certified` (the found pair is then the closest pair of
    the two disks to ``1e-12 (R_i + R_j)``, whichever basin the samples would have found),
    and the sampled search is first replaced by one refinement from last step's rim point
    (offset ``wo`` from c_i [m]), kept when certified.
    """
    # reference direction w: towards c_j within plane i, else along n_j's in-plane part q
    wx, wy, wz, qx, qy, qz, qn = _in_plane_parts(
        cix, ciy, ciz, nix, niy, niz, cjx, cjy, cjz, njx, njy, njz
    )
    h0 = njx * (cix - cjx) + njy * (ciy - cjy) + njz * (ciz - cjz)
    sg = -1.0 if h0 >= 0.0 else 1.0
    if abs(h0) >= ri * qn:
        # Certificate: the height above plane j, h0 + R_i q.u, keeps its sign along the circle
        # and F >= h^2 >= h(u_a)^2 at the circle point u_a nearest the plane; if that point
        # projects inside disk j, F(u_a) = h(u_a)^2 is the global minimum (face-rim contact).
        k = sg * ri / qn
        px = cix + k * qx
        py = ciy + k * qy
        pz = ciz + k * qz
        h = njx * (px - cjx) + njy * (py - cjy) + njz * (pz - cjz)
        bx = px - h * njx
        by = py - h * njy
        bz = pz - h * njz
        rho2 = (bx - cjx) ** 2 + (by - cjy) ** 2 + (bz - cjz) ** 2
        if rho2 <= rj * rj:
            done = warm and _pair_certified(
                cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj,
                px, py, pz, bx, by, bz,
            )  # fmt: skip
            return h * h, px, py, pz, bx, by, bz, done
    # circle i laterally clear of disk j (floes side by side): Newton from the facing point,
    # certified by a lateral lower bound (the common near-coplanar rim-rim contact)
    ok, fs, spx, spy, spz, sbx, sby, sbz = _circle_disk_apart(
        cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj, h0
    )
    if ok:
        done = warm and _pair_certified(
            cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj,
            spx, spy, spz, sbx, sby, sbz,
        )  # fmt: skip
        return fs, spx, spy, spz, sbx, sby, sbz, done
    # attempt 0: the warm start (one refinement, certified); attempt 1: the sampled search.
    # One call site of the refinement: inlined twice, it doubled this kernel's compile time.
    fbest = np.inf
    p_x = p_y = p_z = b_x = b_y = b_z = 0.0
    for attempt in range(2):
        if attempt == 0:
            if not warm:
                continue
            ok, ux, uy, uz, tx, ty, tz = _warm_frame(nix, niy, niz, ri, wox, woy, woz)
            if not ok:
                continue
            use_a, kb1, kb2 = True, -1, -1
            tha, cta, sta = 0.0, 1.0, 0.0
        else:
            wn = math.sqrt(wx * wx + wy * wy + wz * wz)
            if wn > 1e-12 * (ri + rj):
                ux, uy, uz = wx / wn, wy / wn, wz / wn
            else:
                ux, uy, uz = qx / qn, qy / qn, qz / qn
            tx = niy * uz - niz * uy
            ty = niz * ux - nix * uz
            tz = nix * uy - niy * ux
            # analytic candidate: the circle point nearest plane j (height h0 + R_i q.u)
            tha = math.atan2(sg * (qx * tx + qy * ty + qz * tz), sg * (qx * ux + qy * uy + qz * uz))
            if tha < 0.0:
                tha += _TWO_PI
            cta = math.cos(tha)
            sta = math.sin(tha)
            fa = _cd_eval(
                cta, sta, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
                cjx, cjy, cjz, njx, njy, njz, rj,
            )[0]  # fmt: skip
            ka = int(tha / (0.25 * math.pi))  # tha lies in the sample interval [ka, ka + 1]
            if ka > 7:
                ka = 7
            use_a, kb1, kb2 = _sampled_starts(
                ka, fa, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
                cjx, cjy, cjz, njx, njy, njz, rj,
            )  # fmt: skip
        fbest, p_x, p_y, p_z, b_x, b_y, b_z = _refine_starts(
            use_a, kb1, kb2, tha, cta, sta, cix, ciy, ciz, ri, ux, uy, uz, tx, ty, tz,
            cjx, cjy, cjz, njx, njy, njz, rj,
        )  # fmt: skip
        if attempt == 1:
            break
        if _pair_certified(
            cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj,
            p_x, p_y, p_z, b_x, b_y, b_z,
        ):  # fmt: skip
            return fbest, p_x, p_y, p_z, b_x, b_y, b_z, True
    # the sampled search (after an uncertified warm start, its result may be certified)
    done = warm and _pair_certified(
        cix, ciy, ciz, nix, niy, niz, ri, cjx, cjy, cjz, njx, njy, njz, rj,
        p_x, p_y, p_z, b_x, b_y, b_z,
    )  # fmt: skip
    return fbest, p_x, p_y, p_z, b_x, b_y, b_z, done


# ----------------------------------------------------------------------------------------------
# core distance
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _mean_normal(
    n1x: float, n1y: float, n1z: float, n2x: float, n2y: float, n2z: float, cs: float
) -> tuple[float, float, float]:
    """Unit mean normal ``(n1 + sign(cs) n2) / |.|`` of two planes (``cs = n1 . n2``)."""
    sg = 1.0 if cs >= 0.0 else -1.0
    mx = n1x + sg * n2x
    my = n1y + sg * n2y
    mz = n1z + sg * n2z
    mn = math.sqrt(mx * mx + my * my + mz * mz)
    return mx / mn, my / mn, mz / mn


@numba.njit(cache=True)
def _closest_parallel(c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2, cs):
    """Closed-form core distance of disks in parallel planes (``cs = n1 . n2``).

    Returns ``(d, p1, p2, intersecting, m, ell)``: as :func:`_closest`, plus the mean normal
    ``m`` (3 scalars) and the lateral centre distance ``ell`` [m], which the contact point
    of :func:`contact_geometry_scalar` reuses.
    """
    dcx = c2x - c1x
    dcy = c2y - c1y
    dcz = c2z - c1z
    # parallel planes: mean normal, vertical offset s, lateral offset v
    mx, my, mz = _mean_normal(n1x, n1y, n1z, n2x, n2y, n2z, cs)
    s = dcx * mx + dcy * my + dcz * mz
    vx = dcx - s * mx
    vy = dcy - s * my
    vz = dcz - s * mz
    ell = math.sqrt(vx * vx + vy * vy + vz * vz)
    if ell > 0.0:
        vx /= ell
        vy /= ell
        vz /= ell
    if ell <= R1 + R2:
        # face-face: middle of the overlap of the two radii intervals along v
        lo = max(-R1, ell - R2)
        hi = min(R1, ell + R2)
        t = 0.5 * (lo + hi)
        if ell == 0.0:
            t = 0.0
    else:
        t = R1
    p1x = c1x + t * vx
    p1y = c1y + t * vy
    p1z = c1z + t * vz
    e = n1x * (p1x - c1x) + n1y * (p1y - c1y) + n1z * (p1z - c1z)
    p1x -= e * n1x
    p1y -= e * n1y
    p1z -= e * n1z
    if ell <= R1 + R2:
        e = n2x * (p1x - c2x) + n2y * (p1y - c2y) + n2z * (p1z - c2z)
        p2x = p1x - e * n2x
        p2y = p1y - e * n2y
        p2z = p1z - e * n2z
    else:
        p2x = c2x - R2 * vx
        p2y = c2y - R2 * vy
        p2z = c2z - R2 * vz
        e = n2x * (p2x - c2x) + n2y * (p2y - c2y) + n2z * (p2z - c2z)
        p2x -= e * n2x
        p2y -= e * n2y
        p2z -= e * n2z
    if s == 0.0 and ell <= R1 + R2:
        px = 0.5 * (p1x + p2x)
        py = 0.5 * (p1y + p2y)
        pz = 0.5 * (p1z + p2z)
        return 0.0, px, py, pz, px, py, pz, True, mx, my, mz, ell
    ddx = p1x - p2x
    ddy = p1y - p2y
    ddz = p1z - p2z
    d = math.sqrt(ddx * ddx + ddy * ddy + ddz * ddz)
    return d, p1x, p1y, p1z, p2x, p2y, p2z, False, mx, my, mz, ell


@numba.njit(cache=True, inline="always")
def _closest(c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2):
    """Scalar core of :func:`core_closest_points`: returns ``(d, p1, p2, intersecting)``."""
    return _closest_warm(
        c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2, 0, 0.0, 0.0, 0.0
    )[:8]


@numba.njit(cache=True, inline="always")
def _closest_warm(
    c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2, wh, wox, woy, woz
):  # fmt: skip
    """:func:`_closest` warm-started from last step's closest pair of the same two disks.

    ``wh``: which circle held last step's closest rim point (1: circle 1 against disk 2,
    2: circle 2 against disk 1, 0: none), ``wo`` that point relative to its disk's centre
    [m]. The warm start replaces only the sampled search of that half (:func:`_circle_disk`)
    and is kept only when certified the closest pair of the two disks; that half then runs
    first and the other is not needed.

    Returns:
        ``(d, p1, p2, intersecting, half, o)``: as :func:`_closest`, plus the warm start of
        the next step: the circle holding the closest rim point (1, 2; 0 for parallel or
        intersecting disks) and that point relative to its centre (3 scalars) [m].
    """
    dcx = c2x - c1x
    dcy = c2y - c1y
    dcz = c2z - c1z
    crx = n1y * n2z - n1z * n2y
    cry = n1z * n2x - n1x * n2z
    crz = n1x * n2y - n1y * n2x
    sn = math.sqrt(crx * crx + cry * cry + crz * crz)
    cs = n1x * n2x + n1y * n2y + n1z * n2z
    if sn <= _PARALLEL_SIN:
        d, p1x, p1y, p1z, p2x, p2y, p2z, inter = _closest_parallel(
            c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2, cs
        )[:8]
        return d, p1x, p1y, p1z, p2x, p2y, p2z, inter, 0, 0.0, 0.0, 0.0

    s1 = -(n2x * dcx + n2y * dcy + n2z * dcz)  # height of c1 above plane 2
    s2 = n1x * dcx + n1y * dcy + n1z * dcz  # height of c2 above plane 1
    rr2 = (R1 + R2) * (R1 + R2)
    dd2 = dcx * dcx + dcy * dcy + dcz * dcz
    ell12 = dd2 - s1 * s1  # |lateral offset of c1 in plane 2|^2
    ell21 = dd2 - s2 * s2
    if ell12 > rr2 and ell21 > rr2:
        # Side by side, each circle laterally clear of the other disk: the disks cannot
        # intersect (each projects outside the other), the closest points are rim points of
        # both, and one certified 2-D Newton minimisation over both rim angles gives them.
        ok, f, p1x, p1y, p1z, p2x, p2y, p2z = _rim_rim_apart(
            c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2, s2
        )
        if ok:
            ddx = p1x - p2x
            ddy = p1y - p2y
            ddz = p1z - p2z
            d = math.sqrt(ddx * ddx + ddy * ddy + ddz * ddz)
            return d, p1x, p1y, p1z, p2x, p2y, p2z, False, 1, p1x - c1x, p1y - c1y, p1z - c1z

    # intersection test: chords of both disks on the planes' intersection line
    if abs(s1) <= R1 * sn and abs(s2) <= R2 * sn:
        a1 = s1 / sn
        a2 = s2 / sn
        w1 = math.sqrt(max((R1 - abs(a1)) * (R1 + abs(a1)), 0.0))
        w2 = math.sqrt(max((R2 - abs(a2)) * (R2 + abs(a2)), 0.0))
        ex = crx / sn
        ey = cry / sn
        ez = crz / sn
        t2 = ex * dcx + ey * dcy + ez * dcz  # c2 along the line, relative to c1
        lo = max(-w1, t2 - w2)
        hi = min(w1, t2 + w2)
        if lo <= hi:
            tm = 0.5 * (lo + hi)
            # foot of c1 on the line: c1 - s1 (n2 - cs n1) / sn^2
            k = s1 / (sn * sn)
            fx = c1x - k * (n2x - cs * n1x)
            fy = c1y - k * (n2y - cs * n1y)
            fz = c1z - k * (n2z - cs * n1z)
            px = fx + tm * ex
            py = fy + tm * ey
            pz = fz + tm * ez
            return 0.0, px, py, pz, px, py, pz, True, 0, 0.0, 0.0, 0.0

    # If circle i projects entirely outside disk j (lateral distance of c_i from the axis of j
    # above R_i + R_j), all its closest points on disk j are rim points, so
    # dist(circle i, disk j) >= dist(circle j, disk i) and that problem can be skipped: the
    # common case of two floes side by side needs one circle-disk minimisation only.
    skip1 = ell12 > rr2
    skip2 = ell21 > rr2 and not skip1
    # Lower bounds: dist(circle i, disk j) >= min height of circle i above plane j; solve the
    # half with the smaller bound first and skip the other when its bound is not below the
    # result (stacked floes: usually one certified face-rim minimisation only).
    lb1 = max(abs(s1) - R1 * sn, 0.0) ** 2
    lb2 = max(abs(s2) - R2 * sn, 0.0) ** 2
    fa = np.inf
    fb = np.inf
    ax = ay = az = bx = by = bz = qx = qy = qz = gx = gy = gz = 0.0
    one_first = lb1 <= lb2
    # a warm-started half runs first: certified, it is the closest pair and the other is
    # not needed (otherwise the order changes nothing but the skips on exact ties)
    if wh == 1 and not skip1:
        one_first = True
    elif wh == 2 and not skip2:
        one_first = False
    done = False
    for step in range(2):
        if done:
            break
        if (step == 0) == one_first:
            if not skip1 and lb1 < fb:
                fa, ax, ay, az, bx, by, bz, done = _circle_disk(
                    c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2,
                    wh == 1, wox, woy, woz,
                )  # fmt: skip
        elif not skip2 and lb2 < fa:
            fb, qx, qy, qz, gx, gy, gz, done = _circle_disk(
                c2x, c2y, c2z, n2x, n2y, n2z, R2, c1x, c1y, c1z, n1x, n1y, n1z, R1,
                wh == 2, wox, woy, woz,
            )  # fmt: skip
    if fa <= fb:
        half = 1
        p1x, p1y, p1z, p2x, p2y, p2z = ax, ay, az, bx, by, bz
        ox, oy, oz = ax - c1x, ay - c1y, az - c1z
    else:
        half = 2
        p1x, p1y, p1z, p2x, p2y, p2z = gx, gy, gz, qx, qy, qz
        ox, oy, oz = qx - c2x, qy - c2y, qz - c2z
    ddx = p1x - p2x
    ddy = p1y - p2y
    ddz = p1z - p2z
    d = math.sqrt(ddx * ddx + ddy * ddy + ddz * ddz)
    return d, p1x, p1y, p1z, p2x, p2y, p2z, False, half, ox, oy, oz


@numba.njit(cache=True)
def core_closest_points(
    c1: np.ndarray, n1: np.ndarray, R1: float, c2: np.ndarray, n2: np.ndarray, R2: float
) -> tuple[float, np.ndarray, np.ndarray]:
    """Exact minimal distance between two filled flat disks in 3-D and a closest pair.

    Args:
        c1: centre of core 1, shape (3,) [m].
        n1: unit normal of core 1, shape (3,) [-].
        R1: radius of core 1 [m].
        c2: centre of core 2, shape (3,) [m].
        n2: unit normal of core 2, shape (3,) [-].
        R2: radius of core 2 [m].

    Returns:
        (d, p1, p2): the distance d >= 0 [m] and points p1 on core 1 and p2 on core 2, shape
        (3,) [m], with ``|p1 - p2| = d``. If the cores intersect, ``d = 0`` and ``p1 = p2`` is
        the midpoint of their common segment (for coplanar overlapping disks: a point of the
        overlap on the centre line).
    """
    d, p1x, p1y, p1z, p2x, p2y, p2z, _ = _closest(
        c1[0], c1[1], c1[2], n1[0], n1[1], n1[2], R1, c2[0], c2[1], c2[2], n2[0], n2[1], n2[2], R2
    )
    p1 = np.empty(3)
    p2 = np.empty(3)
    p1[0] = p1x
    p1[1] = p1y
    p1[2] = p1z
    p2[0] = p2x
    p2[1] = p2y
    p2[2] = p2z
    return d, p1, p2


# ----------------------------------------------------------------------------------------------
# 2-D region disk & disk & half-plane: area and centroid
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _arc_in_disk(xi, yi, ri, xj, yj, rj, prefer_full):
    """Arc of circle i inside disk j: ``(status, start, length)``, status 0 empty/1 full/2 arc.

    ``prefer_full`` breaks the tie of coincident circles (only one of them may be counted).
    """
    dx = xj - xi
    dy = yj - yi
    d = math.sqrt(dx * dx + dy * dy)
    if prefer_full:
        if d + ri <= rj:
            return 1, 0.0, _TWO_PI
        if d + rj <= ri:
            return 0, 0.0, 0.0
    else:
        if d + rj <= ri:
            return 0, 0.0, 0.0
        if d + ri <= rj:
            return 1, 0.0, _TWO_PI
    if d >= ri + rj:
        return 0, 0.0, 0.0
    a = (d * d + ri * ri - rj * rj) / (2.0 * d)
    h = math.sqrt(max((ri - a) * (ri + a), 0.0))
    beta = math.atan2(h, a)
    alpha = math.atan2(dy, dx)
    return 2, alpha - beta, 2.0 * beta


@numba.njit(cache=True)
def _arc_in_halfplane(xi, yi, ri, gx, gy, gn, kappa):
    """Arc of circle i inside ``{X : G.X < kappa}``: ``(status, start, length)``."""
    v = kappa - (gx * xi + gy * yi)
    if v >= ri * gn:
        return 1, 0.0, _TWO_PI
    if v <= -ri * gn:
        return 0, 0.0, 0.0
    q = v / (ri * gn)
    phi = math.atan2(math.sqrt(max((1.0 - q) * (1.0 + q), 0.0)), q)
    return 2, math.atan2(gy, gx) + phi, _TWO_PI - 2.0 * phi


@numba.njit(cache=True)
def _arc_intersect(st1, s1, l1, st2, s2, l2):
    """Intersection of two arcs of one circle: ``(count, startA, lenA, startB, lenB)``."""
    if st1 == 0 or st2 == 0:
        return 0, 0.0, 0.0, 0.0, 0.0
    if st1 == 1:
        if st2 == 1:
            return 1, 0.0, _TWO_PI, 0.0, 0.0
        return 1, s2, l2, 0.0, 0.0
    if st2 == 1:
        return 1, s1, l1, 0.0, 0.0
    o = (s2 - s1) % _TWO_PI
    cnt = 0
    sa = la = sb = lb = 0.0
    lo = max(0.0, o)
    hi = min(l1, o + l2)
    if hi > lo:
        cnt = 1
        sa = s1 + lo
        la = hi - lo
    lo = 0.0
    hi = min(l1, o + l2 - _TWO_PI)
    if hi > lo:
        if cnt == 0:
            sa = s1 + lo
            la = hi - lo
        else:
            sb = s1 + lo
            lb = hi - lo
        cnt += 1
    return cnt, sa, la, sb, lb


@numba.njit(cache=True)
def _arc_moments(cx, cy, r, s, ln, ox, oy):
    """Area and first moments (about O) of the fan O -> arc (counter-clockwise) [m^2, m^3].

    Four trig calls: cos and sin of the start s and of the half length; the end and mid
    directions follow by the angle-sum formulas and sin(ln) = 2 sin(ln/2) cos(ln/2).
    """
    cs = math.cos(s)
    ss = math.sin(s)
    ch = math.cos(0.5 * ln)
    sh = math.sin(0.5 * ln)
    cm = cs * ch - ss * sh  # direction of the mid angle s + ln / 2
    sm = ss * ch + cs * sh
    psx = cx + r * cs - ox
    psy = cy + r * ss - oy
    pex = cx + r * (cm * ch - sm * sh) - ox
    pey = cy + r * (sm * ch + cm * sh) - oy
    tri = 0.5 * (psx * pey - psy * pex)
    mx = tri * (psx + pex) / 3.0
    my = tri * (psy + pey) / 3.0
    if ln < 0.1:
        # ln - sin(ln) by its series (no cancellation): truncation below 1e-19 relative
        l2 = ln * ln
        lms = (
            ln * l2 / 6.0
            * (1.0 - l2 / 20.0 * (1.0 - l2 / 42.0 * (1.0 - l2 / 72.0 * (1.0 - l2 / 110.0))))
        )  # fmt: skip
    else:
        lms = ln - 2.0 * sh * ch
    aseg = 0.5 * r * r * lms
    if lms > 0.0:
        k = 4.0 * r * sh * sh * sh / (3.0 * lms)
        gx = cx + k * cm - ox
        gy = cy + k * sm - oy
        mx += aseg * gx
        my += aseg * gy
    return tri + aseg, mx, my


@numba.njit(cache=True)
def _add_arcs(
    area: float,
    mx: float,
    my: float,
    count: int,
    cx: float,
    cy: float,
    r: float,
    sa: float,
    la: float,
    sb: float,
    lb: float,
    ox: float,
    oy: float,
) -> tuple[float, float, float]:
    """Add the fans O -> arc of ``count`` (0, 1 or 2) arcs of one circle to area and moments.

    Args:
        area, mx, my: running area [m^2] and first moments about O [m^3].
        count: how many of the arcs (start ``sa``, length ``la``; ``sb``, ``lb``) [rad] count.
        cx, cy, r: the circle's centre and radius [m].
        ox, oy: the fan origin O [m].

    Returns:
        The updated (area, mx, my).
    """
    if count >= 1:
        a, u, v = _arc_moments(cx, cy, r, sa, la, ox, oy)
        area += a
        mx += u
        my += v
    if count == 2:
        a, u, v = _arc_moments(cx, cy, r, sb, lb, ox, oy)
        area += a
        mx += u
        my += v
    return area, mx, my


@numba.njit(cache=True)
def _region_centroid(x1, y1, r1, x2, y2, r2, gx, gy, kappa):
    """Area and centroid of ``disk(x1, r1) & disk(x2, r2) & {X : G.X < kappa}`` in 2-D.

    Green's theorem over the boundary: arcs of each circle inside the other disk and the
    half-plane (up to two pieces each) and the chord of the half-plane's line inside both disks,
    as triangle fans from a boundary point plus circular segments. Returns ``(A, xc, yc)``;
    ``A = 0`` for an empty region.
    """
    dx = x2 - x1
    dy = y2 - y1
    if dx * dx + dy * dy >= (r1 + r2) * (r1 + r2):
        return 0.0, 0.0, 0.0
    gn = math.sqrt(gx * gx + gy * gy)
    sd1, a1, l1 = _arc_in_disk(x1, y1, r1, x2, y2, r2, True)
    sd2, a2, l2 = _arc_in_disk(x2, y2, r2, x1, y1, r1, False)
    sh1, b1, m1 = _arc_in_halfplane(x1, y1, r1, gx, gy, gn, kappa)
    sh2, b2, m2 = _arc_in_halfplane(x2, y2, r2, gx, gy, gn, kappa)
    n1, s1a, l1a, s1b, l1b = _arc_intersect(sd1, a1, l1, sh1, b1, m1)
    n2, s2a, l2a, s2b, l2b = _arc_intersect(sd2, a2, l2, sh2, b2, m2)
    # chord of the line G.X = kappa inside both disks (only if the line crosses both)
    nseg = 0
    qlx = qly = qhx = qhy = 0.0
    if sh1 == 2 and sh2 == 2:
        ghx = gx / gn
        ghy = gy / gn
        ex = -ghy
        ey = ghx
        w1 = (gx * x1 + gy * y1 - kappa) / gn
        w2 = (gx * x2 + gy * y2 - kappa) / gn
        h1 = math.sqrt(max((r1 - w1) * (r1 + w1), 0.0))
        h2 = math.sqrt(max((r2 - w2) * (r2 + w2), 0.0))
        fx = x1 - w1 * ghx
        fy = y1 - w1 * ghy
        t2 = dx * ex + dy * ey
        lo = max(-h1, t2 - h2)
        hi = min(h1, t2 + h2)
        if hi > lo:
            nseg = 1
            qlx = fx + lo * ex
            qly = fy + lo * ey
            qhx = fx + hi * ex
            qhy = fy + hi * ey
    if n1 == 0 and n2 == 0 and nseg == 0:
        return 0.0, 0.0, 0.0
    # origin: a boundary point (keeps slivers well conditioned)
    if nseg == 1:
        ox, oy = qlx, qly
    elif n1 > 0:
        ox = x1 + r1 * math.cos(s1a)
        oy = y1 + r1 * math.sin(s1a)
    else:
        ox = x2 + r2 * math.cos(s2a)
        oy = y2 + r2 * math.sin(s2a)
    area, mx, my = _add_arcs(0.0, 0.0, 0.0, n1, x1, y1, r1, s1a, l1a, s1b, l1b, ox, oy)
    area, mx, my = _add_arcs(area, mx, my, n2, x2, y2, r2, s2a, l2a, s2b, l2b, ox, oy)
    if nseg == 1:
        ax = qlx - ox
        ay = qly - oy
        bx = qhx - ox
        by = qhy - oy
        tri = 0.5 * (ax * by - ay * bx)
        area += tri
        mx += tri * (ax + bx) / 3.0
        my += tri * (ay + by) / 3.0
    if not area > 0.0:
        return 0.0, 0.0, 0.0
    return area, ox + mx / area, oy + my / area


# ----------------------------------------------------------------------------------------------
# contact geometry
# ----------------------------------------------------------------------------------------------


@numba.njit(cache=True, inline="always")
def _parallel_rim(c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2):
    """Rim-type contact of disks in parallel planes side by side, in closed form.

    Returns ``(found, delta, normal, point)``; ``found`` False (the rest zeros) unless the
    disks are laterally clear (offset in the mean plane above R1 + R2) and apart: then the
    general path would compute the same bits again, reusing the mean normal and offset.
    """
    d, p1x, p1y, p1z, p2x, p2y, p2z, inter, _, _, _, ell = _closest_parallel(
        c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2,
        n1x * n2x + n1y * n2y + n1z * n2z,
    )  # fmt: skip
    if not inter and ell > R1 + R2 and d > 0.0:
        delta = r1 + r2 - d
        rnx = (p1x - p2x) / d
        rny = (p1y - p2y) / d
        rnz = (p1z - p2z) / d
        hr = r2 - 0.5 * delta
        return True, delta, rnx, rny, rnz, p2x + hr * rnx, p2y + hr * rny, p2z + hr * rnz
    return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@numba.njit(cache=True, inline="always")
def _intersect_normal(n1x, n1y, n1z, n2x, n2y, n2z, dcx, dcy, dcz, rsum):
    """Normal of intersecting cores: the centre offset ``dc`` perpendicular to their line.

    Fallback (offset along the line, or coincident centres): ``n2`` oriented towards c1.
    ``rsum``: R1 + R2 + r1 + r2 [m], the scale of the degenerate-offset test.
    """
    crx = n1y * n2z - n1z * n2y
    cry = n1z * n2x - n1x * n2z
    crz = n1x * n2y - n1y * n2x
    sn = math.sqrt(crx * crx + cry * cry + crz * crz)
    vx, vy, vz = dcx, dcy, dcz
    if sn > _PARALLEL_SIN:
        ex = crx / sn
        ey = cry / sn
        ez = crz / sn
        t = vx * ex + vy * ey + vz * ez
        vx -= t * ex
        vy -= t * ey
        vz -= t * ez
    vn = math.sqrt(vx * vx + vy * vy + vz * vz)
    if vn > 1e-12 * rsum:
        return vx / vn, vy / vn, vz / vn
    sg = -1.0 if n2x * dcx + n2y * dcy + n2z * dcz < 0.0 else 1.0
    return sg * n2x, sg * n2y, sg * n2z


@numba.njit(cache=True, inline="always")
def _mean_plane_basis(mx, my, mz, lx, ly, lz, ell, scale):
    """Orthonormal basis (e1, e2) of the plane normal to m, e1 along the lateral offset l.

    ``ell`` = |l|; below 1e-12 ``scale`` [m] e1 is built from the axis least along m.
    """
    if ell > 1e-12 * scale:
        e1x, e1y, e1z = lx / ell, ly / ell, lz / ell
    else:
        if abs(mx) <= abs(my) and abs(mx) <= abs(mz):
            ax, ay, az = 1.0, 0.0, 0.0
        elif abs(my) <= abs(mz):
            ax, ay, az = 0.0, 1.0, 0.0
        else:
            ax, ay, az = 0.0, 0.0, 1.0
        t = ax * mx + ay * my + az * mz
        e1x, e1y, e1z = ax - t * mx, ay - t * my, az - t * mz
        en = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
        e1x /= en
        e1y /= en
        e1z /= en
    e2x = my * e1z - mz * e1y
    e2y = mz * e1x - mx * e1z
    e2z = mx * e1y - my * e1x
    return e1x, e1y, e1z, e2x, e2y, e2z


@numba.njit(cache=True, inline="always")
def _face_centroid(
    c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2,
    mx, my, mz, e1x, e1y, e1z, e2x, e2y, e2z,
):  # fmt: skip
    """Face-type region of the lens where the core gap is below r1 + r2, and its point.

    In the mean plane (normal m, oriented from body 2 to body 1, basis e1 e2) about
    o = (c1 + c2) / 2. Returns ``(area [m^2], point (3 scalars) [m])``: the region's
    centroid lifted to the middle of the overlap between the cores (zeros if area <= 0).
    """
    # 2-D centres about o = (c1 + c2) / 2
    hx = 0.5 * (c1x - c2x)
    hy = 0.5 * (c1y - c2y)
    hz = 0.5 * (c1z - c2z)
    x1 = hx * e1x + hy * e1y + hz * e1z
    y1 = hx * e2x + hy * e2y + hz * e2z
    # heights of the core planes above the mean plane: z_i(X) = al_i + be_i . X
    nm1 = n1x * mx + n1y * my + n1z * mz
    nm2 = n2x * mx + n2y * my + n2z * mz
    al1 = (n1x * hx + n1y * hy + n1z * hz) / nm1
    al2 = -(n2x * hx + n2y * hy + n2z * hz) / nm2
    b1x = -(n1x * e1x + n1y * e1y + n1z * e1z) / nm1
    b1y = -(n1x * e2x + n1y * e2y + n1z * e2z) / nm1
    b2x = -(n2x * e1x + n2y * e1y + n2z * e1z) / nm2
    b2y = -(n2x * e2x + n2y * e2y + n2z * e2z) / nm2
    # gap z1 - z2 (m oriented from 2 to 1) below r1 + r2: G.X < kappa
    gx = b1x - b2x
    gy = b1y - b2y
    kappa = r1 + r2 - (al1 - al2)
    area, xc, yc = _region_centroid(x1, y1, R1, -x1, -y1, R2, gx, gy, kappa)
    if area <= 0.0:
        return area, 0.0, 0.0, 0.0
    zc = 0.5 * (al1 + b1x * xc + b1y * yc + al2 + b2x * xc + b2y * yc) + 0.5 * (r2 - r1)
    ox = 0.5 * (c1x + c2x)
    oy = 0.5 * (c1y + c2y)
    oz = 0.5 * (c1z + c2z)
    fpx = ox + xc * e1x + yc * e2x + zc * mx
    fpy = oy + xc * e1y + yc * e2y + zc * my
    fpz = oz + xc * e1z + yc * e2z + zc * mz
    return area, fpx, fpy, fpz


@numba.njit(cache=True, inline="always")
def _face_contact(
    c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2,
    delta, rnx, rny, rnz, rpx, rpy, rpz, mx, my, mz, wt,
):  # fmt: skip
    """The face-type contact, blended with the rim-type one (normal rn, point rp).

    ``m``: the mean normal (unoriented); ``wt``: the tilt weight of the face-type
    treatment (<= 0: none, >= 1: full). Returns the tuple of
    :func:`contact_geometry_scalar`: rim-type where the projections' lens or the region
    is empty.
    """
    dcx = c1x - c2x
    dcy = c1y - c2y
    dcz = c1z - c2z
    # face-type: region of the projections' lens where the core gap is below r1 + r2
    sc = dcx * mx + dcy * my + dcz * mz
    lx = dcx - sc * mx
    ly = dcy - sc * my
    lz = dcz - sc * mz
    ell = math.sqrt(lx * lx + ly * ly + lz * lz)
    if ell >= R1 + R2 or wt <= 0.0:
        return delta, rnx, rny, rnz, rpx, rpy, rpz, KIND_RIM, 0.0
    if wt < 1.0:
        wt = wt * wt * (3.0 - 2.0 * wt)
    else:
        wt = 1.0
    # orientation of m from body 2 to body 1
    pm = rnx * mx + rny * my + rnz * mz
    if pm > 1e-12:
        so = 1.0
    elif pm < -1e-12:
        so = -1.0
    else:
        so = -1.0 if sc < 0.0 else 1.0
    mx *= so
    my *= so
    mz *= so
    # basis (e1, e2) of the mean plane, e1 along the lateral centre offset
    e1x, e1y, e1z, e2x, e2y, e2z = _mean_plane_basis(mx, my, mz, lx, ly, lz, ell, R1 + R2)
    area, fpx, fpy, fpz = _face_centroid(
        c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2,
        mx, my, mz, e1x, e1y, e1z, e2x, e2y, e2z,
    )  # fmt: skip
    if area <= 0.0:
        return delta, rnx, rny, rnz, rpx, rpy, rpz, KIND_RIM, 0.0
    a0 = _BLEND_AREA_FACTOR * (r1 + r2) * (r1 + r2)
    if area >= a0 and wt >= 1.0:
        return delta, mx, my, mz, fpx, fpy, fpz, KIND_FACE, area
    t = min(area / a0, 1.0)
    w = t * t * (3.0 - 2.0 * t) * wt
    nx = w * mx + (1.0 - w) * rnx
    ny = w * my + (1.0 - w) * rny
    nz = w * mz + (1.0 - w) * rnz
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    return (
        delta,
        nx / nn,
        ny / nn,
        nz / nn,
        w * fpx + (1.0 - w) * rpx,
        w * fpy + (1.0 - w) * rpy,
        w * fpz + (1.0 - w) * rpz,
        KIND_FACE,
        area,
    )


@numba.njit(cache=True, inline="always")
def contact_geometry_warm(
    c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2, wh, wox, woy, woz
):  # fmt: skip
    """:func:`contact_geometry_scalar` warm-started from last step's closest pair.

    ``wh``, ``wo``: the warm start, as :func:`_closest_warm` takes and returns it (``wh = 0``:
    none, then this is :func:`contact_geometry_scalar` bitwise). Returns the tuple of
    :func:`contact_geometry_scalar` followed by the warm start of the next step (``half``,
    ``o`` (3 scalars) [m]).
    """
    crx = n1y * n2z - n1z * n2y
    cry = n1z * n2x - n1x * n2z
    crz = n1x * n2y - n1y * n2x
    if math.sqrt(crx * crx + cry * cry + crz * crz) <= _PARALLEL_SIN:  # as in _closest
        # Parallel disks side by side (level floes at their rims, the common case): the
        # closed form gives the rim-type contact directly.
        found, delta, rnx, rny, rnz, rpx, rpy, rpz = _parallel_rim(
            c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2
        )
        if found:
            return delta, rnx, rny, rnz, rpx, rpy, rpz, KIND_RIM, 0.0, 0, 0.0, 0.0, 0.0
    d, p1x, p1y, p1z, p2x, p2y, p2z, inter, half, ox, oy, oz = _closest_warm(
        c1x, c1y, c1z, n1x, n1y, n1z, R1, c2x, c2y, c2z, n2x, n2y, n2z, R2, wh, wox, woy, woz
    )
    delta = r1 + r2 - d
    dcx = c1x - c2x
    dcy = c1y - c2y
    dcz = c1z - c2z
    if inter:
        nx, ny, nz = _intersect_normal(
            n1x, n1y, n1z, n2x, n2y, n2z, dcx, dcy, dcz, R1 + R2 + r1 + r2
        )
        h = 0.5 * (r2 - r1)
        px, py, pz = p1x + h * nx, p1y + h * ny, p1z + h * nz
        return delta, nx, ny, nz, px, py, pz, KIND_INTERSECT, 0.0, 0, 0.0, 0.0, 0.0

    # exact (rim-type) normal and point
    ddx = p1x - p2x
    ddy = p1y - p2y
    ddz = p1z - p2z
    dn = math.sqrt(ddx * ddx + ddy * ddy + ddz * ddz)
    cs = n1x * n2x + n1y * n2y + n1z * n2z
    # face-type treatment fades out between relative tilts of 30 and 60 degrees
    wt = (abs(cs) - _FACE_COS_OFF) / (_FACE_COS_FULL - _FACE_COS_OFF)
    if dn > 0.0:
        # Rim-type unless the lateral centre offset in the mean plane, ell, is below R1 + R2
        # (tested without normalising the mean normal m = mu / |mu|: ell^2 |mu|^2 = |dc|^2
        # |mu|^2 - (dc . mu)^2), so floes side by side skip the mean normal altogether.
        sg = 1.0 if cs >= 0.0 else -1.0
        mux = n1x + sg * n2x
        muy = n1y + sg * n2y
        muz = n1z + sg * n2z
        mm = mux * mux + muy * muy + muz * muz
        scu = dcx * mux + dcy * muy + dcz * muz
        dd2 = dcx * dcx + dcy * dcy + dcz * dcz
        if wt <= 0.0 or dd2 * mm - scu * scu >= (R1 + R2) * (R1 + R2) * mm:
            rnx, rny, rnz = ddx / dn, ddy / dn, ddz / dn
            hr = r2 - 0.5 * delta
            return (
                delta,
                rnx,
                rny,
                rnz,
                p2x + hr * rnx,
                p2y + hr * rny,
                p2z + hr * rnz,
                KIND_RIM,
                0.0,
                half,
                ox,
                oy,
                oz,
            )
    mx, my, mz = _mean_normal(n1x, n1y, n1z, n2x, n2y, n2z, cs)
    if dn > 0.0:
        rnx, rny, rnz = ddx / dn, ddy / dn, ddz / dn
    else:  # d underflowed: use the mean normal oriented by the centre offset
        so = -1.0 if dcx * mx + dcy * my + dcz * mz < 0.0 else 1.0
        rnx, rny, rnz = so * mx, so * my, so * mz
    hr = r2 - 0.5 * delta
    dl, fnx, fny, fnz, fpx, fpy, fpz, kind, area = _face_contact(
        c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2,
        delta, rnx, rny, rnz, p2x + hr * rnx, p2y + hr * rny, p2z + hr * rnz, mx, my, mz, wt,
    )  # fmt: skip
    return dl, fnx, fny, fnz, fpx, fpy, fpz, kind, area, half, ox, oy, oz


@numba.njit(cache=True)  # called: its callers inline none of the pair's path (compile time)
def contact_geometry_scalar(
    c1x: float,
    c1y: float,
    c1z: float,
    n1x: float,
    n1y: float,
    n1z: float,
    R1: float,
    r1: float,
    c2x: float,
    c2y: float,
    c2z: float,
    n2x: float,
    n2y: float,
    n2z: float,
    R2: float,
    r2: float,
) -> tuple[float, float, float, float, float, float, float, int, float]:
    """Scalar core of :func:`contact_geometry` (arguments as there, one scalar per component).

    Hot loops call this form: it takes and returns scalars only, so no array views (each a
    reference-count round trip in numba) are made per pair.

    Returns:
        (delta [m], normal (3 scalars), point (3 scalars) [m], kind, face-region area [m^2]).
    """
    return contact_geometry_warm(
        c1x, c1y, c1z, n1x, n1y, n1z, R1, r1, c2x, c2y, c2z, n2x, n2y, n2z, R2, r2, 0, 0.0, 0.0, 0.0
    )[:9]


@numba.njit(cache=True, inline="always")
def core_distance_lower_bound_scalar(
    c1x: float,
    c1y: float,
    c1z: float,
    n1x: float,
    n1y: float,
    n1z: float,
    R1: float,
    c2x: float,
    c2y: float,
    c2z: float,
    n2x: float,
    n2y: float,
    n2z: float,
    R2: float,
) -> float:
    """Scalar form of :func:`core_distance_lower_bound` (one scalar per component) [m]."""
    dx = c1x - c2x
    dy = c1y - c2y
    dz = c1z - c2z
    a = dx * n2x + dy * n2y + dz * n2z
    lx = dx - a * n2x
    ly = dy - a * n2y
    lz = dz - a * n2z
    rho = math.sqrt(lx * lx + ly * ly + lz * lz)
    cx = n1y * n2z - n1z * n2y
    cy = n1z * n2x - n1x * n2z
    cz = n1x * n2y - n1y * n2x
    lean = R1 * math.sqrt(cx * cx + cy * cy + cz * cz)
    gl = max(0.0, rho - R1 - R2)
    ga = max(0.0, abs(a) - lean)
    return math.sqrt(gl * gl + ga * ga)


@numba.njit(cache=True)
def core_distance_lower_bound(
    c1: np.ndarray, n1: np.ndarray, R1: float, c2: np.ndarray, n2: np.ndarray, R2: float
) -> float:
    """A cheap lower bound of the distance between two disk cores [m].

    In the frame of disk 2, any p in core 1 and q in core 2 have a lateral separation of at
    least rho - R1 - R2 (rho the lateral distance of the centres; projection shortens) and an
    axial one of at least |a| - R1 |n1 x n2| (a the axial offset of c1; core 1 leans out of
    its plane by at most R1 sin(tilt)). Exact for parallel disks side by side; used to skip
    the exact kernel for pairs that cannot touch.

    Args:
        c1, n1, R1: centre (3,) [m], unit normal (3,), radius [m] of core 1.
        c2, n2, R2: the same of core 2.
    """
    return core_distance_lower_bound_scalar(
        c1[0], c1[1], c1[2], n1[0], n1[1], n1[2], R1, c2[0], c2[1], c2[2], n2[0], n2[1], n2[2], R2
    )


@numba.njit(cache=True)
def contact_geometry_into(
    c1: np.ndarray,
    n1: np.ndarray,
    R1: float,
    r1: float,
    c2: np.ndarray,
    n2: np.ndarray,
    R2: float,
    r2: float,
    normal: np.ndarray,
    point: np.ndarray,
) -> tuple[float, int]:
    """:func:`contact_geometry` writing the normal and point into (3,) arrays (no allocation).

    Returns:
        (delta [m], kind); ``normal`` and ``point`` are overwritten.
    """
    delta, nx, ny, nz, px, py, pz, kind, _ = contact_geometry_scalar(
        c1[0], c1[1], c1[2], n1[0], n1[1], n1[2], R1, r1,
        c2[0], c2[1], c2[2], n2[0], n2[1], n2[2], R2, r2,
    )  # fmt: skip
    normal[0] = nx
    normal[1] = ny
    normal[2] = nz
    point[0] = px
    point[1] = py
    point[2] = pz
    return delta, kind


@numba.njit(cache=True)
def contact_geometry(
    c1: np.ndarray,
    n1: np.ndarray,
    R1: float,
    r1: float,
    c2: np.ndarray,
    n2: np.ndarray,
    R2: float,
    r2: float,
) -> tuple[float, np.ndarray, np.ndarray, int]:
    """Overlap, normal and contact point of two dilated disks.

    Args:
        c1: centre of floe 1, shape (3,) [m].
        n1: unit normal of floe 1, shape (3,) [-].
        R1: core radius of floe 1 [m].
        r1: dilation radius of floe 1 (half thickness) [m].
        c2: centre of floe 2, shape (3,) [m].
        n2: unit normal of floe 2, shape (3,) [-].
        R2: core radius of floe 2 [m].
        r2: dilation radius of floe 2 [m].

    Returns:
        (delta, normal, point, kind): the overlap ``delta = r1 + r2 - d`` [m] (contact when
        > 0), the unit normal from body 2 to body 1, shape (3,) [-], the contact point, shape
        (3,) [m], and the kind: 0 rim-type, 1 face-type, 2 cores intersecting (see the module
        docstring for each).
    """
    normal = np.empty(3)
    point = np.empty(3)
    delta, kind = contact_geometry_into(c1, n1, R1, r1, c2, n2, R2, r2, normal, point)
    return delta, normal, point, kind


@numba.njit(cache=True)
def face_region(
    c1: np.ndarray,
    n1: np.ndarray,
    R1: float,
    r1: float,
    c2: np.ndarray,
    n2: np.ndarray,
    R2: float,
    r2: float,
) -> float:
    """Area of the face-contact region in the mean plane [m^2] (0 when rim-type or crossing).

    Same arguments as :func:`contact_geometry`; for diagnostics and tests.
    """
    return contact_geometry_scalar(
        c1[0], c1[1], c1[2], n1[0], n1[1], n1[2], R1, r1,
        c2[0], c2[1], c2[2], n2[0], n2[1], n2[2], R2, r2,
    )[8]  # fmt: skip
