"""PackIceTransit-v0: keep a commanded course and speed through pack ice, under own power.

See :class:`PackIceTransitEnv`, a subclass of :class:`iceship_env.env.PackIceShipEnv`: the
same ``step`` and ``reset`` (its hooks overridden), a free ship (mooring kind ``"none"``)
driven by its propeller and rudder (``sim.ship.propulsion``) through an endless ice field
(``sim.ice.tiles``: the DEM runs in a window that follows the ship; the ice ahead is always
undisturbed, a deterministic function of the seed and of the position).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from gymnasium import spaces

import sim
from sim.checks import positive, real_in
from sim.ship.hull import HullParams
from sim.step.world_step import LOAD_SLICES

from . import observation as obs_mod
from .conditions import CONDITION_KEYS, Conditions, check_range, draw
from .contacts import hull_contacts_info
from .env import PackIceShipEnv, checked_action
from .ice_map import IceMapParams, ice_map
from .observation import ObsField, wrap_angle
from .record import StepRecord, hull_loads
from .transit_presets import (
    DEFAULT_TRANSIT_PRESET,
    TRANSIT_COMMANDS,
    TRANSIT_PRESETS,
    TRANSIT_TILES,
)

__all__ = [
    "TRANSIT_OBS_FIELDS",
    "TRANSIT_REWARD_TERMS",
    "TRANSIT_REWARD_WEIGHTS",
    "PackIceTransitEnv",
    "TransitConditions",
    "TransitRecord",
]

#: The conditions a transit adds to the ice and drift (reset options too).
TRANSIT_KEYS = ("commanded_speed", "commanded_course")
#: Their admitted values: speed over ground [m/s] and course from world +x [rad].
TRANSIT_BOUNDS = {
    "commanded_speed": (0.0, 10.0),
    "commanded_course": (-0.5 * math.pi, 0.5 * math.pi),
}
#: [m/s] the heading vector added to the velocity over ground when taking the course, so that
#: the course is the heading at rest and the velocity's direction under way
COURSE_REGULARISATION = 0.05

#: The reward's terms, in the order they are summed.
TRANSIT_REWARD_TERMS: tuple[str, ...] = (
    "course",
    "speed",
    "ice_load",
    "energy",
    "alive",
    "termination",
)
#: The default weight of each term (``reward_weights`` overrides them).
TRANSIT_REWARD_WEIGHTS: dict[str, float] = {
    "course": 1.0,
    "speed": 1.0,
    "ice_load": 0.1,
    "energy": 0.1,
    "alive": 1.0,
    "termination": 100.0,
}
#: The default observation scales of the transit (the keyword arguments of the same names).
TRANSIT_SCALES = {
    "ice_force_scale": 1.0e6,  # [N]
    "ice_moment_scale": 2.0e7,  # [N m]
    "velocity_scale": 2.0,  # [m/s]
    "yaw_rate_scale": 0.05,  # [rad/s]
    "drift_scale": 1.0,  # [m/s] (unused by the layout)
}


@dataclass(frozen=True)
class TransitConditions(Conditions):
    """The ice and drift of an episode and the commanded course and speed.

    Attributes:
        commanded_speed: the speed over ground to keep [m/s].
        commanded_course: the course over ground to keep, from world +x [rad].
    """

    commanded_speed: float = 0.0
    commanded_course: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """The conditions as a plain dict (the ice's, then the commanded speed and course)."""
        d = super().as_dict()
        d["commanded_speed"] = float(self.commanded_speed)
        d["commanded_course"] = float(self.commanded_course)
        return d


@dataclass(frozen=True)
class TransitRecord(StepRecord):
    """What a transit's control step measured: a :class:`StepRecord` and the passage.

    The mooring's fields of the base record are empty (no lines, ``offset`` 0), ``station``
    is the start pose and ``heading_error`` is the heading minus the commanded course.

    Attributes:
        commanded_course: [rad] from world +x. commanded_speed: [m/s].
        course: course over ground, wrapped to [-pi, pi) [rad] (the direction of the
            velocity over ground plus a 0.05 m/s heading vector: the heading at rest).
        course_error: ``course - commanded_course``, wrapped [rad].
        speed: speed over ground [m/s].
        speed_error: the velocity over ground along the commanded course minus the
            commanded speed [m/s].
        cross_track: distance of the reference point from the path (the line through the
            start along the commanded course), positive to port of it [m].
        along_track: distance made good along the path from the start [m].
        propulsion_command: (2,) propeller and rudder command in [-1, 1].
        propeller: propeller rate n / n_max [-], end of step.
        rudder: rudder angle delta [rad] (> 0 turns to port), end of step.
        propeller_thrust: propeller thrust T [N], end of step.
        rudder_force: (3,) the rudder's surge, sway force [N] and yaw moment [N m], body.
        power: ideal (momentum-theory) propeller power at the end of the step [W].
        energy: propulsion energy of the step (trapezoidal in the power) [J].
        ice_resistance: mean ice force against the ship's surge, -F_x ship frame [N].
        ice_map: (2, rows, cols) float32 map of the ice ahead (:mod:`iceship_env.ice_map`).
        n_floes: floes in the DEM window.
    """

    commanded_course: float
    commanded_speed: float
    course: float
    course_error: float
    speed: float
    speed_error: float
    cross_track: float
    along_track: float
    propulsion_command: np.ndarray
    propeller: float
    rudder: float
    propeller_thrust: float
    rudder_force: np.ndarray
    power: float
    energy: float
    ice_resistance: float
    ice_map: np.ndarray
    n_floes: int


def _base_fields(*names: str) -> tuple[ObsField, ...]:
    """The fields of the station-keeping layout called ``names`` (its ice loads, motion)."""
    return tuple(obs_mod.OBS_FIELDS[obs_mod.index_of(n)] for n in names)


def _transit_fields() -> tuple[ObsField, ...]:
    c = obs_mod.OBS_CLIP
    motion = _base_fields("u", "v", "r")
    passage = (
        ObsField(
            "course_err",
            "course over ground minus commanded course, wrapped",
            "rad",
            "pi",
            -1.0,
            1.0,
            quantity="course_error",
        ),
        ObsField(
            "heading_err",
            "heading minus commanded course, wrapped",
            "rad",
            "pi",
            -1.0,
            1.0,
            quantity="heading_error",
        ),
        ObsField(
            "speed_err",
            "velocity over ground along the course minus commanded speed",
            "m/s",
            "velocity_scale",
            quantity="speed_error",
        ),
        ObsField(
            "speed_cmd",
            "commanded speed over ground",
            "m/s",
            "velocity_scale",
            0.0,
            c,
            quantity="commanded_speed",
        ),
        ObsField(
            "cross_track",
            "distance from the path (through the start along the commanded course), to port",
            "m",
            "cross_track_scale",
            quantity="cross_track",
        ),
    )
    loads = _base_fields(
        "ice_fx_mean",
        "ice_fy_mean",
        "ice_fz_mean",
        "ice_mz_mean",
        "ice_fx_peak",
        "ice_fy_peak",
        "ice_fz_peak",
        "ice_mz_peak",
    )
    propulsion = (
        ObsField(
            "prop_rate",
            "propeller rate n / n_max, end of step",
            "-",
            "1",
            -1.5,
            1.5,
            quantity="propeller",
        ),
        ObsField(
            "rudder_angle",
            "rudder angle (> 0 to port), end of step",
            "rad",
            "max_rudder",
            -1.5,
            1.5,
            quantity="rudder",
        ),
        ObsField(
            "prop_thrust",
            "propeller thrust, end of step",
            "N",
            "bollard_thrust",
            -1.5,
            1.5,
            quantity="propeller_thrust",
        ),
        ObsField(
            "rudder_fy",
            "rudder sway force (body), end of step",
            "N",
            "bollard_thrust",
            quantity="rudder_force",
            index=1,
        ),
        ObsField(
            "prop_cmd",
            "propeller command",
            "-",
            "1",
            -1.0,
            1.0,
            quantity="propulsion_command",
            index=0,
        ),
        ObsField(
            "rudder_cmd",
            "rudder command",
            "-",
            "1",
            -1.0,
            1.0,
            quantity="propulsion_command",
            index=1,
        ),
    )
    return motion + passage + loads + propulsion  # fmt: skip


#: The layout of the observation's ``"state"`` vector.
TRANSIT_OBS_FIELDS: tuple[ObsField, ...] = _transit_fields()


def _saturating(x: float) -> float:
    """x^2 / (1 + x^2): quadratic near 0, 1/2 at |x| = 1, bounded by 1."""
    return x * x / (1.0 + x * x)


def transit_reward_terms(
    weights: Mapping[str, float],
    rec: TransitRecord,
    course_tolerance: float,
    speed_tolerance: float,
    ice_force_scale: float,
    power_scale: float,
    dt: float,
    terminated: bool,
) -> dict[str, float]:
    """The named reward terms of a transit step (in :data:`TRANSIT_REWARD_TERMS` order).

    ``course`` -w s(course_error / course_tolerance), ``speed`` -w s(speed_error /
    speed_tolerance) with s(x) = x^2 / (1 + x^2) (each in [-w, 0], -w/2 at one tolerance),
    ``ice_load`` -w peak horizontal |F_ice| over the step / ice_force_scale, ``energy`` -w
    (energy of the step / dt) / power_scale (the mean propeller power as a fraction of its
    bollard power), ``alive`` +w, ``termination`` -w on the terminating step.

    Args:
        weights: weight per term.
        rec: the step's record.
        course_tolerance: [rad]; speed_tolerance: [m/s].
        ice_force_scale: [N]; power_scale: [W].
        dt: the control step [s].
        terminated: whether this step ends the episode.
    """
    return {
        "course": -weights["course"] * _saturating(rec.course_error / course_tolerance),
        "speed": -weights["speed"] * _saturating(rec.speed_error / speed_tolerance),
        "ice_load": -weights["ice_load"] * (rec.ice_force_h_peak / ice_force_scale),
        "energy": -weights["energy"] * (rec.energy / dt) / power_scale,
        "alive": weights["alive"],
        "termination": -weights["termination"] if terminated else 0.0,
    }


def ideal_power(
    thrust: float, u: float, wake_fraction: float, diameter: float, rho: float
) -> float:
    """The momentum-theory (actuator-disk) power of a propeller delivering ``thrust`` [W].

    P = |T| (|u_a| + w_i), u_a = (1 - w_P) u the inflow and
    w_i = (sqrt(u_a^2 + 2 |T| / (rho A)) - |u_a|) / 2 the induced velocity at the disk of
    area A = pi D^2 / 4 (Rankine-Froude): the least power that delivers the thrust, finite
    at the bollard (a real propeller needs its ideal efficiency over its open-water
    efficiency more, typically 1.3-2 times).

    Args:
        thrust: T [N]; u: surge speed [m/s]; wake_fraction: w_P; diameter: D_P [m];
        rho: water density [kg/m^3].
    """
    t = abs(float(thrust))
    ua = abs((1.0 - wake_fraction) * float(u))
    area = 0.25 * math.pi * diameter * diameter
    wi = 0.5 * (math.sqrt(ua * ua + 2.0 * t / (rho * area)) - ua)
    return t * (ua + wi)


#: The DEM windows the transit runs in (``sim.DomainParams.window``).
TRANSIT_WINDOWS = ("follow", "follow_xy")


@dataclass(frozen=True)
class TransitSettings:
    """The transit's own settings (the rest are the base env's :class:`EnvConfig`).

    Attributes:
        commanded_speed_range: (lo, hi) or a fixed commanded speed [m/s].
        commanded_course_range: (lo, hi) or a fixed commanded course from world +x [rad].
        ice_map: the map of the ice ahead.
        tiles: the endless field's tiles (``sim.TileParams``).
        reward_weights: weight per term of :data:`TRANSIT_REWARD_TERMS`.
        course_tolerance: the course error at which the course term is half its weight [rad].
        speed_tolerance: the speed error at which the speed term is half its weight [m/s].
        terminate_cross_track: largest distance from the path [m] (``inf``: never).
        cross_track_scale: scale of the cross-track entry [m].
        window: the DEM window's ``sim.DomainParams.window``: "follow" (in x, periodic in
            y) or "follow_xy" (in x and y over the plane's tiles: any course).
    """

    commanded_speed_range: float | tuple[float, float]
    commanded_course_range: float | tuple[float, float]
    ice_map: IceMapParams
    tiles: sim.TileParams
    reward_weights: dict[str, float]
    course_tolerance: float
    speed_tolerance: float
    terminate_cross_track: float
    cross_track_scale: float
    window: str = "follow"


def transit_reward_weights(overrides: Mapping[str, float] | None) -> dict[str, float]:
    """The default transit weights updated by ``overrides`` (unknown keys are an error)."""
    w = dict(TRANSIT_REWARD_WEIGHTS)
    for k, v in (overrides or {}).items():
        if k not in w:
            raise ValueError(f"unknown reward weight {k!r}; known: {list(w)}")
        w[k] = real_in(f"reward weight {k!r}", v, numpy_scalars=True)
    return w


def _transit_settings(
    preset: str,
    commanded_speed_range: Any,
    commanded_course_range: Any,
    ice_map_params: IceMapParams | None,
    tiles: Any,
    reward_weights: Mapping[str, float] | None,
    course_tolerance: float,
    speed_tolerance: float,
    terminate_cross_track: float,
    cross_track_scale: float,
    window: str = "follow",
) -> TransitSettings:
    """The checked transit settings (None: the preset's command ranges, the defaults)."""
    if not isinstance(preset, str) or preset not in TRANSIT_COMMANDS:
        raise ValueError(f"preset must be one of {tuple(TRANSIT_COMMANDS)}, got {preset!r}")
    cmd = TRANSIT_COMMANDS[preset]
    sb, cb = TRANSIT_BOUNDS["commanded_speed"], TRANSIT_BOUNDS["commanded_course"]
    speed = check_range(
        "commanded_speed_range",
        cmd.speed_range if commanded_speed_range is None else commanded_speed_range,
        *sb,
        lo_open=True,
    )
    course = check_range(
        "commanded_course_range",
        cmd.course_range if commanded_course_range is None else commanded_course_range,
        *cb,
    )
    if ice_map_params is None:
        ice_map_params = IceMapParams()
    if not isinstance(ice_map_params, IceMapParams):
        raise ValueError(f"ice_map must be an IceMapParams or None, got {ice_map_params!r}")
    if tiles is None:
        tiles = TRANSIT_TILES
    if not isinstance(tiles, sim.TileParams):
        raise ValueError(f"tiles must be a sim.TileParams or None, got {tiles!r}")
    if window not in TRANSIT_WINDOWS:
        raise ValueError(f"window must be one of {TRANSIT_WINDOWS}, got {window!r}")
    stop = terminate_cross_track
    if not (isinstance(stop, (int, float)) and stop == math.inf):
        stop = positive("terminate_cross_track (or math.inf)", stop, numpy_scalars=True)
    return TransitSettings(
        commanded_speed_range=speed,
        commanded_course_range=course,
        ice_map=ice_map_params,
        tiles=tiles,
        reward_weights=transit_reward_weights(reward_weights),
        course_tolerance=positive("course_tolerance", course_tolerance, numpy_scalars=True),
        speed_tolerance=positive("speed_tolerance", speed_tolerance, numpy_scalars=True),
        terminate_cross_track=float(stop),
        cross_track_scale=positive("cross_track_scale", cross_track_scale, numpy_scalars=True),
        window=window,
    )


def transit_vessel(vessel: Any, propulsion: Any) -> Any:
    """The free ship: ``vessel`` (default ``VesselParams()``) without lines or thrusters.

    Its mooring becomes kind ``"none"``, its thrusters get no capacity (the propeller and the
    rudder drive it), its ``propulsion`` is ``propulsion`` (default: the vessel's, else
    ``PropulsionParams()``).
    """
    from sim.ship.mooring import MooringParams
    from sim.ship.propulsion import PropulsionParams
    from sim.ship.thrusters import ThrusterParams
    from sim.ship.vessel import VesselParams

    if vessel is not None and not isinstance(vessel, VesselParams):
        raise ValueError(f"vessel must be a sim.ship.vessel.VesselParams or None, got {vessel!r}")
    if propulsion is not None and not isinstance(propulsion, PropulsionParams):
        raise ValueError(f"propulsion must be a PropulsionParams or None, got {propulsion!r}")
    vp = VesselParams() if vessel is None else vessel
    pp = propulsion or vp.propulsion or PropulsionParams()
    return replace(
        vp,
        mooring=MooringParams(kind="none"),
        thrusters=ThrusterParams(max_surge=0.0, max_sway=0.0, max_yaw=0.0),
        propulsion=pp,
    )


class PackIceTransitEnv(PackIceShipEnv):
    """Keep a commanded course and speed through pack ice under own power (3-D DEM ice).

    The ship (by default the ship-shaped hull ``HullParams.ship_shaped()``, 100 m x 20 m,
    6 m draft) is free (mooring kind ``"none"``) and driven by a main propeller and a
    rudder (``sim.ship.propulsion``, after the MMG standard method). It starts at rest,
    its propeller stopped, heading along the episode's commanded course (from world +x,
    drawn from the preset's range) and has to reach and keep the commanded speed over
    ground along it. The DEM runs in a window (``domain``: 400 m along x by 140 m, periodic
    in y) that follows the ship through an endless ice field of tiles, a deterministic
    function of the seed and of the position (``sim.ice.tiles``; ``DomainParams(
    ice_inflow="fresh", window="follow")``); the ice drifts with a current as in
    ``PackIceShip-v0``.

    **Action**: ``Box(-1, 1, (2,), float32)``: the propeller command (the fraction of the
    maximum rate, ahead positive) and the rudder command (the fraction of the maximum
    rudder angle, 35 deg; positive turns to port); the rate and the angle follow at their
    rate limits (20 s stop to full; 2.32 deg/s). Out-of-range values are clipped; NaN raises
    ``ValueError``.

    **Observation**: ``Dict`` of

    * ``"state"``: ``Box(low, high, (22,), float32)``, the entries of :attr:`OBS_FIELDS`
      (docs/transit.md's table; ``iceship_env.observation.observation_table(fields=...)``):
      the own motion (u, v, r), the course and heading errors (/ pi), the speed error and
      the commanded speed (/ velocity_scale, 2 m/s), the cross-track error (/ 50 m), the hull
      ice loads (mean and peak over the step of the ship-frame force and yaw moment, as in
      ``PackIceShip-v0``, / 1 MN and 20 MN m), the propeller rate, the rudder angle
      (/ its maximum), the propeller thrust and the rudder's sway force (/ the bollard
      thrust) and the two commands;
    * ``"ice_map"``: ``Box(0, [1, 10], (2, rows, cols), float32)``, the map of the ice ahead
      (:mod:`iceship_env.ice_map`; default 8 x 8 cells of 20 m x 10 m from midship to 160
      m ahead, 80 m wide): channel 0 the concentration, channel 1 the mean thickness of the
      ice in the cell / 2 m. ``[c, i, j]``: row i along the ship's x from the near edge,
      column j along y from starboard to port.

    **Reward**: the sum, in order, of ``info["reward_terms"]`` (:func:`transit_reward_terms`):
    ``course``, ``speed`` (each -w s(error / tolerance), s(x) = x^2 / (1 + x^2); 10 deg and
    0.5 m/s), ``ice_load`` (-w peak horizontal |F_ice| / 1 MN), ``energy`` (-w mean ideal
    propeller power / its bollard value), ``alive`` (+w) and ``termination`` (-w). Default
    weights: course 1, speed 1, ice_load 0.1, energy 0.1, alive 1, termination 100.

    **Termination**: the ship farther than ``terminate_cross_track`` (100 m) from the path
    ("off_track"), or a simulation failure ("sim_error"). Truncation: ``max_episode_steps``
    (600 control steps = 10 min via ``gym.make``).

    **Seeding**: as ``PackIceShip-v0``: ``reset(seed=s)`` seeds ``self.np_random``, draws the
    conditions in the order of :attr:`OPTION_KEYS` (the ice's, then the commanded speed and
    course; always all of them) and seeds the endless field with ``s``.

    Args:
        preset: "calm", "moderate" (default) or "severe" (``iceship_env.transit_presets``).
        commanded_speed_range: (lo, hi) or a fixed commanded speed [m/s] (default: the
            preset's).
        commanded_course_range: (lo, hi) or a fixed commanded course from world +x [rad]
            (default: the preset's).
        control_dt, dem_dt, domain, current_speed_range, current_direction_range,
        drift_turn_rate_range, thickness_choices, floe_diameter_choices,
        concentration_range, drift_direction_limits, return_load_history, render_mode,
        render_size: as ``PackIceShipEnv`` (``domain`` is the DEM window, length along x).
        ice_map: the map's extent and resolution (``IceMapParams``).
        tiles: the endless field's tiles (``sim.TileParams``; leads, dense bands; default
            ``TileParams(length=100.0)``).
        hull: the hull (default ``HullParams.ship_shaped()``).
        vessel: the ship's ``VesselParams`` (its mooring and thrusters replaced).
        propulsion: the ``PropulsionParams`` (default: the vessel's, else the defaults).
        reward_weights: overrides of :data:`TRANSIT_REWARD_WEIGHTS`.
        course_tolerance: [rad]; speed_tolerance: [m/s] (see the reward).
        terminate_cross_track: [m] (``math.inf``: never).
        window: "follow" (default: the window follows the ship in x, periodic in y; courses
            within +-atan(W / (L/2))) or "follow_xy" (it follows in x and y over the plane's
            tiles: any course, turns).
        cross_track_scale: [m]; ice_force_scale: [N]; ice_moment_scale: [N m];
        velocity_scale: [m/s]; yaw_rate_scale: [rad/s]: observation scales.
    """

    OBS_FIELDS = TRANSIT_OBS_FIELDS
    PRESETS = TRANSIT_PRESETS
    OPTION_KEYS = CONDITION_KEYS + TRANSIT_KEYS

    def __init__(
        self,
        preset: str | None = None,
        commanded_speed_range: float | tuple[float, float] | None = None,
        commanded_course_range: float | tuple[float, float] | None = None,
        control_dt: float = 1.0,
        dem_dt: float | None = None,
        domain: tuple[float, float] | None = None,
        current_speed_range: float | tuple[float, float] | None = None,
        current_direction_range: float | tuple[float, float] | None = None,
        drift_turn_rate_range: float | tuple[float, float] | None = None,
        thickness_choices: float | tuple[float, ...] | None = None,
        floe_diameter_choices: float | tuple[float, ...] | None = None,
        concentration_range: float | tuple[float, float] | None = None,
        drift_direction_limits: tuple[float, float] | None = None,
        ice_map: IceMapParams | None = None,
        tiles: Any = None,
        hull: HullParams | None = None,
        vessel: Any = None,
        propulsion: Any = None,
        reward_weights: Mapping[str, float] | None = None,
        course_tolerance: float = math.radians(10.0),
        speed_tolerance: float = 0.5,
        terminate_cross_track: float = 100.0,
        cross_track_scale: float = 50.0,
        window: str = "follow",
        ice_force_scale: float = TRANSIT_SCALES["ice_force_scale"],
        ice_moment_scale: float = TRANSIT_SCALES["ice_moment_scale"],
        velocity_scale: float = TRANSIT_SCALES["velocity_scale"],
        yaw_rate_scale: float = TRANSIT_SCALES["yaw_rate_scale"],
        return_load_history: bool = False,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (800, 400),
    ) -> None:
        name = DEFAULT_TRANSIT_PRESET if preset is None else preset
        self.transit = _transit_settings(
            name, commanded_speed_range, commanded_course_range, ice_map, tiles,
            reward_weights, course_tolerance, speed_tolerance, terminate_cross_track,
            cross_track_scale, window,
        )  # fmt: skip
        super().__init__(
            scenario="random",
            mooring=None,
            vessel=transit_vessel(vessel, propulsion),
            control_dt=control_dt,
            dem_dt=dem_dt,
            domain=domain,
            current_speed_range=current_speed_range,
            current_direction_range=current_direction_range,
            drift_turn_rate_range=drift_turn_rate_range,
            thickness_choices=thickness_choices,
            floe_diameter_choices=floe_diameter_choices,
            concentration_range=concentration_range,
            drift_direction_limits=drift_direction_limits,
            terminate_radius=math.inf,
            ice_force_scale=ice_force_scale,
            ice_moment_scale=ice_moment_scale,
            velocity_scale=velocity_scale,
            yaw_rate_scale=yaw_rate_scale,
            return_load_history=return_load_history,
            render_mode=render_mode,
            render_size=render_size,
            hull=HullParams.ship_shaped() if hull is None else hull,
            preset=name,
            ice_inflow="fresh",
        )
        self._check_window()

    # ------------------------------------------------------------------ settings
    @property
    def reward_weights(self) -> dict[str, float]:  # type: ignore[override]
        """The weight of each reward term (:data:`TRANSIT_REWARD_TERMS`)."""
        return self.transit.reward_weights

    @property
    def propulsion_params(self) -> Any:
        """The ship's ``sim.ship.propulsion.PropulsionParams``."""
        return self.vessel_params.propulsion

    @property
    def power_scale(self) -> float:
        """The ideal propeller power at the bollard thrust [W] (the energy term's scale)."""
        pp = self.propulsion_params
        rho = sim.WaterParams().density
        return ideal_power(self.scales["bollard_thrust"], 0.0, pp.wake_fraction,
                           pp.propeller_diameter, rho)  # fmt: skip

    def _check_window(self) -> None:
        """Refuse a map that reaches beyond the DEM window, or a course it cannot hold."""
        length, width = self.domain
        m = self.transit.ice_map
        half = 0.5 * length
        if max(abs(m.x_min), abs(m.x_max)) > half or m.half_width > 0.5 * width:
            raise ValueError(
                f"ice_map (x in [{m.x_min:g}, {m.x_max:g}] m, |y| <= {m.half_width:g} m) must lie "
                f"in the DEM window about the ship (|x| <= {half:g} m, |y| <= {0.5 * width:g} m): "
                "shrink the map or widen domain"
            )
        if self.transit.window == "follow_xy":
            return  # the window follows in y too: any course
        c = self.transit.commanded_course_range
        lo, hi = (c, c) if isinstance(c, float) else c
        # the y-periodic window brings the ship back to its own track after W / tan(course)
        # along x: that must lie beyond the window's half length (its wake is dropped there)
        worst = max(abs(math.tan(lo)), abs(math.tan(hi)))
        if worst * half > width:
            raise ValueError(
                f"commanded_course_range ({math.degrees(lo):.4g} to {math.degrees(hi):.4g} deg) "
                f"is wider than the window {length:g} m x {width:g} m holds: |course| <= "
                f"{math.degrees(math.atan(width / half)):.4g} deg"
            )

    # ------------------------------------------------------------------ hooks: spaces
    def _scale_table(self) -> dict[str, float]:
        """The base scales plus the rudder's, the bollard thrust and the cross-track scale."""
        pp = self.config.vessel_params.propulsion
        return {
            **self.config.scales,
            "max_rudder": float(pp.max_rudder),
            "bollard_thrust": float(pp.bollard_pull / (1.0 - pp.thrust_deduction)),
            "cross_track_scale": float(self.transit.cross_track_scale),
        }

    def _action_space(self) -> spaces.Space:
        """The action space: propeller and rudder command in [-1, 1]."""
        return spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)

    def _observation_space(self) -> spaces.Space:
        """``Dict(state=Box(OBS_FIELDS' bounds), ice_map=Box(0, [1, 10], (2, rows, cols)))``."""
        shape = self.transit.ice_map.shape
        high = np.empty(shape, dtype=np.float32)
        high[0], high[1] = 1.0, obs_mod.OBS_CLIP
        return spaces.Dict(
            {
                "state": spaces.Box(self._obs_low, self._obs_high, dtype=np.float32),
                "ice_map": spaces.Box(np.zeros(shape, np.float32), high, dtype=np.float32),
            }
        )

    # ------------------------------------------------------------------ hooks: reset
    def _draw_conditions(self, options: Mapping[str, Any]) -> TransitConditions:
        """The ice's conditions (the base's draw), then the commanded speed and course."""
        base = super()._draw_conditions(options)
        rng = self.np_random
        drawn = {
            "commanded_speed": draw(rng, self.transit.commanded_speed_range),
            "commanded_course": draw(rng, self.transit.commanded_course_range),
        }
        for k in TRANSIT_KEYS:
            if k in options:
                lo, hi = TRANSIT_BOUNDS[k]
                drawn[k] = real_in(f"reset option {k!r}", options[k], lo, hi,
                                   lo_open=k == "commanded_speed", numpy_scalars=True)  # fmt: skip
        return TransitConditions(**vars(base), **drawn)

    def _scenario(self, c: Conditions) -> sim.Scenario:
        """The base scenario on a window that follows the ship, the bow on the course."""
        sc = super()._scenario(c)
        length, width = self.domain
        dom = sim.DomainParams(
            length, width, ice_inflow="fresh", window=self.transit.window, tiles=self.transit.tiles
        )
        return sc.replace(domain=dom, hull_heading=float(c.commanded_course))  # type: ignore[attr-defined]

    def _make_radar(self, s: sim.Simulation) -> None:
        """No radar: the transit's ice sensor is the map of :meth:`_measure`."""
        return None

    # ------------------------------------------------------------------ hooks: step
    def _apply_action(self, action: Any) -> None:
        """Set the propulsion command: (2,) propeller and rudder in [-1, 1], clipped."""
        self.sim.set_propulsion_command(checked_action(action, 2))

    def _measure(self, rows: np.ndarray, error: str | None) -> TransitRecord:
        """The record of the control step: the ship, its loads, the passage and the map.

        Args:
            rows: (k, LOAD_COLUMNS) the step's load rows (k = 0 at reset and after a failure).
            error: the simulation's failure in this step, or None.
        """
        s = self.sim
        st = s.vessel_state()
        c: TransitConditions = self.conditions  # type: ignore[assignment]
        eta, nu = st.eta, st.nu
        psi = float(eta[2])
        k = rows.shape[0]
        loads = hull_loads(rows, rows[:, LOAD_SLICES["eta"]][:, 2] if k else np.zeros(0))
        co, si = math.cos(psi), math.sin(psi)
        vg = np.array([co * nu[0] - si * nu[1], si * nu[0] + co * nu[1]])  # over ground
        eps = COURSE_REGULARISATION
        course = wrap_angle(math.atan2(vg[1] + eps * si, vg[0] + eps * co))
        chi, speed_cmd = float(c.commanded_course), float(c.commanded_speed)
        start = st.station[:2]  # the start pose: the free ship's station
        d = eta[:2] - start
        pp = self.propulsion_params
        power = ideal_power(st.propeller_thrust, nu[0], pp.wake_fraction,
                            pp.propeller_diameter, s.scenario.water.density)  # fmt: skip
        prev = self.last_step
        energy = 0.5 * (prev.power + power) * self.dt if k and prev is not None else 0.0
        radius = 0.5 * s.floe_diameters
        dom = s.scenario.domain
        grid = ice_map(self.transit.ice_map, s.positions[:, :2], radius, s.floe_thicknesses,
                       eta[:2], psi, period=(dom.length, dom.width))  # fmt: skip
        grid[1] = np.minimum(grid[1], obs_mod.OBS_CLIP)
        z2 = np.zeros(2)
        return TransitRecord(
            t=float(s.t),
            eta=eta,
            nu=nu,
            thrust=st.thrust,
            command=st.command,
            station=st.station,
            tension=st.tension,
            anchors=st.anchors_world,
            fairleads=st.fairleads_world,
            offset_vector=z2,
            mooring_centre=eta[:2].copy(),
            offset=0.0,
            pos_err=z2.copy(),
            heading_error=wrap_angle(psi - chi),
            rows=rows,
            tension_max=0.0,
            radar=np.zeros(0),
            drift_rel=z2.copy(),
            current=self.drift.velocity,
            sim_error=error,
            commanded_course=chi,
            commanded_speed=speed_cmd,
            course=course,
            course_error=wrap_angle(course - chi),
            speed=float(math.hypot(vg[0], vg[1])),
            speed_error=float(vg[0] * math.cos(chi) + vg[1] * math.sin(chi) - speed_cmd),
            cross_track=float(-d[0] * math.sin(chi) + d[1] * math.cos(chi)),
            along_track=float(d[0] * math.cos(chi) + d[1] * math.sin(chi)),
            propulsion_command=st.propulsion_command,
            propeller=float(st.propeller),
            rudder=float(st.rudder),
            propeller_thrust=float(st.propeller_thrust),
            rudder_force=st.rudder_force,
            power=float(power),
            energy=float(energy),
            ice_resistance=float(-loads["ice_force"][0]),
            ice_map=grid,
            n_floes=int(s.n_floes),
            **loads,
        )

    def _observation(self, rec: StepRecord) -> dict[str, np.ndarray]:  # type: ignore[override]
        """``{"state": the scaled OBS_FIELDS of the record, "ice_map": its map}``."""
        state = super()._observation(rec)
        return {"state": state, "ice_map": rec.ice_map.copy()}  # type: ignore[attr-defined]

    def _termination_reason(self, rec: StepRecord) -> str | None:
        """The reason "off_track" beyond ``terminate_cross_track`` of the path, else None."""
        off = abs(rec.cross_track) > self.transit.terminate_cross_track  # type: ignore[attr-defined]
        return "off_track" if off else None

    def _reward_terms(self, rec: StepRecord, terminated: bool) -> dict[str, float]:
        """The named transit reward terms (:func:`transit_reward_terms`)."""
        return transit_reward_terms(
            self.reward_weights,
            rec,  # type: ignore[arg-type]
            self.transit.course_tolerance,
            self.transit.speed_tolerance,
            self.scales["ice_force_scale"],
            self.power_scale,
            self.dt,
            terminated,
        )

    def _info(
        self, rec: StepRecord, terms: dict[str, float] | None, reason: str | None
    ) -> dict[str, Any]:
        """The info dict of a record (copies)."""
        r: TransitRecord = rec  # type: ignore[assignment]
        return {
            "t": r.t,
            "eta": r.eta.copy(),
            "nu": r.nu.copy(),
            "course": r.course,
            "course_error": r.course_error,
            "heading_error": r.heading_error,
            "speed": r.speed,
            "speed_error": r.speed_error,
            "cross_track": r.cross_track,
            "along_track": r.along_track,
            "commanded_course": r.commanded_course,
            "commanded_speed": r.commanded_speed,
            "ice_force": r.ice_force.copy(),
            "ice_moment": r.ice_moment.copy(),
            "ice_force_peak": r.ice_force_peak.copy(),
            "ice_moment_peak": r.ice_moment_peak.copy(),
            "ice_force_world": r.ice_force_world.copy(),
            "ice_force_h_peak": float(r.ice_force_h_peak),
            "ice_resistance": r.ice_resistance,
            "n_contacts": int(r.n_contacts),
            "n_floes": r.n_floes,
            "propulsion_command": r.propulsion_command.copy(),
            "propeller": r.propeller,
            "rudder": r.rudder,
            "propeller_thrust": r.propeller_thrust,
            "rudder_force": r.rudder_force.copy(),
            "power": r.power,
            "energy": r.energy,
            "current": r.current.copy(),
            "reward_terms": dict(terms) if terms is not None else {},
            "termination_reason": reason,
            "hull_contacts": hull_contacts_info(self.sim, rec),
        }
