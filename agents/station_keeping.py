"""Classical station-keeping controllers for ``PackIceShip-v0`` (the baselines RL must beat).

All policies act on the observation only (no privileged simulator state): they unscale it
with the env's documented scales (``env.unwrapped.scales`` / ``obs_fields``, see
``docs/env.md``) and return the thrust command ``(3,)`` float32 in [-1, 1] (surge force,
sway force, yaw moment as fractions of the thruster capacities).

* :class:`BaselineController`: dynamic positioning (DP) with a PID per axis in the ship
  frame (position error x, y and heading error; the derivative from the measured body
  velocities), conditional-integration anti-windup and thrust saturation, **ice-load
  feedforward** (minus the low-pass filtered hull ice force and yaw moment of the
  observation) and **heading into the measured ice drift** (the heading set-point turns the
  bow towards the low-pass filtered relative drift, limited to the yaw authority of the
  mooring, see :func:`yaw_authority`).
* :class:`PIDController`: the same PID, no feedforward, fixed heading (the station's).
* :class:`PassivePolicy`: zero thrust (the mooring alone).

Gains (:func:`design_gains`): pole placement per axis on the linearised moored ship
``M_ii x'' + K_ii x = tau`` (``M_ii`` rigid-body + added mass, ``K_ii`` the mooring
stiffness at the station), PID with the derivative on the measured velocity and a triple
closed-loop pole at ``-omega_c``::

    M s^3 + K_d s^2 + (K + K_p) s + K_i = M (s + omega_c)^3
    => K_d = 3 M omega_c,  K_p = 3 M omega_c^2 - K,  K_i = M omega_c^3.

The bandwidth ``omega_c`` is chosen above the moored natural frequencies (spread: periods
63 s surge, 75 s sway, 46 s yaw; ``omega_n`` = 0.08-0.14 rad/s), so the loop stiffens the
mooring, and well below the thruster ramp (5 s to full thrust: ``1 / 5 s`` = 0.2 rad/s)
and the control step (1 s, Nyquist 3.1 rad/s): default ``omega_c`` = 0.15 rad/s in surge
and yaw and 0.12 rad/s in sway (the weakest thruster, 150 kN). These were then checked on
seeded episodes (``iceship evaluate``; see ``docs/agents.md``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iceship_env import observation as obs_mod
from iceship_env.vessel_io import ship_limits

# observation entries the controllers read, looked up by name in the env's layout
I_POS_X, I_POS_Y, I_HEAD = (obs_mod.index_of(k) for k in ("pos_err_x", "pos_err_y", "heading_err"))
I_U, I_V, I_R = (obs_mod.index_of(k) for k in ("u", "v", "r"))
I_FX, I_FY, I_MZ = (obs_mod.index_of(k) for k in ("ice_fx_mean", "ice_fy_mean", "ice_mz_mean"))
I_DRIFT_X, I_DRIFT_Y = (obs_mod.index_of(k) for k in ("drift_rel_x", "drift_rel_y"))
#: Number of fixed (non-radar) observation entries.
N_FIXED = sum(1 for f in obs_mod.OBS_FIELDS if not f.name.startswith("radar_"))

#: Default thruster capacities [N, N, N m] (``sim.ship.vessel.VesselParams()``).
DEFAULT_CAPACITY = ship_limits(None)[0]
#: Default physical scales of the fixed observation entries (``docs/env.md``).
DEFAULT_SCALES = np.array(
    [obs_mod.scale_table(*ship_limits(None))[f.scale] for f in obs_mod.OBS_FIELDS[:N_FIXED]]
)


@dataclass(frozen=True)
class AxisGains:
    """PID gains of one axis (surge, sway or yaw).

    Attributes:
        kp: proportional gain [N/m] or [N m/rad].
        ki: integral gain [N/(m s)] or [N m/(rad s)].
        kd: derivative gain on the measured velocity [N s/m] or [N m s/rad].
    """

    kp: float
    ki: float
    kd: float


@dataclass(frozen=True)
class PlantModel:
    """The linearised moored ship the gains are designed on (diagonal, body frame).

    Attributes:
        mass: (3,) M_RB + M_A diagonal: surge, sway [kg], yaw [kg m^2].
        stiffness: (3,) mooring stiffness at the station: surge, sway [N/m], yaw
            [N m/rad] (for the turret the yaw stiffness with the reference point held).
        capacity: (3,) thruster capacities [N, N, N m].
        sway_yaw_coupling: |K_y,psi| of the mooring [N/rad] (turret: the lines pull the
            bow sideways when the ship yaws about midship).
        kind: mooring kind ("spread", "turret", "rigid", "dp").
        line_stiffness: axial stiffness of one line [N/m].
        yaw_stretch: largest line stretch per radian of yaw about midship [m/rad] (spread:
            the corner fairleads move along the lines; 0 for turret and rigid).
    """

    mass: np.ndarray
    stiffness: np.ndarray
    capacity: np.ndarray
    sway_yaw_coupling: float = 0.0
    kind: str = "spread"
    line_stiffness: float = 30.0e3
    yaw_stretch: float = 6.6

    @classmethod
    def default(cls) -> PlantModel:
        """The default ship (5.6e6 kg, 55 m) on the default spread mooring."""
        return cls(
            mass=np.array([5.88e6, 8.40e6, 1.376e9]),
            stiffness=np.array([5.905e4, 5.905e4, 2.590e7]),
            capacity=DEFAULT_CAPACITY.copy(),
        )

    @property
    def natural_periods(self) -> np.ndarray:
        """Undamped natural periods (3,) [s] of the diagonal model (inf without stiffness)."""
        k = np.maximum(self.stiffness, 0.0)
        with np.errstate(divide="ignore"):
            return np.where(k > 0, 2.0 * np.pi * np.sqrt(self.mass / np.where(k > 0, k, 1)), np.inf)


def plant_from_env(env: Any) -> PlantModel:
    """The design model of an env's ship: masses, mooring stiffness, thruster capacities.

    These are the ship's *design parameters* (the DP designer knows the ship and its
    mooring), not its state: computed with :mod:`sim.ship.vessel` from ``env.vessel_params``
    and the hull (the env's built hull after a reset, else the default hull).

    Args:
        env: a ``PackIceShipEnv`` (or a wrapper of one).
    """
    u = getattr(env, "unwrapped", env)
    vp = getattr(u, "vessel_params", None)
    if vp is None:  # the paper's fixed hull: nothing moves; any sane gains do
        return PlantModel.default()
    from sim import WaterParams
    from sim.ship.mooring import mooring_stiffness
    from sim.ship.vessel import make_vessel_state, vessel_kernel_params

    s = getattr(u, "sim", None)
    geometry = getattr(s, "hull_geometry", None) if s is not None else None
    if geometry is None:
        from sim.ship.hull import HullParams, build_hull

        geometry = build_hull(HullParams())
    rho = float(s.scenario.water.density) if s is not None else WaterParams().density
    kp = vessel_kernel_params(vp, geometry, rho)
    cap = np.asarray(u.capacity, dtype=float)
    mass = np.array([kp.m11, kp.m22, kp.m66])
    if vp.mooring.kind in ("rigid", "dp"):  # held fixed, or no lines: no mooring stiffness
        return PlantModel(mass, np.zeros(3), cap, 0.0, vp.mooring.kind, 0.0, 0.0)
    mo = vp.mooring
    st = make_vessel_state(vp, geometry, np.array([0.0, 0.0, 0.0]))
    K = mooring_stiffness(st, kp)
    K = 0.5 * (K + K.T)
    # line stretch per radian of yaw about midship: fairlead velocity (-y, x) along the line
    d = st.anchors - st.fairleads
    ln = np.hypot(d[:, 0], d[:, 1])
    along = (-st.fairleads[:, 1] * d[:, 0] + st.fairleads[:, 0] * d[:, 1]) / ln
    cos_el = ln / np.sqrt(ln**2 + mo.water_depth**2)
    stretch = float(np.max(np.abs(along) * cos_el))
    k_yaw = float(K[2, 2])
    if mo.kind == "turret" and K[1, 1] > 0:  # yaw about the held turret: (nearly) free
        k_yaw = max(k_yaw - K[1, 2] ** 2 / K[1, 1], 0.0)
    return PlantModel(
        mass,
        np.array([K[0, 0], K[1, 1], k_yaw]),
        cap,
        float(abs(K[1, 2])),
        mo.kind,
        float(mo.stiffness),
        0.0 if mo.kind == "turret" else stretch,
    )


def design_gains(
    plant: PlantModel, bandwidth: tuple[float, float, float] = (0.15, 0.12, 0.15)
) -> tuple[AxisGains, AxisGains, AxisGains]:
    """PID gains by pole placement (triple pole at ``-omega_c``) per axis.

    ``K_d = 3 M w``, ``K_p = max(3 M w^2 - K, 0.2 M w^2)``, ``K_i = M w^3`` (see the
    module notes); ``M``, ``K`` from ``plant``.

    Args:
        plant: the design model.
        bandwidth: closed-loop bandwidths omega_c (surge, sway, yaw) [rad/s].

    Returns:
        The (surge, sway, yaw) gains.
    """
    out = []
    for i in range(3):
        m, k, w = float(plant.mass[i]), float(plant.stiffness[i]), float(bandwidth[i])
        kp = max(3.0 * m * w * w - k, 0.2 * m * w * w)
        out.append(AxisGains(kp=kp, ki=m * w**3, kd=3.0 * m * w))
    return out[0], out[1], out[2]


def yaw_authority(
    plant: PlantModel,
    fraction: float = 0.5,
    tension_budget: float = 1.0e3,
) -> float:
    """Largest heading offset from the station [rad] the controller may ask for.

    * spread: yawing about midship stretches the corner lines (two of them, by
      ``yaw_stretch`` m per rad), so the peak line tension rises by ``k yaw_stretch dpsi``;
      the offset is the smaller of ``fraction max_yaw / K_psi`` (thrust to hold it against
      the mooring's yaw stiffness) and ``tension_budget / (k yaw_stretch)`` (default 1 kN:
      0.3 deg; turning the bow on a spread mooring costs more line tension than it saves).
    * turret: the controller holds the turret, whose offset the env measures (the ship
      weathervanes about it: no line stretch, no yaw stiffness): pi / 2, i.e. the bow
      may follow the drift.
    * dp: no lines, no yaw stiffness: pi / 2, the bow may follow the drift.
    * rigid: 0.

    Args:
        plant: the design model.
        fraction: share of the yaw capacity allowed for the offset (spread) [-].
        tension_budget: allowed rise of the peak line tension (spread) [N].
    """
    if plant.kind == "rigid":
        return 0.0
    lim = math.pi / 2
    if plant.kind in ("turret", "dp"):
        return float(lim)
    if plant.stiffness[2] > 0:
        lim = min(lim, fraction * plant.capacity[2] / plant.stiffness[2])
    if plant.yaw_stretch > 0 and plant.line_stiffness > 0:
        lim = min(lim, tension_budget / (plant.line_stiffness * plant.yaw_stretch))
    return float(lim)


def _scales_from_env(env: Any) -> np.ndarray:
    u = getattr(env, "unwrapped", env)
    return np.array([u.scales[f.scale] for f in u.obs_fields], dtype=float)


class PassivePolicy:
    """Zero thrust: the mooring alone holds the ship."""

    name = "passive"

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The zero command (3,) float32."""
        return np.zeros(3, dtype=np.float32)

    def reset(self) -> None:
        """Nothing to reset."""

    @classmethod
    def from_env(cls, env: Any) -> PassivePolicy:
        """The passive policy (the env is not needed)."""
        return cls()


@dataclass
class BaselineController:
    """Dynamic positioning from the observation: PID + ice-load feedforward + heading to drift.

    Per control step (``dt`` [s]), with the unscaled observation (ship frame: x to the bow,
    y to port; e = position error of the mooring centre (midship; the turret, about which
    the ship weathervanes, for a turret mooring) from its station [m], e_psi = heading error
    minus the heading set-point [rad]; u, v, r the body velocities)::

        tau_i = -(K_p,i e_i + K_i,i int e_i dt + K_d,i nu_i) - k_ff F_ice,i^lp

    with ``F_ice^lp`` the hull ice force / yaw moment of the observation through a
    first-order low-pass of time constant ``ff_time_constant``. The command is ``tau /
    capacity`` clipped to [-1, 1] (saturation); the integrators freeze while their axis is
    saturated in the direction of the error and are clamped to ``integral_limit`` of the
    capacity (anti-windup). The heading set-point (from the station heading) is the
    direction the low-pass filtered relative ice drift comes from, clipped to
    ``+-max_heading_offset`` (the yaw authority of the mooring) and rate-limited; 0 (the
    station heading) with ``heading_to_drift=False`` or a drift below
    ``min_drift_speed``.

    Args:
        gains: (surge, sway, yaw) :class:`AxisGains`.
        capacity: (3,) thruster capacities [N, N, N m].
        scales: physical scale of each observation entry (the env's, ``docs/env.md``).
        dt: control step [s].
        feedforward: use the ice-load feedforward.
        ff_gain: feedforward gain k_ff [-].
        ff_time_constant: low-pass time constant of the feedforward [s].
        heading_to_drift: turn the bow into the measured drift.
        max_heading_offset: largest heading set-point offset from the station [rad].
        drift_time_constant: low-pass time constant of the measured drift [s].
        heading_rate_limit: largest rate of change of the heading set-point [rad/s].
        min_drift_speed: below this relative drift [m/s] the set-point holds.
        integral_limit: clamp of each integral term, fraction of the capacity [-].
        name: the policy's name (metrics).
    """

    gains: tuple[AxisGains, AxisGains, AxisGains]
    capacity: np.ndarray = field(default_factory=lambda: DEFAULT_CAPACITY.copy())
    scales: np.ndarray = field(default_factory=lambda: DEFAULT_SCALES.copy())
    dt: float = 1.0
    feedforward: bool = True
    ff_gain: float = 1.0
    ff_time_constant: float = 8.0
    heading_to_drift: bool = True
    max_heading_offset: float = 0.05
    drift_time_constant: float = 20.0
    heading_rate_limit: float = 0.005
    min_drift_speed: float = 0.05
    integral_limit: float = 0.6
    name: str = "baseline-pid-ff"

    def __post_init__(self) -> None:
        self.capacity = np.asarray(self.capacity, dtype=float).reshape(3)
        self.scales = np.asarray(self.scales, dtype=float).reshape(-1)
        if self.scales.shape[0] < 20:
            raise ValueError(f"scales must have >= 20 entries, got {self.scales.shape[0]}")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dt must be a finite number > 0 [s], got {self.dt!r}")
        self.reset()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_env(
        cls,
        env: Any,
        bandwidth: tuple[float, float, float] = (0.15, 0.12, 0.15),
        authority_fraction: float = 0.5,
        tension_budget: float = 1.0e3,
        **kwargs: Any,
    ) -> BaselineController:
        """The controller for an env: its scales, control step, ship and mooring.

        Args:
            env: a ``PackIceShipEnv`` or a wrapper of one (``gym.make``).
            bandwidth: closed-loop bandwidths (surge, sway, yaw) [rad/s], see
                :func:`design_gains`.
            authority_fraction: share of the yaw capacity for the heading offset, see
                :func:`yaw_authority`.
            tension_budget: allowed line-tension rise from the heading offset [N] (spread).
            **kwargs: other constructor arguments (override the derived ones).
        """
        u = getattr(env, "unwrapped", env)
        plant = plant_from_env(u)
        kw: dict[str, Any] = {
            "gains": design_gains(plant, bandwidth),
            "capacity": plant.capacity,
            "scales": _scales_from_env(u),
            "dt": float(u.dt),
            "max_heading_offset": yaw_authority(plant, authority_fraction, tension_budget),
        }
        kw.update(kwargs)
        return cls(**kw)

    # ------------------------------------------------------------------ policy API
    def reset(self) -> None:
        """Clear the integrators and the filters (call at every episode start)."""
        self._int = np.zeros(3)
        self._ff = None  # low-pass ice load (3,) [N, N, N m]
        self._drift = None  # low-pass relative drift (2,) [m/s]
        self._psi_ref = 0.0  # heading set-point offset from the station [rad]

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The thrust command (3,) float32 in [-1, 1] for one observation."""
        return self.act(obs)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The thrust command (3,) float32 in [-1, 1] for one observation (updates state)."""
        o = np.nan_to_num(np.asarray(obs, dtype=float).reshape(-1)[:N_FIXED], nan=0.0)
        x = o * self.scales[:N_FIXED]
        dt = self.dt
        e_head = x[I_HEAD]
        # heading set-point: into the filtered relative drift, within the yaw authority
        if self.heading_to_drift:
            d = x[[I_DRIFT_X, I_DRIFT_Y]]
            a = dt / (self.drift_time_constant + dt)
            self._drift = d.copy() if self._drift is None else self._drift + a * (d - self._drift)
            sp = float(np.hypot(*self._drift))
            if sp > self.min_drift_speed:
                # the ice comes from -drift: the bow turns by atan2(-dy, -dx) from now
                target = e_head + math.atan2(-self._drift[1], -self._drift[0])
                target = obs_mod.wrap_angle(target)
                target = float(np.clip(target, -self.max_heading_offset, self.max_heading_offset))
                step = self.heading_rate_limit * dt
                self._psi_ref += float(np.clip(target - self._psi_ref, -step, step))
        else:
            self._psi_ref = 0.0
        err = np.array([x[I_POS_X], x[I_POS_Y], obs_mod.wrap_angle(e_head - self._psi_ref)])
        # the derivative term damps the midship velocity (u, v, r), also for the turret: damping
        # the turret's sway rate v + x_t r instead couples the yaw rate into sway thrust and
        # measured worse (turret, 3 episodes from seed 4: max offset 1.58 m against 0.91 m)
        vel = x[[I_U, I_V, I_R]]
        kp = np.array([g.kp for g in self.gains])
        ki = np.array([g.ki for g in self.gains])
        kd = np.array([g.kd for g in self.gains])
        tau = -(kp * err + kd * vel)
        if self.feedforward:
            f = x[[I_FX, I_FY, I_MZ]]
            a = dt / (self.ff_time_constant + dt)
            self._ff = f.copy() if self._ff is None else self._ff + a * (f - self._ff)
            tau = tau - self.ff_gain * self._ff
        # anti-windup: integrate unless saturated and the error drives further into it
        trial = tau - ki * self._int
        sat = np.abs(trial) >= self.capacity
        pushing = np.sign(trial) == -np.sign(err)
        grow = ~(sat & pushing)
        self._int = np.where(grow, self._int + err * dt, self._int)
        lim = self.integral_limit * self.capacity / np.maximum(ki, 1e-300)
        self._int = np.clip(self._int, -lim, lim)
        tau = tau - ki * self._int
        cmd = np.clip(tau / self.capacity, -1.0, 1.0)
        return np.nan_to_num(cmd, nan=0.0).astype(np.float32)

    @property
    def heading_setpoint(self) -> float:
        """The current heading set-point offset from the station heading [rad]."""
        return float(self._psi_ref)

    def describe(self) -> dict[str, Any]:
        """Gains and settings as a JSON-able dict (SI units)."""
        return {
            "name": self.name,
            "gains": {
                ax: {"kp": g.kp, "ki": g.ki, "kd": g.kd}
                for ax, g in zip(("surge", "sway", "yaw"), self.gains, strict=True)
            },
            "capacity": self.capacity.tolist(),
            "dt_s": self.dt,
            "feedforward": self.feedforward,
            "ff_gain": self.ff_gain,
            "ff_time_constant_s": self.ff_time_constant,
            "heading_to_drift": self.heading_to_drift,
            "max_heading_offset_rad": self.max_heading_offset,
            "drift_time_constant_s": self.drift_time_constant,
            "heading_rate_limit_rad_s": self.heading_rate_limit,
            "integral_limit": self.integral_limit,
        }


class PIDController(BaselineController):
    """The plain PID of :class:`BaselineController`: no feedforward, fixed (station) heading."""

    def __init__(self, gains: tuple[AxisGains, AxisGains, AxisGains], **kwargs: Any) -> None:
        kwargs.setdefault("name", "pid")
        kwargs["feedforward"] = False
        kwargs["heading_to_drift"] = False
        super().__init__(gains, **kwargs)

    @classmethod
    def from_env(
        cls,
        env: Any,
        bandwidth: tuple[float, float, float] = (0.15, 0.12, 0.15),
        **kwargs: Any,
    ) -> PIDController:
        """The PID for an env (the baseline's gains, see :meth:`BaselineController.from_env`)."""
        u = getattr(env, "unwrapped", env)
        plant = plant_from_env(u)
        kw: dict[str, Any] = {
            "capacity": plant.capacity,
            "scales": _scales_from_env(u),
            "dt": float(u.dt),
        }
        kw.update(kwargs)
        return cls(design_gains(plant, bandwidth), **kw)


class _Lazy:
    """A policy class imported on first use (the MPC's module imports this one)."""

    def __init__(self, module: str, attr: str) -> None:
        self.module, self.attr = module, attr

    def from_env(self, env: Any, **kwargs: Any) -> Any:
        """The policy's ``from_env``."""
        import importlib

        cls = getattr(importlib.import_module(self.module, __package__), self.attr)
        return cls.from_env(env, **kwargs)


#: The classical policies by name: "baseline" is the load-aware MPC station keeper
#: (:class:`agents.mpc_keeping.MPCStationKeeper`, the benchmark's reference);
#: "baseline-pid-ff" the PID with ice-load feedforward and heading to drift
#: (:class:`BaselineController`, the base of the shipped residual policy).
POLICIES: Mapping[str, Any] = {
    "baseline": _Lazy(".mpc_keeping", "MPCStationKeeper"),
    "baseline-pid-ff": BaselineController,
    "pid": PIDController,
    "passive": PassivePolicy,
}


def make_policy(name: str, env: Any, **kwargs: Any) -> Any:
    """A classical policy by name (:data:`POLICIES`) for an env.

    Args:
        name: the policy's name ("baseline", "baseline-pid-ff", "pid", "passive").
        env: the env (its scales, control step and ship).
        **kwargs: passed to ``from_env``.
    """
    if name not in POLICIES:
        raise ValueError(f"unknown policy {name!r}; known: {sorted(POLICIES)}")
    return POLICIES[name].from_env(env, **kwargs)
