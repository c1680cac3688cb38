"""Contact forces between floes and between floes and the hull (Ji et al. 2013, eqs. 1-3).

Law, per contact with overlap delta = r_i + r_j - d (d the distance of the two cores), unit
normal n (from body j to body i) and relative velocity v = v_i - v_j at the contact point:

    F_n = max(0, K_n delta - C_n v.n),              C_n = 2 zeta sqrt(m_eff K_n)     (eq. 2)
    F_t = F_t,old* - K_t dt v_t,  |F_t| <= mu F_n                                   (eq. 3)

m_eff is the reduced rigid-body mass (m_i m_j / (m_i + m_j) between floes, m_i against the
hull); added mass is not included, so zeta is the damping ratio of the contact oscillator
in vacuo. F_t,old* is the stored tangential force rotated into the current tangent plane
(its normal component removed, its length kept). There is no tension and no tangential
damping. Forces act at the contact point; torques are taken about each body's centre.

Contact histories: floe-floe pairs live in (i, j)-sorted lists, matched to the previous
step's list by a merge; a pair that separates drops its history. Beside its tangential
force a pair keeps the warm start of its contact geometry (``ContactList.warm``: last
step's closest rim point, :func:`sim.contact.geometry.contact_geometry_warm`). A floe
touching several overlapping hull disks gets ONE combined contact with the hull: depth the
largest overlap, normal and point the overlap-weighted means, one tangential history per
floe. The weights go to zero as a disk's overlap does, so the force stays continuous
across the seams.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..step.state import Buffers, ContactList, FloeProps, Floes, Hull, StepParams
from .broadphase import min_image
from .geometry import (
    contact_geometry_scalar,
    contact_geometry_warm,
    core_distance_lower_bound_scalar,
)

STATUS_OK = 0
STATUS_OVERFLOW = 1
STATUS_NONFINITE = 2
STATUS_INTERPENETRATION = 3
STATUS_ENERGY = 4
STATUS_CELL_OVERFLOW = 5  # the neighbour list's cell entries (sim.step.state.Buffers.nl_floes)
STATUS_HULL_OVERFLOW = 6  # the floe-hull list (sim.step.state.Buffers.hp_floes)
STATUS_CONTACT_OVERFLOW = 7  # the hull contacts' record (sim.step.state.Buffers.hc_force)


@njit(cache=True, inline="always")
def contact_force_scalar(
    delta: float,
    nx: float,
    ny: float,
    nz: float,
    vx: float,
    vy: float,
    vz: float,
    ox: float,
    oy: float,
    oz: float,
    kn: float,
    kt: float,
    mu: float,
    c_n: float,
    dt: float,
) -> tuple[float, float, float, float, float, float]:
    """Scalar core of :func:`contact_force_into` (one scalar per vector component).

    Hot loops call this form: scalars in and out, no array views per contact.

    Args:
        delta: overlap [m] (> 0).
        nx, ny, nz: unit normal from body 2 to body 1.
        vx, vy, vz: velocity of body 1 minus body 2 at the contact point [m/s].
        ox, oy, oz: tangential force of the previous step [N] (zeros for a new contact).
        kn, kt, mu, c_n, dt: stiffnesses [N/m], friction, damping [N s/m], time step [s].

    Returns:
        (force on body 1 (3 scalars) [N], new tangential force (3 scalars) [N]).
    """
    vn = vx * nx + vy * ny + vz * nz
    fn = kn * delta - c_n * vn
    if fn < 0.0:
        fn = 0.0
    # rotate the stored spring into the current tangent plane, keeping its length
    fo = ox * nx + oy * ny + oz * nz
    tx = ox - fo * nx
    ty = oy - fo * ny
    tz = oz - fo * nz
    old2 = ox**2 + oy**2 + oz**2
    new2 = tx * tx + ty * ty + tz * tz
    if new2 > 0.0:
        s = np.sqrt(old2 / new2)
        tx *= s
        ty *= s
        tz *= s
    ftx = tx - kt * dt * (vx - vn * nx)
    fty = ty - kt * dt * (vy - vn * ny)
    ftz = tz - kt * dt * (vz - vn * nz)
    cap = mu * fn
    mag = np.sqrt(ftx**2 + fty**2 + ftz**2)
    if mag > cap:
        s = cap / mag if mag > 0.0 else 0.0
        ftx *= s
        fty *= s
        ftz *= s
    return fn * nx + ftx, fn * ny + fty, fn * nz + ftz, ftx, fty, ftz


@njit(cache=True)
def contact_force_into(
    delta: float,
    normal: np.ndarray,
    v_rel: np.ndarray,
    ft_old: np.ndarray,
    kn: float,
    kt: float,
    mu: float,
    c_n: float,
    dt: float,
    f: np.ndarray,
    ft: np.ndarray,
) -> None:
    """Spring-dashpot normal force and Coulomb-capped incremental tangential force.

    Allocation-free: writes the results into ``f`` and ``ft`` (``ft`` may be ``ft_old``).

    Args:
        delta: overlap [m] (> 0).
        normal: (3,) unit normal from body 2 to body 1.
        v_rel: (3,) velocity of body 1 minus body 2 at the contact point [m/s].
        ft_old: (3,) tangential force of the previous step [N] (zeros for a new contact).
        kn, kt: normal and tangential stiffness [N/m].
        mu: Coulomb friction coefficient.
        c_n: normal damping coefficient [N s/m].
        dt: time step [s].
        f: (3,) output, force on body 1 [N].
        ft: (3,) output, new tangential force [N].
    """
    f[0], f[1], f[2], ft[0], ft[1], ft[2] = contact_force_scalar(
        delta, normal[0], normal[1], normal[2], v_rel[0], v_rel[1], v_rel[2],
        ft_old[0], ft_old[1], ft_old[2], kn, kt, mu, c_n, dt,
    )  # fmt: skip


@njit(cache=True)
def contact_force(
    delta: float,
    normal: np.ndarray,
    v_rel: np.ndarray,
    ft_old: np.ndarray,
    kn: float,
    kt: float,
    mu: float,
    c_n: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`contact_force_into` returning (force on body 1 (3,) [N], new F_t (3,) [N])."""
    f = np.empty(3)
    ft = np.empty(3)
    contact_force_into(delta, normal, v_rel, ft_old, kn, kt, mu, c_n, dt, f, ft)
    return f, ft


@njit(cache=True, inline="always")
def _relative_velocity(
    v1: np.ndarray,
    w1: np.ndarray,
    i1: int,
    a1x: float,
    a1y: float,
    a1z: float,
    v2: np.ndarray,
    w2: np.ndarray,
    i2: int,
    a2x: float,
    a2y: float,
    a2z: float,
) -> tuple[float, float, float]:
    """Relative velocity at a contact, (v1 + w1 x arm1) - (v2 + w2 x arm2) [m/s].

    Body k's velocity and angular velocity are rows ``ik`` of ``vk`` and ``wk`` (indexed in
    place: no row views); the arms are given as scalars [m].
    """
    rx = (v1[i1, 0] + w1[i1, 1] * a1z - w1[i1, 2] * a1y) - (
        v2[i2, 0] + w2[i2, 1] * a2z - w2[i2, 2] * a2y
    )
    ry = (v1[i1, 1] + w1[i1, 2] * a1x - w1[i1, 0] * a1z) - (
        v2[i2, 1] + w2[i2, 2] * a2x - w2[i2, 0] * a2z
    )
    rz = (v1[i1, 2] + w1[i1, 0] * a1y - w1[i1, 1] * a1x) - (
        v2[i2, 2] + w2[i2, 0] * a2y - w2[i2, 1] * a2x
    )
    return rx, ry, rz


@njit(cache=True, inline="always")
def _add_cross(
    out: np.ndarray, k: int, ax: float, ay: float, az: float, fx: float, fy: float, fz: float,
    sign: float,
) -> None:  # fmt: skip
    """out[k] += sign * arm x f (arm and f as scalars)."""
    out[k, 0] += sign * (ay * fz - az * fy)
    out[k, 1] += sign * (az * fx - ax * fz)
    out[k, 2] += sign * (ax * fy - ay * fx)


PAIR_APART = 0
PAIR_CONTACT = 1
PAIR_INTERPENETRATING = 2
# per-pair record of pass 1: force on i (3) [N], torque on i (3), torque on j (3) [N m]
# (signs applied), new tangential force (3) [N], warm start of the next step's geometry (4:
# the circle holding the closest rim point, 1 or 2 (0: none), that point relative to its
# centre [m]; sim.contact.geometry.contact_geometry_warm)
PAIR_RECORD = 16
COL_WARM = 12


@njit(cache=True)
def pair_span(
    k0: int,
    k1: int,
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    prm: StepParams,
    prev: ContactList,
) -> None:
    """Pass 1 of the floe-floe contacts: geometry and force of candidate pairs k0 .. k1 - 1.

    Each pair on its own (no accumulation): ``buf.par_code[k]`` PAIR_APART, PAIR_CONTACT or
    PAIR_INTERPENETRATING, ``buf.par_delta[k]`` its overlap [m], ``buf.par_record[k]``
    (PAIR_RECORD) its force and torques (contacts only). Pairs whose bounding spheres
    (R + r) do not overlap are apart at once: the pairs the neighbour list holds within its
    skin cost only this test, the others see exactly the arithmetic of a list rebuilt every
    step. Scalars throughout: a row view (pos[i], ...) costs a reference-count round trip.
    Arguments as :func:`floe_floe_contacts`.
    """
    pos, vel, omega = floes.pos, floes.vel, floes.omega
    core_radius, dil_radius = props.core_radius, props.dil_radius
    outer_radius, mass = props.outer_radius, props.mass
    normals, pair_i, pair_j = buf.normals, buf.pair_i, buf.pair_j
    code, delta_out, record = buf.par_code, buf.par_delta, buf.par_record
    prev_i, prev_j, prev_ft, prev_warm = prev.i, prev.j, prev.ft, prev.warm
    n_prev = buf.n_prev[0]
    length, width = prm.length, prm.width
    kn, kt, mu, zeta, dt = prm.kn, prm.kt, prm.mu, prm.zeta, prm.dt
    # the merge pointer into the previous (sorted) contact list, found for k0
    p = 0
    if k0 < k1:
        i0 = pair_i[k0]
        j0 = pair_j[k0]
        lo = 0
        hi = n_prev
        while lo < hi:
            mid = (lo + hi) // 2
            if prev_i[mid] < i0 or (prev_i[mid] == i0 and prev_j[mid] < j0):
                lo = mid + 1
            else:
                hi = mid
        p = lo
    for k in range(k0, k1):
        i = pair_i[k]
        j = pair_j[k]
        code[k] = PAIR_APART
        c1x = pos[i, 0]
        c1y = pos[i, 1]
        c1z = pos[i, 2]
        dx = min_image(pos[j, 0] - c1x, length)
        dy = min_image(pos[j, 1] - c1y, width)
        c2z = pos[j, 2]
        dz = c2z - c1z
        rr = outer_radius[i] + outer_radius[j]
        # advance the merge pointer over the previous (sorted) contact list
        while p < n_prev and (prev_i[p] < i or (prev_i[p] == i and prev_j[p] < j)):
            p += 1
        if dx * dx + dy * dy + dz * dz >= rr * rr:  # the broad phase's own test
            continue
        touching = p < n_prev and prev_i[p] == i and prev_j[p] == j
        c2x = c1x + dx
        c2y = c1y + dy
        n1x = normals[i, 0]
        n1y = normals[i, 1]
        n1z = normals[i, 2]
        n2x = normals[j, 0]
        n2y = normals[j, 1]
        n2z = normals[j, 2]
        rsum = dil_radius[i] + dil_radius[j]
        # the cheap bound rejects pairs that cannot touch; pairs in contact last step
        # almost always still are, so they go straight to the exact geometry
        if not touching and core_distance_lower_bound_scalar(
            c1x, c1y, c1z, n1x, n1y, n1z, core_radius[i],
            c2x, c2y, c2z, n2x, n2y, n2z, core_radius[j],
        ) >= rsum:  # fmt: skip
            continue
        # a pair in contact last step starts from last step's closest rim point
        wh = 0
        wox = woy = woz = 0.0
        if touching:
            wh = int(prev_warm[p, 0])
            wox = prev_warm[p, 1]
            woy = prev_warm[p, 2]
            woz = prev_warm[p, 3]
        delta, nx, ny, nz, px, py, pz, kind, _, half, ox, oy, oz = contact_geometry_warm(
            c1x, c1y, c1z, n1x, n1y, n1z, core_radius[i], dil_radius[i],
            c2x, c2y, c2z, n2x, n2y, n2z, core_radius[j], dil_radius[j], wh, wox, woy, woz,
        )  # fmt: skip
        delta_out[k] = delta
        if kind == 2 or delta >= rsum:
            code[k] = PAIR_INTERPENETRATING
            continue
        if delta <= 0.0:
            continue
        ox = oy = oz = 0.0
        if touching:
            ox = prev_ft[p, 0]
            oy = prev_ft[p, 1]
            oz = prev_ft[p, 2]
        a1x = px - c1x
        a1y = py - c1y
        a1z = pz - c1z
        a2x = px - c2x
        a2y = py - c2y
        a2z = pz - c2z
        vx, vy, vz = _relative_velocity(vel, omega, i, a1x, a1y, a1z, vel, omega, j, a2x, a2y, a2z)
        m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
        c_n = 2.0 * zeta * np.sqrt(m_eff * kn)
        fx, fy, fz, tx, ty, tz = contact_force_scalar(
            delta, nx, ny, nz, vx, vy, vz, ox, oy, oz, kn, kt, mu, c_n, dt
        )
        code[k] = PAIR_CONTACT
        record[k, 0] = fx
        record[k, 1] = fy
        record[k, 2] = fz
        # arm x f with the sign of the body (+ on i, - on j), as summed into the torques
        record[k, 3] = 1.0 * (a1y * fz - a1z * fy)
        record[k, 4] = 1.0 * (a1z * fx - a1x * fz)
        record[k, 5] = 1.0 * (a1x * fy - a1y * fx)
        record[k, 6] = -1.0 * (a2y * fz - a2z * fy)
        record[k, 7] = -1.0 * (a2z * fx - a2x * fz)
        record[k, 8] = -1.0 * (a2x * fy - a2y * fx)
        record[k, 9] = tx
        record[k, 10] = ty
        record[k, 11] = tz
        record[k, COL_WARM] = half
        record[k, COL_WARM + 1] = ox
        record[k, COL_WARM + 2] = oy
        record[k, COL_WARM + 3] = oz


@njit(cache=True)
def compact_pairs(
    props: FloeProps,
    buf: Buffers,
    n_pairs: int,
    new: ContactList,
    stats: np.ndarray,
) -> tuple[int, int, int]:
    """The contact list ``new`` and the overlap maxima of pass 1, in list order.

    Returns:
        (number of contacts, status, offending floe or -1), as :func:`floe_floe_contacts`.
    """
    pair_i, pair_j, dil_radius = buf.pair_i, buf.pair_j, props.dil_radius
    code, delta, record = buf.par_code, buf.par_delta, buf.par_record
    new_i, new_j, new_ft, new_warm = new.i, new.j, new.ft, new.warm
    n_new = 0
    for k in range(n_pairs):
        c = code[k]
        if c == PAIR_APART:
            continue
        i = pair_i[k]
        if c == PAIR_INTERPENETRATING:
            return n_new, STATUS_INTERPENETRATION, i
        j = pair_j[k]
        d = delta[k]
        rsum = dil_radius[i] + dil_radius[j]
        if d > stats[0]:
            stats[0] = d
        if d / rsum > stats[1]:
            stats[1] = d / rsum
        new_ft[n_new, 0] = record[k, 9]
        new_ft[n_new, 1] = record[k, 10]
        new_ft[n_new, 2] = record[k, 11]
        for a in range(4):
            new_warm[n_new, a] = record[k, COL_WARM + a]
        new_i[n_new] = i
        new_j[n_new] = j
        n_new += 1
    return n_new, STATUS_OK, -1


@njit(cache=True)
def gather_span(x0: int, x1: int, buf: Buffers) -> None:
    """Pass 2: add the pair forces and torques of floes x0 .. x1 - 1, each in list order.

    Floe x gets first the pairs (i, x), i < x, by increasing i, then the pairs (x, j) by
    increasing j: the order in which a loop over the (i, j)-sorted list adds them, so the
    sums are bitwise those of that loop, however the floes are shared out. Reads pass 1's
    ``buf.par_code``, ``buf.par_record`` and the list's index by floe ``buf.par_i_start``,
    ``buf.par_j_start``, ``buf.par_j_pairs`` (:func:`sim.contact.broadphase.index_pairs`);
    adds into ``buf.force``, ``buf.torque``.
    """
    code, record, force, torque = buf.par_code, buf.par_record, buf.force, buf.torque
    i_start, j_start, j_pairs = buf.par_i_start, buf.par_j_start, buf.par_j_pairs
    for x in range(x0, x1):
        f0 = force[x, 0]
        f1 = force[x, 1]
        f2 = force[x, 2]
        t0 = torque[x, 0]
        t1 = torque[x, 1]
        t2 = torque[x, 2]
        for q in range(j_start[x], j_start[x + 1]):  # pairs (i, x), increasing i
            k = j_pairs[q]
            if code[k] == PAIR_CONTACT:
                f0 -= record[k, 0]
                f1 -= record[k, 1]
                f2 -= record[k, 2]
                t0 += record[k, 6]
                t1 += record[k, 7]
                t2 += record[k, 8]
        for k in range(i_start[x], i_start[x + 1]):  # pairs (x, j), increasing j
            if code[k] == PAIR_CONTACT:
                f0 += record[k, 0]
                f1 += record[k, 1]
                f2 += record[k, 2]
                t0 += record[k, 3]
                t1 += record[k, 4]
                t2 += record[k, 5]
        force[x, 0] = f0
        force[x, 1] = f1
        force[x, 2] = f2
        torque[x, 0] = t0
        torque[x, 1] = t1
        torque[x, 2] = t2


@njit(cache=True)
def floe_floe_contacts(
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    prm: StepParams,
    n_pairs: int,
    prev: ContactList,
    new: ContactList,
    stats: np.ndarray,
) -> tuple[int, int, int]:
    """Narrow phase and forces of all candidate floe pairs; accumulates into force/torque.

    Three passes (:func:`pair_span`, :func:`compact_pairs`, :func:`gather_span`); the sums
    are those of one loop over the sorted list adding each pair's force to both floes.

    Args:
        floes: the floe state (centres [m], velocities [m/s], world angular velocities
            [rad/s]).
        props: floe constants (R, r, R + r [m], m [kg]).
        buf: reads ``normals`` (n, 3) core normals, the candidate pairs ``pair_i``,
            ``pair_j`` (a superset of the pairs whose bounding spheres overlap, sorted by
            (i, j)), their index by floe ``par_i_start``, ``par_j_start``, ``par_j_pairs``
            (:func:`sim.contact.broadphase.index_pairs`) and ``n_prev[0]``, the length of
            ``prev``; scratch ``par_code``, ``par_delta``, ``par_record``; adds into the (n,
            3) accumulators ``force`` [N] and ``torque`` [N m].
        prm: periodic domain ``length``, ``width`` [m], contact law ``kn``, ``kt``, ``mu``,
            ``zeta`` and time step ``dt``.
        n_pairs: candidate pairs in ``buf.pair_i``, ``buf.pair_j``.
        prev: last step's contacts, tangential forces [N] and warm starts of the contact
            geometry (``buf.n_prev[0]`` of them).
        new: output, this step's contacts (capacity >= n_pairs); not ``prev``'s arrays.
        stats: (4,) running [max overlap [m], max overlap / (r_i + r_j), -, -].

    Returns:
        (number of contacts, status, index of the offending floe or -1).
    """
    pair_span(0, n_pairs, floes, props, buf, prm, prev)
    n_new, status, bad = compact_pairs(props, buf, n_pairs, new, stats)
    if status == STATUS_OK:
        gather_span(0, floes.pos.shape[0], buf)
    return n_new, status, bad


@njit(cache=True)
def sort_indices(a: np.ndarray, n: int) -> None:
    """Sort ``a[:n]`` (int64) ascending in place.

    Insertion sort up to 64 entries (the floes touching a hull in a step: no allocation,
    which numba's ``sort`` makes, 4 per call), the library sort above.
    """
    if n > 64:
        a[:n].sort()
        return
    for k in range(1, n):
        v = a[k]
        m = k - 1
        while m >= 0 and a[m] > v:
            a[m + 1] = a[m]
            m -= 1
        a[m + 1] = v


# the parts of floe_hull_contacts are inlined into it: a call would pay for each array of
# its structure arguments (~60), ~1 us per step
@njit(cache=True, inline="always")
def _hull_overlaps(
    floes: Floes, props: FloeProps, buf: Buffers, hull: Hull, prm: StepParams, distribute: bool
) -> tuple[int, int, int]:
    """The floe-hull overlaps, summed per floe into the scratch of :func:`floe_hull_contacts`.

    Per touching floe: ``buf.work_w`` the sum of its overlaps [m], ``buf.work_d`` the
    largest [m], ``buf.work_n`` and ``buf.work_p`` the overlap-weighted sums of the normals
    and of the contact points relative to the floe centre [m^2]; ``buf.touched`` lists the
    floes in the order found. With ``distribute`` (after :func:`_hull_forces` has left each
    touching floe's force per metre of overlap in ``buf.work_n``) the same overlaps share
    the floes' forces out over the disks instead: ``hull.disk_force[h] -= delta_ih g_i``.

    Returns:
        (number of floes touching the hull, status, offending floe index or -1).
    """
    pos, normals = floes.pos, buf.normals
    core_radius, dil_radius, outer_radius = props.core_radius, props.dil_radius, props.outer_radius
    hp_start, hp_floes, touched = buf.hp_start, buf.hp_floes, buf.touched
    work_w, work_n, work_p, work_d = buf.work_w, buf.work_n, buf.work_p, buf.work_d
    hull_c, hull_n, hull_core, hull_dil = hull.world_c, hull.world_n, hull.core, hull.dil
    hull_ref = hull.ref
    length, width = prm.length, prm.width
    n_touch = 0
    # scalars in the candidate loop: a row view costs a reference-count round trip
    for h in range(hull_c.shape[0]):
        chx = hull_c[h, 0]
        chy = hull_c[h, 1]
        chz = hull_c[h, 2]
        hnx = hull_n[h, 0]
        hny = hull_n[h, 1]
        hnz = hull_n[h, 2]
        for k in range(hp_start[h], hp_start[h + 1]):
            i = hp_floes[k]
            # the floe's image nearest the hull's reference point
            cfx = hull_ref[0] + min_image(pos[i, 0] - hull_ref[0], length)
            cfy = hull_ref[1] + min_image(pos[i, 1] - hull_ref[1], width)
            cfz = pos[i, 2]
            dx = cfx - chx
            dy = cfy - chy
            dz = cfz - chz
            rr = outer_radius[i] + hull_core[h] + hull_dil[h]
            if dx * dx + dy * dy + dz * dz >= rr * rr:
                continue
            n1x = normals[i, 0]
            n1y = normals[i, 1]
            n1z = normals[i, 2]
            lb = core_distance_lower_bound_scalar(
                cfx, cfy, cfz, n1x, n1y, n1z, core_radius[i],
                chx, chy, chz, hnx, hny, hnz, hull_core[h],
            )  # fmt: skip
            if lb >= dil_radius[i] + hull_dil[h]:
                continue
            delta, nx, ny, nz, px, py, pz, kind, _ = contact_geometry_scalar(
                cfx, cfy, cfz, n1x, n1y, n1z, core_radius[i], dil_radius[i],
                chx, chy, chz, hnx, hny, hnz, hull_core[h], hull_dil[h],
            )  # fmt: skip
            rsum = dil_radius[i] + hull_dil[h]
            if kind == 2 or delta >= rsum:
                return n_touch, STATUS_INTERPENETRATION, i
            if delta <= 0.0:
                continue
            if distribute:  # the reaction on disk h of its share of floe i's contact
                for a in range(3):
                    hull.disk_force[h, a] -= delta * work_n[i, a]
                continue
            if work_w[i] == 0.0:
                touched[n_touch] = i
                n_touch += 1
            work_w[i] += delta
            if delta > work_d[i]:
                work_d[i] = delta
                buf.hull_disk[i] = h
            work_n[i, 0] += delta * nx
            work_n[i, 1] += delta * ny
            work_n[i, 2] += delta * nz
            work_p[i, 0] += delta * (px - cfx)
            work_p[i, 1] += delta * (py - cfy)
            work_p[i, 2] += delta * (pz - cfz)
    return n_touch, STATUS_OK, -1


@njit(cache=True, inline="always")
def _hull_forces(
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    hull: Hull,
    prm: StepParams,
    n_touch: int,
    hull_load: np.ndarray,
    stats: np.ndarray,
) -> None:
    """One combined contact per touching floe (``buf.touched[:n_touch]``, sorted).

    From :func:`_hull_overlaps`' sums: depth the largest overlap, normal and point the
    overlap-weighted means; adds the force to the floe's accumulators and its reaction to
    ``hull_load``, updates ``buf.hull_ft``. Arguments as :func:`floe_hull_contacts`.
    """
    pos, vel, omega = floes.pos, floes.vel, floes.omega
    mass, tl, hull_ft = props.mass, buf.touched, buf.hull_ft
    work_w, work_n, work_p, work_d = buf.work_w, buf.work_n, buf.work_p, buf.work_d
    force, torque, hull_ref = buf.force, buf.torque, hull.ref
    length, width = prm.length, prm.width
    kn, kt, mu, zeta, dt = prm.kn, prm.kt, prm.mu_hull, prm.zeta, prm.dt
    hv = hull.vel.reshape((1, 3))
    hw = hull.omega.reshape((1, 3))
    rec_idx, rec_f = buf.hc_idx, buf.hc_force
    r0 = buf.hc_n[0]
    fits = r0 + n_touch <= rec_f.shape[0]
    for q in range(n_touch):
        i = tl[q]
        w = work_w[i]
        nn = np.sqrt(work_n[i, 0] ** 2 + work_n[i, 1] ** 2 + work_n[i, 2] ** 2)
        cfx = hull_ref[0] + min_image(pos[i, 0] - hull_ref[0], length)
        cfy = hull_ref[1] + min_image(pos[i, 1] - hull_ref[1], width)
        cfz = pos[i, 2]
        if nn > 0.0:
            nx = work_n[i, 0] / nn
            ny = work_n[i, 1] / nn
            nz = work_n[i, 2] / nn
        else:
            nx, ny, nz = 0.0, 0.0, 1.0
        afx = work_p[i, 0] / w  # contact point relative to the floe centre
        afy = work_p[i, 1] / w
        afz = work_p[i, 2] / w
        ahx = cfx + afx - hull_ref[0]  # and to the hull's reference point
        ahy = cfy + afy - hull_ref[1]
        ahz = cfz + afz - hull_ref[2]
        delta = work_d[i]
        if delta > stats[2]:
            stats[2] = delta
        vx, vy, vz = _relative_velocity(vel, omega, i, afx, afy, afz, hv, hw, 0, ahx, ahy, ahz)
        c_n = 2.0 * zeta * np.sqrt(mass[i] * kn)
        fx, fy, fz, hull_ft[i, 0], hull_ft[i, 1], hull_ft[i, 2] = contact_force_scalar(
            delta, nx, ny, nz, vx, vy, vz, hull_ft[i, 0], hull_ft[i, 1],
            hull_ft[i, 2], kn, kt, mu, c_n, dt,
        )  # fmt: skip
        if prm.disk_loads:  # the force per metre of overlap, for _hull_overlaps' sharing
            work_n[i, 0] = fx / w
            work_n[i, 1] = fy / w
            work_n[i, 2] = fz / w
        force[i, 0] += fx
        hull_load[0] -= fx
        force[i, 1] += fy
        hull_load[1] -= fy
        force[i, 2] += fz
        hull_load[2] -= fz
        _add_cross(torque, i, afx, afy, afz, fx, fy, fz, 1.0)
        hull_load[3] -= ahy * fz - ahz * fy
        hull_load[4] -= ahz * fx - ahx * fz
        hull_load[5] -= ahx * fy - ahy * fx
        if fits:  # the contact's record: its force on the hull, the terms of hull_load
            r = r0 + q
            rec_idx[r, 1] = i
            rec_idx[r, 2] = buf.hull_disk[i]
            rec_f[r, 0] = -fx
            rec_f[r, 1] = -fy
            rec_f[r, 2] = -fz
    if fits:
        buf.hc_n[0] = r0 + n_touch


@njit(cache=True, inline="always")
def _hull_history(buf: Buffers, n_touch: int) -> None:
    """Drop the histories of the floes that left the hull; the scratch back to zero.

    Only last step's list ``buf.hull_prev`` can hold a floe with a history; this step's
    touching floes ``buf.touched[:n_touch]`` become the new list.
    """
    tl, hull_ft, hull_prev = buf.touched, buf.hull_ft, buf.hull_prev
    work_w, work_n, work_p, work_d = buf.work_w, buf.work_n, buf.work_p, buf.work_d
    for q in range(n_touch):
        i = tl[q]
        work_w[i] = -1.0  # mark as touching this step
    for q in range(buf.n_hull_prev[0]):
        i = hull_prev[q]
        if work_w[i] >= 0.0:
            hull_ft[i, 0] = 0.0
            hull_ft[i, 1] = 0.0
            hull_ft[i, 2] = 0.0
    for q in range(n_touch):
        i = tl[q]
        hull_prev[q] = i
        work_w[i] = 0.0
        work_d[i] = 0.0
        for a in range(3):
            work_n[i, a] = 0.0
            work_p[i, a] = 0.0
    buf.n_hull_prev[0] = n_touch


@njit(cache=True, inline="always")
def _record_disks(hull: Hull) -> None:
    """Add this step's disk forces to the running sums and the sides' y forces to the record."""
    port = 0.0
    stbd = 0.0
    for h in range(hull.disk_force.shape[0]):
        for a in range(3):
            f = hull.disk_force[h, a]
            hull.disk_sum[h, a] += f
            hull.disk_abs_sum[h, a] += abs(f)
        if hull.disk_side[h] == 1:
            port += hull.disk_force[h, 1]
        elif hull.disk_side[h] == 2:
            stbd += hull.disk_force[h, 1]
    k = hull.side_n[0]
    if k < hull.side_rec.shape[0]:
        hull.side_rec[k, 0] = port
        hull.side_rec[k, 1] = stbd
        hull.side_n[0] = k + 1


@njit(cache=True)
def floe_hull_contacts(
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    hull: Hull,
    prm: StepParams,
    hull_load: np.ndarray,
    stats: np.ndarray,
) -> tuple[int, int, int]:
    """Combined floe-hull contacts; accumulates floe forces and the hull's reaction.

    Args:
        floes, props: the floe state and constants (see :func:`floe_floe_contacts`).
        buf: reads ``normals`` and the candidate floes of each hull disk ``hp_start``,
            ``hp_floes`` (a superset of those within reach:
            :func:`sim.contact.broadphase.hull_pairs`; each floe's overlaps are summed in
            increasing disk order, so any superset gives the same sums); updates
            ``hull_ft`` (n, 3), the per-floe tangential force history against the hull
            [N], and ``hull_prev`` (n,) int64, the floes touching the hull after the
            previous call, sorted (``n_hull_prev[0]`` of them): every floe with a non-zero
            ``hull_ft`` row must be listed (only these can lose a history, so no O(n)
            reset is needed); scratch ``work_w``, ``work_d`` (n,) and ``work_n``,
            ``work_p`` (n, 3), zero on entry and left zero, and ``touched`` (n,) int64;
            adds into the floe accumulators ``force`` [N] and ``torque`` [N m].
        hull: the hull disks' world centres ``world_c`` [m] and normals ``world_n``, their
            R and r ``core``, ``dil`` [m], the reference point ``ref`` (midship,
            centreline, z = 0) [m], its velocity ``vel`` [m/s] and angular velocity
            ``omega`` [rad/s].
        prm: periodic domain ``length``, ``width`` [m], contact law ``kn``, ``kt``,
            ``mu_hull`` (hull friction), ``zeta`` and time step ``dt``.
        hull_load: (6,) output: ice force on the hull (3,) [N] and moment (3,) [N m] about
            ``hull.ref``, world frame; with ``prm.disk_loads`` also ``hull.disk_force``
            (m, 3), each disk's share [N] (the overlap-weighted split of each floe's
            combined contact; the rows sum to the force to round-off).
            Each contact is also recorded from row ``buf.hc_n[0]`` on (then advanced by
            the contacts): ``buf.hc_idx[r, 1:]`` its floe row and the hull disk of its
            largest overlap, ``buf.hc_force[r]`` its force on the hull [N] (the force
            rows, summed in order from zero, give ``hull_load[:3]`` bitwise); nothing is
            recorded (and ``hc_n`` stays) when the contacts do not fit.
        stats: (4,) running [max overlap, max overlap / (r_i + r_j), max hull overlap, -].

    Returns:
        (number of floes touching the hull, status, offending floe index or -1).
    """
    n_touch, status, bad = _hull_overlaps(floes, props, buf, hull, prm, False)
    if status != STATUS_OK:
        return n_touch, status, bad
    # canonical order: by floe index
    sort_indices(buf.touched, np.int64(n_touch))  # typed: one specialisation
    _hull_forces(floes, props, buf, hull, prm, n_touch, hull_load, stats)
    if prm.disk_loads:
        hull.disk_force[:] = 0.0
        _hull_overlaps(floes, props, buf, hull, prm, True)
        _record_disks(hull)
    _hull_history(buf, n_touch)
    return n_touch, STATUS_OK, -1
