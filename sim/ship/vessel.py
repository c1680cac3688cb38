"""The moored ship: 3-DOF horizontal dynamics, its mooring and thrusters acting on it.

The mooring is :mod:`sim.ship.mooring`, the thrusters :mod:`sim.ship.thrusters`.

Frames: world x, y horizontal, z up; the ship's body frame has x' to the bow, y' to port,
z' up, origin at the hull's reference point (midship, centreline, z = 0). The pose is
eta = (x, y, psi) [m, m, rad] (psi the yaw of x' from world +x, not wrapped), the velocity
nu = (u, v, r) [m/s, m/s, rad/s] in the body frame. Heave, roll and pitch stay fixed.

Equations of motion (Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion
Control*, eqs. 6.88-6.92 and section 10.3, the 3-DOF horizontal-plane model with a
constant irrotational current, centre of gravity at the origin, x_g = 0):

    M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r = tau
    eta' = R(psi) nu

with nu_r = nu - nu_c the velocity relative to the current nu_c = R(psi)^T V_c (so that
nu_c' = (r v_c, -r u_c, 0)), and

    M_RB = diag(m, m, I_zz),  M_A = diag(a_11, a_22, a_66) (added mass, surge/sway/yaw),
    C_RB(nu) nu = (-m r v, m r u, 0),
    C_A(nu_r) nu_r = (-a_22 v_r r, a_11 u_r r, 0)  (the Munk moment replaced, see below),
    D(nu_r) nu_r = ((X_|u|u |u_r| + d_11) u_r, (Y_|v|v |v_r| + d_22) v_r,
                    -N_c(u_r, v_r) + (N_r V_r + N_|r|r |r| + d_66) r),
    tau = tau_thrust + tau_mooring + tau_ice.

The mass matrix is diagonal in the body frame (no sway-yaw coupling: x_g = 0 and a
fore-aft symmetric hull).

Current (relative-flow) loads. Fossen's full C_A(nu_r) nu_r has the yaw component
(a_22 - a_11) u_r v_r, the ideal-fluid Munk moment. In a real (viscous) flow it is largely
cancelled by the lift and vortex shedding of the hull (Faltinsen 1990 ch. 6; Newman 1977
*Marine Hydrodynamics* ch. 4), and it alone would hold a turret-moored ship at a
steady tan(delta) = (a_22 - a_11) / (x_turret Y_|v|v) ~ 1.35, i.e. ~54 deg off the current
at any speed. Mooring and DP practice (OCIMF 1994 *Prediction of Wind and Current Loads on
VLCCs*; UFC 4-159-03 section 4-5; Faltinsen 1990 ch. 6; Fossen 2011 section 8.3)
instead take the steady current load from coefficient curves in the relative current
angle beta (body frame, the direction the relative flow comes from, 0 = from the bow,
90 deg = from port: nu_r = V_r (cos beta, sin beta), V_r = |nu_r|):

    X_c = 1/2 rho_w B T V_r^2 C_X(beta),     C_X = -C_x cos beta |cos beta|,
    Y_c = 1/2 rho_w L T V_r^2 C_Y(beta),     C_Y = -C_y sin beta |sin beta|,
    N_c = 1/2 rho_w L^2 T V_r^2 C_N(beta),   C_N = C_Y(beta) x_cp(beta) / L,
    x_cp(beta) = c_cp L cos beta,

i.e. X_c = -X_|u|u |u_r| u_r and Y_c = -Y_|v|v |v_r| v_r (the cross-flow terms above,
unchanged), and the yaw moment N_c = x_cp Y_c = -c_cp L Y_|v|v (u_r / V_r) |v_r| v_r (0 at
V_r = 0) replaces the Munk moment. x_cp is the centre of lateral pressure: c_cp L ahead of
midship in a head-on oblique flow, moving aft to midship for beam flow and to c_cp L abaft
it for a stern-on flow; the moment turns the hull broadside (destabilising, the sign of the
Munk moment), as measured on free hulls. This is the form of UFC 4-159-03's current yaw
moment (eqs. 24-25: M_xyc = F_yc e_c, the eccentricity ratio e_c / L linear in the current
angle, ahead of midship head-on, near 0 beam-on, abaft stern-on), written smooth in beta.
Default c_cp = 0.2 (current_moment_arm); for comparison the linear-derivative centre of
pressure N'_v / Y'_v of Clarke, Gedling and Hine 1983 ("The application of manoeuvring
criteria in hull design using linear theory", *Trans. RINA* 125: Y'_v = -pi (T/L)^2 (1 +
0.40 C_B B/T), N'_v = -pi (T/L)^2 (0.5 + 2.4 T/L)) is 0.28 L for the paper's hull (L, B, T
= 55, 25, 5 m, C_B = 0.79). The peak of C_N is then |C_N| = 0.385 c_cp C_y = 0.046 at beta
= 55 deg, against 0.325 sin beta cos beta (peak 0.16) for the Munk moment of the default
added masses (a_22 - a_11 = 0.45 m): the viscous moment is ~30 % of the ideal-fluid one.
With the centre of pressure at most c_cp L ahead, a turret at x_t > c_cp L (default 0.4 L)
lies ahead of it at every beta: the current's sway force, acting aft of the turret, turns
the bow into the current (weathervaning), with the yaw moment about the turret (c_cp L cos
beta - x_t) Y_c. Without current the same loads act on the ship's motion through still
water. The cross-flow C_Y has no linear (lift) part, so the restoring moment near beta = 0
is quadratic in beta.

Lift yaw damping. The hull in a relative flow V_r also damps yaw rate linearly (the lift of
its ends): N = -N_r V_r r with N_r = -1/2 rho_w L^4 N'_r, N'_r = -pi (T/L)^2 (1/4 +
0.039 B/T - 0.56 B/L) (Clarke et al. 1983, as quoted by Fossen 2011 section 7.1; the prime
system r' = r L / V_r, N' = N / (1/2 rho_w L^3 V_r^2)); -0.0049 for the paper's hull, i.e.
N_r = 2.3e7 kg m (at 0.4 m/s 9.3e6 N m s, ~7 d_66). Fossen's C_A has no yaw-rate term in
yaw, so this is not counted twice. Without it the ideal-fluid sway force of the rotating
hull in the current ((a_22 - a_11) U r at rest in a current U, from C_A and M_A nu_c')
drives a growing yaw-sway oscillation of the turret-moored ship (period ~37 s, growth rate
~0.0045 U / (1 m/s) per s: fishtailing); with it the linearised turret mooring is stable at
0.4-2 m/s.

Quadratic damping (cross-flow drag principle, Fossen 2011 section 6.4, Faltinsen 1990
*Sea Loads on Ships and Offshore Structures* ch. 7):

    X_|u|u = 1/2 rho_w C_x B T,   Y_|v|v = 1/2 rho_w C_y L T,
    N_|r|r = 1/2 rho_w C_y T int_{-L/2}^{L/2} |x| x^2 dx = 1/2 rho_w C_y T L^4 / 32.

Default C_x = 0.13 (on B T): form drag 0.1 B T plus ITTC-1957 skin friction
C_f = 0.075 / (log10 Re - 2)^2 = 0.0027 at 0.4 m/s (Re = 1.8e7) on the wetted surface
S ~ 1.7 L T + V / T = 1560 m^2 (the longitudinal current load model of UFC 4-159-03,
*Design: Moorings*, 2005, section 4-7). Default C_y = 0.6: UFC 4-159-03's lateral current
coefficient C_yc = C_0 + (C_1 - C_0) (T/d)^2 with C_0 = 0.22 L^2 A_m / (B V) = 0.56 (deep
water) and C_1 = 3.2, at T/d = 5/60. These are estimates, not model-test values.
Linear damping d_ii = M_ii / T_lin (T_lin = 1000 s: 0.5 % of critical in surge on the
default mooring) stands for skin friction and wave-drift damping at low speed, where the
quadratic law vanishes (Fossen 2011 section 6.4: linear damping dominates at low speed).

Under its own power (``propulsion``, :mod:`sim.ship.propulsion`): the propeller's surge
force X_P = (1 - t_P) T and the rudder's X_R, Y_R, N_R (the MMG standard method) are added
to tau, computed with the velocity relative to the water (u_r, v_r, r). A free-running
ship also needs the hull's manoeuvring forces, which the moored model lacks: its sway force
is quadratic in v_r (no lift), its sway and yaw cross-flow terms are uncoupled, and its
current moment N_c is a stand-in for the ideal-fluid Munk moment. With
``hull_derivatives="clarke"`` (the default with a propulsion) the hull loads in sway and yaw
are instead

    Y = 1/2 rho_w L^2 Y'_v |u_r| v_r + 1/2 rho_w L^3 Y'_r |u_r| r + Y_cf - d_22 v_r,
    N = 1/2 rho_w L^3 N'_v u_r v_r - N_r V_r r + N_cf - d_66 r,
    Y'_v = -pi (T/L)^2 (1 + 0.40 C_B B/T),   Y'_r = -pi (T/L)^2 (-1/2 + 2.2 B/L - 0.080 B/T),
    N'_v = -pi (T/L)^2 (1/2 + 2.4 T/L)

(Clarke, Gedling and Hine 1983, as above, C_B = V / (L B T); N_r the lift yaw damping
above, Clarke's N'_r). The linear lift goes with |u_r| and the destabilising N'_v with
u_r v_r (the Munk moment's form, sin 2 beta): Clarke's values at small drift, nothing at
beam flow, where the cross-flow drag acts alone; N'_v holds the whole destabilising moment
at small drift, so N_c is not added. The cross-flow drag is integrated over the length,
Y_cf = -(Y_|v|v / L) int |w| w dx, N_cf = -(Y_|v|v / L) int x |w| w dx, w = v_r + x r
(Fossen 2011 section 6.4; :func:`crossflow_load`): it equals the moored model's
-Y_|v|v |v_r| v_r and -N_|r|r |r| r for pure sway and pure yaw and adds their coupling (the
v^2 r and v r^2 terms of MMG's hull model), which limits the drift in a turn. The surge
equation is unchanged. The moored default ("none" without a propulsion) is the model above,
bitwise.

Time stepping, per DEM substep dt: thrust ramp (and propeller and rudder ramps); forces at
the old pose; nu += dt M^-1 f
(M = M_RB + M_A); eta += dt R(psi_old) nu_new (semi-implicit, symplectic Euler).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from ..checks import real_in
from .mooring import (
    KIND_RIGID,
    MOORING_KINDS,
    MooringParams,
    mooring_layout,
    mooring_load,
    mooring_stiffness,
)
from .propulsion import (
    PropulsionKernelParams,
    PropulsionParams,
    propulsion_forces,
    propulsion_kernel_params,
    propulsion_ramp,
)
from .thrusters import ThrusterParams, thrust_ramp
from .towing import KIND_TOWED, TowingParams

HULL_DERIVATIVES = ("none", "clarke")
CROSSFLOW_STRIPS = 32  # strips of the free-running hull's cross-flow integral


@dataclass(frozen=True)
class VesselParams:
    """The ship's rigid-body, added-mass and damping properties, mooring and thrusters.

    Attributes:
        mass: rigid-body mass m [kg]; None = rho_w x the hull's displacement volume below
            z = 0 (5.60e6 kg for the paper's hull at 5 m draft).
        izz: yaw moment of inertia I_zz [kg m^2]; None = m (0.25 L)^2 (yaw radius of
            gyration 0.25 L, the usual ship value, Fossen 2011 section 7.1 / ITTC).
        added_mass_surge: a_11 / m (0.05).
        added_mass_sway: a_22 / m (0.5).
        added_inertia_yaw: a_66 / I_zz (0.3).
        surge_drag_coef: C_x of X_|u|u = 1/2 rho_w C_x B T (0.13, see the module notes).
        sway_drag_coef: cross-flow C_y of Y_|v|v = 1/2 rho_w C_y L T and
            N_|r|r = 1/2 rho_w C_y T L^4 / 32 (0.6).
        current_moment_arm: c_cp, the centre of lateral pressure x_cp = c_cp L cos beta
            ahead of midship of the current yaw moment N_c = x_cp Y_c (0.2, in [0, 0.5];
            see the module notes).
        yaw_lift_damping: c_r = -N'_r >= 0 of the lift yaw damping
            N = -1/2 rho_w L^4 c_r V_r r (V_r the relative flow speed [m/s]); None =
            Clarke et al. 1983, pi (T/L)^2 (1/4 + 0.039 B/T - 0.56 B/L) (floored
            at 0).
        linear_damping_time: T_lin of the linear damping d_ii = M_ii / T_lin [s] (1000);
            inf = none.
        mooring: the mooring.
        thrusters: the thrusters.
        propulsion: a main propeller and rudder (:mod:`sim.ship.propulsion`); None = none
            (the thrusters alone).
        hull_derivatives: the hull's linear sway-yaw derivatives: "none" or "clarke"
            (Clarke et al. 1983, see the module notes); None = "clarke" with a
            propulsion, "none" without (the moored model, unchanged).
        towing: a towed ship (:mod:`sim.ship.towing`): its pose prescribed at constant
            speed along its heading; needs mooring kind "none" and no propulsion. None =
            the ship moves under its loads.
    """

    mass: float | None = None
    izz: float | None = None
    added_mass_surge: float = 0.05
    added_mass_sway: float = 0.5
    added_inertia_yaw: float = 0.3
    surge_drag_coef: float = 0.13
    sway_drag_coef: float = 0.6
    current_moment_arm: float = 0.2
    yaw_lift_damping: float | None = None
    linear_damping_time: float = 1000.0
    mooring: MooringParams = field(default_factory=MooringParams)
    thrusters: ThrusterParams = field(default_factory=ThrusterParams)
    propulsion: PropulsionParams | None = None
    hull_derivatives: str | None = None
    towing: TowingParams | None = None

    def __post_init__(self) -> None:
        if self.mass is not None:
            real_in("vessel.mass", self.mass, 0.0, lo_open=True)
        if self.izz is not None:
            real_in("vessel.izz", self.izz, 0.0, lo_open=True)
        for name in ("added_mass_surge", "added_mass_sway", "added_inertia_yaw"):
            real_in(f"vessel.{name}", getattr(self, name), 0.0, 10.0)
        real_in("vessel.surge_drag_coef", self.surge_drag_coef, 0.0)
        real_in("vessel.sway_drag_coef", self.sway_drag_coef, 0.0)
        real_in("vessel.current_moment_arm", self.current_moment_arm, 0.0, 0.5)
        if self.yaw_lift_damping is not None:
            real_in("vessel.yaw_lift_damping", self.yaw_lift_damping, 0.0)
        t = self.linear_damping_time
        if not (isinstance(t, (int, float)) and not isinstance(t, bool) and t > 0) or t != t:
            raise ValueError(
                f"vessel.linear_damping_time must be a number in (0, inf] [s], got {t!r}"
            )
        if not isinstance(self.mooring, MooringParams):
            raise ValueError(f"vessel.mooring must be a MooringParams, got {self.mooring!r}")
        if not isinstance(self.thrusters, ThrusterParams):
            raise ValueError(f"vessel.thrusters must be a ThrusterParams, got {self.thrusters!r}")
        if self.propulsion is not None and not isinstance(self.propulsion, PropulsionParams):
            raise ValueError(
                f"vessel.propulsion must be a PropulsionParams or None, got {self.propulsion!r}"
            )
        if self.hull_derivatives is not None and self.hull_derivatives not in HULL_DERIVATIVES:
            raise ValueError(
                f"vessel.hull_derivatives must be one of {HULL_DERIVATIVES} or None, "
                f"got {self.hull_derivatives!r}"
            )
        if self.towing is not None:
            if not isinstance(self.towing, TowingParams):
                raise ValueError(
                    f"vessel.towing must be a sim.ship.towing.TowingParams or None, "
                    f"got {self.towing!r}"
                )
            if self.mooring.kind != "none" or self.propulsion is not None:
                raise ValueError(
                    'vessel.towing needs mooring kind "none" and propulsion None (the carriage '
                    f"holds the ship), got mooring {self.mooring.kind!r} and propulsion "
                    f"{self.propulsion!r}"
                )

    @property
    def derivatives(self) -> str:
        """The hull derivatives in use: ``hull_derivatives``, or its default for None."""
        if self.hull_derivatives is not None:
            return self.hull_derivatives
        return "clarke" if self.propulsion is not None else "none"


def towed_vessel(speed: float, vessel: VesselParams | None = None) -> VesselParams:
    """``vessel`` (default ``VesselParams()``) as a ship towed at ``speed`` [m/s].

    Its mooring becomes ``MooringParams(kind="none")`` (no lines) and its propulsion None.
    """
    from dataclasses import replace

    vp = VesselParams() if vessel is None else vessel
    return replace(
        vp, mooring=MooringParams(kind="none"), propulsion=None, towing=TowingParams(speed)
    )


class VesselKernelParams(NamedTuple):
    """Constants of :func:`vessel_substep` (SI).

    Attributes:
        kind: KIND_SPREAD, KIND_TURRET, KIND_RIGID, KIND_DP, KIND_NONE or KIND_TOWED.
        mass: rigid-body mass m [kg]. a11, a22: surge and sway added mass [kg].
        m11, m22, m66: M_RB + M_A diagonal [kg, kg, kg m^2].
        xuu, yvv: [kg/m]; nrr: [kg m^2]: quadratic damping coefficients.
        ncp: c_cp L Y_|v|v [kg] of the current yaw moment
            N_c = -ncp (u_r / V_r) |v_r| v_r.
        nrv: N_r [kg m] of the lift yaw damping -N_r V_r r.
        d11, d22: [kg/s]; d66: [kg m^2/s]: linear damping.
        pretension, stiffness, depth: T_0 [N], k [N/m], h [m].
        capacity: (3,) thrust capacities [N, N, N m]; rate: (3,) capacity / ramp_time
            [N/s, N/s, N m/s] (inf: instantaneous).
        linear_hull: whether the linear hull derivatives act.
        hyv, hyr: 1/2 rho_w L^2 Y'_v [kg/m], 1/2 rho_w L^3 Y'_r [kg]; hnv: 1/2 rho_w L^3
            N'_v [kg] (the sway and yaw loads are these times V_r v_r or V_r r).
        propulsion: the propeller's and rudder's constants (``active`` False: none).
        length: L [m] (the cross-flow integral's span).
        tow_speed: the towing speed U [m/s] of KIND_TOWED (0 otherwise).
    """

    kind: int
    mass: float
    a11: float
    a22: float
    m11: float
    m22: float
    m66: float
    xuu: float
    yvv: float
    nrr: float
    ncp: float
    nrv: float
    d11: float
    d22: float
    d66: float
    pretension: float
    stiffness: float
    depth: float
    capacity: np.ndarray
    rate: np.ndarray
    linear_hull: bool
    hyv: float
    hyr: float
    hnv: float
    propulsion: PropulsionKernelParams
    length: float
    tow_speed: float


class VesselState(NamedTuple):
    """The ship's state arrays (updated in place by :func:`vessel_substep`).

    Attributes:
        eta: (3,) pose x, y [m], psi [rad] (world; psi not wrapped).
        nu: (3,) body velocities u, v [m/s], r [rad/s].
        thrust: (3,) realised thrust, body frame [N, N, N m].
        command: (3,) thrust command in [-1, 1] (fraction of capacity).
        tension: (n_lines,) line tensions of the last substep [N].
        peak_tension: (n_lines,) largest tension so far [N].
        station: (3,) the pose the mooring was laid for [m, m, rad].
        anchors: (n_lines, 2) anchor positions, world x, y [m] (at z = -h).
        fairleads: (n_lines, 2) fairlead positions, body x', y' [m] (at z = 0).
        length0: (n_lines,) line lengths at the station [m].
        prop_command: (2,) propeller and rudder commands in [-1, 1].
        prop: (2,) propeller rate n / n_max and rudder angle delta [rad] (port positive).
        prop_load: (4,) propeller thrust T [N] and the rudder's X_R, Y_R [N], N_R [N m]
            (body) of the last substep.
    """

    eta: np.ndarray
    nu: np.ndarray
    thrust: np.ndarray
    command: np.ndarray
    tension: np.ndarray
    peak_tension: np.ndarray
    station: np.ndarray
    anchors: np.ndarray
    fairleads: np.ndarray
    length0: np.ndarray
    prop_command: np.ndarray
    prop: np.ndarray
    prop_load: np.ndarray


@dataclass(frozen=True)
class VesselSnapshot:
    """Copies of a ship's state at one instant (``sim.Simulation.vessel_state``).

    World frame (x, y horizontal, z up) unless noted; body frame x' to the bow, y' to port.

    Attributes:
        eta: (3,) pose x, y [m], psi [rad] (world; psi not wrapped).
        nu: (3,) body velocities u, v [m/s], r [rad/s].
        thrust: (3,) realised thrust, body [N, N, N m].
        command: (3,) thrust command in [-1, 1] (fraction of capacity).
        tension: (n_lines,) line tensions of the last substep [N] (empty without lines).
        peak_tension: (n_lines,) largest tension so far [N].
        broken: (n_lines,) bool, peak tension above the breaking load.
        station: (3,) the pose the mooring was laid for [m, m, rad].
        offset_vector: (2,) horizontal displacement of the mooring centre (midship; the
            turret for "turret") from its station position, periodic minimum image [m].
        offset: length of ``offset_vector`` [m], to compare with the watch circle.
        mooring_centre_world: (2,) where the mooring centre is now, world x, y [m].
        anchors_world: (n_lines, 2) anchor positions, world x, y [m].
        fairleads_world: (n_lines, 2) fairlead positions, world x, y [m].
        propulsion_command: (2,) propeller and rudder commands in [-1, 1] (zeros without
            a propulsion).
        propeller: propeller rate as a fraction of n_max (ahead positive).
        rudder: rudder angle delta [rad] (positive: trailing edge to port, turning the ship
            to port).
        propeller_thrust: thrust T [N] (the surge force is (1 - t_P) T).
        rudder_force: (3,) the rudder's X_R, Y_R [N] and N_R [N m], body frame.
    """

    eta: np.ndarray
    nu: np.ndarray
    thrust: np.ndarray
    command: np.ndarray
    tension: np.ndarray
    peak_tension: np.ndarray
    broken: np.ndarray
    station: np.ndarray
    offset_vector: np.ndarray
    offset: float
    mooring_centre_world: np.ndarray
    anchors_world: np.ndarray
    fairleads_world: np.ndarray
    propulsion_command: np.ndarray = field(default_factory=lambda: np.zeros(2))
    propeller: float = 0.0
    rudder: float = 0.0
    propeller_thrust: float = 0.0
    rudder_force: np.ndarray = field(default_factory=lambda: np.zeros(3))


# ---------------------------------------------------------------------------- kernels
@njit(cache=True)
def crossflow_load(v: float, r: float, yvv: float, length: float) -> tuple[float, float]:
    """Cross-flow drag sway force [N] and yaw moment [N m] of a hull in sway and yaw.

    Y = -(Y_|v|v / L) int |w| w dx, N = -(Y_|v|v / L) int x |w| w dx over
    x in [-L/2, L/2], w = v + x r the local lateral velocity (Fossen 2011 section 6.4),
    by the midpoint rule on CROSSFLOW_STRIPS strips.

    Args:
        v: sway velocity relative to the water [m/s]. r: yaw rate [rad/s].
        yvv: Y_|v|v = 1/2 rho_w C_y L T [kg/m]. length: L [m].
    """
    dx = length / CROSSFLOW_STRIPS
    y = 0.0
    n = 0.0
    for k in range(CROSSFLOW_STRIPS):
        x = (k + 0.5) * dx - 0.5 * length
        w = v + x * r
        q = abs(w) * w
        y -= q
        n -= x * q
    c = yvv / length * dx
    return c * y, c * n


@njit(cache=True)
def vessel_substep(
    state: VesselState,
    vprm: VesselKernelParams,
    hull_load: np.ndarray,
    current: np.ndarray,
    dt: float,
) -> None:
    """Advance the ship by one DEM substep, in place (see the module notes).

    Args:
        state: the vessel state (eta, nu, thrust, tension, peak_tension updated).
        vprm: the constants.
        hull_load: (6,) ice force (3,) [N] and moment (3,) [N m] about the reference
            point, world frame; F_x, F_y and M_z drive the ship.
        current: (3,) uniform current, world [m/s] (z ignored).
        dt: time step [s].
    """
    th = state.thrust
    thrust_ramp(th, state.command, vprm.capacity, vprm.rate, dt)
    pk = vprm.propulsion
    if pk.active:
        propulsion_ramp(state.prop, state.prop_command, pk, dt)
    if vprm.kind == KIND_TOWED:  # the carriage: nu prescribed, eta advanced by it
        eta = state.eta
        state.nu[0] = vprm.tow_speed
        state.nu[1] = 0.0
        state.nu[2] = 0.0
        eta[0] += dt * (np.cos(eta[2]) * vprm.tow_speed)
        eta[1] += dt * (np.sin(eta[2]) * vprm.tow_speed)
        return
    if vprm.kind == KIND_RIGID:
        for k in range(state.tension.shape[0]):
            state.tension[k] = vprm.pretension
            if vprm.pretension > state.peak_tension[k]:
                state.peak_tension[k] = vprm.pretension
        return
    eta = state.eta
    nu = state.nu
    fx, fy, mz = mooring_load(
        eta,
        state.anchors,
        state.fairleads,
        state.length0,
        vprm.pretension,
        vprm.stiffness,
        vprm.depth,
        state.tension,
    )
    for k in range(state.tension.shape[0]):
        if state.tension[k] > state.peak_tension[k]:
            state.peak_tension[k] = state.tension[k]
    fx += hull_load[0]
    fy += hull_load[1]
    mz += hull_load[5]
    c = np.cos(eta[2])
    s = np.sin(eta[2])
    u, v, r = nu[0], nu[1], nu[2]
    uc = c * current[0] + s * current[1]
    vc = -s * current[0] + c * current[1]
    ur = u - uc
    vr = v - vc
    m, a11, a22 = vprm.mass, vprm.a11, vprm.a22
    # tau (body) - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r + M_A nu_c'
    fu = c * fx + s * fy + th[0]
    fu += m * r * v + a22 * vr * r + a11 * r * vc
    fu -= (vprm.xuu * abs(ur) + vprm.d11) * ur
    fv = -s * fx + c * fy + th[1]
    fv += -m * r * u - a11 * ur * r - a22 * r * uc
    fr = mz + th[2]
    vrel = np.sqrt(ur * ur + vr * vr)
    if vprm.linear_hull:  # free-running: see the module notes
        yc, nc = crossflow_load(vr, r, vprm.yvv, vprm.length)
        fv += yc + (vprm.hyv * vr + vprm.hyr * r) * abs(ur) - vprm.d22 * vr
        fr += vprm.hnv * ur * vr - vprm.nrv * vrel * r + nc - vprm.d66 * r
    else:
        fv -= (vprm.yvv * abs(vr) + vprm.d22) * vr
        if vrel > 0.0:  # N_c = x_cp Y_c, x_cp = c_cp L u_r / V_r (replaces the Munk moment)
            fr -= vprm.ncp * (ur / vrel) * abs(vr) * vr
        fr -= vprm.nrv * vrel * r
        fr -= (vprm.nrr * abs(r) + vprm.d66) * r
    if pk.active:
        pl = state.prop_load
        propulsion_forces(state.prop, ur, vr, r, pk, pl)
        fu += (1.0 - pk.t_p) * pl[0] + pl[1]
        fv += pl[2]
        fr += pl[3]
    u += dt * fu / vprm.m11
    v += dt * fv / vprm.m22
    r += dt * fr / vprm.m66
    nu[0] = u
    nu[1] = v
    nu[2] = r
    eta[0] += dt * (c * u - s * v)
    eta[1] += dt * (s * u + c * v)
    eta[2] += dt * r


# ---------------------------------------------------------------------------- builders
def _dimensions(geometry: Any) -> tuple[float, float, float, float]:
    """Length, beam, draft [m] and displacement volume [m^3] of a built hull."""
    return (
        float(geometry.length),
        float(geometry.beam),
        float(geometry.draft),
        float(geometry.displacement_volume),
    )


def hull_derivatives(geometry: Any, rho_w: float) -> tuple[float, float, float]:
    """Clarke et al. 1983's 1/2 rho_w L^2 Y'_v [kg/m], 1/2 rho_w L^3 Y'_r, N'_v [kg].

    See the module notes (C_B = V / (L B T)).
    """
    length, beam, draft, volume = _dimensions(geometry)
    cb = volume / (length * beam * draft)
    k = math.pi * (draft / length) ** 2
    yv = -k * (1.0 + 0.40 * cb * beam / draft)
    yr = -k * (-0.5 + 2.2 * beam / length - 0.080 * beam / draft)
    nv = -k * (0.5 + 2.4 * draft / length)
    q = 0.5 * rho_w
    return q * length**2 * yv, q * length**3 * yr, q * length**3 * nv


def vessel_kernel_params(vp: VesselParams, geometry: Any, rho_w: float) -> VesselKernelParams:
    """The kernel constants of ``vp`` for a built hull (``sim.ship.hull.HullGeometry``).

    Args:
        vp: the vessel parameters.
        geometry: the hull (length, beam, draft, displacement_volume are used).
        rho_w: water density [kg/m^3].
    """
    length, beam, draft, volume = _dimensions(geometry)
    m = rho_w * volume if vp.mass is None else float(vp.mass)
    izz = m * (0.25 * length) ** 2 if vp.izz is None else float(vp.izz)
    a11 = vp.added_mass_surge * m
    a22 = vp.added_mass_sway * m
    a66 = vp.added_inertia_yaw * izz
    m11, m22, m66 = m + a11, m + a22, izz + a66
    t_lin = float(vp.linear_damping_time)
    if vp.yaw_lift_damping is None:  # Clarke et al. 1983: -N'_r
        tl = draft / length
        nr_lift = max(math.pi * tl * tl * (0.25 + 0.039 * beam / draft - 0.56 * beam / length), 0.0)
    else:
        nr_lift = float(vp.yaw_lift_damping)
    cap = vp.thrusters.capacity
    ramp = float(vp.thrusters.ramp_time)
    rate = cap / ramp if ramp > 0.0 else np.full(3, np.inf)
    mo = vp.mooring
    linear = vp.derivatives == "clarke"
    hyv, hyr, hnv = hull_derivatives(geometry, rho_w) if linear else (0.0, 0.0, 0.0)
    return VesselKernelParams(
        kind=KIND_TOWED if vp.towing is not None else MOORING_KINDS[mo.kind],
        mass=float(m),
        a11=float(a11),
        a22=float(a22),
        m11=float(m11),
        m22=float(m22),
        m66=float(m66),
        xuu=float(0.5 * rho_w * vp.surge_drag_coef * beam * draft),
        yvv=float(0.5 * rho_w * vp.sway_drag_coef * length * draft),
        nrr=float(0.5 * rho_w * vp.sway_drag_coef * draft * length**4 / 32.0),
        ncp=float(
            vp.current_moment_arm * length * 0.5 * rho_w * vp.sway_drag_coef * length * draft
        ),
        nrv=float(0.5 * rho_w * length**4 * nr_lift),
        d11=float(m11 / t_lin),
        d22=float(m22 / t_lin),
        d66=float(m66 / t_lin),
        pretension=float(mo.pretension),
        stiffness=float(mo.stiffness),
        depth=float(mo.water_depth),
        capacity=np.ascontiguousarray(cap, dtype=np.float64),
        rate=np.ascontiguousarray(rate, dtype=np.float64),
        linear_hull=bool(linear),
        hyv=float(hyv),
        hyr=float(hyr),
        hnv=float(hnv),
        propulsion=propulsion_kernel_params(vp.propulsion, geometry, rho_w),
        length=float(length),
        tow_speed=0.0 if vp.towing is None else float(vp.towing.speed),
    )


def make_vessel_state(vp: VesselParams, geometry: Any, station: np.ndarray) -> VesselState:
    """The vessel at rest at ``station`` (3,) [x, y, psi], its mooring laid in equilibrium.

    Each anchor lies ``anchor_radius`` out from its fairlead along the line's direction
    (rotated by the station heading), ``water_depth`` below it; l_0 = sqrt(R_a^2 + h^2).
    """
    mo = vp.mooring
    st = np.array(station, dtype=np.float64).reshape(3)
    fair, ang = mooring_layout(mo, geometry)
    n = fair.shape[0]
    c, s = math.cos(st[2]), math.sin(st[2])
    anchors = np.empty((n, 2))
    for k in range(n):
        wx = st[0] + c * fair[k, 0] - s * fair[k, 1]
        wy = st[1] + s * fair[k, 0] + c * fair[k, 1]
        anchors[k, 0] = wx + mo.anchor_radius * math.cos(st[2] + ang[k])
        anchors[k, 1] = wy + mo.anchor_radius * math.sin(st[2] + ang[k])
    # the lengths as the kernel measures them, so the station tension is T_0 to round-off
    length0 = np.empty(n)
    for k in range(n):
        wx = st[0] + c * fair[k, 0] - s * fair[k, 1]
        wy = st[1] + s * fair[k, 0] + c * fair[k, 1]
        dx, dy = anchors[k, 0] - wx, anchors[k, 1] - wy
        length0[k] = math.sqrt(dx * dx + dy * dy + mo.water_depth**2)
    tension = np.full(n, float(mo.pretension))
    nu = np.zeros(3)
    if vp.towing is not None:  # a towed ship is under way from the start
        nu[0] = vp.towing.speed
    return VesselState(
        eta=st.copy(),
        nu=nu,
        thrust=np.zeros(3),
        command=np.zeros(3),
        tension=tension,
        peak_tension=tension.copy(),
        station=st.copy(),
        anchors=anchors,
        fairleads=np.ascontiguousarray(fair),
        length0=length0,
        prop_command=np.zeros(2),
        prop=np.zeros(2),
        prop_load=np.zeros(4),
    )


def dummy_vessel() -> tuple[VesselState, VesselKernelParams]:
    """Placeholders of the kernel's types for a world without a vessel."""
    z3 = np.zeros(3)
    st = VesselState(
        eta=z3.copy(),
        nu=z3.copy(),
        thrust=z3.copy(),
        command=z3.copy(),
        tension=np.zeros(1),
        peak_tension=np.zeros(1),
        station=z3.copy(),
        anchors=np.zeros((1, 2)),
        fairleads=np.zeros((1, 2)),
        length0=np.ones(1),
        prop_command=np.zeros(2),
        prop=np.zeros(2),
        prop_load=np.zeros(4),
    )
    kp = VesselKernelParams(
        kind=KIND_RIGID,
        mass=1.0,
        a11=0.0,
        a22=0.0,
        m11=1.0,
        m22=1.0,
        m66=1.0,
        xuu=0.0,
        yvv=0.0,
        nrr=0.0,
        ncp=0.0,
        nrv=0.0,
        d11=0.0,
        d22=0.0,
        d66=0.0,
        pretension=0.0,
        stiffness=0.0,
        depth=1.0,
        capacity=np.zeros(3),
        rate=np.zeros(3),
        linear_hull=False,
        hyv=0.0,
        hyr=0.0,
        hnv=0.0,
        propulsion=propulsion_kernel_params(None, None, 1.0),
        length=1.0,
        tow_speed=0.0,
    )
    return st, kp


# ---------------------------------------------------------------------------- analysis
def natural_periods(state: VesselState, vprm: VesselKernelParams) -> np.ndarray:
    """Undamped natural periods (3,) [s] of the surge-, sway- and yaw-dominated modes.

    The eigenvalues omega^2 of M^-1 K (K the linearised mooring stiffness of
    :func:`mooring_stiffness`, M = M_RB + M_A), each mode assigned to the degree of freedom
    that dominates its kinetic energy; period 2 pi / omega, inf for a mode without
    stiffness (the turret's free weathervaning) and for "rigid". For the symmetric spread,
    K is diagonal and the periods are 2 pi sqrt(M_ii / K_ii).
    """
    if vprm.kind == KIND_RIGID:
        return np.full(3, np.inf)
    K = mooring_stiffness(state, vprm)
    K = 0.5 * (K + K.T)
    sq = np.sqrt(np.array([vprm.m11, vprm.m22, vprm.m66]))
    w2, vec = np.linalg.eigh(K / np.outer(sq, sq))
    out = np.full(3, np.inf)
    taken = np.zeros(3, dtype=bool)
    for j in np.argsort(-w2):
        e = vec[:, j] ** 2
        e[taken] = -1.0
        i = int(np.argmax(e))
        taken[i] = True
        scale = max(abs(float(w2.max())), 1e-300)
        if w2[j] > 1e-9 * scale:
            out[i] = 2.0 * np.pi / np.sqrt(w2[j])
    return out
