"""The validated settings of :class:`iceship_env.env.PackIceShipEnv` (:class:`EnvConfig`).

:meth:`EnvConfig.build` checks the constructor's keyword arguments (each bad value a
ValueError naming the setting and its range), merges them with the preset's, chooses the
DEM step and refuses at construction a domain the hull, the field or the drift do not fit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

import sim
from sim.checks import integer, is_real, positive
from sim.ship.hull import HullParams
from sim.step.capacity import check_field_memory, check_hull_fits, planned_floes

from . import drift as drift_mod
from . import observation as obs_mod
from . import presets as presets_mod
from . import reward as reward_mod
from .conditions import CONDITION_BOUNDS, check_choices, check_range
from .vessel_io import ship_limits

MOORINGS = ("spread", "turret", "rigid", "dp")
SCENARIOS = ("random", "paper")

PAPER_DEM_DT = 0.005  # [s] the reference case's DEM step (docs/paper.md), kept for "paper"
# [s] the coarsest default DEM step: single- and ten-floe bow impacts agree within 0.23 %
# with 10 ms (0.4 and 0.6 m floes), 20 seeds of the 600 s reference case give F_max, F'_max
# and mean F_x within 1.6 standard errors of 5 ms, and the env benchmark's 27 cells agree
# with 10 ms (docs/performance.md, "The env's DEM step"; docs/benchmark.md)
DEFAULT_DEM_DT_MAX = 0.02

# the keyword arguments a preset sets (explicit values override the preset's)
_PRESET_KEYS = (
    "domain",
    "current_speed_range",
    "current_direction_range",
    "drift_turn_rate_range",
    "thickness_choices",
    "floe_diameter_choices",
    "concentration_range",
    "drift_direction_limits",
)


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


@dataclass(frozen=True)
class EnvConfig:
    """The env's settings, validated (built by :meth:`build` from the constructor's kwargs).

    Attributes:
        scenario: "random" or "paper".
        preset: the condition preset's name (``iceship_env.presets``).
        floe_distribution: the preset's heterogeneous field, or None (floes of one size).
        domain: (length, width) of the periodic domain [m] ("random").
        ranges: per condition key, a fixed value, a (lo, hi) range or a tuple of choices.
        drift_direction_limits: (lo, hi) directions from +x [rad] the drift turns within.
        dem_dt: DEM time step [s].
        dem_dt_auto: the DEM step was chosen (``dem_dt=None``), not given.
        substeps: DEM steps per control step.
        radar_radius: radius of the ice radar [m].
        radar_sectors: number of radar sectors.
        reward_weights: weight per reward term.
        terminate_radius: largest offset from the station [m] (``inf``: never).
        return_load_history: put the step's load rows in ``info["load_history"]``.
        render_mode: None, "rgb_array" or "human".
        render_size: (width, height) of rendered frames [px].
        vessel_params: the ship's ``sim.ship.vessel.VesselParams`` (None: the hull is held).
        hull_params: the hull's ``sim.ship.hull.HullParams``.
        obs_scales: the configurable observation scales (:data:`observation.DEFAULT_SCALES`).
        ice_inflow: ``sim.DomainParams.ice_inflow``: "periodic" (the default) or "fresh"
            (floes from an endless tiled field enter upstream, the wake leaves downstream).
    """

    scenario: str
    preset: str
    floe_distribution: sim.FloeDistribution | None
    domain: tuple[float, float]
    ranges: dict[str, Any]
    drift_direction_limits: tuple[float, float]
    dem_dt: float
    dem_dt_auto: bool
    substeps: int
    radar_radius: float
    radar_sectors: int
    reward_weights: dict[str, float]
    terminate_radius: float
    return_load_history: bool
    render_mode: str | None
    render_size: tuple[int, int]
    vessel_params: Any
    hull_params: HullParams
    obs_scales: dict[str, float]
    ice_inflow: str = "periodic"

    @property
    def dt(self) -> float:
        """Control step [s] (``substeps * dem_dt``)."""
        return self.substeps * self.dem_dt

    @property
    def capacity(self) -> np.ndarray:
        """(3,) thruster capacity: max surge [N], sway [N], yaw [N m]."""
        return ship_limits(self.vessel_params)[0]

    @property
    def watch_circle(self) -> float:
        """Watch-circle radius [m]."""
        return ship_limits(self.vessel_params)[1]

    @property
    def breaking_load(self) -> float:
        """Line breaking load [N]."""
        return ship_limits(self.vessel_params)[2]

    @property
    def scales(self) -> dict[str, float]:
        """The value of every scale key of the observation (``obs = value / scale``)."""
        return obs_mod.scale_table(*ship_limits(self.vessel_params), **self.obs_scales)

    @classmethod
    def build(
        cls,
        *,
        scenario: str,
        mooring: Any,
        vessel: Any,
        control_dt: float,
        dem_dt: float | None,
        radar_radius: float,
        radar_sectors: int,
        reward_weights: Mapping[str, float] | None,
        terminate_radius: float | None,
        return_load_history: bool,
        render_mode: str | None,
        render_size: tuple[int, int],
        hull: HullParams | None,
        preset: str | None,
        render_modes: Sequence[str],
        presets: Mapping[str, presets_mod.Preset] | None = None,
        ice_inflow: str = "periodic",
        **settings: Any,
    ) -> EnvConfig:
        """The validated settings of the env's keyword arguments (see ``PackIceShipEnv``).

        Args:
            scenario, mooring, ..., preset: the constructor's keyword arguments of the same
                names.
            render_modes: the env's admitted render modes.
            presets: the presets ``preset`` names (None: ``iceship_env.presets.PRESETS``).
            **settings: the preset's keys (``domain``, the ``*_range`` and ``*_choices``,
                ``drift_direction_limits``; None: the preset's) and the observation scales
                (``ice_force_scale``, ...).

        Raises:
            ValueError: a bad setting, named with its admitted range.
        """
        if scenario not in SCENARIOS:
            raise ValueError(f"scenario must be one of {SCENARIOS}, got {scenario!r}")
        if ice_inflow not in sim.params.ICE_INFLOWS:
            raise ValueError(
                f"ice_inflow must be one of {sim.params.ICE_INFLOWS}, got {ice_inflow!r}"
            )
        name, kw, dist = _preset_settings(scenario, preset, settings, presets)
        if render_mode is not None and render_mode not in render_modes:
            raise ValueError(
                f"render_mode must be None or one of {list(render_modes)}, got {render_mode!r}"
            )
        positive("control_dt", control_dt, numpy_scalars=True)
        if dem_dt is not None:
            positive("dem_dt", dem_dt, numpy_scalars=True)
        obs_scales = {k: settings.get(k, v) for k, v in obs_mod.DEFAULT_SCALES.items()}
        for key, v in (*obs_scales.items(), ("radar_radius", radar_radius)):
            positive(key, v, numpy_scalars=True)
        integer("radar_sectors", radar_sectors, 1)
        domain = _pair("domain", "(length, width) [m]", kw["domain"], positive, "length", "width")
        render_size = _pair(
            "render_size", "(width, height) [px]", render_size,
            lambda n, v, _: integer(n, v, 1), "width", "height",
        )  # fmt: skip
        radius = _terminate_radius(terminate_radius)
        ranges = _ranges(kw)
        limits = _drift_limits(kw["drift_direction_limits"], ranges["current_direction"])
        dem_dt_auto = dem_dt is None
        if dem_dt is None:
            dem_dt = (
                PAPER_DEM_DT
                if scenario == "paper"
                else default_dem_dt(
                    float(control_dt),
                    lightest_time_step_limit(ranges["thickness"], ranges["floe_diameter"], dist),
                )
            )
        substeps = control_dt / dem_dt
        if abs(substeps - round(substeps)) >= 1e-9:
            raise ValueError(
                f"control_dt ({control_dt} s) must be a positive integer multiple of dem_dt "
                f"({dem_dt} s)"
            )
        weights = reward_mod.reward_weights(reward_weights)
        vp = vessel_params(scenario, mooring, vessel)
        if hull is not None and not isinstance(hull, HullParams):
            raise ValueError(
                f"hull must be a sim.ship.hull.HullParams or None, got {type(hull).__name__}"
            )
        cfg = cls(
            scenario=scenario,
            preset=name,
            floe_distribution=dist,
            domain=(float(domain[0]), float(domain[1])),
            ranges=ranges,
            drift_direction_limits=(float(limits[0]), float(limits[1])),
            dem_dt=float(dem_dt),
            dem_dt_auto=dem_dt_auto,
            substeps=int(round(substeps)),
            radar_radius=float(radar_radius),
            radar_sectors=int(radar_sectors),
            reward_weights=weights,
            terminate_radius=ship_limits(vp)[1] if radius is None else radius,
            return_load_history=bool(return_load_history),
            render_mode=render_mode,
            render_size=(int(render_size[0]), int(render_size[1])),
            vessel_params=vp,
            hull_params=HullParams() if hull is None else hull,
            obs_scales={k: float(v) for k, v in obs_scales.items()},
            ice_inflow=ice_inflow,
        )
        check_domain(cfg)
        return cfg


def _preset_settings(
    scenario: str,
    preset: str | None,
    settings: Mapping[str, Any],
    presets: Mapping[str, presets_mod.Preset] | None = None,
) -> tuple[str, dict[str, Any], sim.FloeDistribution | None]:
    """The preset's name, its kwargs overridden by the given ones, and its floe distribution."""
    unknown = set(settings) - set(_PRESET_KEYS) - set(obs_mod.DEFAULT_SCALES)
    if unknown:
        raise TypeError(f"unknown setting(s) {sorted(unknown)}")
    if preset is not None and scenario == "paper":
        raise ValueError(
            "preset applies to scenario='random': scenario='paper' is the paper's own "
            f"case (got preset={preset!r}); drop one of them"
        )
    name = presets_mod.DEFAULT_PRESET if preset is None else preset
    pr = presets_mod.preset(name, presets)
    given = {k: settings.get(k) for k in _PRESET_KEYS}
    kw = {**pr.kwargs(), **{k: v for k, v in given.items() if v is not None}}
    # floes of one size asked for explicitly replace the preset's distribution
    one_size = kw["thickness_choices"] is given["thickness_choices"] or (
        kw["floe_diameter_choices"] is given["floe_diameter_choices"]
    )
    return name, kw, None if one_size else pr.floe_distribution


def _pair(name: str, what: str, value: Any, check: Any, first: str, second: str) -> tuple:
    """``value`` as a checked pair: ``check(label, v, True)`` of each of its two entries."""
    if isinstance(value, (str, bytes)) or np.shape(value) != (2,):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return (
        check(f"{name}[0] ({first})", value[0], True),
        check(f"{name}[1] ({second})", value[1], True),
    )


def _terminate_radius(value: float | None) -> float | None:
    """The checked ``terminate_radius``: None (the watch circle), ``math.inf`` or > 0 [m]."""
    if value is None:
        return None
    if is_real(value, numpy_scalars=True) and value == math.inf:
        return math.inf
    return positive("terminate_radius (or None, or math.inf)", value, True)


def _ranges(kw: Mapping[str, Any]) -> dict[str, Any]:
    """The checked range or choices of every condition key."""
    b = CONDITION_BOUNDS
    return {
        "current_speed": check_range(
            "current_speed_range", kw["current_speed_range"], *b["current_speed"]
        ),
        "current_direction": check_range(
            "current_direction_range", kw["current_direction_range"], *b["current_direction"]
        ),
        "drift_turn_rate": check_range(
            "drift_turn_rate_range", kw["drift_turn_rate_range"], *b["drift_turn_rate"]
        ),
        "thickness": check_choices("thickness_choices", kw["thickness_choices"], *b["thickness"]),
        "floe_diameter": check_choices(
            "floe_diameter_choices", kw["floe_diameter_choices"], *b["floe_diameter"]
        ),
        "concentration": check_range(
            "concentration_range", kw["concentration_range"], *b["concentration"], lo_open=True
        ),
    }


def _drift_limits(
    limits: tuple[float, float] | None, direction: float | tuple[float, float]
) -> tuple[float, float]:
    """The checked ``drift_direction_limits`` (None: the direction range), holding it [rad]."""
    c_lo, c_hi = (direction, direction) if isinstance(direction, float) else direction
    if limits is None:
        return (c_lo, c_hi)
    lim = check_range("drift_direction_limits", limits, *CONDITION_BOUNDS["current_direction"])
    out = (lim, lim) if isinstance(lim, float) else lim
    if not (out[0] <= c_lo and c_hi <= out[1]):
        raise ValueError(
            f"drift_direction_limits {out} must hold current_direction_range ({c_lo}, {c_hi}) [rad]"
        )
    return out


def vessel_params(scenario: str, mooring: Any, vessel: Any) -> Any:
    """The scenario's ``VesselParams`` (None: no vessel model, the hull is held fixed).

    Args:
        scenario: "random" or "paper".
        mooring: a name of :data:`MOORINGS`, a ``MooringParams`` or None (the vessel's).
        vessel: a ``VesselParams`` or None (the defaults).
    """
    from sim.ship.mooring import MooringParams
    from sim.ship.vessel import VesselParams

    if vessel is not None and not isinstance(vessel, VesselParams):
        raise ValueError(f"vessel must be a sim.ship.vessel.VesselParams or None, got {vessel!r}")
    if scenario == "paper" and mooring == "rigid" and vessel is None:
        return None  # exactly the paper's reference case (prescribed, fixed hull)
    vp = VesselParams() if vessel is None else vessel
    if mooring is None:
        return vp
    if isinstance(mooring, str):
        if mooring not in MOORINGS:
            raise ValueError(f"mooring must be one of {MOORINGS}, got {mooring!r}")
        mo = MooringParams(kind=mooring)
        if vessel is not None:
            mo = replace(vessel.mooring, kind=mooring)
    elif isinstance(mooring, MooringParams):
        mo = mooring
    else:
        raise ValueError(f"mooring must be a name or MooringParams, got {mooring!r}")
    return replace(vp, mooring=mo)


def check_domain(cfg: EnvConfig) -> None:
    """Refuse at construction a domain the hull, the field or the drift do not fit."""
    if cfg.scenario == "paper":
        ref = sim.Scenario.paper_reference()
        length, width = ref.domain.length, ref.domain.width
        diameters: tuple[float, ...] = (ref.ice.floe_diameter,)
        conc_max = ref.ice.concentration
    else:
        length, width = cfg.domain
        d = cfg.ranges["floe_diameter"]
        diameters = (d,) if isinstance(d, float) else d
        c = cfg.ranges["concentration"]
        conc_max = c if isinstance(c, float) else c[1]
        lo, hi = cfg.drift_direction_limits  # the widest the drift turns to
        drift_mod.check_directions(
            "current_direction_range (or drift_direction_limits)", lo, hi, length, width
        )
    check_field_memory(planned_floes(length, width, 0.5 * min(diameters), conc_max, None), "domain")
    vp = cfg.vessel_params
    can_turn = vp is not None and vp.mooring.free_heading  # turret, dp: any heading
    check_hull_fits(
        sim.step.driver.hull_geometry(cfg.hull_params),
        None if can_turn else math.pi,
        length,
        width,
        0.5 * max(diameters),
    )
