"""PackIceShip-v0: station keeping of a moored, thruster-assisted ship in drifting pack ice.

See :class:`PackIceShipEnv`. Its ``step`` is a fixed sequence of overridable methods (the
HighwayEnv pattern): :meth:`~PackIceShipEnv._apply_action`, :meth:`~PackIceShipEnv._advance`,
:meth:`~PackIceShipEnv._measure` (one :class:`~iceship_env.record.StepRecord` of the step,
which every later stage reads), :meth:`~PackIceShipEnv._observation`,
:meth:`~PackIceShipEnv._termination_reason`, :meth:`~PackIceShipEnv._reward_terms` and
:meth:`~PackIceShipEnv._info`; the spaces (:meth:`~PackIceShipEnv._action_space`,
:meth:`~PackIceShipEnv._observation_space`, the layout :attr:`PackIceShipEnv.OBS_FIELDS`)
and the reset's conditions (:meth:`~PackIceShipEnv._draw_conditions`,
:meth:`~PackIceShipEnv._scenario`) are hooks too. A new task is a subclass that overrides
them, without copying ``step`` or ``reset``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any, SupportsFloat, TypeVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import sim
from sim.checks import real_in
from sim.rotation import yaw_of_quat
from sim.ship.hull import HullParams
from sim.step.world_step import LOAD_COLUMNS

from . import drift as drift_mod
from . import health
from . import observation as obs_mod
from . import presets as presets_mod
from . import reward as reward_mod
from .conditions import (
    CONDITION_BOUNDS,
    CONDITION_KEYS,
    Conditions,
    choose,
    draw,
    paper_conditions,
)
from .config import (
    DEFAULT_DEM_DT_MAX,
    MOORINGS,
    PAPER_DEM_DT,
    SCENARIOS,
    EnvConfig,
    default_dem_dt,
    lightest_time_step_limit,
)
from .contacts import hull_contacts_info
from .record import StepRecord, step_record
from .termination import termination_reason
from .vessel_io import ShipIO, ship_limits

__all__ = [
    "CONDITION_BOUNDS",
    "DEFAULT_DEM_DT_MAX",
    "MOORINGS",
    "PAPER_DEM_DT",
    "SCENARIOS",
    "EnvConfig",
    "PackIceShipEnv",
    "StepRecord",
    "checked_action",
    "default_dem_dt",
    "lightest_time_step_limit",
    "with_observation_table",
]

_E = TypeVar("_E", bound=type)


def _with_field(c: Conditions, s: sim.Simulation) -> Conditions:
    """The conditions with what a heterogeneous field drew (means and class counts)."""
    ice = s.scenario.ice
    dist = ice.distribution
    core, dil = ice.class_radii()
    counts = np.bincount(s.floe_classes, minlength=core.size)
    diam = s.floe_diameters
    summary = {
        "n_floes": int(s.n_floes),
        "class_counts": [int(v) for v in counts],
        "diameters_m": [float(v) for v in 2.0 * (core + dil)],
        "thicknesses_m": [float(v) for v in 2.0 * dil],
        "largest_diameter_m": float(diam.max()) if diam.size else 0.0,
        "d_min_m": float(dist.d_min),
        "d_max_m": float(dist.d_max),
        "alpha": float(dist.alpha),
        "band_spacing_m": float(dist.band_spacing),
        "band_contrast": float(dist.band_contrast),
    }
    return replace(
        c,
        thickness=float(s.floe_thicknesses.mean()),
        floe_diameter=float(diam.mean()),
        floe_distribution=summary,
    )


def checked_action(action: Any, n: int) -> np.ndarray:
    """An action as (n,) float64, finite values clipped to [-1, 1] (Gymnasium convention).

    Args:
        action: (n,) real numbers.
        n: the action's size.

    Raises:
        ValueError: not real numbers, not of shape (n,) (a (1, n) batch is not reshaped), or
            NaN or infinite values (not clipped).
    """
    raw = np.asarray(action)
    if raw.dtype.kind not in "iuf":
        raise ValueError(f"action must be real numbers, got dtype {raw.dtype}")
    if raw.shape != (n,):
        raise ValueError(f"action must have shape ({n},), got {raw.shape}")
    a = np.asarray(raw, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite (no NaN, no inf), got {action!r}")
    return np.clip(a, -1.0, 1.0)


def with_observation_table(cls: _E) -> _E:
    """Class decorator: fill ``{observation_table}`` in the docstring from ``cls.OBS_FIELDS``.

    The table (:func:`iceship_env.observation.text_table`, with the default scales) is put
    as an indented literal block in place of the placeholder's line.
    """
    doc = cls.__doc__ or ""
    key = "{observation_table}"
    if key in doc:
        line = next(x for x in doc.splitlines() if key in x)
        indent = line[: len(line) - len(line.lstrip())]
        table = obs_mod.text_table(cls.OBS_FIELDS, obs_mod.scale_table(*ship_limits(None)))
        cls.__doc__ = doc.replace(line, "\n".join(indent + x for x in table.splitlines()))
    return cls


class _Setting:
    """A read-only attribute of the env that is the setting of the same name in its config."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = "scenario" if name == "scenario_name" else name

    def __get__(self, env: Any, owner: type | None = None) -> Any:
        return self if env is None else getattr(env.config, self.name)

    def __set__(self, env: Any, value: Any) -> None:
        raise AttributeError(f"{self.name!r} is a setting of the env's config: make a new env")


@with_observation_table
class PackIceShipEnv(gym.Env):
    """Station keeping of a ship in drifting pack ice (3-D DEM of the floes, 3-DOF ship).

    The ship (the disk-built hull of Ji et al. 2013, 55 m x 25 m, 5 m draft) is moored at
    the centre of a periodic ice field with its bow facing -x (heading pi), into ice that
    drifts with a current of drawn speed and direction, which turns slowly during the
    episode. The agent commands the thrusters (surge force, sway force, yaw moment) once
    per control step to hold the station against the ice load.

    **Action**: ``Box(-1, 1, (3,), float32)``: surge force, sway force and yaw moment as a
    fraction of the thruster capacity (``max_surge``, ``max_sway``, ``max_yaw``); the
    realised thrust follows the command at the thrusters' rate limit. Finite out-of-range
    values are clipped (Gymnasium convention); NaN, infinite values and any shape other
    than (3,) raise ``ValueError``.

    **Observation**: ``Box(low, high, (20 + radar_sectors,), float32)``, each entry the
    physical value divided by its scale and clipped to its bounds; the layout is
    :attr:`OBS_FIELDS` (default scales in brackets; ship frame: x to the bow, y to port;
    the radar's sectors counter-clockwise from sector 0, centred on the bow)::

        {observation_table}

    Bounds: [-10, 10] for signed entries, [0, 10] for peaks and tension, [-1, 1] for the
    heading, [-1.5, 1.5] for thrust, [0, 1] for the radar. The ice loads are the hull rows
    of every DEM substep of the control step (world frame) rotated into the ship frame with
    each substep's heading. The measured drift is the mean velocity of the floes within the
    radar radius (the current if there are none) minus the ship's velocity over ground.

    **Reward**: the Python sum, in a fixed order, of the terms in ``info["reward_terms"]``
    (see :mod:`iceship_env.reward`): ``position`` -w (offset / watch_circle)^2, ``heading``
    -w (heading_error / pi)^2, ``thrust`` -w mean(command^2), ``ice_load`` -w peak
    horizontal |F_ice| / ice_force_scale, ``mooring`` -w (max tension / breaking_load)^2,
    ``alive`` +w, ``termination`` -w on termination. Default weights: position 1, heading 1,
    thrust 0.1, ice_load 0.1, mooring 0.5, alive 1, termination 100.

    **Termination**: offset of the mooring centre > ``terminate_radius`` (default: the watch
    circle, 5 m), a line tension > breaking load, or a simulation failure ("sim_error": a
    ``sim.SimulationError``, or a non-finite ship state, load or tension, named in
    ``info["sim_error"]``; the observation is then the last finite one and the reward the
    termination term alone). ``step()`` after a termination raises ``RuntimeError`` until
    ``reset()``. Truncation: ``max_episode_steps`` (600 control steps = 10 min by default
    via ``gym.make``).

    **Seeding**: ``reset(seed=s)`` seeds ``self.np_random`` and builds the ice field with
    ``sim.Simulation(scenario, seed=s)``, so ``scenario="paper", mooring="rigid"`` gives
    exactly ``sim.Simulation(sim.Scenario.paper_reference(), seed=s)`` (= ``iceship
    reproduce --seed s``). A reset without a seed draws the sim seed as
    ``self.np_random.integers(2**31 - 1)`` after the conditions. The conditions are drawn
    from ``self.np_random`` in the order of :data:`CONDITION_KEYS` (always all of them, so
    ``options`` do not shift the stream).

    Args:
        scenario: "random" (conditions drawn from the ranges below, domain ``domain``) or
            "paper" (the paper's reference case: ``sim.Scenario.paper_reference()``, drift
            0.4 m/s along +x, H = 0.6 m, D = 5 m, C = 0.7, 200 m x 70 m; options may
            change thickness, current_speed, concentration and floe_diameter).
        mooring: "spread" (default), "turret", "rigid" (the ship held at its station),
            "dp" (no lines: dynamic positioning by the thrusters alone; the tension
            observation and the mooring reward term are then 0),
            or a ``sim.ship.mooring.MooringParams``.
        vessel: optional ``sim.ship.vessel.VesselParams`` (its mooring replaced by ``mooring``
            unless ``mooring`` is None).
        control_dt: control step [s]; an integer multiple of ``dem_dt``.
        dem_dt: DEM time step [s]; None: 5 ms for ``scenario="paper"`` (the paper's
            reference), otherwise the coarsest divisor of ``control_dt`` at most 20 ms and
            at most the stability limit of the lightest floes the choices can draw
            (:func:`default_dem_dt`; 20 ms for every preset).
        domain: (length, width) of the periodic domain [m] ("random" only; default: the
            preset's, 200 x 100 for "moderate").
        current_speed_range: (lo, hi) current speed [m/s] or a fixed value (default: the
            preset's, 0.2-0.6 m/s for "moderate").
        current_direction_range: (lo, hi) direction from +x [rad] (default: the preset's,
            +-30 deg for "moderate"; the direction stays in it while turning). Wider ranges
            need a wider domain.
        drift_turn_rate_range: (lo, hi) rate of turn [rad/s] (default: the preset's, +-1e-3
            rad/s for "moderate", up to 34 deg in 10 min) or a fixed value (0: constant).
        thickness_choices: ice thicknesses to draw from [m] (default: the preset's, 0.4,
            0.6, 0.8 for "moderate"). Each (thickness, diameter) pair builds a hydrodynamic
            table once per process (about 1.5-4 s), hence a few choices rather than a range.
            Given explicitly, it (like ``floe_diameter_choices``) replaces a preset's floe
            distribution by floes of one size.
        floe_diameter_choices: floe diameters to draw from [m] (default: the preset's, 5
            and 6 m for "moderate", the small end of the paper's 5-8 m study).
        concentration_range: (lo, hi) concentration or a fixed value (default: the
            preset's, 0.5-0.8 for "moderate").
        drift_direction_limits: (lo, hi) directions from +x [rad] within which the drift
            turns (reflected at them); must hold ``current_direction_range``. None: the
            preset's ("severe": +-90 deg, turning from an initial +-30 deg), else the
            ``current_direction_range`` itself.
        radar_radius: radius of the ice radar [m] (clipped below half the domain width).
        radar_sectors: number of radar sectors.
        reward_weights: overrides of :data:`iceship_env.reward.DEFAULT_REWARD_WEIGHTS`.
        terminate_radius: largest offset from the station [m]; None = the watch circle;
            ``math.inf`` disables.
        ice_force_scale: force scale [N] of the observation and the ice_load term.
        ice_moment_scale: moment scale [N m].
        velocity_scale: velocity scale [m/s].
        yaw_rate_scale: yaw-rate scale [rad/s].
        drift_scale: relative-drift scale [m/s].
        return_load_history: put the full-rate rows of ``Simulation.step`` of the step in
            ``info["load_history"]`` ((substeps, LOAD_COLUMNS), world frame).
        render_mode: None, "rgb_array" or "human".
        render_size: (width, height) of rendered frames [px].
        hull: optional ``sim.ship.hull.HullParams`` of the ship's hull (default: the paper's,
            with the wedge bow; ``HullParams(bow_form="stem")`` for the profile reading). The
            vessel's mass and inertia follow from the built hull.
        ice_inflow: "periodic" (the default, the paper's: the floes leaving the domain come
            back on its other side, with the ship's wake) or "fresh": undisturbed floes of
            an endless tiled field enter upstream and the wake leaves downstream
            (``sim.DomainParams.ice_inflow``; docs/model.md, "Endless ice field").
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}
    #: The observation layout (the default 8 radar sectors; ``radar_sectors`` sets their
    #: number): a subclass replaces it, with the quantities of its step record.
    OBS_FIELDS: tuple[obs_mod.ObsField, ...] = obs_mod.OBS_FIELDS
    #: The condition presets ``preset=`` names (a subclass gives its own).
    PRESETS: Mapping[str, presets_mod.Preset] = presets_mod.PRESETS
    #: The keys ``reset(options=...)`` takes (a subclass adds its own conditions).
    OPTION_KEYS: tuple[str, ...] = CONDITION_KEYS

    # the validated settings (``self.config``), read-only
    scenario_name = _Setting()
    preset = _Setting()
    floe_distribution = _Setting()
    domain = _Setting()
    ranges = _Setting()
    drift_direction_limits = _Setting()
    dem_dt = _Setting()
    dem_dt_auto = _Setting()
    substeps = _Setting()
    dt = _Setting()
    radar_radius = _Setting()
    radar_sectors = _Setting()
    reward_weights = _Setting()
    terminate_radius = _Setting()
    return_load_history = _Setting()
    render_size = _Setting()
    vessel_params = _Setting()
    hull_params = _Setting()
    capacity = _Setting()
    watch_circle = _Setting()
    breaking_load = _Setting()

    def __init__(
        self,
        scenario: str = "random",
        mooring: str | Any | None = "spread",
        vessel: Any | None = None,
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
        radar_radius: float = 40.0,
        radar_sectors: int = 8,
        reward_weights: Mapping[str, float] | None = None,
        terminate_radius: float | None = None,
        ice_force_scale: float = obs_mod.DEFAULT_SCALES["ice_force_scale"],
        ice_moment_scale: float = obs_mod.DEFAULT_SCALES["ice_moment_scale"],
        velocity_scale: float = obs_mod.DEFAULT_SCALES["velocity_scale"],
        yaw_rate_scale: float = obs_mod.DEFAULT_SCALES["yaw_rate_scale"],
        drift_scale: float = obs_mod.DEFAULT_SCALES["drift_scale"],
        return_load_history: bool = False,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (800, 400),
        hull: HullParams | None = None,
        preset: str | None = None,
        ice_inflow: str = "periodic",
    ) -> None:
        settings = {k: v for k, v in locals().items() if k != "self"}
        self.config = EnvConfig.build(
            render_modes=self.metadata["render_modes"], presets=self.PRESETS, **settings
        )
        self.render_mode = self.config.render_mode
        # scales (known before the first reset, so the spaces are fixed)
        self.scales = self._scale_table()
        self.obs_fields = obs_mod.with_radar_sectors(self.OBS_FIELDS, self.config.radar_sectors)
        self._obs_scale = np.array([self.scales[f.scale] for f in self.obs_fields])
        self._obs_low, self._obs_high = obs_mod.bounds(self.obs_fields)
        self.observation_space = self._observation_space()
        self.action_space = self._action_space()

        self.sim: sim.Simulation | None = None
        self.ship: ShipIO | None = None
        self.conditions: Conditions | None = None
        self.drift: drift_mod.Drift | None = None
        self.sim_seed: int | None = None
        self.last_step: StepRecord | None = None  # the record of the last reset or step
        self._radar: obs_mod.IceRadar | None = None
        self._renderer: Any = None
        self._ended: str | None = None  # the termination reason of the episode: reset() first

    # ------------------------------------------------------------------ hooks: spaces
    def _scale_table(self) -> dict[str, float]:
        """The value of every scale key of the observation (``obs = value / scale``)."""
        return self.config.scales

    def _action_space(self) -> spaces.Space:
        """The action space: surge, sway, yaw command in [-1, 1] (see :meth:`_apply_action`)."""
        return spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)

    def _observation_space(self) -> spaces.Space:
        """The observation space: the bounds of :attr:`obs_fields`."""
        return spaces.Box(self._obs_low, self._obs_high, dtype=np.float32)

    # ------------------------------------------------------------------ hooks: reset
    def _draw_conditions(self, options: Mapping[str, Any]) -> Conditions:
        """The episode's conditions: drawn from ``self.np_random``, fixed by ``options``.

        Every condition is drawn, in the order of :data:`CONDITION_KEYS` (so ``options`` do
        not shift the stream); an option replaces its draw (checked against its bounds).
        """
        rng = self.np_random
        drawn = {
            "current_speed": draw(rng, self.ranges["current_speed"]),
            "current_direction": draw(rng, self.ranges["current_direction"]),
            "drift_turn_rate": draw(rng, self.ranges["drift_turn_rate"]),
            "thickness": choose(rng, self.ranges["thickness"]),
            "floe_diameter": choose(rng, self.ranges["floe_diameter"]),
            "concentration": draw(rng, self.ranges["concentration"]),
        }
        if self.scenario_name == "paper":
            drawn = paper_conditions()
        for k, v in options.items():
            if k not in CONDITION_KEYS:
                continue
            if self.scenario_name == "paper" and k in ("current_direction", "drift_turn_rate"):
                raise ValueError(f"option {k!r} is fixed in scenario='paper'")
            if self.floe_distribution is not None and k in ("thickness", "floe_diameter"):
                raise ValueError(
                    f"reset option {k!r}: preset {self.preset!r} draws a floe distribution "
                    "(several sizes and thicknesses); give thickness_choices or "
                    "floe_diameter_choices at gym.make for floes of one size"
                )
            lo, hi = CONDITION_BOUNDS[k]
            drawn[k] = real_in(
                f"reset option {k!r}",
                v,
                lo,
                hi,
                lo_open=k in ("thickness", "floe_diameter", "concentration"),
                numpy_scalars=True,
            )
        if self.scenario_name != "paper" and "current_direction" in options:
            d = drawn["current_direction"]
            drift_mod.check_directions("reset option 'current_direction'", d, d, *self.domain)
        return Conditions(**drawn)

    def _scenario(self, c: Conditions) -> sim.Scenario:
        """The ``sim.Scenario`` of the episode's conditions."""
        lim = lightest_time_step_limit(c.thickness, c.floe_diameter, self.floe_distribution)
        if self.dem_dt > lim:
            how = " (chosen from thickness_choices and floe_diameter_choices)" * self.dem_dt_auto
            raise ValueError(
                f"the floes of this episode (thickness {c.thickness} m, floe_diameter "
                f"{c.floe_diameter} m) need a DEM step of at most {lim:.4g} s (T_c,min / 10), "
                f"above the env's dem_dt = {self.dem_dt:.4g} s{how}: make the env with "
                f"dem_dt <= {lim:.4g} s (valid range: 0 < dem_dt <= {lim:.4g} s)"
            )
        if self.scenario_name == "paper":
            sc = sim.Scenario.paper_reference(
                thickness=c.thickness,
                speed=c.current_speed,
                concentration=c.concentration,
                floe_diameter=c.floe_diameter,
                dt=self.dem_dt,
            )
        else:
            u = (
                c.current_speed * math.cos(c.current_direction),
                c.current_speed * math.sin(c.current_direction),
            )
            sc = sim.Scenario(
                ice=sim.IceParams(
                    thickness=c.thickness,
                    floe_diameter=c.floe_diameter,
                    concentration=c.concentration,
                    distribution=self.floe_distribution,
                ),
                water=sim.WaterParams(current=u),
                domain=sim.DomainParams(*self.domain),
                solver=sim.SolverParams(dt=self.dem_dt),
                hull=self.hull_params,
                hull_heading=math.pi,
                variant="custom",
            )
        if self.scenario_name == "paper":
            sc = sc.replace(hull=self.hull_params)
        if self.vessel_params is not None:
            sc = sc.replace(vessel=self.vessel_params)
        if self.config.ice_inflow != "periodic":
            sc = sc.replace(domain=replace(sc.domain, ice_inflow=self.config.ice_inflow))
        return sc

    def _drift(self, c: Conditions, options: Mapping[str, Any]) -> drift_mod.Drift:
        """The episode's turning drift (its limits widened to hold a fixed direction)."""
        rng_dir = self.drift_direction_limits
        if self.scenario_name == "paper" or "current_direction" in options:
            lo = min(rng_dir[0], c.current_direction)
            hi = max(rng_dir[1], c.current_direction)
            rng_dir = (lo, hi)
        return drift_mod.Drift(c.current_speed, c.current_direction, c.drift_turn_rate, rng_dir)

    def _make_radar(self, s: sim.Simulation) -> obs_mod.IceRadar:
        """The ice radar around the hull of ``s`` (each floe's own area for a distribution)."""
        sc = s.scenario
        ref, q = s.hull_pose
        wl_ship = obs_mod.world_to_ship(s.hull_waterline_world() - ref[:2], yaw_of_quat(q))
        if self.floe_distribution is None:
            floe_area: Any = math.pi * (0.5 * sc.ice.floe_diameter) ** 2
        else:  # each floe's own plan area, in the order of s.positions
            floe_area = 0.25 * math.pi * s.floe_diameters**2
        return obs_mod.IceRadar(
            self.radar_radius,
            self.radar_sectors,
            wl_ship,
            floe_area,
            (sc.domain.length, sc.domain.width),
        )

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Draw the conditions, build the ice field and return the first observation.

        Args:
            seed: seeds ``self.np_random`` and the ice field (see the class docstring).
            options: fixes any of :data:`CONDITION_KEYS` (current_speed [m/s],
                current_direction [rad], drift_turn_rate [rad/s], thickness [m],
                floe_diameter [m], concentration [-]).

        Returns:
            (observation, info); info has "conditions", "sim_seed" and the step keys.
        """
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(
                f"reset options must be a dict of {CONDITION_KEYS} values or None, got {options!r}"
            )
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - set(self.OPTION_KEYS)
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)}; known: {self.OPTION_KEYS}"
            )
        c = self._draw_conditions(options)
        self._ended = None
        self.sim_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        self.conditions = c
        s = sim.Simulation(self._scenario(c), seed=self.sim_seed)
        if self.floe_distribution is not None:  # the field drawn: its sizes and thicknesses
            c = _with_field(c, s)
            self.conditions = c
        self.sim = s
        self.ship = ShipIO(s)
        self.drift = self._drift(c, options)
        self._radar = self._make_radar(s)
        self.ship.command(np.zeros(3))
        rec = self._measure(np.zeros((0, LOAD_COLUMNS)), None)
        self.last_step = rec
        obs = self._observation(rec)
        info = self._info(rec, None, None)
        info["conditions"] = c.as_dict()
        info["sim_seed"] = self.sim_seed
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply the action for one control step (``substeps`` DEM steps).

        The fixed sequence of hooks: :meth:`_apply_action`, :meth:`_advance`, :meth:`_measure`
        (the step's one record, ``self.last_step``), :meth:`_observation`,
        :meth:`_termination_reason` (a simulation failure is always "sim_error"),
        :meth:`_reward_terms` (the reward is their sum) and :meth:`_info`.

        A simulation failure (:meth:`_advance`'s error, or a non-finite load row, ship
        state or tension, or observation: :func:`iceship_env.health.step_fault`) ends the
        episode as "sim_error" without measuring the broken state: the record is the last
        one (its time the failure's), so the observation stays the last finite one, and the
        reward is the termination term of :meth:`_reward_terms` alone.

        Args:
            action: (3,) surge, sway, yaw command; finite values are clipped to [-1, 1],
                NaN, infinite values or another shape are a ``ValueError``.

        Returns:
            (observation, reward, terminated, truncated, info); see the class docstring.

        Raises:
            RuntimeError: before ``reset()``, or after the episode terminated.
        """
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if self._ended is not None:
            raise RuntimeError(
                f"the episode has ended (termination_reason {self._ended!r}): "
                "call reset() before step()"
            )
        self._apply_action(action)
        rows, error = self._advance()
        error = error or health.step_fault(rows, self.ship.state(), self.sim.t)
        rec = obs = None
        if error is None:
            rec = self._measure(rows, None)
            obs = self._observation(rec)
            error = health.observation_fault(obs, self.obs_fields, self.sim.t)
        if error is not None:  # the last sane record, never the broken state
            rec = replace(
                self.last_step, t=float(self.sim.t), rows=np.zeros((0, LOAD_COLUMNS)),
                sim_error=error,
            )  # fmt: skip
            obs = self._observation(rec)
        self.last_step = rec
        reason = "sim_error" if error is not None else self._termination_reason(rec)
        terminated = reason is not None
        terms = self._reward_terms(rec, terminated)
        if error is not None:
            terms = health.failure_terms(terms, self._reward_terms(rec, False))
        reward = reward_mod.total(terms)
        info = self._info(rec, terms, reason)
        if error is not None:
            info["sim_error"] = error
        self._ended = reason
        if self.return_load_history:
            info["load_history"] = rows
        if self.render_mode == "human":
            self.render()
        return obs, reward, bool(terminated), False, info

    # ------------------------------------------------------------------ hooks: step
    def _apply_action(self, action: Any) -> None:
        """Map the action to the thrust command: (3,) surge, sway, yaw in [-1, 1], clipped."""
        self.ship.command(checked_action(action, 3))

    def _advance(self) -> tuple[np.ndarray, str | None]:
        """Advance the simulation over the control step and turn the drift.

        Returns:
            (the step's load rows (substeps, LOAD_COLUMNS), world frame, or none after a
            failure; the failure's message or None).
        """
        cur = self.drift.velocity
        if not np.array_equal(cur, self.sim.current):
            self.sim.set_current(cur)
        error = None
        try:
            rows = self.sim.step(self.substeps)
        except sim.SimulationError as e:
            error = str(e)
            rows = np.zeros((0, LOAD_COLUMNS))
        self.drift.advance(self.dt)
        return rows, error

    def _measure(self, rows: np.ndarray, error: str | None) -> StepRecord:
        """The record of the control step (the ship's state now, the rows' loads, sensors).

        Args:
            rows: (k, LOAD_COLUMNS) the step's load rows (k = 0 at reset).
            error: the simulation's failure in this step, or None.
        """
        return step_record(
            t=float(self.sim.t),
            state=self.ship.state(),
            rows=rows,
            has_vessel=self.ship.has_vessel,
            radar=self._radar,
            floe_xy=self.sim.positions[:, :2],
            floe_vel=self.sim.velocities,
            sim_current=self.sim.current,
            current=self.drift.velocity,
            sim_error=error,
        )

    def _observation(self, rec: StepRecord) -> np.ndarray:
        """The observation of a record: :attr:`obs_fields` read from it by name, scaled."""
        scale, low, high = self._obs_scale, self._obs_low, self._obs_high
        return obs_mod.assemble(self.obs_fields, rec, scale, low, high)

    def _termination_reason(self, rec: StepRecord) -> str | None:
        """Why the episode ends after this step ("excursion", "line_break"), or None."""
        return termination_reason(
            rec.offset, self.terminate_radius, rec.tension_max, self.breaking_load
        )

    def _reward_terms(self, rec: StepRecord, terminated: bool) -> dict[str, float]:
        """The named reward terms of the step (:mod:`iceship_env.reward`), summed to the reward.

        On a terminating step the offset and the tension enter at most at the limits that
        end an episode (``terminate_radius``, the breaking load): the reward stays bounded.
        """
        offset, tension = rec.offset, rec.tension_max
        if terminated:
            offset = min(offset, self.terminate_radius)
            tension = min(tension, self.breaking_load)
        return reward_mod.reward_terms(
            self.reward_weights,
            offset,
            self.watch_circle,
            rec.heading_error,
            float(np.mean(rec.command * rec.command)),
            rec.ice_force_h_peak,
            self.scales["ice_force_scale"],
            tension,
            self.breaking_load,
            terminated,
        )

    def _info(
        self, rec: StepRecord, terms: dict[str, float] | None, reason: str | None
    ) -> dict[str, Any]:
        """The info dict of a record (copies: the caller may change them)."""
        return {
            "t": rec.t,
            "ice_force": rec.ice_force.copy(),
            "ice_moment": rec.ice_moment.copy(),
            "ice_force_peak": rec.ice_force_peak.copy(),
            "ice_moment_peak": rec.ice_moment_peak.copy(),
            "ice_force_world": rec.ice_force_world.copy(),
            "line_tensions": rec.tension.copy(),
            "tension_max": float(rec.tension_max),
            "n_contacts": int(rec.n_contacts),
            "offset": rec.offset,
            "offset_vector": np.array(rec.offset_vector, dtype=np.float64),
            "heading_error": rec.heading_error,
            "eta": rec.eta.copy(),
            "nu": rec.nu.copy(),
            "thrust": rec.thrust.copy(),
            "command": rec.command.copy(),
            "current": rec.current.copy(),
            "reward_terms": dict(terms) if terms is not None else {},
            "termination_reason": reason,
            "hull_contacts": hull_contacts_info(self.sim, rec),
        }

    # ------------------------------------------------------------------ render / pickle
    def render(self) -> np.ndarray | None:
        """Top-down picture: floes shaded by height, hull, lines, ice-force arrow.

        Returns:
            ``rgb_array``: (H, W, 3) uint8; ``human``: None (a matplotlib window).
        """
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode=...")
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        from .render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.render_size, human=self.render_mode == "human")
        frame = self._renderer.draw(self)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        d["_renderer"] = None
        return d

    def __setstate__(self, d: dict[str, Any]) -> None:
        self.__dict__.update(d)
