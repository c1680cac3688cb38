"""Linear model-predictive control (MPC) of the moored ship, solved by OSQP each control step.

The model (:func:`build_model`) is the 3-DOF linearised ship the PID gains are designed on
(:func:`agents.station_keeping.plant_from_env`: rigid-body + added mass ``M``, the mooring
stiffness ``K`` at the station, the thruster capacities), in the body frame at midship
(Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*, ch. 7 and 12)::

    M q'' + K q = diag(c) (T + d),    T' = u,    |T| <= 1,    |u| <= 1 / t_ramp

with ``q = (x, y, psi)`` the midship displacement from its reference and the heading
deviation from the heading set-point, ``T`` the realised thrust as a fraction of the
capacities ``c`` (a state: the thrusters ramp, ``t_ramp`` = 5 s to full thrust), ``u`` its
rate (the decision variable) and ``d`` the ice load in the same units (a measured
disturbance, with a preview over the horizon). For the turret mooring ``K`` is the full
matrix with the sway-yaw coupling of the lines on the turret at ``x_t`` ahead of midship
(``K_y,psi = k_t x_t``), so that a sway force turns the ship about the turret and the yaw
moment has to hold it. Each axis carries the integral of its output (the turret's position
for the turret, midship otherwise, and the heading) for offset-free tracking.

Discretised exactly over the control step (zero-order hold on ``u`` and ``d``): ``z+ = A z
+ B u + E d`` with ``z = (xi, q, q', T)`` (12,). The MPC minimises over ``N`` steps::

    sum_k (z_k - z_ref,k)' Q (z_k - z_ref,k) + u_k' R u_k  +  (z_N - z_ref,N)' P (z_N - z_ref,N)

with ``z_ref`` zero but for the thrust, whose reference is the feedforward ``-d_k`` (the
equilibrium of the model under the load), ``P`` the solution of the discrete algebraic
Riccati equation (so that, where no constraint binds, the first move is the infinite-horizon
LQR's, ``u = -K_lqr (z - z_ref)``: tested), subject to the rate and thrust limits at every
step. The QP is condensed (decision variables ``u_0..u_N-1`` only), its Hessian and
constraint matrix fixed (set up once); each step updates the linear term and the bounds and
warm-starts from the previous plan shifted by one step. OSQP (Stellato et al. 2020, "OSQP:
an operator splitting solver for quadratic programs", Math. Prog. Comp. 12) runs
single-threaded with a fixed iteration budget: the same observations give the same actions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: State layout: integrals (3), displacements (3), velocities (3), thrusts (3).
N_STATE = 12
#: Inputs: the thrust rates (surge, sway, yaw) [1/s, fraction of capacity].
N_INPUT = 3
SL_XI, SL_Q, SL_W, SL_T = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)


@dataclass(frozen=True)
class LinearModel:
    """The discretised 3-DOF moored ship ``z+ = A z + B u + E d``.

    Attributes:
        A: (12, 12) state transition.
        B: (12, 3) input (thrust rate [1/s]) matrix.
        E: (12, 3) disturbance (ice load, fraction of capacity) matrix.
        C: (3, 3) outputs (surge, sway of the control point, heading) from ``q``.
        dt: control step [s].
        max_rate: (3,) thrust rate limit [1/s] (fraction of capacity per second).
        turret_offset: x of the control point ahead of midship [m] (0 but for turret).
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    dt: float
    max_rate: np.ndarray
    turret_offset: float = 0.0


def _expm(m: np.ndarray) -> np.ndarray:
    from scipy.linalg import expm

    return expm(m)


def build_model(
    mass: np.ndarray,
    stiffness: np.ndarray,
    capacity: np.ndarray,
    dt: float,
    ramp_time: float = 5.0,
    turret_offset: float = 0.0,
    damping: np.ndarray | None = None,
) -> LinearModel:
    """The discretised model of the module notes.

    Args:
        mass: (3,) diagonal M (surge, sway [kg], yaw [kg m^2]).
        stiffness: (3, 3) mooring stiffness at midship [N/m, N/rad, N m/rad].
        capacity: (3,) thruster capacities [N, N, N m].
        dt: control step [s], > 0.
        ramp_time: thruster time from zero to full thrust [s], > 0.
        turret_offset: control point ahead of midship [m] (the turret; 0 otherwise).
        damping: (3,) linear damping [N s/m, N s/m, N m s/rad]; None: none (the design
            model of the PID; the hull's damping only helps).

    Raises:
        ValueError: a non-positive mass, step or ramp time.
    """
    m = np.asarray(mass, dtype=float).reshape(3)
    k = np.asarray(stiffness, dtype=float).reshape(3, 3)
    c = np.asarray(capacity, dtype=float).reshape(3)
    if not np.all(m > 0):
        raise ValueError(f"mass must be > 0, got {m}")
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"dt must be a finite number > 0 [s], got {dt!r}")
    if not (ramp_time > 0 and np.isfinite(ramp_time)):
        raise ValueError(f"ramp_time must be a finite number > 0 [s], got {ramp_time!r}")
    dmp = np.zeros(3) if damping is None else np.asarray(damping, dtype=float).reshape(3)
    cout = np.eye(3)
    cout[1, 2] = turret_offset  # y of the control point = y_midship + x_t psi
    minv = np.diag(1.0 / m)
    ac = np.zeros((N_STATE, N_STATE))
    ac[SL_XI, SL_Q] = cout
    ac[SL_Q, SL_W] = np.eye(3)
    ac[SL_W, SL_Q] = -minv @ k
    ac[SL_W, SL_W] = -minv @ np.diag(dmp)
    ac[SL_W, SL_T] = minv @ np.diag(c)
    bc = np.zeros((N_STATE, N_INPUT))
    bc[SL_T, :] = np.eye(3)
    ec = np.zeros((N_STATE, 3))
    ec[SL_W, :] = minv @ np.diag(c)
    # zero-order hold of [u, d]: the exponential of the augmented matrix
    big = np.zeros((N_STATE + 6, N_STATE + 6))
    big[:N_STATE, :N_STATE] = ac
    big[:N_STATE, N_STATE : N_STATE + 3] = bc
    big[:N_STATE, N_STATE + 3 :] = ec
    ed = _expm(big * dt)
    return LinearModel(
        A=ed[:N_STATE, :N_STATE],
        B=ed[:N_STATE, N_STATE : N_STATE + 3],
        E=ed[:N_STATE, N_STATE + 3 :],
        C=cout,
        dt=float(dt),
        max_rate=np.full(3, 1.0 / ramp_time),
        turret_offset=float(turret_offset),
    )


@dataclass(frozen=True)
class MPCWeights:
    """Stage-cost weights, as the largest acceptable deviation of each quantity (Bryson).

    Each weight is ``1 / max^2``: a deviation of ``max`` costs as much as any other at its
    own ``max`` (Bryson's rule; Franklin, Powell & Emami-Naeini, *Feedback Control of
    Dynamic Systems*, 7th ed., sect. 7.9). The axis with the smallest ``max`` is held first
    when the thrust does not suffice for all (the priorities of the allocation).

    Attributes:
        position: (surge, sway) of the control point [m].
        heading: heading deviation [rad].
        integral: (surge, sway, yaw) integrals [m s, m s, rad s].
        velocity: (surge, sway) [m/s] and yaw rate [rad/s].
        thrust: deviation of the thrust from the feedforward (fraction of capacity).
        rate: thrust rate [1/s].
    """

    position: tuple[float, float] = (0.12, 0.15)
    heading: float = 0.01
    integral: tuple[float, float, float] = (3.0, 4.0, 0.3)
    velocity: tuple[float, float, float] = (0.03, 0.04, 0.002)
    thrust: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rate: tuple[float, float, float] = (0.2, 0.2, 0.2)

    def matrices(self, model: LinearModel) -> tuple[np.ndarray, np.ndarray]:
        """The stage weights ``Q`` (12, 12) and ``R`` (3, 3) for ``model``."""
        q = np.zeros((N_STATE, N_STATE))
        out = np.array([*self.position, self.heading], dtype=float)
        qy = np.diag(1.0 / out**2)
        c = model.C
        q[SL_XI, SL_XI] = np.diag(1.0 / np.asarray(self.integral, dtype=float) ** 2)
        q[SL_Q, SL_Q] = c.T @ qy @ c
        qv = np.diag(1.0 / np.asarray(self.velocity, dtype=float) ** 2)
        q[SL_W, SL_W] = c.T @ qv @ c
        q[SL_T, SL_T] = np.diag(1.0 / np.asarray(self.thrust, dtype=float) ** 2)
        r = np.diag(1.0 / np.asarray(self.rate, dtype=float) ** 2)
        return q, r


def lqr(model: LinearModel, q: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The infinite-horizon discrete LQR: gain ``K`` (3, 12) and Riccati solution ``P``."""
    from scipy.linalg import solve_discrete_are

    p = solve_discrete_are(model.A, model.B, q, r)
    bt_p = model.B.T @ p
    k = np.linalg.solve(r + bt_p @ model.B, bt_p @ model.A)
    return k, 0.5 * (p + p.T)


#: OSQP's settings of every MPC solve: a fixed tolerance, warm starts, no polishing, and
#: the step size ``rho`` adapted on a fixed iteration schedule (deterministic).
OSQP_SETTINGS: dict[str, object] = {
    "verbose": False,
    "warm_starting": True,
    "polishing": False,
    "eps_abs": 1e-6,
    "eps_rel": 1e-6,
    "check_termination": 10,
    "adaptive_rho": True,
    "adaptive_rho_interval": 25,
}


class CondensedMPC:
    """The condensed QP of the module notes over ``horizon`` steps, solved by OSQP.

    Args:
        model: the discretised model.
        weights: the stage-cost weights.
        horizon: prediction steps N [-], >= 1.
        max_iter: OSQP's iteration budget per solve (fixed: deterministic run time bound).
    """

    def __init__(
        self, model: LinearModel, weights: MPCWeights, horizon: int = 30, max_iter: int = 200
    ) -> None:
        from scipy import sparse

        if not (isinstance(horizon, int) and horizon >= 1):
            raise ValueError(f"horizon must be an integer >= 1, got {horizon!r}")
        self.model, self.weights, self.horizon = model, weights, int(horizon)
        n, m, nh = N_STATE, N_INPUT, self.horizon
        q, r = weights.matrices(model)
        self.k_lqr, p = lqr(model, q, r)
        a, b, e = model.A, model.B, model.E
        # X = Phi z0 + Gamma U + Psi D, X = (z_1..z_N), U = (u_0..u_N-1), D = (d_0..d_N-1)
        phi = np.zeros((nh * n, n))
        gam = np.zeros((nh * n, nh * m))
        psi = np.zeros((nh * n, nh * 3))
        ak = np.eye(n)
        powers = [ak]
        for _ in range(nh):
            ak = a @ ak
            powers.append(ak)
        for i in range(nh):
            phi[i * n : (i + 1) * n] = powers[i + 1]
            for j in range(i + 1):
                gam[i * n : (i + 1) * n, j * m : (j + 1) * m] = powers[i - j] @ b
                psi[i * n : (i + 1) * n, j * 3 : (j + 1) * 3] = powers[i - j] @ e
        qbar = np.zeros((nh * n, nh * n))
        for i in range(nh):
            qbar[i * n : (i + 1) * n, i * n : (i + 1) * n] = q if i < nh - 1 else p
        rbar = np.kron(np.eye(nh), r)
        self._phi, self._gam, self._psi = phi, gam, psi
        self._gtq = gam.T @ qbar  # (N m, N n)
        h = gam.T @ qbar @ gam + rbar
        h = 0.5 * (h + h.T)
        # constraints: the rates (identity) and the thrust states z_k[T] (k = 1..N)
        sel = np.zeros((nh * 3, nh * n))
        for i in range(nh):
            sel[i * 3 : (i + 1) * 3, i * n + SL_T.start : i * n + SL_T.stop] = np.eye(3)
        self._sel = sel
        st_g = sel @ gam
        st_g[np.abs(st_g) < 1e-14] = 0.0
        acon = np.vstack([np.eye(nh * m), st_g])
        rate = np.tile(model.max_rate, nh)
        self._rate = rate
        self._qp = (sparse.triu(sparse.csc_matrix(h), format="csc"), sparse.csc_matrix(acon))
        self._max_iter = int(max_iter)
        self._nvar = nh * m
        self._ncon = acon.shape[0]
        self.reset()

    def reset(self) -> None:
        """A fresh solver, no warm start (at an episode's start).

        The solver is set up anew: OSQP adapts its step size ``rho`` during the solves, so
        a solver that has run carries state that the warm start alone does not reset.
        """
        import osqp

        nh, m = self.horizon, N_INPUT
        self._solver = osqp.OSQP()
        self._solver.setup(
            P=self._qp[0],
            q=np.zeros(nh * m),
            A=self._qp[1],
            l=np.concatenate([-self._rate, -np.ones(nh * 3)]),
            u=np.concatenate([self._rate, np.ones(nh * 3)]),
            max_iter=self._max_iter,
            **OSQP_SETTINGS,
        )
        self._x_prev = np.zeros(self._nvar)
        self._y_prev = np.zeros(self._ncon)
        self.last_status = ""

    def reference(self, d: np.ndarray) -> np.ndarray:
        """The stacked reference (N n,): zero but for the thrust, ``-d_k`` within [-1, 1]."""
        nh, n = self.horizon, N_STATE
        ref = np.zeros(nh * n)
        for i in range(nh):
            ref[i * n + SL_T.start : i * n + SL_T.stop] = np.clip(-d[i], -1.0, 1.0)
        return ref

    def bounds(
        self, z0: np.ndarray, d: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A solve's free response, linear cost and rate/thrust bounds.

        Args:
            z0: (12,) the state now; d: (N, 3) the predicted disturbance.

        Returns:
            (free (N n,) the response with no input, lin (N m,) the cost's linear term,
            lo, hi (N m + 3 N,) the rates' and the thrusts' bounds).
        """
        free = self._phi @ z0 + self._psi @ d.reshape(-1)
        lin = self._gtq @ (free - self.reference(d))
        tt = self._sel @ free
        lo = np.concatenate([-self._rate, -1.0 - tt])
        hi = np.concatenate([self._rate, 1.0 - tt])
        # a thrust already beyond its limit (a changed capacity): let the bound follow it
        return free, lin, np.minimum(lo, hi), hi

    def run_solver(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Solve the QP as updated, warm-started from the last plan: (x, y), or Nones."""
        self._solver.warm_start(x=self._x_prev, y=self._y_prev)
        res = self._solver.solve(raise_error=False)
        self.last_status = str(res.info.status)
        x = res.x
        if x is None or not np.all(np.isfinite(x)):
            return None, None
        return x, res.y

    def lqr_plan(self, z0: np.ndarray, d: np.ndarray) -> np.ndarray:
        """No plan: the unconstrained LQR move, rate-limited (the allocation clips it), (N m,)."""
        u0 = -self.k_lqr @ (z0 - self.reference(d)[:N_STATE])
        return np.tile(np.clip(u0, -self.model.max_rate, self.model.max_rate), self.horizon)

    def solve(self, z0: np.ndarray, d: np.ndarray) -> np.ndarray:
        """The plan ``U`` (N, 3) of thrust rates [1/s] from the state ``z0`` (12,).

        Args:
            z0: the state now.
            d: (N, 3) predicted disturbance per step (fraction of capacity).
        """
        d = np.asarray(d, dtype=float).reshape(self.horizon, 3)
        _, lin, lo, hi = self.bounds(z0, d)
        self._solver.update(q=lin, l=lo, u=hi)
        x, y = self.run_solver()
        if x is None:
            x = self.lqr_plan(z0, d)
            self._x_prev = np.zeros(self._nvar)
            self._y_prev = np.zeros(self._ncon)
        else:
            m = N_INPUT
            self._x_prev = np.concatenate([x[m:], x[-m:]])
            nh3 = self.horizon * 3
            self._y_prev = np.concatenate(
                [y[m : self._nvar], y[self._nvar - m : self._nvar],
                 y[self._nvar + 3 :], y[self._nvar + nh3 - 3 :]]
            )  # fmt: skip
        return np.asarray(x, dtype=float).reshape(self.horizon, N_INPUT)
