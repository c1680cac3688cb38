"""Threaded variants of the world step's per-floe and per-pair kernels (numba ``prange``).

Results are bitwise those of the serial kernels, for any thread count: each floe's or
pair's arithmetic is the serial kernel's own inlined body (:func:`sim.hydro._hydro_floe`,
:func:`sim.integrate._integrate_floe`, :func:`sim.contact.pair_contact`), and nothing is
summed across threads. The floe-floe forces take two passes: one writes every candidate
pair's force and torques (:func:`pair_forces_par`), a second gathers them per floe in the
serial kernel's order (:func:`gather_pair_forces_par`): for floe x, first the pairs
(i, x), i < x, by increasing i, then the pairs (x, j) by increasing j, which is the order
in which the (i, j)-sorted serial loop adds them. The pair index by second floe
(:func:`index_pairs`) is built with the neighbour list. Sums over all floes (the total
drag) and the contact-list compaction stay serial, in index order.

Separate functions from the serial kernels (numba's cache can load a stale variant when
the decorator options of one function differ). The thread count is numba's
(``NUMBA_NUM_THREADS``, ``numba.set_num_threads``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .contact import (
    PAIR_APART,
    PAIR_CONTACT,
    PAIR_INTERPENETRATING,
    STATUS_INTERPENETRATION,
    STATUS_OK,
    pair_contact,
)
from .hydro import _hydro_floe
from .integrate import _integrate_floe
from .rotation import normal_of

# per-pair record of pass 1: force on i (3) [N], torque on i (3), torque on j (3) [N m]
# (signs applied), new tangential force (3) [N]
PAIR_RECORD = 12


@njit(cache=True)
def index_pairs(
    pair_i: np.ndarray,
    pair_j: np.ndarray,
    n_pairs: int,
    n: int,
    i_start: np.ndarray,
    j_start: np.ndarray,
    j_pairs: np.ndarray,
) -> None:
    """Index an (i, j)-sorted pair list by floe (counting sort, serial).

    Args:
        pair_i, pair_j, n_pairs: the list.
        n: number of floes.
        i_start: (n + 1,) int64 output; pairs i_start[x] .. i_start[x + 1] - 1 have i = x.
        j_start: (n + 1,) int64 output; j_pairs[j_start[x] .. j_start[x + 1] - 1] are the
            pairs with j = x, in increasing list order (hence increasing i).
        j_pairs: (capacity,) int64 output.
    """
    for x in range(n + 1):
        i_start[x] = 0
        j_start[x] = 0
    for k in range(n_pairs):
        i_start[pair_i[k] + 1] += 1
        j_start[pair_j[k] + 1] += 1
    for x in range(n):
        i_start[x + 1] += i_start[x]
        j_start[x + 1] += j_start[x]
    fill = j_start[:n].copy()
    for k in range(n_pairs):
        x = pair_j[k]
        j_pairs[fill[x]] = k
        fill[x] += 1


@njit(cache=True, parallel=True)
def normals_into_par(quat: np.ndarray, out: np.ndarray) -> None:
    """Threaded :func:`sim.rotation.normals_into`."""
    for i in prange(quat.shape[0]):
        nx, ny, nz = normal_of(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        out[i, 0] = nx
        out[i, 1] = ny
        out[i, 2] = nz


@njit(cache=True, parallel=True)
def hydro_loads_par(
    pos, normal, vel, omega, kind, current, h0, dh, dalpha, vol, moment, area, rot_len,
    rho_w, g, c_d, force, torque, v_sub, drag,
):  # fmt: skip
    """Threaded :func:`sim.hydro.hydro_loads`; the total drag summed serially.

    ``drag``: (n, 3) scratch, each floe's drag [N]. Returns the total drag (3,) [N],
    summed in index order as the serial kernel does.
    """
    for p in prange(pos.shape[0]):
        fx, fy, fz = _hydro_floe(
            p, pos, normal, vel, omega, kind, current, h0, dh, dalpha, vol, moment, area,
            rot_len, rho_w, g, c_d, force, torque, v_sub,
        )  # fmt: skip
        drag[p, 0] = fx
        drag[p, 1] = fy
        drag[p, 2] = fz
    total = np.zeros(3)
    for p in range(pos.shape[0]):
        total[0] += drag[p, 0]
        total[1] += drag[p, 1]
        total[2] += drag[p, 2]
    return total


@njit(cache=True, parallel=True)
def integrate_floes_par(
    pos, quat, vel, omega, normals, mass, inertia, force, torque, v_sub, added_mass_coef,
    rho_w, current_accel, gravity, dt,
):  # fmt: skip
    """Threaded :func:`sim.integrate.integrate_floes`."""
    for i in prange(pos.shape[0]):
        _integrate_floe(
            i, pos, quat, vel, omega, normals, mass, inertia, force, torque, v_sub,
            added_mass_coef, rho_w, current_accel, gravity, dt,
        )  # fmt: skip


@njit(cache=True)
def _find_prev(prev_i: np.ndarray, prev_j: np.ndarray, n_prev: int, i: int, j: int) -> int:
    """Row of the pair (i, j) in the (i, j)-sorted previous contact list, or -1."""
    lo = 0
    hi = n_prev
    while lo < hi:
        mid = (lo + hi) // 2
        if prev_i[mid] < i or (prev_i[mid] == i and prev_j[mid] < j):
            lo = mid + 1
        else:
            hi = mid
    if lo < n_prev and prev_i[lo] == i and prev_j[lo] == j:
        return lo
    return -1


@njit(cache=True, parallel=True)
def pair_forces_par(
    pos, normals, vel, omega, core_radius, dil_radius, outer_radius, mass, length, width,
    pair_i, pair_j, n_pairs, prev_i, prev_j, prev_ft, n_prev, kn, kt, mu, zeta, dt, code,
    delta, record,
):  # fmt: skip
    """Pass 1 of the threaded floe-floe contacts: every candidate pair on its own.

    Args:
        (as :func:`sim.contact.floe_floe_contacts`)
        code: (capacity,) int64 output, the pair's PAIR_* code.
        delta: (capacity,) output, its overlap [m] (contacts and interpenetrations).
        record: (capacity, PAIR_RECORD) output, see ``PAIR_RECORD``.
    """
    for k in prange(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        p = _find_prev(prev_i, prev_j, n_prev, i, j)
        c, d, _, fx, fy, fz, a1x, a1y, a1z, a2x, a2y, a2z, tx, ty, tz = pair_contact(
            i, j, p >= 0, prev_ft, p, pos, normals, vel, omega, core_radius, dil_radius,
            outer_radius, mass, length, width, kn, kt, mu, zeta, dt,
        )  # fmt: skip
        code[k] = c
        delta[k] = d
        if c == PAIR_CONTACT:
            record[k, 0] = fx
            record[k, 1] = fy
            record[k, 2] = fz
            # the serial kernel's _add_cross terms, sign included
            record[k, 3] = 1.0 * (a1y * fz - a1z * fy)
            record[k, 4] = 1.0 * (a1z * fx - a1x * fz)
            record[k, 5] = 1.0 * (a1x * fy - a1y * fx)
            record[k, 6] = -1.0 * (a2y * fz - a2z * fy)
            record[k, 7] = -1.0 * (a2z * fx - a2x * fz)
            record[k, 8] = -1.0 * (a2x * fy - a2y * fx)
            record[k, 9] = tx
            record[k, 10] = ty
            record[k, 11] = tz


@njit(cache=True, parallel=True)
def gather_pair_forces_par(
    code: np.ndarray,
    record: np.ndarray,
    i_start: np.ndarray,
    j_start: np.ndarray,
    j_pairs: np.ndarray,
    force: np.ndarray,
    torque: np.ndarray,
) -> None:
    """Pass 2: add each floe's pair forces and torques in the serial kernel's order."""
    for x in prange(force.shape[0]):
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
def compact_pairs(
    pair_i: np.ndarray,
    pair_j: np.ndarray,
    n_pairs: int,
    code: np.ndarray,
    delta: np.ndarray,
    record: np.ndarray,
    dil_radius: np.ndarray,
    new_i: np.ndarray,
    new_j: np.ndarray,
    new_ft: np.ndarray,
    stats: np.ndarray,
) -> tuple[int, int, int]:
    """The contact list and overlap maxima of pass 1, in list order (serial).

    Returns:
        (number of contacts, status, offending floe or -1), as
        :func:`sim.contact.floe_floe_contacts`.
    """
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
        new_i[n_new] = i
        new_j[n_new] = j
        n_new += 1
    return n_new, STATUS_OK, -1
