"""Time integration of the floes' 6-DOF motion.

Translation, semi-implicit (symplectic) Euler with added mass (paper eq. 6):

    (m + m_a) dv/dt = F + m_a dV_w/dt,   m_a = C_m rho_w V_sub,     then x += v dt

(the added-mass force acts on the acceleration relative to the water; V_w the current).

Rotation, a splitting of Euler's equations that keeps |q| = 1 and, torque-free, |L| and the
rotational energy to round-off: a torque kick L += tau dt (world angular momentum), then the
EXACT free motion of an axisymmetric rigid body (I_1 = I_2 != I_3, as a floe is) over dt:

    q <- rot(L/|L|, |L| dt / I_1) * q * rot(e_3', L_3 (1/I_3 - 1/I_1) dt),   L_3 = L . n

a rotation about the fixed angular momentum composed with the body-frame precession about
the symmetry axis, i.e. the gyroscopic term of Euler's equations solved in closed form
(e.g. Landau & Lifshitz, Mechanics, sec. 33). omega = L/I_1 + (1/I_3 - 1/I_1) L_3 n.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..rotation import normal_of
from .state import Buffers, FloeProps, Floes, StepParams


@njit(cache=True)
def angular_momentum_scalar(
    wx: float, wy: float, wz: float, nx: float, ny: float, nz: float, i1: float, i3: float
) -> tuple[float, float, float]:
    """Scalar form of :func:`angular_momentum`: (L_x, L_y, L_z) [kg m^2/s]."""
    k = (i3 - i1) * (wx * nx + wy * ny + wz * nz)
    return i1 * wx + k * nx, i1 * wy + k * ny, i1 * wz + k * nz


@njit(cache=True)
def angular_momentum(omega: np.ndarray, normal: np.ndarray, i1: float, i3: float) -> np.ndarray:
    """World angular momentum L = I_1 omega + (I_3 - I_1)(omega.n) n (3,) [kg m^2/s]."""
    out = np.empty(3)
    out[0], out[1], out[2] = angular_momentum_scalar(
        omega[0], omega[1], omega[2], normal[0], normal[1], normal[2], i1, i3
    )
    return out


@njit(cache=True, inline="always")
def _rotate_free(
    quat: np.ndarray, i: int, lx: float, ly: float, lz: float, i1: float, i3: float, dt: float
) -> None:
    """Exact torque-free rotation of quat[i] over dt, in place, allocation-free.

    q <- qa * q * qb with qa = rot(L/|L|, |L| dt / I_1) (world) and
    qb = rot(e_3', L_3 (1/I_3 - 1/I_1) dt) (body).
    """
    lmag = np.sqrt(lx * lx + ly * ly + lz * lz)
    if lmag == 0.0:
        return
    w, x, y, z = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
    nx, ny, nz = normal_of(w, x, y, z)
    l3 = lx * nx + ly * ny + lz * nz
    ha = 0.5 * lmag * dt / i1
    sa = np.sin(ha) / lmag
    aw, ax, ay, az = np.cos(ha), lx * sa, ly * sa, lz * sa
    # p = qa * q
    pw = aw * w - ax * x - ay * y - az * z
    px = aw * x + ax * w + ay * z - az * y
    py = aw * y - ax * z + ay * w + az * x
    pz = aw * z + ax * y - ay * x + az * w
    hb = 0.5 * l3 * (1.0 / i3 - 1.0 / i1) * dt
    bw, bz = np.cos(hb), np.sin(hb)
    # out = p * qb, qb = (bw, 0, 0, bz)
    ow = pw * bw - pz * bz
    ox = px * bw + py * bz
    oy = py * bw - px * bz
    oz = pz * bw + pw * bz
    s = 1.0 / np.sqrt(ow * ow + ox * ox + oy * oy + oz * oz)
    quat[i, 0] = ow * s
    quat[i, 1] = ox * s
    quat[i, 2] = oy * s
    quat[i, 3] = oz * s


@njit(cache=True)
def free_rotation(q: np.ndarray, ang: np.ndarray, i1: float, i3: float, dt: float) -> np.ndarray:
    """Exact torque-free rotation of an axisymmetric body over dt.

    Args:
        q: (4,) orientation (body -> world).
        ang: (3,) world angular momentum [kg m^2/s].
        i1, i3: in-plane and symmetry-axis principal moments [kg m^2].
        dt: time step [s].

    Returns:
        The new unit quaternion (4,).
    """
    out = q.copy().reshape(1, 4)
    _rotate_free(out, 0, ang[0], ang[1], ang[2], i1, i3, dt)
    return out[0]


@njit(cache=True)
def integrate_span(
    lo: int,
    hi: int,
    pos: np.ndarray,
    quat: np.ndarray,
    vel: np.ndarray,
    omega: np.ndarray,
    normals: np.ndarray,
    mass: np.ndarray,
    inertia: np.ndarray,
    force: np.ndarray,
    torque: np.ndarray,
    v_sub: np.ndarray,
    added_mass_coef: float,
    rho_w: float,
    current_accel: np.ndarray,
    gravity: float,
    dt: float,
) -> None:
    """Advance floes lo .. hi - 1 by one step in place (all floes: ``0, n``).

    The loop lives here (not in a per-floe helper) so that the arrays cross one call,
    not one per floe; the threaded step calls it on blocks of floes.

    Args:
        lo, hi: the floes lo .. hi - 1.
        pos, vel, omega: (n, 3) centres [m], velocities [m/s], world angular velocities
            [rad/s].
        quat: (n, 4) orientations.
        normals: (n, 3) core normals at the start of the step.
        mass: (n,) [kg]; inertia: (n, 2) (I_1, I_3) [kg m^2].
        force, torque: (n, 3) contact + hydrodynamic force [N] and torque [N m], no gravity.
        v_sub: (n,) immersed volume [m^3].
        added_mass_coef: C_m; rho_w: water density [kg/m^3].
        current_accel: (3,) dV_w/dt of the current over this step [m/s^2].
        gravity: g [m/s^2]; dt: time step [s].
    """
    for i in range(lo, hi):
        m = mass[i]
        ma = added_mass_coef * rho_w * v_sub[i]
        inv = 1.0 / (m + ma)
        for a in range(3):
            fa = force[i, a] + ma * current_accel[a]
            if a == 2:
                fa -= m * gravity
            vel[i, a] += dt * fa * inv
            pos[i, a] += dt * vel[i, a]
        i1 = inertia[i, 0]
        i3 = inertia[i, 1]
        # L = I_1 w + (I_3 - I_1)(w.n) n, then the torque kick
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        w3 = (i3 - i1) * (wx * nx + wy * ny + wz * nz)
        lx = i1 * wx + w3 * nx + dt * torque[i, 0]
        ly = i1 * wy + w3 * ny + dt * torque[i, 1]
        lz = i1 * wz + w3 * nz + dt * torque[i, 2]
        _rotate_free(quat, i, lx, ly, lz, i1, i3, dt)
        nx, ny, nz = normal_of(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        c = (1.0 / i3 - 1.0 / i1) * (lx * nx + ly * ny + lz * nz)
        omega[i, 0] = lx / i1 + c * nx
        omega[i, 1] = ly / i1 + c * ny
        omega[i, 2] = lz / i1 + c * nz


@njit(cache=True, inline="always")  # a call would pay for each array of the structures
def integrate_block(
    lo: int, hi: int, floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams,
    current_accel: np.ndarray,
) -> None:  # fmt: skip
    """:func:`integrate_span` of floes lo .. hi - 1 on the step's structures, in place.

    The loads are ``buf.force``, ``buf.torque``, ``buf.v_sub`` and the normals
    ``buf.normals`` at the start of the step; ``current_accel``: (3,) dV_w/dt of the
    current [m/s^2]. No periodic wrap.
    """
    integrate_span(
        lo, hi, floes.pos, floes.quat, floes.vel, floes.omega, buf.normals, props.mass,
        props.inertia, buf.force, buf.torque, buf.v_sub, prm.added_mass_coef, prm.rho_w,
        current_accel, prm.gravity, prm.dt,
    )  # fmt: skip


@njit(cache=True)
def kinetic_energy(
    vel: np.ndarray, omega: np.ndarray, normals: np.ndarray, mass: np.ndarray, inertia: np.ndarray
) -> float:
    """Total kinetic energy sum 1/2 m v^2 + 1/2 omega.L [J] (rigid-body mass only)."""
    e = 0.0
    for i in range(vel.shape[0]):
        e += 0.5 * mass[i] * (vel[i, 0] ** 2 + vel[i, 1] ** 2 + vel[i, 2] ** 2)
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        lx, ly, lz = angular_momentum_scalar(  # scalars: no per-floe arrays
            wx, wy, wz, normals[i, 0], normals[i, 1], normals[i, 2], inertia[i, 0], inertia[i, 1]
        )
        e += 0.5 * (wx * lx + wy * ly + wz * lz)
    return e
