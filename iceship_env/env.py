"""PackIceShip-v0: station keeping of a moored, thruster-assisted ship in drifting pack ice.

See :class:`PackIceShipEnv`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import sim
from sim.checks import integer, is_real, positive, real_in
from sim.rotation import yaw_of_quat
from sim.ship.hull import HullParams
from sim.step.capacity import check_field_memory, check_hull_fits, planned_floes

from . import drift as drift_mod
from . import observation as obs_mod
from . import presets as presets_mod
from . import reward as reward_mod
from .conditions import (
    CONDITION_BOUNDS,
    CONDITION_KEYS,
    Conditions,
    check_choices,
    check_range,
    choose,
    draw,
    paper_conditions,
)
from .termination import termination_reason
from .vessel_io import ShipIO, ship_limits

MOORINGS = ("spread", "turret", "rigid", "dp")
SCENARIOS = ("random", "paper")


PAPER_DEM_DT = 0.005  # [s] the reference case's DEM step (docs/paper.md), kept for "paper"
# [s] the coarsest default DEM step: single- and ten-floe bow impacts agree within 0.23 %
# with 10 ms (0.4 and 0.6 m floes), 20 seeds of the 600 s reference case give F_max, F'_max
# and mean F_x within 1.6 standard errors of 5 ms, and the env benchmark's 27 cells agree
# with 10 ms (docs/performance.md, "The env's DEM step"; docs/benchmark.md)
DEFAULT_DEM_DT_MAX = 0.02


def lightest_time_step_limit(
    thickness: float | tuple[float, ...],
    floe_diameter: float | tuple[float, ...],
    distribution: sim.FloeDistribution | None = None,
) -> float:
    """The DEM step limit [s] of the lightest floes an env can draw (T_c,min / 10).

    Args:
        thickness: the thickness choices [m] (one value or a tuple).
        floe_diameter: the floe diameter choices [m] (one value or a tuple).
        distribution: a heterogeneous field (then its classes bind, not the choices).

    Returns:
        min over the fields of ``sim.ice_time_step_limit`` [s].
    """
    contact = sim.ContactParams()
    if distribution is not None:
        return sim.ice_time_step_limit(sim.IceParams(distribution=distribution), contact)
    return min(
        sim.ice_time_step_limit(sim.IceParams(thickness=float(h), floe_diameter=float(d)), contact)
        for h in np.atleast_1d(thickness)
        for d in np.atleast_1d(floe_diameter)
    )


def default_dem_dt(control_dt: float, dt_limit: float, dt_max: float = DEFAULT_DEM_DT_MAX) -> float:
    """The coarsest DEM step [s] that divides the control step and is at most min(dt_max, dt_limit).

    Args:
        control_dt: control step [s].
        dt_limit: the stability limit of the floes [s] (:func:`lightest_time_step_limit`).
        dt_max: the coarsest step admitted by the convergence checks [s].

    Returns:
        control_dt / n [s], n the smallest integer with control_dt / n <= min(dt_max, dt_limit).
    """
    n = math.ceil(control_dt / min(dt_max, dt_limit) * (1.0 - 1e-12))
    return control_dt / max(n, 1)


def _with_field(c: Conditions, s: sim.Simulation) -> Conditions:
    """The conditions with what a heterogeneous field drew (means and class counts)."""
    from dataclasses import replace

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


@dataclass
class _StepRecord:
    """What the last control step measured (kept for the observation, info and render)."""

    rows: np.ndarray
    f_mean: np.ndarray = field(default_factory=lambda: np.zeros(3))
    m_mean: np.ndarray = field(default_factory=lambda: np.zeros(3))
    f_peak: np.ndarray = field(default_factory=lambda: np.zeros(3))
    m_peak: np.ndarray = field(default_factory=lambda: np.zeros(3))
    f_world_mean: np.ndarray = field(default_factory=lambda: np.zeros(3))
    f_h_peak: float = 0.0
    tension_max: float = 0.0
    n_contacts: int = 0


class PackIceShipEnv(gym.Env):
    """Station keeping of a ship in drifting pack ice (3-D DEM of the floes, 3-DOF ship).

    The ship (the disk-built hull of Ji et al. 2013, 55 m x 25 m, 5 m draft) is moored at
    the centre of a periodic ice field with its bow facing -x (heading pi), into ice that
    drifts with a current of drawn speed and direction, which turns slowly during the
    episode. The agent commands the thrusters (surge force, sway force, yaw moment) once
    per control step to hold the station against the ice load.

    **Action**: ``Box(-1, 1, (3,), float32)``: surge force, sway force and yaw moment as a
    fraction of the thruster capacity (``max_surge``, ``max_sway``, ``max_yaw``); the
    realised thrust follows the command at the thrusters' rate limit. Out-of-range values
    are clipped (Gymnasium convention); NaN raises ``ValueError``.

    **Observation**: ``Box(low, high, (20 + radar_sectors,), float32)``, each entry the
    physical value divided by its scale and clipped to its bounds (default scales in
    brackets; ship frame: x to the bow, y to port)::

        idx  name          meaning                                  unit  scale
        0    pos_err_x     position error (ship - station), ship x  m     watch_circle (5)
        1    pos_err_y     position error (ship - station), ship y  m     watch_circle (5)
        2    heading_err   heading - station heading, wrapped       rad   pi
        3    u             surge velocity (body)                    m/s   velocity_scale (0.5)
        4    v             sway velocity (body)                     m/s   velocity_scale (0.5)
        5    r             yaw rate                                 rad/s yaw_rate_scale (0.05)
        6    ice_fx_mean   hull ice force, ship x, step mean        N     ice_force_scale (1e5)
        7    ice_fy_mean   hull ice force, ship y, step mean        N     ice_force_scale (1e5)
        8    ice_fz_mean   hull ice force, z, step mean             N     ice_force_scale (1e5)
        9    ice_mz_mean   hull ice yaw moment, step mean           N m   ice_moment_scale (1e6)
        10   ice_fx_peak   peak |ice force, ship x| over the step   N     ice_force_scale
        11   ice_fy_peak   peak |ice force, ship y| over the step   N     ice_force_scale
        12   ice_fz_peak   peak |ice force, z| over the step        N     ice_force_scale
        13   ice_mz_peak   peak |ice yaw moment| over the step      N m   ice_moment_scale
        14   thrust_surge  realised surge thrust, end of step       N     max_surge (3e5)
        15   thrust_sway   realised sway thrust, end of step        N     max_sway (1.5e5)
        16   thrust_yaw    realised yaw thrust moment, end of step  N m   max_yaw (3e6)
        17   tension_max   largest line tension over the step       N     breaking_load (6e5)
        18   drift_rel_x   measured ice drift rel. to ship, ship x  m/s   drift_scale (1)
        19   drift_rel_y   measured ice drift rel. to ship, ship y  m/s   drift_scale (1)
        20+k radar_k       ice concentration, sector k (0 centred   -     1
                           on the bow, counter-clockwise)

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
    circle, 5 m), a line tension > breaking load, or a simulation failure. Truncation:
    ``max_episode_steps`` (600 control steps = 10 min by default via ``gym.make``).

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
            or a ``sim.ship.vessel.MooringParams``.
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
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}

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
    ) -> None:
        if scenario not in SCENARIOS:
            raise ValueError(f"scenario must be one of {SCENARIOS}, got {scenario!r}")
        if preset is not None and scenario == "paper":
            raise ValueError(
                "preset applies to scenario='random': scenario='paper' is the paper's own "
                f"case (got preset={preset!r}); drop one of them"
            )
        self.preset = presets_mod.DEFAULT_PRESET if preset is None else preset
        pr = presets_mod.preset(self.preset)
        given = {
            "domain": domain,
            "current_speed_range": current_speed_range,
            "current_direction_range": current_direction_range,
            "drift_turn_rate_range": drift_turn_rate_range,
            "thickness_choices": thickness_choices,
            "floe_diameter_choices": floe_diameter_choices,
            "concentration_range": concentration_range,
            "drift_direction_limits": drift_direction_limits,
        }
        kw = {**pr.kwargs(), **{k: v for k, v in given.items() if v is not None}}
        drift_direction_limits = kw["drift_direction_limits"]
        domain = kw["domain"]
        current_speed_range = kw["current_speed_range"]
        current_direction_range = kw["current_direction_range"]
        drift_turn_rate_range = kw["drift_turn_rate_range"]
        thickness_choices = kw["thickness_choices"]
        floe_diameter_choices = kw["floe_diameter_choices"]
        concentration_range = kw["concentration_range"]
        # floes of one size asked for explicitly replace the preset's distribution
        one_size = thickness_choices is given["thickness_choices"] or (
            floe_diameter_choices is given["floe_diameter_choices"]
        )
        self.floe_distribution = None if one_size else pr.floe_distribution
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        positive("control_dt", control_dt, numpy_scalars=True)
        if dem_dt is not None:
            positive("dem_dt", dem_dt, numpy_scalars=True)
        for name, v in (
            ("ice_force_scale", ice_force_scale),
            ("ice_moment_scale", ice_moment_scale),
            ("velocity_scale", velocity_scale),
            ("yaw_rate_scale", yaw_rate_scale),
            ("drift_scale", drift_scale),
            ("radar_radius", radar_radius),
        ):
            positive(name, v, numpy_scalars=True)
        integer("radar_sectors", radar_sectors, 1)
        if isinstance(domain, (str, bytes)) or np.shape(domain) != (2,):
            raise ValueError(f"domain must be (length, width) [m], got {domain!r}")
        domain = (
            positive("domain[0] (length)", domain[0], numpy_scalars=True),
            positive("domain[1] (width)", domain[1], numpy_scalars=True),
        )
        if isinstance(render_size, (str, bytes)) or np.shape(render_size) != (2,):
            raise ValueError(f"render_size must be (width, height) [px], got {render_size!r}")
        render_size = (
            integer("render_size[0] (width)", render_size[0], 1),
            integer("render_size[1] (height)", render_size[1], 1),
        )
        if terminate_radius is not None:
            if is_real(terminate_radius, numpy_scalars=True) and terminate_radius == math.inf:
                terminate_radius = math.inf
            else:
                terminate_radius = positive(
                    "terminate_radius (or None, or math.inf)", terminate_radius, True
                )
        ranges = {
            "current_speed": check_range(
                "current_speed_range", current_speed_range, *CONDITION_BOUNDS["current_speed"]
            ),
            "current_direction": check_range(
                "current_direction_range",
                current_direction_range,
                *CONDITION_BOUNDS["current_direction"],
            ),
            "drift_turn_rate": check_range(
                "drift_turn_rate_range", drift_turn_rate_range, *CONDITION_BOUNDS["drift_turn_rate"]
            ),
            "thickness": check_choices(
                "thickness_choices", thickness_choices, *CONDITION_BOUNDS["thickness"]
            ),
            "floe_diameter": check_choices(
                "floe_diameter_choices", floe_diameter_choices, *CONDITION_BOUNDS["floe_diameter"]
            ),
            "concentration": check_range(
                "concentration_range",
                concentration_range,
                *CONDITION_BOUNDS["concentration"],
                lo_open=True,
            ),
        }
        cdr = ranges["current_direction"]
        c_lo, c_hi = (cdr, cdr) if isinstance(cdr, float) else cdr
        if drift_direction_limits is None:
            limits = (c_lo, c_hi)
        else:
            lim = check_range(
                "drift_direction_limits",
                drift_direction_limits,
                *CONDITION_BOUNDS["current_direction"],
            )
            limits = (lim, lim) if isinstance(lim, float) else lim
            if not (limits[0] <= c_lo and c_hi <= limits[1]):
                raise ValueError(
                    f"drift_direction_limits {limits} must hold current_direction_range "
                    f"({c_lo}, {c_hi}) [rad]"
                )
        self.drift_direction_limits = (float(limits[0]), float(limits[1]))
        self.scenario_name = scenario
        self.dem_dt_auto = dem_dt is None
        if dem_dt is None:
            dem_dt = (
                PAPER_DEM_DT
                if scenario == "paper"
                else default_dem_dt(
                    float(control_dt),
                    lightest_time_step_limit(
                        ranges["thickness"], ranges["floe_diameter"], self.floe_distribution
                    ),
                )
            )
        substeps = control_dt / dem_dt
        if abs(substeps - round(substeps)) >= 1e-9:
            raise ValueError(
                f"control_dt ({control_dt} s) must be a positive integer multiple of dem_dt "
                f"({dem_dt} s)"
            )
        self.substeps = int(round(substeps))
        self.dem_dt = float(dem_dt)
        self.dt = self.substeps * self.dem_dt
        self.domain = (float(domain[0]), float(domain[1]))
        self.ranges: dict[str, Any] = ranges
        self.radar_radius = float(radar_radius)
        self.radar_sectors = int(radar_sectors)
        self.reward_weights = reward_mod.reward_weights(reward_weights)
        self.return_load_history = bool(return_load_history)
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.vessel_params = self._vessel_params(mooring, vessel)
        if hull is not None and not isinstance(hull, HullParams):
            raise ValueError(
                f"hull must be a sim.ship.hull.HullParams or None, got {type(hull).__name__}"
            )
        self.hull_params = HullParams() if hull is None else hull
        self._check_domain()

        # scales (known before the first reset, so the spaces are fixed)
        capacity, watch, breaking = ship_limits(self.vessel_params)
        self.watch_circle = watch
        self.breaking_load = breaking
        self.capacity = capacity
        self.terminate_radius = watch if terminate_radius is None else terminate_radius
        self.scales = obs_mod.scale_table(
            capacity,
            watch,
            breaking,
            velocity_scale=float(velocity_scale),
            yaw_rate_scale=float(yaw_rate_scale),
            ice_force_scale=float(ice_force_scale),
            ice_moment_scale=float(ice_moment_scale),
            drift_scale=float(drift_scale),
        )
        self.obs_fields = obs_mod.obs_fields(self.radar_sectors)
        self._obs_scale = np.array([self.scales[f.scale] for f in self.obs_fields])
        low, high = obs_mod.bounds(self.radar_sectors)
        self._obs_low, self._obs_high = low, high
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)

        self.sim: sim.Simulation | None = None
        self.ship: ShipIO | None = None
        self.conditions: Conditions | None = None
        self.drift: drift_mod.Drift | None = None
        self.sim_seed: int | None = None
        self._radar: obs_mod.IceRadar | None = None
        self._record: _StepRecord | None = None
        self._obs: np.ndarray | None = None
        self._renderer: Any = None
        self._ended_on_error = False  # the episode ended on sim_error: reset() first

    # ------------------------------------------------------------------ set-up
    def _check_domain(self) -> None:
        """Refuse at construction a domain the hull, the field or the drift do not fit."""
        if self.scenario_name == "paper":
            ref = sim.Scenario.paper_reference()
            length, width = ref.domain.length, ref.domain.width
            diameters: tuple[float, ...] = (ref.ice.floe_diameter,)
            conc_max = ref.ice.concentration
        else:
            length, width = self.domain
            d = self.ranges["floe_diameter"]
            diameters = (d,) if isinstance(d, float) else d
            c = self.ranges["concentration"]
            conc_max = c if isinstance(c, float) else c[1]
            lo, hi = self.drift_direction_limits  # the widest the drift turns to
            drift_mod.check_directions(
                "current_direction_range (or drift_direction_limits)", lo, hi, length, width
            )
        check_field_memory(
            planned_floes(length, width, 0.5 * min(diameters), conc_max, None), "domain"
        )
        vp = self.vessel_params
        can_turn = vp is not None and vp.mooring.free_heading  # turret, dp: any heading
        check_hull_fits(
            sim.step.driver.hull_geometry(self.hull_params),
            None if can_turn else math.pi,
            length,
            width,
            0.5 * max(diameters),
        )

    def _vessel_params(self, mooring: Any, vessel: Any) -> Any:
        """The scenario's VesselParams (None: no vessel model, the hull is held fixed)."""
        from sim.ship.mooring import MooringParams
        from sim.ship.vessel import VesselParams

        if self.scenario_name == "paper" and mooring == "rigid" and vessel is None:
            return None  # exactly the paper's reference case (prescribed, fixed hull)
        vp = VesselParams() if vessel is None else vessel
        if mooring is None:
            return vp
        if isinstance(mooring, str):
            if mooring not in MOORINGS:
                raise ValueError(f"mooring must be one of {MOORINGS}, got {mooring!r}")
            mo = MooringParams(kind=mooring)
            if vessel is not None:
                from dataclasses import replace

                mo = replace(vessel.mooring, kind=mooring)
        elif isinstance(mooring, MooringParams):
            mo = mooring
        else:
            raise ValueError(f"mooring must be a name or MooringParams, got {mooring!r}")
        from dataclasses import replace

        return replace(vp, mooring=mo)

    def _draw_conditions(self, options: Mapping[str, Any]) -> Conditions:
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
        return sc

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
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - set(CONDITION_KEYS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: {CONDITION_KEYS}")
        c = self._draw_conditions(options)
        self._ended_on_error = False
        self.sim_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        self.conditions = c
        sc = self._scenario(c)
        s = sim.Simulation(sc, seed=self.sim_seed)
        if self.floe_distribution is not None:  # the field drawn: its sizes and thicknesses
            c = _with_field(c, s)
            self.conditions = c
        self.sim = s
        self.ship = ShipIO(s)
        rng_dir = self.drift_direction_limits
        if self.scenario_name == "paper" or "current_direction" in options:
            lo = min(rng_dir[0], c.current_direction)
            hi = max(rng_dir[1], c.current_direction)
            rng_dir = (lo, hi)
        self.drift = drift_mod.Drift(
            c.current_speed, c.current_direction, c.drift_turn_rate, rng_dir
        )
        ref, q = s.hull_pose
        psi = yaw_of_quat(q)
        wl = s.hull_waterline_world()
        d = wl - ref[:2]
        wl_ship = obs_mod.world_to_ship(d, psi)
        if self.floe_distribution is None:
            floe_area: Any = math.pi * (0.5 * sc.ice.floe_diameter) ** 2
        else:  # each floe's own plan area, in the order of s.positions
            floe_area = 0.25 * math.pi * s.floe_diameters**2
        self._radar = obs_mod.IceRadar(
            self.radar_radius,
            self.radar_sectors,
            wl_ship,
            floe_area,
            (sc.domain.length, sc.domain.width),
        )
        self._record = _StepRecord(rows=np.zeros((0, int(sim.step.world_step.LOAD_COLUMNS))))
        self.ship.command(np.zeros(3))
        snap = self.ship.snapshot()
        self._record.tension_max = float(snap.tension.max()) if snap.tension.size else 0.0
        obs = self._observation(snap)
        info = self._info(snap, None, None)
        info["conditions"] = c.as_dict()
        info["sim_seed"] = self.sim_seed
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply the thrust command for one control step (``substeps`` DEM steps).

        Args:
            action: (3,) surge, sway, yaw command in [-1, 1] (clipped; NaN is an error).

        Returns:
            (observation, reward, terminated, truncated, info); see the class docstring.
        """
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if self._ended_on_error:
            raise RuntimeError(
                "the episode ended on a simulation failure (termination_reason 'sim_error'): "
                "call reset() before step()"
            )
        raw = np.asarray(action)
        if raw.dtype.kind not in "iuf":
            raise ValueError(f"action must be real numbers, got dtype {raw.dtype}")
        a = np.asarray(raw, dtype=np.float64)
        if a.shape != (3,):
            a = a.reshape(-1)
            if a.shape != (3,):
                raise ValueError(f"action must have shape (3,), got {np.shape(action)}")
        if np.any(np.isnan(a)):
            raise ValueError(f"action contains NaN: {action!r}")
        cmd = np.clip(a, -1.0, 1.0)
        self.ship.command(cmd)
        cur = self.drift.velocity
        if not np.array_equal(cur, self.sim.current):
            self.sim.set_current(cur)
        error = None
        try:
            rows = self.sim.step(self.substeps)
        except sim.SimulationError as e:
            error = str(e)
            rows = np.zeros((0, int(sim.step.world_step.LOAD_COLUMNS)))
        self.drift.advance(self.dt)
        snap = self.ship.snapshot()
        self._measure(rows, snap)
        obs = self._observation(snap)
        offset, head_err = self._errors(snap)
        reason = termination_reason(
            offset, self.terminate_radius, self._record.tension_max, self.breaking_load
        )
        if error is not None:
            reason = "sim_error"
        terminated = reason is not None
        terms = reward_mod.reward_terms(
            self.reward_weights,
            offset,
            self.watch_circle,
            head_err,
            float(np.mean(cmd * cmd)),
            self._record.f_h_peak,
            self.scales["ice_force_scale"],
            self._record.tension_max,
            self.breaking_load,
            terminated,
        )
        reward = reward_mod.total(terms)
        info = self._info(snap, terms, reason)
        if error is not None:
            info["sim_error"] = error
            self._ended_on_error = True
        if self.return_load_history:
            info["load_history"] = rows
        if self.render_mode == "human":
            self.render()
        return obs, reward, bool(terminated), False, info

    # ------------------------------------------------------------------ measurements
    def _measure(self, rows: np.ndarray, snap: Any) -> None:
        rec = _StepRecord(rows=rows)
        if rows.shape[0]:
            c = sim.step.world_step.LOAD_SLICES
            fw = rows[:, c["force"]]
            mw = rows[:, c["moment"]]
            if self.ship.has_vessel:
                psi = rows[:, c["eta"]][:, 2]
            else:
                psi = np.full(rows.shape[0], snap.eta[2])
            # into the ship frame, each substep with its heading (one cos, sin for both)
            co, si = np.cos(psi), np.sin(psi)
            fs = np.empty_like(fw)
            fs[:, 0], fs[:, 1] = obs_mod.rotate_to_ship(fw[:, 0], fw[:, 1], co, si)
            fs[:, 2] = fw[:, 2]
            ms = np.empty_like(mw)
            ms[:, 0], ms[:, 1] = obs_mod.rotate_to_ship(mw[:, 0], mw[:, 1], co, si)
            ms[:, 2] = mw[:, 2]
            rec.f_mean = fs.mean(axis=0)
            rec.m_mean = ms.mean(axis=0)
            rec.f_peak = np.abs(fs).max(axis=0)
            rec.m_peak = np.abs(ms).max(axis=0)
            rec.f_world_mean = fw.mean(axis=0)
            rec.f_h_peak = float(np.sqrt(fw[:, 0] ** 2 + fw[:, 1] ** 2).max())
            rec.n_contacts = int(rows[-1, c["n_contacts"]])
        if rows.shape[0] and self.ship.has_vessel:
            rec.tension_max = float(rows[:, sim.step.world_step.LOAD_SLICES["max_tension"]].max())
        else:
            rec.tension_max = float(snap.tension.max()) if snap.tension.size else 0.0
        self._record = rec

    def _errors(self, snap: Any) -> tuple[float, float]:
        # the mooring centre's offset: midship, or the turret about which the ship turns
        d = snap.offset_vector
        return float(math.hypot(d[0], d[1])), obs_mod.wrap_angle(
            float(snap.eta[2] - snap.station[2])
        )

    def _observation(self, snap: Any) -> np.ndarray:
        rec = self._record
        psi = float(snap.eta[2])
        err = obs_mod.world_to_ship(snap.offset_vector, psi)
        head = obs_mod.wrap_angle(float(snap.eta[2] - snap.station[2]))
        pos = self.sim.positions
        vel = self.sim.velocities
        radar, ice_v = self._radar.scan(pos[:, :2], vel, snap.eta[:2], psi)
        if ice_v is None:
            ice_v = self.sim.current
        ship_v = np.array(
            [
                math.cos(psi) * snap.nu[0] - math.sin(psi) * snap.nu[1],
                math.sin(psi) * snap.nu[0] + math.cos(psi) * snap.nu[1],
            ]
        )
        rel = obs_mod.world_to_ship(ice_v - ship_v, psi)
        raw = np.concatenate(
            [
                err,
                [head],
                snap.nu,
                rec.f_mean,
                [rec.m_mean[2]],
                rec.f_peak,
                [rec.m_peak[2]],
                snap.thrust,
                [rec.tension_max],
                rel,
                radar,
            ]
        )
        obs = np.clip(raw / self._obs_scale, self._obs_low, self._obs_high).astype(np.float32)
        obs = np.nan_to_num(obs, nan=0.0)
        self._obs = obs
        return obs

    def _info(
        self, snap: Any, terms: dict[str, float] | None, reason: str | None
    ) -> dict[str, Any]:
        rec = self._record
        offset, head = self._errors(snap)
        return {
            "t": float(self.sim.t),
            "ice_force": rec.f_mean.copy(),
            "ice_moment": rec.m_mean.copy(),
            "ice_force_peak": rec.f_peak.copy(),
            "ice_moment_peak": rec.m_peak.copy(),
            "ice_force_world": rec.f_world_mean.copy(),
            "line_tensions": snap.tension.copy(),
            "tension_max": float(rec.tension_max),
            "n_contacts": int(rec.n_contacts),
            "offset": offset,
            "offset_vector": np.array(snap.offset_vector, dtype=np.float64),
            "heading_error": head,
            "eta": snap.eta.copy(),
            "nu": snap.nu.copy(),
            "thrust": snap.thrust.copy(),
            "command": snap.command.copy(),
            "current": self.drift.velocity if self.drift is not None else np.zeros(2),
            "reward_terms": dict(terms) if terms is not None else {},
            "termination_reason": reason,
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
