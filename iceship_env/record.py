"""What one control step of :class:`iceship_env.env.PackIceShipEnv` measured (:class:`StepRecord`).

The env builds one record per control step (and one at reset) with :func:`step_record`;
the observation, the termination, the reward terms, the info and the render all read it.
Frames: world (x, y horizontal, z up) and ship (x to the bow, y to port, z up; a world
vector ``w`` is ``R(psi)^T w`` in the ship frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.ship.vessel import VesselSnapshot
from sim.step.world_step import LOAD_SLICES

from .observation import IceRadar, rotate_to_ship, world_to_ship, wrap_angle


@dataclass(frozen=True)
class StepRecord:
    """The ship, its ice loads and its sensors after a control step (or at reset).

    Attributes:
        t: simulated time [s].
        eta: (3,) pose x, y [m], psi [rad], world.
        nu: (3,) body velocities u, v [m/s], r [rad/s].
        thrust: (3,) realised thrust, body [N, N, N m], end of step.
        command: (3,) thrust command in [-1, 1].
        station: (3,) station pose [m, m, rad].
        tension: (n_lines,) line tensions, end of step [N] (empty without lines).
        anchors: (n_lines, 2) anchors, world [m].
        fairleads: (n_lines, 2) fairleads, world [m].
        offset_vector: (2,) displacement of the mooring centre (midship; the turret for a
            turret mooring) from its station, world, periodic minimum image [m].
        mooring_centre: (2,) where the mooring centre is, world [m].
        offset: length of ``offset_vector`` [m].
        pos_err: (2,) ``offset_vector`` in the ship frame [m].
        heading_error: heading minus station heading, wrapped to [-pi, pi) [rad].
        rows: (substeps, LOAD_COLUMNS) the step's load rows of ``Simulation.step``, world
            frame (empty at reset and after a simulation failure).
        ice_force: (3,) hull ice force, ship frame, mean over the step [N].
        ice_moment: (3,) hull ice moment, ship frame, mean [N m].
        ice_force_peak: (3,) peak |ice force| per ship-frame component over the step [N].
        ice_moment_peak: (3,) peak |ice moment| per component [N m].
        ice_force_world: (3,) hull ice force, world frame, mean [N].
        ice_force_h_peak: peak horizontal |ice force| over the step [N].
        tension_max: largest line tension over the step [N] (0 without lines).
        n_contacts: hull contacts of the last substep.
        radar: (n_sectors,) ice concentration per radar sector, in [0, 1].
        drift_rel: (2,) measured ice drift relative to the ship, ship frame [m/s].
        current: (2,) the current (ice drift) velocity, world [m/s].
        sim_error: why the simulation failed in this step, or None.
    """

    t: float
    eta: np.ndarray
    nu: np.ndarray
    thrust: np.ndarray
    command: np.ndarray
    station: np.ndarray
    tension: np.ndarray
    anchors: np.ndarray
    fairleads: np.ndarray
    offset_vector: np.ndarray
    mooring_centre: np.ndarray
    offset: float
    pos_err: np.ndarray
    heading_error: float
    rows: np.ndarray
    ice_force: np.ndarray
    ice_moment: np.ndarray
    ice_force_peak: np.ndarray
    ice_moment_peak: np.ndarray
    ice_force_world: np.ndarray
    ice_force_h_peak: float
    tension_max: float
    n_contacts: int
    radar: np.ndarray
    drift_rel: np.ndarray
    current: np.ndarray
    sim_error: str | None


def hull_loads(rows: np.ndarray, psi: np.ndarray) -> dict[str, np.ndarray | float | int]:
    """Means and peaks of the hull's ice load rows, in the ship frame of each row's heading.

    Args:
        rows: (k, LOAD_COLUMNS) load rows, world frame (k may be 0).
        psi: (k,) the heading of each row [rad].

    Returns:
        ``ice_force``, ``ice_moment``, ``ice_force_peak``, ``ice_moment_peak``,
        ``ice_force_world`` (3,) and ``ice_force_h_peak``, ``n_contacts`` (zeros for k = 0).
    """
    if not rows.shape[0]:
        z = np.zeros(3)
        return {
            "ice_force": z, "ice_moment": z.copy(), "ice_force_peak": z.copy(),
            "ice_moment_peak": z.copy(), "ice_force_world": z.copy(),
            "ice_force_h_peak": 0.0, "n_contacts": 0,
        }  # fmt: skip
    c = LOAD_SLICES
    fw = rows[:, c["force"]]
    mw = rows[:, c["moment"]]
    # into the ship frame, each substep with its heading (one cos, sin for both)
    co, si = np.cos(psi), np.sin(psi)
    fs = np.empty_like(fw)
    fs[:, 0], fs[:, 1] = rotate_to_ship(fw[:, 0], fw[:, 1], co, si)
    fs[:, 2] = fw[:, 2]
    ms = np.empty_like(mw)
    ms[:, 0], ms[:, 1] = rotate_to_ship(mw[:, 0], mw[:, 1], co, si)
    ms[:, 2] = mw[:, 2]
    return {
        "ice_force": fs.mean(axis=0),
        "ice_moment": ms.mean(axis=0),
        "ice_force_peak": np.abs(fs).max(axis=0),
        "ice_moment_peak": np.abs(ms).max(axis=0),
        "ice_force_world": fw.mean(axis=0),
        "ice_force_h_peak": float(np.sqrt(fw[:, 0] ** 2 + fw[:, 1] ** 2).max()),
        "n_contacts": int(rows[-1, c["n_contacts"]]),
    }


def step_record(
    *,
    t: float,
    state: VesselSnapshot,
    rows: np.ndarray,
    has_vessel: bool,
    radar: IceRadar,
    floe_xy: np.ndarray,
    floe_vel: np.ndarray,
    sim_current: np.ndarray,
    current: np.ndarray,
    sim_error: str | None = None,
) -> StepRecord:
    """The record of a control step: the ship's state, the step's loads and the sensors.

    Args:
        t: simulated time [s].
        state: the ship's state at the end of the step.
        rows: (k, LOAD_COLUMNS) the step's load rows, world frame (k = 0: none).
        has_vessel: the rows carry the ship's heading and line tensions (else the hull is
            held at ``state.eta``).
        radar: the ice radar.
        floe_xy: (n, 2) floe centres, world [m].
        floe_vel: (n, 3) floe velocities, world [m/s].
        sim_current: (2,) the simulation's current [m/s], the drift measured without floes
            in the radar's reach.
        current: (2,) the env's drift velocity, world [m/s].
        sim_error: the simulation's failure in this step, or None.
    """
    eta = state.eta
    psi = float(eta[2])
    k = rows.shape[0]
    head = rows[:, LOAD_SLICES["eta"]][:, 2] if has_vessel else np.full(k, eta[2])
    loads = hull_loads(rows, head)
    if k and has_vessel:
        tension_max = float(rows[:, LOAD_SLICES["max_tension"]].max())
    else:
        tension_max = float(state.tension.max()) if state.tension.size else 0.0
    conc, ice_v = radar.scan(floe_xy, floe_vel, eta[:2], psi)
    if ice_v is None:
        ice_v = sim_current
    nu = state.nu
    ship_v = np.array(
        [
            math.cos(psi) * nu[0] - math.sin(psi) * nu[1],
            math.sin(psi) * nu[0] + math.cos(psi) * nu[1],
        ]
    )
    d = state.offset_vector
    return StepRecord(
        t=t,
        eta=eta,
        nu=nu,
        thrust=state.thrust,
        command=state.command,
        station=state.station,
        tension=state.tension,
        anchors=state.anchors_world,
        fairleads=state.fairleads_world,
        offset_vector=d,
        mooring_centre=state.mooring_centre_world,
        # the mooring centre's offset: midship, or the turret about which the ship turns
        offset=float(math.hypot(d[0], d[1])),
        pos_err=world_to_ship(d, psi),
        heading_error=wrap_angle(float(eta[2] - state.station[2])),
        rows=rows,
        tension_max=tension_max,
        radar=conc,
        drift_rel=world_to_ship(ice_v - ship_v, psi),
        current=current,
        sim_error=sim_error,
        **loads,
    )
