"""Uniform access to the ship's state of a :class:`sim.Simulation`, with or without a vessel.

With a vessel (``scenario.vessel`` set and ``Simulation.vessel_state`` available) the state
comes from the simulation; without one (the paper's prescribed, fixed hull) the ship is held
at its initial pose: zero velocity, zero thrust, no lines.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

import sim
from sim.rotation import yaw_of_quat


@dataclass
class ShipSnapshot:
    """The ship's state after a step.

    Attributes:
        eta: (3,) pose x, y [m], psi [rad], world.
        nu: (3,) body velocities u, v [m/s], r [rad/s].
        thrust: (3,) realised thrust, body [N, N, N m].
        command: (3,) thrust command in [-1, 1].
        tension: (n_lines,) line tensions [N] (empty without lines).
        station: (3,) station pose [m, m, rad].
        anchors: (n_lines, 2) anchors, world [m].
        fairleads: (n_lines, 2) fairleads, world [m].
        offset_vector: (2,) displacement of the mooring centre (midship; the turret for a
            turret mooring) from its station, world, periodic minimum image [m].
        centre: (2,) where the mooring centre is, world [m].
    """

    eta: np.ndarray
    nu: np.ndarray
    thrust: np.ndarray
    command: np.ndarray
    tension: np.ndarray
    station: np.ndarray
    anchors: np.ndarray
    fairleads: np.ndarray
    offset_vector: np.ndarray
    centre: np.ndarray


def ship_limits(vessel_params: Any | None) -> tuple[np.ndarray, float, float]:
    """Thruster capacity, watch circle and breaking load of a ship.

    Args:
        vessel_params: ``sim.ship.vessel.VesselParams``, or None (no vessel: the defaults of
            ``VesselParams()``, which also scale the observation of a held hull).

    Returns:
        (capacity (3,) max surge [N], sway [N], yaw [N m]; watch circle [m]; breaking load [N]).
    """
    from sim.ship.vessel import VesselParams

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

    def snapshot(self) -> ShipSnapshot:
        """The ship's current state."""
        if not self.has_vessel:
            e = self._fixed_eta.copy()
            z = np.zeros(3)
            return ShipSnapshot(
                e, z.copy(), z.copy(), self._command.copy(), np.zeros(0), e.copy(),
                np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(2), e[:2].copy(),
            )  # fmt: skip
        d: dict[str, Any] = self.sim.vessel_state()

        def arr(key: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
            v = d.get(key)
            if v is None:
                return np.zeros(shape if shape is not None else (0,))
            return np.array(v, dtype=np.float64)

        tension = arr("tension")
        n = tension.shape[0]
        anchors = arr("anchors_world", (n, 2))
        fair = arr("fairleads_world", (n, 2))
        return ShipSnapshot(
            arr("eta", (3,)),
            arr("nu", (3,)),
            arr("thrust", (3,)),
            arr("command", (3,)),
            tension,
            arr("station", (3,)),
            anchors[:, :2] if anchors.ndim == 2 else anchors.reshape(-1, 2),
            fair[:, :2] if fair.ndim == 2 else fair.reshape(-1, 2),
            arr("offset_vector", (2,)),
            arr("mooring_centre_world", (2,)),
        )
