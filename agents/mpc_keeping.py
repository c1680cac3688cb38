"""The load-aware station keeper (``--agent baseline``): MPC + prioritised allocation.

Per control step, from the observation only (no simulator state), see ``docs/agents.md``:

1. **State** of the MPC model (:mod:`agents.mpc`): the position error of the control point
   (midship; the turret for a turret mooring), the heading deviation from the heading
   set-point, the body velocities, the realised thrusts (the observation's ``thrust_*``:
   the ramp's state) and the output integrals (conditional integration: an integral
   freezes while its axis is saturated in the direction the error asks).
2. **Measured disturbance**: the hull ice force and yaw moment of the observation through a
   first-order low-pass (``ff_time_constant``), and its **preview** from the radar: the
   concentration of the upstream sector (where the relative drift comes from) against the
   mean around the ship scales the load over the horizon, reaching the ratio when the
   upstream ice arrives (half the radar radius over the drift speed).
3. **Heading set-point** (turret and DP, where the mooring lets the ship turn): into the
   ice drift, the absolute drift (relative drift + the ship's velocity) low-passed in the
   station frame so that the ship's own yaw does not move it (the feedback that made the
   PID's heading loop a limit cycle on the turret), weighted by the load (``F^2 / (F^2 +
   F_h^2)``: at 30 kN the bow stays near the station heading, at 350 kN it follows the
   drift), limited to the mooring's yaw authority and rate-limited. Spread: the station
   heading (turning the bow stretches the corner lines).
4. **MPC** over the horizon with the thrust limits and the ramp as constraints (OSQP);
   on the spread mooring with the soft constraint on the predicted peak line tension
   (:mod:`agents.mpc_tension`: the lines' tensions linearised about the present state).
5. **Allocation** (:func:`agents.allocation.allocate`): the first planned thrust, served
   yaw first, then surge; sway is given up first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from iceship_env import observation as obs_mod

from .allocation import DEFAULT_PRIORITY, allocate
from .mpc import SL_Q, SL_T, SL_W, SL_XI, CondensedMPC, MPCWeights, build_model
from .mpc_tension import LineModel, TensionMPC, line_linearisation, line_model_from_env
from .station_keeping import (
    DEFAULT_SCALES,
    I_DRIFT_X,
    I_DRIFT_Y,
    I_FX,
    I_FY,
    I_HEAD,
    I_MZ,
    I_POS_X,
    I_POS_Y,
    I_R,
    I_U,
    I_V,
    N_FIXED,
    PlantModel,
    _scales_from_env,
    plant_from_env,
    yaw_authority,
)

I_THRUST = obs_mod.index_of("thrust_surge")


def stiffness_matrix(plant: PlantModel) -> tuple[np.ndarray, float]:
    """The (3, 3) midship mooring stiffness of ``plant`` and the turret offset x_t [m].

    For the turret the yaw stiffness about midship is rebuilt from the one about the held
    turret (``K_psi,psi = k_yaw + K_y,psi^2 / K_yy``) and ``x_t = K_y,psi / K_yy`` (the
    lines on a turret ahead of midship).
    """
    k = np.diag(np.maximum(np.asarray(plant.stiffness, dtype=float), 0.0))
    xt = 0.0
    if plant.kind == "turret" and plant.stiffness[1] > 0:
        c = float(plant.sway_yaw_coupling)
        k[1, 2] = k[2, 1] = c
        k[2, 2] = float(plant.stiffness[2]) + c * c / float(plant.stiffness[1])
        xt = c / float(plant.stiffness[1])
    return k, xt


@dataclass
class MPCStationKeeper:
    """The load-aware station keeper: see the module docstring.

    Args:
        plant: the design model (:func:`agents.station_keeping.plant_from_env`).
        scales: physical scale of each observation entry (the env's).
        dt: control step [s].
        ramp_time: thruster time from zero to full thrust [s].
        weights: the MPC's stage-cost weights.
        horizon: the MPC's prediction steps [-].
        ff_time_constant: low-pass time constant of the measured ice load [s].
        ff_gain: weight of the measured ice load in the model's disturbance [-].
        preview_gain: weight of the radar preview (0: the load held constant) [-].
        radar_radius: the radar's radius [m] (the preview's reach).
        heading_to_drift: turn the bow into the drift where the mooring allows it.
        max_heading_offset: largest heading set-point offset from the station [rad];
            None: the mooring's yaw authority.
        heading_load: ice load F_h at which the set-point goes halfway (in the square) to
            the drift direction [N].
        drift_time_constant: low-pass time constant of the ice drift (station frame) [s].
        heading_rate_limit: largest rate of change of the heading set-point [rad/s].
        min_drift_speed: below this ice drift speed [m/s] the set-point holds.
        integral_limit: clamp of each integral, in its weight's ``integral`` max [-].
        priority: the allocation's axis order (:mod:`agents.allocation`).
        lines: the mooring's lines (:func:`agents.mpc_tension.line_model_from_env`; set by
            :meth:`from_env` on the spread mooring); None: no line-tension term.
        tension_max: the predicted peak line-tension rise above the pretension that costs
            as much as a position error at its max (Bryson) [N].
        tension_weight: multiplier of the line-tension term (0: off, the MPC without it).
        name: the policy's name.
    """

    plant: PlantModel = field(default_factory=PlantModel.default)
    scales: np.ndarray = field(default_factory=lambda: DEFAULT_SCALES.copy())
    dt: float = 1.0
    ramp_time: float = 5.0
    weights: MPCWeights = field(default_factory=MPCWeights)
    horizon: int = 30
    ff_time_constant: float = 8.0
    ff_gain: float = 1.0
    preview_gain: float = 1.0
    radar_radius: float = 40.0
    heading_to_drift: bool = True
    max_heading_offset: float | None = None
    heading_load: float = 1.5e5
    drift_time_constant: float = 60.0
    heading_rate_limit: float = 0.002
    min_drift_speed: float = 0.05
    integral_limit: float = 3.0
    priority: tuple[int, int, int] = DEFAULT_PRIORITY
    lines: LineModel | None = None
    tension_max: float = 3.0e3
    tension_weight: float = 1.0
    name: str = "baseline"

    def __post_init__(self) -> None:
        self.scales = np.asarray(self.scales, dtype=float).reshape(-1)
        if self.scales.shape[0] < N_FIXED:
            raise ValueError(f"scales must have >= {N_FIXED} entries, got {self.scales.shape[0]}")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dt must be a finite number > 0 [s], got {self.dt!r}")
        self.capacity = np.asarray(self.plant.capacity, dtype=float).reshape(3)
        k, self.turret_offset = stiffness_matrix(self.plant)
        self.model = build_model(
            self.plant.mass, k, self.capacity, self.dt, self.ramp_time, self.turret_offset
        )
        if not (self.tension_weight >= 0 and math.isfinite(self.tension_weight)):
            raise ValueError(
                f"tension_weight must be a finite number >= 0, got {self.tension_weight!r}"
            )
        if self.lines is not None and self.tension_weight > 0:
            self.mpc = TensionMPC(
                self.model,
                self.weights,
                self.horizon,
                n_lines=self.lines.n_lines,
                pretension=self.lines.pretension,
                tension_max=self.tension_max,
                tension_weight=self.tension_weight,
            )
        else:
            self.mpc = CondensedMPC(self.model, self.weights, self.horizon)
        if self.max_heading_offset is None:
            self.max_heading_offset = (
                yaw_authority(self.plant) if self.plant.kind in ("turret", "dp") else 0.0
            )
        self.reset()

    @classmethod
    def from_env(cls, env: Any, **kwargs: Any) -> MPCStationKeeper:
        """The controller for an env: its ship, mooring, scales, control step and ramp."""
        u = getattr(env, "unwrapped", env)
        kw: dict[str, Any] = {
            "plant": plant_from_env(u),
            "scales": _scales_from_env(u),
            "dt": float(u.dt),
        }
        vp = getattr(u, "vessel_params", None)
        if vp is not None and float(vp.thrusters.ramp_time) > 0:
            kw["ramp_time"] = float(vp.thrusters.ramp_time)
        radius = getattr(u, "radar_radius", None)
        if radius is not None:
            kw["radar_radius"] = float(radius)
        if kw["plant"].kind == "spread":  # the line-tension term: the spread mooring's lines
            kw["lines"] = line_model_from_env(u)
        kw.update(kwargs)
        return cls(**kw)

    # ------------------------------------------------------------------ policy API
    def reset(self) -> None:
        """Clear the integrals, the filters and the warm start (at every episode start)."""
        self._xi = np.zeros(3)
        self._ice = None  # low-pass ice load (3,) [N, N, N m]
        self._drift = None  # low-pass ice drift, station frame (2,) [m/s]
        self._load = 0.0  # low-pass horizontal ice force [N] (heading schedule)
        self._conc = None  # low-pass mean radar concentration [-]
        self._psi_ref = 0.0
        self.mpc.reset()
        self.last_plan = np.zeros((self.horizon, 3))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The thrust command (3,) float32 in [-1, 1] for one observation."""
        return self.act(obs)

    def _lowpass(self, old: Any, new: Any, tau: float) -> Any:
        if old is None:
            return np.array(new, dtype=float, copy=True)
        return old + (self.dt / (tau + self.dt)) * (new - old)

    def _heading_setpoint(self, x: np.ndarray, ice: np.ndarray) -> None:
        if not (self.heading_to_drift and self.max_heading_offset > 0):
            self._psi_ref = 0.0
            return
        e_head = float(x[I_HEAD])
        # the ice's own drift (relative + the ship's velocity), rotated to the station frame:
        # the ship's yaw then leaves it unchanged (no feedback of the heading on its set-point)
        d_ship = x[[I_DRIFT_X, I_DRIFT_Y]] + x[[I_U, I_V]]
        c, s = math.cos(e_head), math.sin(e_head)
        d_st = np.array([c * d_ship[0] - s * d_ship[1], s * d_ship[0] + c * d_ship[1]])
        self._drift = self._lowpass(self._drift, d_st, self.drift_time_constant)
        f = float(np.hypot(ice[0], ice[1]))
        self._load = float(self._lowpass(self._load, f, self.drift_time_constant))
        if float(np.hypot(*self._drift)) <= self.min_drift_speed:
            return
        upstream = math.atan2(-self._drift[1], -self._drift[0])  # the bow into the ice
        w = self._load**2 / (self._load**2 + self.heading_load**2)
        lim = float(self.max_heading_offset)
        target = float(np.clip(w * upstream, -lim, lim))
        step = self.heading_rate_limit * self.dt
        self._psi_ref += float(np.clip(target - self._psi_ref, -step, step))

    def _preview(self, o: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Load multiplier per horizon step (N,) from the radar's upstream concentration."""
        nh = self.horizon
        radar = o[N_FIXED:]
        if self.preview_gain == 0.0 or radar.size == 0:
            return np.ones(nh)
        drift = x[[I_DRIFT_X, I_DRIFT_Y]]
        speed = float(np.hypot(*drift))
        mean = float(np.mean(radar))
        self._conc = self._lowpass(self._conc, mean, self.ff_time_constant)
        if speed <= self.min_drift_speed:
            return np.ones(nh)
        # sector k is centred k * 360/n deg from the bow, counter-clockwise
        n = radar.size
        ang = math.atan2(-drift[1], -drift[0]) % (2.0 * math.pi)
        pos = ang / (2.0 * math.pi / n)
        k0 = int(math.floor(pos)) % n
        frac = pos - math.floor(pos)
        up = (1.0 - frac) * radar[k0] + frac * radar[(k0 + 1) % n]
        ratio = float(np.clip((up + 0.05) / (float(self._conc) + 0.05), 0.5, 2.0))
        arrival = float(np.clip(0.5 * self.radar_radius / speed, self.dt, 600.0))
        t = self.dt * np.arange(1, nh + 1)
        return 1.0 + self.preview_gain * (ratio - 1.0) * np.minimum(1.0, t / arrival)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The thrust command (3,) float32 in [-1, 1] for one observation (updates state)."""
        o = np.nan_to_num(np.asarray(obs, dtype=float).reshape(-1), nan=0.0)
        x = o[:N_FIXED] * self.scales[:N_FIXED]
        cap = self.capacity
        ice = x[[I_FX, I_FY, I_MZ]]
        self._ice = self._lowpass(self._ice, ice, self.ff_time_constant)
        self._heading_setpoint(x, self._ice)
        psi = float(obs_mod.wrap_angle(x[I_HEAD] - self._psi_ref))
        xt = self.turret_offset
        thrust = x[I_THRUST : I_THRUST + 3] / cap
        out = np.array([x[I_POS_X], x[I_POS_Y], psi])  # outputs: control point and heading
        z = np.zeros(12)
        z[SL_Q] = [out[0], out[1] - xt * psi, psi]
        z[SL_W] = x[[I_U, I_V, I_R]]
        z[SL_T] = thrust
        # conditional integration: freeze an axis saturated in the direction its error asks
        pushing = np.sign(thrust) == -np.sign(out)
        grow = ~((np.abs(thrust) >= 0.98) & pushing)
        self._xi = np.where(grow, self._xi + out * self.dt, self._xi)
        lim = self.integral_limit * np.asarray(self.weights.integral, dtype=float)
        self._xi = np.clip(self._xi, -lim, lim)
        z[SL_XI] = self._xi
        d = (self.ff_gain * self._ice / cap)[None, :] * self._preview(o, x)[:, None]
        if isinstance(self.mpc, TensionMPC):
            tension, jac = line_linearisation(self.lines, z[SL_Q], float(x[I_HEAD]), self._psi_ref)
            plan = self.mpc.solve_with_tension(z, d, tension, jac)
        else:
            plan = self.mpc.solve(z, d)
        self.last_plan = plan
        target = thrust + self.dt * plan[0]
        # the allocation: the generalised force at the control point, served by priority
        demand = target * cap
        demand[2] = demand[2] - xt * demand[1]
        cmd = allocate(demand, cap, xt, self.priority)
        return np.nan_to_num(cmd, nan=0.0).astype(np.float32)

    @property
    def heading_setpoint(self) -> float:
        """The current heading set-point offset from the station heading [rad]."""
        return float(self._psi_ref)

    def describe(self) -> dict[str, Any]:
        """The design as a JSON-able dict (SI units)."""
        w = self.weights
        return {
            "name": self.name,
            "kind": "mpc",
            "mooring": self.plant.kind,
            "horizon_steps": self.horizon,
            "dt_s": self.dt,
            "ramp_time_s": self.ramp_time,
            "capacity": self.capacity.tolist(),
            "turret_offset_m": self.turret_offset,
            "weights_max": {
                "position_m": list(w.position),
                "heading_rad": w.heading,
                "integral": list(w.integral),
                "velocity": list(w.velocity),
                "thrust": list(w.thrust),
                "rate_per_s": list(w.rate),
            },
            "ff_time_constant_s": self.ff_time_constant,
            "ff_gain": self.ff_gain,
            "preview_gain": self.preview_gain,
            "max_heading_offset_rad": self.max_heading_offset,
            "heading_load_N": self.heading_load,
            "priority": list(self.priority),
            "tension_term": isinstance(self.mpc, TensionMPC),
            "tension_max_N": self.tension_max,
            "tension_weight": self.tension_weight,
        }
