"""Floe-wall contacts: rigid lateral walls at y = 0 and y = W (an ice tank's sides).

A wall is the plane y = 0 (floes on its +y side) or y = W (floes on its -y side), rigid and
at rest. A floe (a disk core of centre c, unit normal n, radius R, dilated by r) meets the
lower wall where its core comes within r of the plane: the core's point nearest the plane is

    p_core = c - R (e_y - n_y n) / sqrt(1 - n_y^2)       (the rim point furthest along -y)

at height y_c - R sqrt(1 - n_y^2), so the overlap is delta = r + R sqrt(1 - n_y^2) - y_c
(mirrored at the upper wall). A core parallel to the wall (n_y = +-1) touches with its
whole face; p_core is then its centre. The contact law is the floe-hull one
(:func:`sim.contact.forces.contact_force_scalar`: spring-dashpot normal force with
C_n = 2 zeta sqrt(m_i K_n), incremental tangential force with history capped by
mu_hull F_n); the force acts at the middle of the overlap, p = p_core - (r - delta / 2) n_w
(n_w the wall's normal, into the channel), like the rim-type floe contact point.

The domain stays periodic in x. In y its period is the channel W plus a wall slab
(:func:`wall_period`): floes pressed on the two faces of the slab are further apart than
any overlap, so no floe pair reaches across it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..step.state import Buffers, FloeProps, Floes, StepParams
from .forces import STATUS_INTERPENETRATION, STATUS_OK, contact_force_scalar


def wall_period(width: float, max_outer_radius: float) -> float:
    """The y period of a walled channel: the channel ``width`` plus a wall slab [m].

    The slab is one floe diameter thick (2 ``max_outer_radius``), so that two floes on
    its two faces stay apart by far more than any overlap.

    Args:
        width: the channel between the walls [m], > 0.
        max_outer_radius: the largest floe's R + r [m], > 0.
    """
    return float(width) + 2.0 * float(max_outer_radius)


@njit(cache=True, inline="always")
def wall_overlap(
    cy: float, ny: float, core_radius: float, dil_radius: float, wall_width: float
) -> tuple[float, float]:
    """The floe's overlap with the nearer wall and that wall's normal (y component).

    Args:
        cy: floe centre y [m], in [0, wall_width] for a floe in the channel.
        ny: y component of the floe's unit core normal.
        core_radius, dil_radius: R, r [m].
        wall_width: the channel W [m] (walls at y = 0 and y = W).

    Returns:
        (delta [m] (<= 0: apart), +1.0 for the wall at y = 0 or -1.0 for y = W).
    """
    e = core_radius * np.sqrt(max(0.0, 1.0 - ny * ny))  # the core's half extent along y
    lo = dil_radius + e - cy
    hi = cy + e + dil_radius - wall_width
    if lo >= hi:
        return lo, 1.0
    return hi, -1.0


@njit(cache=True)
def floe_wall_contacts(
    floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams
) -> tuple[int, int, int]:
    """Contacts of every floe with the lateral walls; adds into the floe accumulators.

    Args:
        floes: the floe state (centres [m], velocities [m/s], world angular velocities
            [rad/s]), world frame.
        props: floe constants (R, r [m], mass [kg]).
        buf: reads ``normals`` (n, 3) core normals; updates ``wall_ft`` (n, 3), each floe's
            tangential force history against a wall [N] (zeroed when the floe leaves);
            adds into ``force`` (n, 3) [N] and ``torque`` (n, 3) [N m].
        prm: ``wall_width`` W [m], the floe-hull contact law ``kn``, ``kt``, ``mu_hull``,
            ``zeta`` and ``dt``.

    Returns:
        (floes touching a wall, status, offending floe or -1): STATUS_INTERPENETRATION when
        a floe's core reaches a wall (delta >= r).
    """
    pos, vel, omega, normals = floes.pos, floes.vel, floes.omega, buf.normals
    core_radius, dil_radius, mass = props.core_radius, props.dil_radius, props.mass
    force, torque, wall_ft = buf.force, buf.torque, buf.wall_ft
    kn, kt, mu, zeta, dt, width = prm.kn, prm.kt, prm.mu_hull, prm.zeta, prm.dt, prm.wall_width
    n_touch = 0
    for i in range(pos.shape[0]):
        cy = pos[i, 1]
        nx0 = normals[i, 0]
        ny0 = normals[i, 1]
        nz0 = normals[i, 2]
        R = core_radius[i]
        r = dil_radius[i]
        delta, side = wall_overlap(cy, ny0, R, r, width)
        if delta <= 0.0:
            wall_ft[i, 0] = 0.0
            wall_ft[i, 1] = 0.0
            wall_ft[i, 2] = 0.0
            continue
        if delta >= r:
            return n_touch, STATUS_INTERPENETRATION, i
        n_touch += 1
        # the core's point nearest the wall, relative to the centre: R times the unit
        # in-plane direction towards the wall, -side (e_y - n_y n) / |...|
        s2 = 1.0 - ny0 * ny0
        ax = 0.0
        ay = 0.0
        az = 0.0
        if s2 > 1e-24:
            k = -side * R / np.sqrt(s2)
            ax = k * (0.0 - ny0 * nx0)
            ay = k * (1.0 - ny0 * ny0)
            az = k * (0.0 - ny0 * nz0)
        ay -= side * (r - 0.5 * delta)  # to the middle of the overlap
        vx = vel[i, 0] + omega[i, 1] * az - omega[i, 2] * ay
        vy = vel[i, 1] + omega[i, 2] * ax - omega[i, 0] * az
        vz = vel[i, 2] + omega[i, 0] * ay - omega[i, 1] * ax
        c_n = 2.0 * zeta * np.sqrt(mass[i] * kn)
        fx, fy, fz, wall_ft[i, 0], wall_ft[i, 1], wall_ft[i, 2] = contact_force_scalar(
            delta, 0.0, side, 0.0, vx, vy, vz, wall_ft[i, 0], wall_ft[i, 1], wall_ft[i, 2],
            kn, kt, mu, c_n, dt,
        )  # fmt: skip
        force[i, 0] += fx
        force[i, 1] += fy
        force[i, 2] += fz
        torque[i, 0] += ay * fz - az * fy
        torque[i, 1] += az * fx - ax * fz
        torque[i, 2] += ax * fy - ay * fx
    return n_touch, STATUS_OK, -1
