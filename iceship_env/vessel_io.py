"""Uniform access to the ship's state of a :class:`sim.Simulation`, with or without a vessel.

With a vessel (``scenario.vessel`` set) the state is ``Simulation.vessel_state()`` (a
:class:`sim.ship.vessel.VesselSnapshot`); without one (the paper's prescribed, fixed hull)
the ship is held at its initial pose: zero velocity, zero thrust, no lines, in the same
record.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import sim
from sim.rotation import yaw_of_quat
from sim.ship.vessel import VesselParams, VesselSnapshot


def ship_limits(vessel_params: Any | None) -> tuple[np.ndarray, float, float]:
    """Thruster capacity, watch circle and breaking load of a ship.

    Args:
        vessel_params: ``sim.ship.vessel.VesselParams``, or None (no vessel: the defaults of
            ``VesselParams()``, which also scale the observation of a held hull).

    Returns:
        (capacity (3,) max surge [N], sway [N], yaw [N m]; watch circle [m]; breaking load [N]).
    """
    vp = VesselParams() if vessel_params is None else vessel_params
    th, mo = vp.thrusters, vp.mooring
    capacity = np.array([th.max_surge, th.max_sway, th.max_yaw], dtype=float)
    return capacity, float(mo.watch_circle), float(mo.breaking_load)


class ShipIO:
    """Commands and state of the ship of one simulation.

    Args:
        simulation: the simulation.
    """

    def __init__(self, simulation: sim.Simulation) -> None:
        self.sim = simulation
        vp = simulation.scenario.vessel
        self.vessel_params = vp
        self.has_vessel = vp is not None
        ref, q = simulation.hull_pose
        self._fixed_eta = np.array([ref[0], ref[1], yaw_of_quat(q)])
        self._command = np.zeros(3)
        self.capacity, self.watch_circle, self.breaking_load = ship_limits(
            vp if self.has_vessel else None
        )
        self.kind = str(vp.mooring.kind) if self.has_vessel else "fixed"

    def command(self, cmd: np.ndarray) -> None:
        """Set the thrust command (3,) in [-1, 1] (ignored without a vessel)."""
        self._command = np.array(cmd, dtype=np.float64)
        if self.has_vessel:
            self.sim.set_thrust_command(self._command)

    def state(self) -> VesselSnapshot:
        """The ship's current state (held at its initial pose without a vessel)."""
        if self.has_vessel:
            return self.sim.vessel_state()
        e = self._fixed_eta.copy()
        z = np.zeros(3)
        return VesselSnapshot(
            eta=e,
            nu=z.copy(),
            thrust=z.copy(),
            command=self._command.copy(),
            tension=np.zeros(0),
            peak_tension=np.zeros(0),
            broken=np.zeros(0, dtype=bool),
            station=e.copy(),
            offset_vector=np.zeros(2),
            offset=0.0,
            mooring_centre_world=e[:2].copy(),
            anchors_world=np.zeros((0, 2)),
            fairleads_world=np.zeros((0, 2)),
        )
