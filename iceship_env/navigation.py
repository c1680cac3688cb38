"""PackIceNavigation-v0: reach a goal line across heterogeneous pack ice, in a channel.

See :class:`PackIceNavigationEnv`, a subclass of :class:`iceship_env.transit.PackIceTransitEnv`
(the same ship, propeller and rudder, the window that follows it through the endless field)
whose hooks it overrides: a goal line 1 km ahead, a channel of bounded width, tiles with
dense bands and leads (:mod:`sim.ice.tile_features`), the hull's work on the ice measured
from the load rows, and the task's own observation, reward and termination.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from sim.checks import positive, real_in
from sim.step.world_step import LOAD_SLICES

from . import observation as obs_mod
from .conditions import Conditions
from .ice_map import IceMapParams
from .navigation_presets import (
    DEFAULT_NAVIGATION_PRESET,
    NAVIGATION_CHANNEL,
    NAVIGATION_GOAL_DISTANCE,
    NAVIGATION_HEADING_RANGE,
    NAVIGATION_PRESETS,
    NAVIGATION_SPEEDS,
    NAVIGATION_TILES,
    NAVIGATION_WINDOW,
)
from .observation import ObsField, wrap_angle
from .record import StepRecord
from .transit import PackIceTransitEnv, TransitRecord

__all__ = [
    "NAVIGATION_ICE_MAP",
    "NAVIGATION_OBS_FIELDS",
    "NAVIGATION_REWARD_TERMS",
    "NAVIGATION_REWARD_WEIGHTS",
    "NavigationRecord",
    "PackIceNavigationEnv",
    "hull_work",
    "navigation_reward_terms",
]

#: The reward's terms, in the order they are summed.
NAVIGATION_REWARD_TERMS: tuple[str, ...] = ("progress", "ice_work", "energy", "hull_load", "goal")
#: The default weight of each term (``reward_weights`` overrides them).
NAVIGATION_REWARD_WEIGHTS: dict[str, float] = {
    "progress": 1.0,
    "ice_work": 1.0,
    "energy": 1.0,
    "hull_load": 1.0,
    "goal": 100.0,
}
#: The map of the ice ahead: 200 m ahead of midship, 70 m to either side, 10 m cells.
NAVIGATION_ICE_MAP = IceMapParams(x_min=0.0, x_max=200.0, half_width=70.0, rows=20, cols=14)
#: The termination reasons of the task (besides "sim_error").
NAVIGATION_REASONS = ("goal", "left_channel", "stuck", "hull_load")


@dataclass(frozen=True)
class NavigationRecord(TransitRecord):
    """What a navigation step measured: a :class:`TransitRecord` and the passage to the goal.

    The transit's commanded course is the start heading (from the channel axis, world +x)
    and its path the line through the start along it; the navigation reads these instead:

    Attributes:
        goal_distance: from the reference point to the goal point (the goal line's
            intersection with the channel's centre line) [m].
        goal_bearing: its bearing from the heading, wrapped, > 0 to port [rad].
        goal_x: distance along +x left to the goal line [m] (< 0: crossed).
        channel_offset: the reference point's y from the channel's centre line, > 0 to
            port of +x [m].
        heading: heading from the channel axis, wrapped [rad].
        course_axis: course over ground from the channel axis, wrapped [rad].
        ice_work: work the hull did on the ice over the step [J] (:func:`hull_work`).
        ice_impulse: horizontal impulse of the ice on the hull over the step, the sum
            of |F_h| dt over the DEM steps [N s].
        stuck_time: time so far below the stuck speed, since the last time above it [s].
        progress: the step's decrease of ``goal_distance`` [m].
    """

    goal_distance: float
    goal_bearing: float
    goal_x: float
    channel_offset: float
    heading: float
    course_axis: float
    ice_work: float
    ice_impulse: float
    stuck_time: float
    progress: float


def _field(name: str, meaning: str, unit: str, scale: str, lo: float, hi: float,
           quantity: str, index: int | None = None) -> ObsField:  # fmt: skip
    return ObsField(name, meaning, unit, scale, lo, hi, quantity=quantity, index=index)


def _navigation_fields() -> tuple[ObsField, ...]:
    base = obs_mod.OBS_FIELDS
    c = obs_mod.OBS_CLIP

    def named(*names: str) -> tuple[ObsField, ...]:
        return tuple(base[obs_mod.index_of(n)] for n in names)

    from .transit import TRANSIT_OBS_FIELDS

    def transit(*names: str) -> tuple[ObsField, ...]:
        return tuple(TRANSIT_OBS_FIELDS[obs_mod.index_of(n, TRANSIT_OBS_FIELDS)] for n in names)

    passage = (
        _field("goal_bearing", "bearing of the goal point from the heading, > 0 to port",
               "rad", "pi", -1.0, 1.0, "goal_bearing"),
        _field("goal_distance", "distance to the goal point", "m", "goal_scale", 0.0, c,
               "goal_distance"),
        _field("goal_x", "distance along the channel axis left to the goal line", "m",
               "goal_scale", -c, c, "goal_x"),
        _field("heading", "heading from the channel axis", "rad", "pi", -1.0, 1.0, "heading"),
        _field("course", "course over ground from the channel axis", "rad", "pi", -1.0, 1.0,
               "course_axis"),
        _field("speed", "speed over ground", "m/s", "velocity_scale", 0.0, c, "speed"),
        _field("channel_offset", "offset from the channel's centre line, > 0 to port", "m",
               "channel_half_width", -c, c, "channel_offset"),
    )  # fmt: skip
    return (
        named("u", "v", "r")
        + passage
        + named("ice_fx_mean", "ice_fy_mean", "ice_fz_mean", "ice_mz_mean",
                "ice_fx_peak", "ice_fy_peak", "ice_fz_peak", "ice_mz_peak")
        + transit("prop_rate", "rudder_angle", "prop_thrust", "rudder_fy", "prop_cmd",
                  "rudder_cmd")
    )  # fmt: skip


#: The layout of the observation's ``"state"`` vector.
NAVIGATION_OBS_FIELDS: tuple[ObsField, ...] = _navigation_fields()


def hull_work(rows: np.ndarray, dt: float) -> tuple[float, float]:
    """The work the hull did on the ice and the ice's impulse on it, over load rows.

    Per DEM step the hull's power into the ice is P = -(F . v + M_z r): F the ice force on
    the hull (world), v the reference point's velocity over ground (the body velocity
    rotated by the heading), M_z the ice's yaw moment about the reference point and r the
    yaw rate (sum over the contacts of F_k . (v + omega x r_k), exactly, for a rigid hull
    moving in the plane). Work = sum P dt; it counts both the kinetic energy given to the
    floes and what the contacts dissipate; < 0 when drifting ice pushes the ship.

    Args:
        rows: (k, LOAD_COLUMNS) load rows of ``Simulation.step`` (world frame).
        dt: the DEM step [s].

    Returns:
        (work [J], horizontal impulse sum |F_h| dt [N s]).
    """
    if rows.shape[0] == 0:
        return 0.0, 0.0
    f = rows[:, LOAD_SLICES["force"]]
    mz = rows[:, LOAD_SLICES["moment"]][:, 2]
    eta, nu = rows[:, LOAD_SLICES["eta"]], rows[:, LOAD_SLICES["nu"]]
    c, s = np.cos(eta[:, 2]), np.sin(eta[:, 2])
    vx = c * nu[:, 0] - s * nu[:, 1]
    vy = s * nu[:, 0] + c * nu[:, 1]
    power = -(f[:, 0] * vx + f[:, 1] * vy + mz * nu[:, 2])
    return float(power.sum() * dt), float(np.hypot(f[:, 0], f[:, 1]).sum() * dt)


def navigation_reward_terms(
    weights: Mapping[str, float],
    rec: NavigationRecord,
    scales: Mapping[str, float],
    hull_load_threshold: float,
    reason: str | None,
) -> dict[str, float]:
    """The named reward terms of a navigation step (:data:`NAVIGATION_REWARD_TERMS` order).

    ``progress`` +w (decrease of the goal distance) / ``progress_scale`` (10 m); ``ice_work``
    -w (the hull's work on the ice) / ``work_scale`` (10 MJ); ``energy`` -w (propulsion
    energy) / ``energy_scale`` (100 MJ); ``hull_load`` -w max(0, peak horizontal |F_ice| -
    threshold) / threshold; ``goal`` +w on the step that reaches the goal line.

    Args:
        weights: weight per term.
        rec: the step's record.
        scales: ``progress_scale`` [m], ``work_scale`` [J], ``energy_scale`` [J].
        hull_load_threshold: [N].
        reason: the step's termination reason, or None.
    """
    over = max(0.0, rec.ice_force_h_peak - hull_load_threshold) / hull_load_threshold
    return {
        "progress": weights["progress"] * rec.progress / scales["progress_scale"],
        "ice_work": -weights["ice_work"] * rec.ice_work / scales["work_scale"],
        "energy": -weights["energy"] * rec.energy / scales["energy_scale"],
        "hull_load": -weights["hull_load"] * over,
        "goal": weights["goal"] if reason == "goal" else 0.0,
    }


def navigation_reward_weights(overrides: Mapping[str, float] | None) -> dict[str, float]:
    """The default navigation weights updated by ``overrides`` (unknown keys are an error)."""
    w = dict(NAVIGATION_REWARD_WEIGHTS)
    for k, v in (overrides or {}).items():
        if k not in w:
            raise ValueError(f"unknown reward weight {k!r}; known: {list(w)}")
        w[k] = real_in(f"reward weight {k!r}", v, numpy_scalars=True)
    return w


@dataclass(frozen=True)
class NavigationSettings:
    """The navigation's own settings.

    Attributes:
        goal_distance: the goal line's distance ahead of the start along +x [m].
        channel: (y lo, y hi) the channel's banks in the window [m].
        reward_weights: weight per term of :data:`NAVIGATION_REWARD_TERMS`.
        stuck_speed: speed over ground below which the ship counts as stuck [m/s].
        stuck_time: time below it that ends the episode [s].
        stuck_grace: time from the start before stuck time counts (to get under way) [s].
        hull_load_threshold: peak horizontal ice force the hull-load term starts at [N].
        hull_load_limit: peak horizontal ice force that ends the episode [N].
        target_speed: the baselines' speed over ground (not observed) [m/s].
    """

    goal_distance: float
    channel: tuple[float, float]
    reward_weights: dict[str, float]
    stuck_speed: float
    stuck_time: float
    stuck_grace: float
    hull_load_threshold: float
    hull_load_limit: float
    target_speed: float

    @property
    def centre(self) -> float:
        """The y of the channel's centre line [m]."""
        return 0.5 * (self.channel[0] + self.channel[1])

    @property
    def half_width(self) -> float:
        """Half the channel's width [m]."""
        return 0.5 * (self.channel[1] - self.channel[0])


class PackIceNavigationEnv(PackIceTransitEnv):
    """Reach a goal line 1 km ahead across heterogeneous pack ice, in a channel (3-D DEM ice).

    The transit's ship (the 100 m x 20 m ship-shaped hull, a free ship with its propeller
    and rudder; :class:`~iceship_env.transit.PackIceTransitEnv`) starts at rest on the
    centre line of a channel ``channel`` (y in [25, 175] m of the window's periodic 200 m
    width; the window follows the ship along x), its heading within +-5 deg of the axis
    (world +x). The ice is the preset's pack with, per 200 m tile, a dense band of bounded
    width and a lead along the route (:data:`~iceship_env.navigation_presets.NAVIGATION_TILES`,
    drawn from the seed: the same seed, the same ice), so the path chosen matters.

    **Action**: as the transit, ``Box(-1, 1, (2,), float32)``: propeller, rudder.

    **Observation**: ``Dict`` of ``"state"`` ``Box((24,), float32)``, the entries of
    :attr:`OBS_FIELDS` (docs/navigation.md's table: own motion, the goal's bearing and
    distances, heading, course and speed, the offset in the channel, the hull ice loads
    mean and peak, propeller and rudder states), and ``"ice_map"`` ``Box(0, [1, 10, 1],
    (3, 20, 14), float32)``: the transit's map of the ice ahead (concentration, mean
    thickness / 2 m) over 200 m ahead and 70 m to either side in 10 m cells, plus channel 2,
    the fraction of each cell inside the channel.

    **Reward**: the sum of ``info["reward_terms"]`` (:func:`navigation_reward_terms`):
    ``progress``, ``ice_work``, ``energy``, ``hull_load``, ``goal``.

    **Termination** (``info["termination_reason"]``): "goal" (the reference point crosses
    the goal line), "left_channel" (it leaves the channel), "stuck" (below ``stuck_speed``
    for ``stuck_time`` after ``stuck_grace``), "hull_load" (a peak horizontal ice force
    above ``hull_load_limit``), "sim_error". Truncation: ``max_episode_steps`` (1500 control
    steps = 25 min via ``gym.make``).

    **Seeding**: as the transit (the conditions, then the start heading and the baselines'
    speed, drawn from ``self.np_random``; the field from the seed).

    Args:
        preset: "calm", "moderate" (default) or "severe" (``iceship_env.navigation_presets``).
        goal_distance: [m]; channel: (y lo, y hi) [m] inside the window's width.
        reward_weights: overrides of :data:`NAVIGATION_REWARD_WEIGHTS`.
        stuck_speed: [m/s]; stuck_time, stuck_grace: [s].
        hull_load_threshold, hull_load_limit: [N].
        progress_scale: [m]; work_scale, energy_scale: [J] (the reward's scales).
        tiles: the field's tiles (default the preset's ``FeatureTiles``).
        ice_map: the map (default :data:`NAVIGATION_ICE_MAP`).
        **kwargs: the transit's other arguments (``control_dt``, ``domain``, ``hull``, ...).
    """

    OBS_FIELDS = NAVIGATION_OBS_FIELDS
    PRESETS = NAVIGATION_PRESETS

    def __init__(
        self,
        preset: str | None = None,
        goal_distance: float = NAVIGATION_GOAL_DISTANCE,
        channel: tuple[float, float] = NAVIGATION_CHANNEL,
        reward_weights: Mapping[str, float] | None = None,
        stuck_speed: float = 0.2,
        stuck_time: float = 60.0,
        stuck_grace: float = 60.0,
        hull_load_threshold: float = 2.0e6,
        hull_load_limit: float = 2.0e7,
        progress_scale: float = 10.0,
        work_scale: float = 1.0e7,
        energy_scale: float = 1.0e8,
        tiles: Any = None,
        ice_map: IceMapParams | None = None,
        **kwargs: Any,
    ) -> None:
        name = DEFAULT_NAVIGATION_PRESET if preset is None else preset
        if not isinstance(name, str) or name not in NAVIGATION_PRESETS:
            raise ValueError(f"preset must be one of {tuple(NAVIGATION_PRESETS)}, got {name!r}")
        if not (isinstance(channel, tuple) and len(channel) == 2):
            raise ValueError(f"channel must be a (y lo, y hi) tuple [m], got {channel!r}")
        lo = real_in("channel[0]", channel[0], 0.0, numpy_scalars=True)
        hi = real_in("channel[1]", channel[1], lo, lo_open=True, numpy_scalars=True)
        limit = positive("hull_load_limit", hull_load_limit, numpy_scalars=True)
        self.navigation = NavigationSettings(
            goal_distance=positive("goal_distance", goal_distance, numpy_scalars=True),
            channel=(lo, hi),
            reward_weights=navigation_reward_weights(reward_weights),
            stuck_speed=positive("stuck_speed", stuck_speed, numpy_scalars=True),
            stuck_time=positive("stuck_time", stuck_time, numpy_scalars=True),
            stuck_grace=real_in("stuck_grace", stuck_grace, 0.0, numpy_scalars=True),
            hull_load_threshold=real_in(
                "hull_load_threshold",
                hull_load_threshold,
                0.0,
                limit,
                lo_open=True,
                numpy_scalars=True,
            ),  # fmt: skip
            hull_load_limit=limit,
            target_speed=NAVIGATION_SPEEDS[name],
        )
        self._nav_scales = {
            "progress_scale": positive("progress_scale", progress_scale, numpy_scalars=True),
            "work_scale": positive("work_scale", work_scale, numpy_scalars=True),
            "energy_scale": positive("energy_scale", energy_scale, numpy_scalars=True),
        }
        kwargs.setdefault("domain", NAVIGATION_WINDOW)
        super().__init__(
            preset=name,
            commanded_speed_range=NAVIGATION_SPEEDS[name],
            commanded_course_range=NAVIGATION_HEADING_RANGE,
            ice_map=NAVIGATION_ICE_MAP if ice_map is None else ice_map,
            tiles=NAVIGATION_TILES[name] if tiles is None else tiles,
            terminate_cross_track=math.inf,
            **kwargs,
        )
        width = self.domain[1]
        if hi > width:
            raise ValueError(f"channel[1] must be <= the window's width {width:g} m, got {hi:g}")
        self._stuck = 0.0

    # ------------------------------------------------------------------ settings
    @property
    def reward_weights(self) -> dict[str, float]:  # type: ignore[override]
        """The weight of each reward term (:data:`NAVIGATION_REWARD_TERMS`)."""
        return self.navigation.reward_weights

    @property
    def goal_x(self) -> float:
        """World x of the goal line [m] (the start's x plus ``goal_distance``)."""
        return 0.5 * self.domain[0] + self.navigation.goal_distance

    # ------------------------------------------------------------------ hooks: spaces
    def _scale_table(self) -> dict[str, float]:
        """The transit's scales plus the goal's and the channel's."""
        return {
            **super()._scale_table(),
            "goal_scale": float(self.navigation.goal_distance),
            "channel_half_width": float(self.navigation.half_width),
        }

    @property
    def reward_scales(self) -> dict[str, float]:
        """The reward's scales (a copy): progress_scale [m], work_scale and energy_scale [J]."""
        return dict(self._nav_scales)

    def _observation_space(self) -> spaces.Space:
        """``Dict(state=Box(OBS_FIELDS' bounds), ice_map=Box(0, [1, 10, 1], (3, rows, cols)))``."""
        rows, cols = self.transit.ice_map.rows, self.transit.ice_map.cols
        high = np.empty((3, rows, cols), dtype=np.float32)
        high[0], high[1], high[2] = 1.0, obs_mod.OBS_CLIP, 1.0
        return spaces.Dict(
            {
                "state": spaces.Box(self._obs_low, self._obs_high, dtype=np.float32),
                "ice_map": spaces.Box(np.zeros_like(high), high, dtype=np.float32),
            }
        )

    # ------------------------------------------------------------------ hooks: reset
    def _scenario(self, c: Conditions) -> Any:
        """The transit's scenario, the ship on the channel's centre line."""
        sc = super()._scenario(c)
        return sc.replace(hull_position=(0.5 * self.domain[0], self.navigation.centre))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        """As the transit's (:class:`PackIceShipEnv.reset`); the stuck clock restarts."""
        self._stuck = 0.0
        return super().reset(seed=seed, options=options)

    # ------------------------------------------------------------------ hooks: step
    def _channel_mask(self, eta: np.ndarray) -> np.ndarray:
        """(rows, cols) fraction of each map cell inside the channel (4 x 4 points a cell)."""
        m = self.transit.ice_map
        k = 4
        xs = m.x_min + (np.arange(m.rows * k) + 0.5) * (m.x_max - m.x_min) / (m.rows * k)
        ys = -m.half_width + (np.arange(m.cols * k) + 0.5) * (2.0 * m.half_width) / (m.cols * k)
        psi = float(eta[2])
        y = eta[1] + math.sin(psi) * xs[:, None] + math.cos(psi) * ys[None, :]
        lo, hi = self.navigation.channel
        inside = ((y >= lo) & (y <= hi)).astype(np.float64)
        return inside.reshape(m.rows, k, m.cols, k).mean(axis=(1, 3))

    def _measure(self, rows: np.ndarray, error: str | None) -> NavigationRecord:
        """The transit's record, the passage to the goal, the hull's work and the map's mask."""
        rec = super()._measure(rows, error)
        nav = self.navigation
        eta = rec.eta
        gx = self.goal_x - float(eta[0])
        gy = nav.centre - float(eta[1])
        dist = math.hypot(gx, gy)
        prev = self.last_step if rows.shape[0] else None
        work, impulse = hull_work(rows, float(self.dem_dt))
        if rows.shape[0]:
            slow = rec.speed < nav.stuck_speed and rec.t > nav.stuck_grace
            self._stuck = self._stuck + self.dt if slow else 0.0
        grid = np.concatenate([rec.ice_map, self._channel_mask(eta)[None].astype(np.float32)])
        base = {f.name: getattr(rec, f.name) for f in dataclasses.fields(rec)}
        base["ice_map"] = grid
        return NavigationRecord(
            **base,
            goal_distance=dist,
            goal_bearing=wrap_angle(math.atan2(gy, gx) - float(eta[2])),
            goal_x=gx,
            channel_offset=float(eta[1]) - nav.centre,
            heading=wrap_angle(float(eta[2])),
            course_axis=rec.course,
            ice_work=work,
            ice_impulse=impulse,
            stuck_time=self._stuck,
            progress=(prev.goal_distance - dist) if prev is not None else 0.0,  # type: ignore[attr-defined]
        )

    def _termination_reason(self, rec: StepRecord) -> str | None:
        """The reason: goal, left_channel, stuck, hull_load (this precedence), or None."""
        r: NavigationRecord = rec  # type: ignore[assignment]
        nav = self.navigation
        if r.goal_x <= 0.0:
            return "goal"
        if abs(r.channel_offset) > nav.half_width:
            return "left_channel"
        if r.stuck_time >= nav.stuck_time:
            return "stuck"
        if r.ice_force_h_peak > nav.hull_load_limit:
            return "hull_load"
        return None

    def _reward_terms(self, rec: StepRecord, terminated: bool) -> dict[str, float]:
        """The named navigation reward terms (:func:`navigation_reward_terms`)."""
        reason = self._termination_reason(rec) if terminated else None
        return navigation_reward_terms(
            self.reward_weights,
            rec,  # type: ignore[arg-type]
            self._nav_scales,
            self.navigation.hull_load_threshold,
            reason,
        )

    def _info(
        self, rec: StepRecord, terms: dict[str, float] | None, reason: str | None
    ) -> dict[str, Any]:
        """The transit's info and the passage: goal, channel, the hull's work and impulse."""
        r: NavigationRecord = rec  # type: ignore[assignment]
        info = super()._info(rec, terms, reason)
        for k in ("commanded_course", "commanded_speed", "course_error", "speed_error",
                  "cross_track", "along_track"):  # fmt: skip
            info.pop(k, None)
        info.update(
            goal_distance=r.goal_distance,
            goal_bearing=r.goal_bearing,
            goal_x=r.goal_x,
            channel_offset=r.channel_offset,
            ice_work=r.ice_work,
            ice_impulse=r.ice_impulse,
            stuck_time=r.stuck_time,
            progress=r.progress,
        )
        return info
