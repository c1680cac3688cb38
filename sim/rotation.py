"""Unit quaternions (w, x, y, z), body -> world: v_world = q v_body q*.

All kernels are ``@njit`` over plain float64 arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def quat_mul_wxyz(
    aw: float, ax: float, ay: float, az: float, b: np.ndarray
) -> tuple[float, float, float, float]:
    """Hamilton product a * b of quaternions (apply b first, then a), ``a`` as scalars.

    Args:
        aw, ax, ay, az: the quaternion a (w, x, y, z).
        b: (4,) the quaternion b.

    Returns:
        The product's (w, x, y, z), without an array.
    """
    return (
        aw * b[0] - ax * b[1] - ay * b[2] - az * b[3],
        aw * b[1] + ax * b[0] + ay * b[3] - az * b[2],
        aw * b[2] - ax * b[3] + ay * b[0] + az * b[1],
        aw * b[3] + ax * b[2] - ay * b[1] + az * b[0],
    )


@njit(cache=True)
def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate the (3,) vector v from body to world by the unit quaternion q (4,)."""
    out = np.empty(3)
    out[0], out[1], out[2] = quat_rotate_xyz(q, v[0], v[1], v[2])
    return out


@njit(cache=True)
def quat_rotate_xyz(q: np.ndarray, vx: float, vy: float, vz: float) -> tuple[float, float, float]:
    """Rotate the vector (vx, vy, vz) from body to world by the unit quaternion q (4,).

    The arithmetic of :func:`quat_rotate` on scalars, without an array (hot loops).
    """
    w, x, y, z = q[0], q[1], q[2], q[3]
    # t = 2 q_vec x v ; v' = v + w t + q_vec x t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


@njit(cache=True)
def normal_of(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """World image (nx, ny, nz) of the body z' axis under the unit quaternion (w, x, y, z)."""
    return 2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True)
def normals_into(quat: np.ndarray, out: np.ndarray) -> None:
    """Write the world core normals (n, 3) of the orientations quat (n, 4) into ``out``."""
    for i in range(quat.shape[0]):
        nx, ny, nz = normal_of(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        out[i, 0] = nx
        out[i, 1] = ny
        out[i, 2] = nz


@njit(cache=True)
def yaw_quat_into(yaw: float, out: np.ndarray) -> None:
    """Write the quaternion (4,) of a rotation by ``yaw`` [rad] about world z into ``out``.

    q = (cos(yaw/2), 0, 0, sin(yaw/2)); the inverse is :func:`yaw_of_quat`.
    """
    out[0] = np.cos(0.5 * yaw)
    out[1] = 0.0
    out[2] = 0.0
    out[3] = np.sin(0.5 * yaw)


def quat_from_yaw(yaw: float) -> np.ndarray:
    """Quaternion (4,) of a rotation by ``yaw`` [rad] about the world z axis (a new array)."""
    out = np.empty(4)
    yaw_quat_into(float(yaw), out)
    return out


def yaw_of_quat(quat: np.ndarray) -> float:
    """Yaw [rad] in (-pi, pi] of a yaw-only quaternion (4,) (w, x, y, z): 2 atan2(z, w)."""
    return 2.0 * math.atan2(float(quat[3]), float(quat[0]))


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3), body -> world, of the unit quaternion q (4,)."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
