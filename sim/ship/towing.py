"""The towed ship: a hull held at constant speed and course, as a model test's carriage holds it.

A resistance test in an ice tank tows the model at a constant speed along a straight course
and measures the force the carriage needs to hold it there: the ice resistance. Here the
ship's 3-DOF pose (:mod:`sim.ship.vessel`) is prescribed instead of integrated:

    nu = (U, 0, 0) (body frame),  eta(t) = eta(0) + U t (cos psi_0, sin psi_0, 0),

whatever the loads; the ice load on the hull (the DEM's contact forces, world frame) is
measured as for any ship, and the resistance is its -x component in the ship frame,
R = -(F_x cos psi + F_y sin psi). Heave, roll and pitch stay fixed, as for every ship of
the model (:mod:`sim.ship.vessel`). The hull's hydrodynamic loads, mooring, thrusters and
propulsion are not computed (the carriage holds the model; a towed ship has no lines and
no propeller, both checked): the measured load is the ice's alone, as in a model test where
the open-water resistance at the same speed is subtracted.

``VesselParams(mooring=MooringParams(kind="none"), towing=TowingParams(speed=U))``, or
:func:`sim.ship.vessel.towed_vessel`; the course is the scenario's ``hull_heading``. The
towed pose is state (``VesselState.eta``, ``.nu``), saved and restored with the
simulation; the speed is a parameter (in the scenario's fingerprint).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

#: The vessel kernel's kind of a towed ship (after ``sim.ship.mooring``'s kinds 0-4).
KIND_TOWED = 5


@dataclass(frozen=True)
class TowingParams:
    """The carriage of a towed ship.

    Attributes:
        speed: towing speed U along the ship's heading [m/s], finite, in [0, 20] (ahead
            positive; 0 holds the ship at rest, as the paper's fixed hull).
    """

    speed: float = 1.0

    def __post_init__(self) -> None:
        v = self.speed
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        if not ok or not 0.0 <= v <= 20.0:
            raise ValueError(f"towing.speed must be a number in [0, 20] [m/s], got {v!r}")
        object.__setattr__(self, "speed", float(v))


def ship_frame_resistance(fx: Any, fy: Any, psi: Any) -> Any:
    """The ice resistance R = -(F_x cos psi + F_y sin psi) [N] (the -x' load, ship frame).

    Args:
        fx, fy: world-frame ice force components [N] (arrays or floats).
        psi: the ship's heading [rad] (same shape, or a float).
    """
    import numpy as np

    return -(np.cos(psi) * fx + np.sin(psi) * fy)
