"""A classical course keeper for ``PackIceTransit-v0``: LOS guidance and PID on heading and speed.

The policy acts on the observation only (its ``"state"`` vector, unscaled with the env's
scales, the entries looked up by name in :data:`iceship_env.transit.TRANSIT_OBS_FIELDS`)
and returns the propulsion command ``(2,)`` float32 in [-1, 1] (propeller, rudder).

* **Guidance** (line of sight, Fossen 2011 section 10.3.2): the path is the line through the
  start along the commanded course chi_c; with the cross-track error e (to port) and the
  lookahead distance Delta, the desired course is chi_d = chi_c - atan(e / Delta). The
  desired heading is psi_d = chi_d - beta, beta = chi - psi the measured crab angle (course
  over ground minus heading; the drift and the ice push the ship sideways), low-pass
  filtered and limited.
* **Heading**: a PID on e_psi = psi - psi_d, the derivative on the measured yaw rate r, the
  rudder command -(K_p e_psi + K_i int e_psi + K_d r) / delta_max, clipped, with
  conditional integration (the integral holds while the rudder is saturated in its
  direction).
* **Speed**: a PI on the speed error (the velocity over ground along the course minus the
  commanded speed), the propeller command K_p (-e_U) + K_i int (-e_U), clipped to [0, 1]
  (ahead only), with the same anti-windup; the integral carries the propeller rate that
  holds the speed against the hull's and the ice's resistance.

Gains (defaults, in command fractions per radian and per m/s), tuned on seeded episodes of
the default ship (docs/transit.md): the heading loop K_p = 1.5 1/rad (full rudder at 38 deg
of heading error), K_d = 80 s/rad (the yaw damping that keeps the 100 m ship from weaving:
with K_p = 2.5, K_d = 60 s it weaved +-10 deg in open pack at 3 m/s), K_i = 0.005 1/(rad s)
(the ice's mean yaw moment); the speed loop of a ship of ~10^7 kg on a propeller worth ~0.7
MN per unit rate: K_p = 0.4 s/m, K_i = 0.01 1/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iceship_env import observation as obs_mod
from iceship_env.transit import TRANSIT_OBS_FIELDS

_NAMES = ("u", "v", "r", "course_err", "heading_err", "speed_err", "speed_cmd", "cross_track")
#: The state entries the course keeper reads (index in the ``"state"`` vector).
INDEX = {k: obs_mod.index_of(k, TRANSIT_OBS_FIELDS) for k in _NAMES}


@dataclass
class CourseKeeper:
    """LOS guidance with a PID heading loop and a PI speed loop (see the module notes).

    Attributes:
        scales: (n,) the physical scale of each ``"state"`` entry (``obs * scale``).
        dt: control step [s].
        max_rudder: the rudder's maximum angle [rad].
        lookahead: LOS lookahead distance Delta [m] (default 2 ship lengths).
        heading_gains: (K_p [1/rad], K_i [1/(rad s)], K_d [s/rad]) of the rudder command.
        speed_gains: (K_p [s/m], K_i [1/m]) of the propeller command.
        crab_time: time constant of the crab angle's low-pass filter [s].
        crab_limit: largest crab angle compensated [rad].
    """

    scales: np.ndarray
    dt: float = 1.0
    max_rudder: float = math.radians(35.0)
    lookahead: float = 200.0
    heading_gains: tuple[float, float, float] = (1.5, 0.005, 80.0)
    speed_gains: tuple[float, float] = (0.4, 0.01)
    crab_time: float = 30.0
    crab_limit: float = math.radians(15.0)
    _int_psi: float = field(default=0.0, init=False)
    _int_u: float = field(default=0.0, init=False)
    _crab: float = field(default=0.0, init=False)

    @classmethod
    def from_env(cls, env: Any, **kwargs: Any) -> CourseKeeper:
        """A course keeper for an env's scales, control step and rudder (a wrapper is fine).

        Args:
            env: a ``PackIceTransit-v0`` env.
            **kwargs: overrides of the other attributes.
        """
        u = env.unwrapped
        scales = np.array([u.scales[f.scale] for f in u.obs_fields], dtype=np.float64)
        length = float(u.hull_params.length)
        kw = {"lookahead": 2.0 * length, **kwargs}
        return cls(scales=scales, dt=float(u.dt), max_rudder=u.scales["max_rudder"], **kw)

    def reset(self) -> None:
        """At an episode's start: the integrators and the crab filter."""
        self._int_psi = 0.0
        self._int_u = 0.0
        self._crab = 0.0

    def __call__(self, obs: Any) -> np.ndarray:
        """The propulsion command (2,) float32 for one observation (a dict or its state)."""
        state = obs["state"] if isinstance(obs, dict) else obs
        x = np.asarray(state, dtype=np.float64) * self.scales
        r = x[INDEX["r"]]
        beta = obs_mod.wrap_angle(float(x[INDEX["course_err"]] - x[INDEX["heading_err"]]))
        a = self.dt / (self.crab_time + self.dt)
        self._crab += a * (min(max(beta, -self.crab_limit), self.crab_limit) - self._crab)
        # LOS: the desired course relative to the commanded one, then the heading error
        chi_d = -math.atan(float(x[INDEX["cross_track"]]) / self.lookahead)
        e_psi = obs_mod.wrap_angle(float(x[INDEX["heading_err"]]) - (chi_d - self._crab))
        kp, ki, kd = self.heading_gains
        raw = -(kp * e_psi + ki * self._int_psi + kd * r)
        rudder = min(max(raw, -1.0), 1.0)
        if rudder == raw or (raw > 0.0) != (e_psi < 0.0):  # integrate unless winding up
            self._int_psi += e_psi * self.dt
        e_u = -float(x[INDEX["speed_err"]])  # commanded minus made good [m/s]
        kpu, kiu = self.speed_gains
        raw_p = kpu * e_u + kiu * self._int_u
        prop = min(max(raw_p, 0.0), 1.0)
        if prop == raw_p or (raw_p > 1.0) != (e_u > 0.0):  # integrate unless winding up
            self._int_u += e_u * self.dt
        return np.array([prop, rudder], dtype=np.float32)

    def describe(self) -> dict[str, Any]:
        """What the controller is (JSON-able)."""
        return {
            "name": "course-keeper",
            "lookahead_m": self.lookahead,
            "heading_gains": list(self.heading_gains),
            "speed_gains": list(self.speed_gains),
            "crab_time_s": self.crab_time,
            "crab_limit_rad": self.crab_limit,
        }


#: The classical agents of the transit (``--agent``).
TRANSIT_AGENTS = ("course-keeper",)


def make_policy(name: str, env: Any, **kwargs: Any) -> CourseKeeper:
    """A transit policy by name ("course-keeper").

    Raises:
        ValueError: an unknown name.
    """
    if name == "course-keeper":
        return CourseKeeper.from_env(env, **kwargs)
    raise ValueError(f"unknown transit agent {name!r}; known: {TRANSIT_AGENTS}")
