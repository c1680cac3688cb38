"""The ship under its own power: a main propeller and a rudder (the MMG standard method).

Frames as in :mod:`sim.ship.vessel`: body x' to the bow, y' to port, z' up, r > 0 turning to
port (anticlockwise seen from above). The MMG standard method (Yasukawa & Yoshimura 2015,
"Introduction of MMG standard method for ship maneuvering predictions", *J. Mar. Sci.
Technol.* 20:37-52, eqs. 6-7 and 11-14; its KVLCC2 values are our dimensionless defaults)
is written with y to starboard and r, delta positive to starboard; mirroring y, v, r, Y, N
and delta maps every one of its formulas below onto itself, so they hold unchanged in our
frame with **delta > 0 = rudder trailing edge to port, turning the ship to port**.

Propeller (single screw on the centreline, no side force or moment). Its rate n [1/s]
follows the command c_p in [-1, 1] (the fraction of the maximum rate n_max, ahead
positive) at most at n_max / propeller_ramp_time per second. With the inflow
u_P = (1 - w_P) u (wake fraction w_P) and J = u_P / (n D_P), ahead (n >= 0)

    T = rho n^2 D_P^4 K_T(J),   K_T(J) = k_0 + k_1 J + k_2 J^2
      = rho D_P^2 (k_0 n^2 D_P^2 + k_1 n D_P u_P + k_2 |u_P| u_P)

(the open-water curve of MMG's KVLCC2 propeller written without the division by n, so that
a stopped propeller drags with k_2 |u_P| u_P < 0 against the motion); astern (n < 0), a
documented simple form: T = -c_astern rho n^2 D_P^4 k_0 + rho D_P^2 k_2 |u_P| u_P (the
bollard thrust astern a fraction c_astern of ahead, no advance dependence). The surge
force X_P = (1 - t_P) T (thrust deduction t_P). n_max is derived from the bollard pull
(the net pull (1 - t_P) T at u = 0, n = n_max): n_max = sqrt(BP / ((1 - t_P) rho D^4 k_0)).

Rudder (at x_R = x'_R L on the centreline, in the propeller slipstream). Its angle delta
follows the command c_r in [-1, 1] (the fraction of delta_max, positive to port) at most at
rudder_rate (2.32 deg/s: SOLAS II-1/29.3.2, 35 deg one side to 30 deg the other in 28 s).
The inflow to the rudder (MMG eqs. 12-14):

    u_R = eps sqrt(eta (u_P + kappa (sqrt(u_P^2 + 8 T / (pi rho D_P^2)) - u_P))^2
                   + (1 - eta) u_P^2)         (T > 0, u_P clipped at 0; else u_R = eps u_P),
    v_R = -gamma_R (v + l_R r)               (flow straightening),
    alpha_R = delta - atan2(v_R, u_R)          (wrapped to (-pi, pi]),

eta = D_P / H_R (capped at 1), H_R = sqrt(Lambda A_R). MMG's v_R = U gamma_R beta_R with
beta_R = beta - l'_R r', beta = atan(-v / u), equals -gamma_R (v + l_R r) to first order
in the drift; the form here also holds at U = 0 and astern. The rudder normal force

    F_N = 1/2 rho A_R (u_R^2 + v_R^2) C_N(alpha_R),
    C_N = f_alpha sin alpha_R             (|alpha_R| <= alpha_stall),
    C_N = c_stall sin alpha_R             (beyond: stalled, a flat plate's normal force),

f_alpha = 6.13 Lambda / (Lambda + 2.25) (Fujii's formula, as in MMG), and the hull-rudder
forces (MMG eq. 11)

    X_R = -(1 - t_R) F_N sin delta,   Y_R = -(1 + a_H) F_N cos delta,
    N_R = -(x_R + a_H x_H) F_N cos delta.

Stall: in free stream a rudder of aspect ratio 1-2 stalls at 25-35 deg; in the propeller
slipstream the stall is delayed to 35-45 deg (Molland & Turnock 2007, *Marine Rudders and
Control Surfaces*, ch. 3), the reason for the usual 35 deg limit. Default alpha_stall = 40
deg, c_stall = 1.2 (the normal-force coefficient of a flat plate of aspect ratio ~2 at large
incidence, Hoerner 1965 *Fluid-Dynamic Drag* ch. 3): at the stall C_N falls from
f_alpha sin 40 = 1.77 to 0.77. Reversed flow at the rudder (astern) gives |alpha_R| >
pi / 2, handled by the stalled branch.

Rudder area: None = DNV's minimum A_R = (L T / 100) (1 + 25 (B / L)^2) (DNV Rules for
Ships Pt. 3 Ch. 3 Sec. 2; 118 m^2 for KVLCC2 against its 137 m^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from ..checks import real_in


@dataclass(frozen=True)
class PropulsionParams:
    """A main propeller and a rudder behind it (see the module notes; SI, radians).

    Dimensionless defaults are MMG's KVLCC2 values (Yasukawa & Yoshimura 2015, table 3).

    Attributes:
        bollard_pull: net pull (1 - t_P) T ahead at n_max and u = 0 [N] (600 kN; sets
            n_max).
        propeller_diameter: D_P [m] (4.0).
        thrust_deduction: t_P, in [0, 1) (0.220).
        wake_fraction: w_P, in [0, 1) (0.40).
        kt_coefficients: (k_0, k_1, k_2) of K_T(J) = k_0 + k_1 J + k_2 J^2 ((0.2931,
            -0.2753, -0.1385)); k_0 > 0.
        astern_ratio: c_astern, bollard thrust astern over ahead, in [0, 1] (0.6).
        propeller_ramp_time: time from zero to full rate n_max [s] (20); 0 = instantaneous.
        rudder_area: A_R [m^2]; None = DNV's minimum (L T / 100) (1 + 25 (B/L)^2).
        rudder_aspect_ratio: Lambda = H_R^2 / A_R (1.827).
        rudder_x: x'_R = x_R / L, rudder position (-0.5, aft).
        rudder_thrust_deduction: t_R, in [0, 1) (0.387).
        rudder_hull_interaction: a_H, rudder-induced hull sway force ratio (0.312).
        rudder_hull_x: x'_H = x_H / L of that force (-0.464).
        flow_straightening: gamma_R, in [0, 2] (0.5, the mean of MMG's 0.395 and 0.640
            for the two signs of beta_R; symmetric here).
        rudder_lever: l'_R = l_R / L of the flow-straightening inflow (-0.710).
        slipstream_ratio: eps = (1 - w_R) / (1 - w_P) (1.09).
        slipstream_kappa: kappa (0.50).
        max_rudder: delta_max [rad] (35 deg).
        rudder_rate: largest |d delta / dt| [rad/s] (65 / 28 deg/s = 2.32 deg/s, SOLAS).
        stall_angle: alpha_stall, effective angle of attack beyond which the rudder is
            stalled [rad] (40 deg), in (0, pi/2].
        stall_normal_coef: c_stall of the stalled C_N = c_stall sin alpha_R (1.2).
    """

    bollard_pull: float = 600.0e3
    propeller_diameter: float = 4.0
    thrust_deduction: float = 0.220
    wake_fraction: float = 0.40
    kt_coefficients: tuple[float, float, float] = (0.2931, -0.2753, -0.1385)
    astern_ratio: float = 0.6
    propeller_ramp_time: float = 20.0
    rudder_area: float | None = None
    rudder_aspect_ratio: float = 1.827
    rudder_x: float = -0.5
    rudder_thrust_deduction: float = 0.387
    rudder_hull_interaction: float = 0.312
    rudder_hull_x: float = -0.464
    flow_straightening: float = 0.5
    rudder_lever: float = -0.710
    slipstream_ratio: float = 1.09
    slipstream_kappa: float = 0.50
    max_rudder: float = math.radians(35.0)
    rudder_rate: float = math.radians(65.0 / 28.0)
    stall_angle: float = math.radians(40.0)
    stall_normal_coef: float = 1.2

    def __post_init__(self) -> None:
        real_in("propulsion.bollard_pull", self.bollard_pull, 0.0, lo_open=True)
        real_in("propulsion.propeller_diameter", self.propeller_diameter, 0.0, lo_open=True)
        real_in("propulsion.thrust_deduction", self.thrust_deduction, 0.0, 1.0, hi_open=True)
        real_in("propulsion.wake_fraction", self.wake_fraction, 0.0, 1.0, hi_open=True)
        kt = self.kt_coefficients
        if not (isinstance(kt, tuple) and len(kt) == 3):
            raise ValueError(f"propulsion.kt_coefficients must be a tuple of 3, got {kt!r}")
        real_in("propulsion.kt_coefficients[0]", kt[0], 0.0, lo_open=True)
        for k in (1, 2):
            real_in(f"propulsion.kt_coefficients[{k}]", kt[k], -math.inf, lo_open=True)
        real_in("propulsion.astern_ratio", self.astern_ratio, 0.0, 1.0)
        real_in("propulsion.propeller_ramp_time", self.propeller_ramp_time, 0.0)
        if self.rudder_area is not None:
            real_in("propulsion.rudder_area", self.rudder_area, 0.0, lo_open=True)
        real_in("propulsion.rudder_aspect_ratio", self.rudder_aspect_ratio, 0.0, lo_open=True)
        real_in("propulsion.rudder_x", self.rudder_x, -1.0, 0.0)
        real_in("propulsion.rudder_thrust_deduction", self.rudder_thrust_deduction, 0.0, 1.0)
        real_in("propulsion.rudder_hull_interaction", self.rudder_hull_interaction, 0.0, 2.0)
        real_in("propulsion.rudder_hull_x", self.rudder_hull_x, -1.0, 1.0)
        real_in("propulsion.flow_straightening", self.flow_straightening, 0.0, 2.0)
        real_in("propulsion.rudder_lever", self.rudder_lever, -2.0, 2.0)
        real_in("propulsion.slipstream_ratio", self.slipstream_ratio, 0.0, 3.0, lo_open=True)
        real_in("propulsion.slipstream_kappa", self.slipstream_kappa, 0.0, 1.0)
        real_in("propulsion.max_rudder", self.max_rudder, 0.0, 0.5 * math.pi, lo_open=True)
        real_in("propulsion.rudder_rate", self.rudder_rate, 0.0, lo_open=True)
        real_in("propulsion.stall_angle", self.stall_angle, 0.0, 0.5 * math.pi, lo_open=True)
        real_in("propulsion.stall_normal_coef", self.stall_normal_coef, 0.0)

    @property
    def lift_slope(self) -> float:
        """f_alpha = 6.13 Lambda / (Lambda + 2.25), the rudder's normal-force slope [1/rad]."""
        lam = self.rudder_aspect_ratio
        return 6.13 * lam / (lam + 2.25)

    def max_rate(self, rho_w: float) -> float:
        """n_max [1/s] from the bollard pull: sqrt(BP / ((1 - t_P) rho_w D_P^4 k_0))."""
        d = self.propeller_diameter
        den = (1.0 - self.thrust_deduction) * rho_w * d**4 * self.kt_coefficients[0]
        return math.sqrt(self.bollard_pull / den)

    def area(self, length: float, beam: float, draft: float) -> float:
        """A_R [m^2]: ``rudder_area`` or DNV's minimum (L T / 100) (1 + 25 (B / L)^2)."""
        if self.rudder_area is not None:
            return float(self.rudder_area)
        return length * draft / 100.0 * (1.0 + 25.0 * (beam / length) ** 2)


class PropulsionKernelParams(NamedTuple):
    """Constants of :func:`propulsion_forces` and :func:`propulsion_ramp` (SI).

    Attributes:
        active: whether the ship has a propeller and rudder (False: no forces).
        rho: water density [kg/m^3]. n_max: maximum propeller rate [1/s].
        n_rate: largest |d(n / n_max) / dt| [1/s] (inf: instantaneous).
        diameter: D_P [m]. t_p, w_p: thrust deduction and wake fraction.
        k0, k1, k2: K_T(J) coefficients. astern: c_astern.
        area: A_R [m^2]. f_alpha: normal-force slope [1/rad]. eta: D_P / H_R (<= 1).
        eps, kappa: slipstream constants. gamma_r: flow straightening. l_r: l_R [m].
        x_r, x_h: x_R and x_H [m]. a_h, t_r: rudder-hull interaction constants.
        delta_max: [rad]. delta_rate: [rad/s]. stall: alpha_stall [rad].
        c_stall: stalled normal-force coefficient.
    """

    active: bool
    rho: float
    n_max: float
    n_rate: float
    diameter: float
    t_p: float
    w_p: float
    k0: float
    k1: float
    k2: float
    astern: float
    area: float
    f_alpha: float
    eta: float
    eps: float
    kappa: float
    gamma_r: float
    l_r: float
    x_r: float
    x_h: float
    a_h: float
    t_r: float
    delta_max: float
    delta_rate: float
    stall: float
    c_stall: float


def propulsion_kernel_params(
    pp: PropulsionParams | None, geometry: Any, rho_w: float
) -> PropulsionKernelParams:
    """The kernel constants of ``pp`` for a built hull (inactive placeholders for None).

    Args:
        pp: the propulsion, or None (no propeller or rudder).
        geometry: the hull (length, beam, draft are used).
        rho_w: water density [kg/m^3].
    """
    if pp is None:
        z = 0.0
        return PropulsionKernelParams(False, float(rho_w), 1.0, 1.0, 1.0, *([z] * 21))
    length, beam, draft = float(geometry.length), float(geometry.beam), float(geometry.draft)
    area = pp.area(length, beam, draft)
    height = math.sqrt(pp.rudder_aspect_ratio * area)
    ramp = float(pp.propeller_ramp_time)
    k0, k1, k2 = (float(k) for k in pp.kt_coefficients)
    return PropulsionKernelParams(
        active=True,
        rho=float(rho_w),
        n_max=pp.max_rate(rho_w),
        n_rate=1.0 / ramp if ramp > 0.0 else math.inf,
        diameter=float(pp.propeller_diameter),
        t_p=float(pp.thrust_deduction),
        w_p=float(pp.wake_fraction),
        k0=k0,
        k1=k1,
        k2=k2,
        astern=float(pp.astern_ratio),
        area=float(area),
        f_alpha=float(pp.lift_slope),
        eta=min(float(pp.propeller_diameter) / height, 1.0),
        eps=float(pp.slipstream_ratio),
        kappa=float(pp.slipstream_kappa),
        gamma_r=float(pp.flow_straightening),
        l_r=float(pp.rudder_lever) * length,
        x_r=float(pp.rudder_x) * length,
        x_h=float(pp.rudder_hull_x) * length,
        a_h=float(pp.rudder_hull_interaction),
        t_r=float(pp.rudder_thrust_deduction),
        delta_max=float(pp.max_rudder),
        delta_rate=float(pp.rudder_rate),
        stall=float(pp.stall_angle),
        c_stall=float(pp.stall_normal_coef),
    )


# ---------------------------------------------------------------------------- kernels
@njit(cache=True)
def _ramp_to(x: float, target: float, step: float) -> float:
    """``x`` moved towards ``target`` by at most ``step``."""
    d = target - x
    if d > step:
        return x + step
    if d < -step:
        return x - step
    return target


@njit(cache=True)
def propulsion_ramp(
    prop: np.ndarray, command: np.ndarray, pk: PropulsionKernelParams, dt: float
) -> None:
    """Move the propeller rate and the rudder angle towards their commands, rate-limited.

    Args:
        prop: (2,) propeller rate n / n_max and rudder angle delta [rad] (updated).
        command: (2,) propeller and rudder commands in [-1, 1].
        pk: the constants.
        dt: time step [s].
    """
    prop[0] = _ramp_to(prop[0], command[0], pk.n_rate * dt)
    prop[1] = _ramp_to(prop[1], command[1] * pk.delta_max, pk.delta_rate * dt)


@njit(cache=True)
def propeller_thrust(n: float, u: float, pk: PropulsionKernelParams) -> float:
    """Propeller thrust T [N] at rate ``n`` [1/s] and surge speed ``u`` [m/s] (module notes)."""
    d = pk.diameter
    up = (1.0 - pk.w_p) * u
    drag = pk.rho * d * d * pk.k2 * abs(up) * up
    if n >= 0.0:
        return pk.rho * d * d * (pk.k0 * n * n * d * d + pk.k1 * n * d * up) + drag
    return -pk.astern * pk.rho * n * n * d**4 * pk.k0 + drag


@njit(cache=True)
def rudder_normal_coef(alpha: float, pk: PropulsionKernelParams) -> float:
    """C_N(alpha): f_alpha sin alpha up to the stall angle, c_stall sin alpha beyond."""
    if abs(alpha) <= pk.stall:
        return pk.f_alpha * np.sin(alpha)
    return pk.c_stall * np.sin(alpha)


@njit(cache=True)
def propulsion_forces(
    prop: np.ndarray, u: float, v: float, r: float, pk: PropulsionKernelParams, out: np.ndarray
) -> None:
    """Propeller and rudder loads at the state ``prop`` and the relative velocity (u, v, r).

    Args:
        prop: (2,) propeller rate n / n_max and rudder angle delta [rad].
        u, v, r: body velocity relative to the water [m/s, m/s, rad/s].
        pk: the constants.
        out: (4,) output: thrust T [N], then the rudder's X_R, Y_R [N], N_R [N m] (body).
    """
    n = prop[0] * pk.n_max
    delta = prop[1]
    t = propeller_thrust(n, u, pk)
    up = (1.0 - pk.w_p) * u
    if t > 0.0 and n > 0.0:
        upc = max(up, 0.0)
        d = pk.diameter
        jet = upc + pk.kappa * (np.sqrt(upc * upc + 8.0 * t / (np.pi * pk.rho * d * d)) - upc)
        ur = pk.eps * np.sqrt(pk.eta * jet * jet + (1.0 - pk.eta) * upc * upc)
    else:
        ur = pk.eps * up
    vr = -pk.gamma_r * (v + pk.l_r * r)
    alpha = delta - np.arctan2(vr, ur)
    if alpha > np.pi:
        alpha -= 2.0 * np.pi
    elif alpha <= -np.pi:
        alpha += 2.0 * np.pi
    fn = 0.5 * pk.rho * pk.area * (ur * ur + vr * vr) * rudder_normal_coef(alpha, pk)
    cd = np.cos(delta)
    out[0] = t
    out[1] = -(1.0 - pk.t_r) * fn * np.sin(delta)
    out[2] = -(1.0 + pk.a_h) * fn * cd
    out[3] = -(pk.x_r + pk.a_h * pk.x_h) * fn * cd
