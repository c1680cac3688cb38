"""The ship's thrusters: capacities, and the rate-limited realised thrust.

Thrusters: the realised thrust tau_t (body frame, surge force, sway force, yaw moment)
moves towards command * capacity at capacity / ramp_time per second (a rate limit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..checks import real_in


@dataclass(frozen=True)
class ThrusterParams:
    """Thruster capacities (body frame, at the reference point) and rate limit.

    Attributes:
        max_surge: surge force capacity [N] (300 kN; ~2 x 2 MW azimuth thrusters at
            ~75 kN/MW bollard pull).
        max_sway: sway force capacity [N] (150 kN, tunnel thrusters + azimuths).
        max_yaw: yaw moment capacity [N m] (3 MN m: 150 kN at +-20 m).
        ramp_time: time from zero to full thrust [s] (5); 0 = instantaneous.
    """

    max_surge: float = 300.0e3
    max_sway: float = 150.0e3
    max_yaw: float = 3.0e6
    ramp_time: float = 5.0

    def __post_init__(self) -> None:
        real_in("thrusters.max_surge", self.max_surge, 0.0)
        real_in("thrusters.max_sway", self.max_sway, 0.0)
        real_in("thrusters.max_yaw", self.max_yaw, 0.0)
        real_in("thrusters.ramp_time", self.ramp_time, 0.0)

    @property
    def capacity(self) -> np.ndarray:
        """(3,) capacities [N, N, N m]."""
        return np.array([self.max_surge, self.max_sway, self.max_yaw], dtype=np.float64)


@njit(cache=True)
def thrust_ramp(
    thrust: np.ndarray, command: np.ndarray, capacity: np.ndarray, rate: np.ndarray, dt: float
) -> None:
    """Move the realised thrust towards command * capacity by at most rate * dt, in place.

    Args:
        thrust: (3,) realised thrust, body frame [N, N, N m] (updated).
        command: (3,) thrust command in [-1, 1] (fraction of capacity).
        capacity: (3,) capacities [N, N, N m].
        rate: (3,) rate limits capacity / ramp_time [N/s, N/s, N m/s] (inf: instantaneous).
        dt: time step [s].
    """
    for a in range(3):
        target = command[a] * capacity[a]
        step = rate[a] * dt
        diff = target - thrust[a]
        if diff > step:
            thrust[a] += step
        elif diff < -step:
            thrust[a] -= step
        else:
            thrust[a] = target
