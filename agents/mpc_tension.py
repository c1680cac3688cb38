"""A line-tension term for the MPC station keeper: the predicted peak line tension, penalised.

The taut elastic lines of :mod:`sim.ship.mooring` (fairlead F on the hull, body frame;
anchor A on the sea bed at depth h; station frame: the station at the origin, its heading
0) carry the tension::

    T_k(p, psi) = max(0, T_0 + k_l (l_k - l_0,k)),   l_k = |(A_k - p - R(psi) F_k, h)|

with ``p`` the midship position and ``psi`` the heading in the station frame. The MPC's
model (:mod:`agents.mpc`) predicts ``q = (x, y, psi)``: the midship displacement in the
ship frame *of the present heading* ``psi_0`` (the frame the observation's ``pos_err`` is
in, held over the horizon: the model is linear) and the heading deviation from the heading
set-point ``psi_ref``; so ``p = R(psi_0) (x, y)`` and the heading is ``psi_ref + q_psi``.
Linearised about the present state ``q_0`` (:func:`line_linearisation`)::

    T_k(q) ~ T_k(q_0) + J_k (q - q_0),
    J_k = -(k_l / l_k) [ d_k' R(psi_0),  d_k' R'(psi) F_k ],   d_k = A_k - p - R(psi) F_k

(zero for a slack line). With the predicted ``q_i`` linear in the plan ``U`` (the condensed
prediction), each line's predicted tension is affine in ``U``. The term
(:class:`TensionMPC`) is a soft constraint on the predicted *peak* over the lines: one
slack ``s_j >= 0`` per sampled horizon step (every 3rd) with ``s_j >= (T_k,i - T_0) /
T_max`` for the most loaded lines now (2: the loaded corner's pair), costing ``w s_j^2``
(Bryson's rule: a peak rise of ``T_max`` costs as much as a
position error at its own max). So the plan spends thrust where the peak tension would
rise, and with the thrust saturated it gives up the position that costs the least tension
(on the spread mooring: the heading turned so that the two loaded corner lines share the
load, sway before surge along the loaded lines). Tension-aware positioning: Berntsen,
Aamo & Leira 2009, "Ensuring mooring line integrity by dynamic positioning: controller
design and experimental tests", Automatica 45(5) (and Berntsen, Aamo, Leira & Sørensen
2008, "Structural reliability-based control of moored interconnected structures", Control
Engineering Practice 16(4)); the mooring model, Fossen 2011, *Handbook of Marine Craft
Hydrodynamics and Motion Control*, ch. 12 (and Sørensen 2011, "A survey of dynamic
positioning control systems", Annual Reviews in Control 35, sect. 3: thruster-assisted
position mooring).

The Jacobian changes with the state, so the constraint matrix's values are updated (its
sparsity pattern is fixed) and OSQP refactorises its KKT matrix each step; it runs the
same fixed iteration budget, so the same observations give the same actions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .mpc import N_INPUT, N_STATE, OSQP_SETTINGS, SL_Q, CondensedMPC, LinearModel, MPCWeights


@dataclass(frozen=True)
class LineModel:
    """The lines of a mooring in the station frame (the designer's knowledge of the layout).

    Attributes:
        anchors: (n, 2) anchor positions, station frame [m].
        fairleads: (n, 2) fairlead positions, body frame at midship [m].
        length0: (n,) line lengths at the station [m].
        pretension: T_0 [N].
        stiffness: axial line stiffness k_l [N/m].
        depth: anchor depth below the fairleads h [m].
    """

    anchors: np.ndarray
    fairleads: np.ndarray
    length0: np.ndarray
    pretension: float
    stiffness: float
    depth: float

    @property
    def n_lines(self) -> int:
        """The number of lines."""
        return int(self.anchors.shape[0])


def line_model_from_env(env: Any) -> LineModel | None:
    """The lines of an env's mooring, laid at the station (None without lines).

    As :func:`agents.station_keeping.plant_from_env`: the design parameters
    (``env.vessel_params`` and the hull), not the simulator's state.
    """
    u = getattr(env, "unwrapped", env)
    vp = getattr(u, "vessel_params", None)
    if vp is None or vp.mooring.line_count == 0 or vp.mooring.kind == "rigid":
        return None
    from sim.ship.vessel import make_vessel_state

    s = getattr(u, "sim", None)
    geometry = getattr(s, "hull_geometry", None) if s is not None else None
    if geometry is None:
        from sim.ship.hull import HullParams, build_hull

        geometry = build_hull(HullParams())
    st = make_vessel_state(vp, geometry, np.zeros(3))
    mo = vp.mooring
    return LineModel(
        anchors=np.array(st.anchors, dtype=float),
        fairleads=np.array(st.fairleads, dtype=float),
        length0=np.array(st.length0, dtype=float),
        pretension=float(mo.pretension),
        stiffness=float(mo.stiffness),
        depth=float(mo.water_depth),
    )


def _rot(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def line_tensions(
    lines: LineModel, q: np.ndarray, frame_heading: float, heading_offset: float = 0.0
) -> np.ndarray:
    """The line tensions (n,) [N] at the MPC displacement ``q`` (see the module notes).

    Args:
        lines: the mooring's lines.
        q: (3,) midship displacement in the ship frame of ``frame_heading`` [m, m] and the
            heading deviation from the set-point [rad].
        frame_heading: the heading psi_0 of the frame of ``q``'s position, station frame
            [rad].
        heading_offset: the heading set-point psi_ref, station frame [rad].
    """
    return line_linearisation(lines, q, frame_heading, heading_offset)[0]


def line_linearisation(
    lines: LineModel, q: np.ndarray, frame_heading: float, heading_offset: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """The tensions (n,) [N] and their Jacobian (n, 3) [N/m, N/m, N/rad] in ``q``.

    Args: as :func:`line_tensions`.
    """
    q = np.asarray(q, dtype=float).reshape(3)
    r0 = _rot(frame_heading)
    p = r0 @ q[:2]
    h = heading_offset + q[2]
    c, s = math.cos(h), math.sin(h)
    f = lines.fairleads
    rf = np.column_stack([c * f[:, 0] - s * f[:, 1], s * f[:, 0] + c * f[:, 1]])
    drf = np.column_stack([-s * f[:, 0] - c * f[:, 1], c * f[:, 0] - s * f[:, 1]])
    d = lines.anchors - p[None, :] - rf
    ln = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2 + lines.depth**2)
    t = lines.pretension + lines.stiffness * (ln - lines.length0)
    taut = t > 0.0
    g = np.where(taut, -lines.stiffness / ln, 0.0)  # dT/dl * dl/d(-d)
    jac = np.empty((lines.n_lines, 3))
    jac[:, :2] = (g[:, None] * d) @ r0
    jac[:, 2] = g * np.sum(d * drf, axis=1)
    return np.where(taut, t, 0.0), jac


class TensionMPC(CondensedMPC):
    """:class:`agents.mpc.CondensedMPC` with the soft constraint on the predicted peak tension.

    Decision variables ``(U, s)``: the rates over the horizon and one slack per sampled
    step (in units of ``tension_max``). Constraints: the rate and thrust limits of the base
    class, then ``s_j - J_k q_i(U) / T_max >= (T_k(q_0) + J_k (q_i,free - q_0) - T_0) /
    T_max`` at the sampled steps ``i`` (every ``stride``-th step, the horizon's end
    included) for the ``n_active`` most loaded lines now, then ``s_j >= 0``. The moored
    periods (46-75 s) are long against the stride, and the peak line is one of the loaded
    corner's pair: the samples and the lines keep the QP small (the solve within its
    budget).

    Args:
        model, weights, horizon, max_iter: as :class:`agents.mpc.CondensedMPC`.
        n_lines: the number of mooring lines, >= 1.
        pretension: the tension T_0 the rise is counted from [N].
        tension_max: the peak tension rise above the pretension that costs as much as a
            position error at its max (Bryson) [N], > 0.
        tension_weight: multiplier of the term [-], > 0.
        stride: steps between the sampled steps [-], >= 1.
        n_active: lines constrained per sampled step (the most loaded now), 1..n_lines.
    """

    def __init__(
        self,
        model: LinearModel,
        weights: MPCWeights,
        horizon: int = 30,
        max_iter: int = 200,
        *,
        n_lines: int,
        pretension: float,
        tension_max: float,
        tension_weight: float = 1.0,
        stride: int = 3,
        n_active: int = 2,
    ) -> None:
        if not (isinstance(n_lines, int) and n_lines >= 1):
            raise ValueError(f"n_lines must be an integer >= 1, got {n_lines!r}")
        if not (tension_max > 0 and math.isfinite(tension_max)):
            raise ValueError(f"tension_max must be a finite number > 0 [N], got {tension_max!r}")
        if not (tension_weight > 0 and math.isfinite(tension_weight)):
            raise ValueError(f"tension_weight must be a finite number > 0, got {tension_weight!r}")
        if not (isinstance(stride, int) and stride >= 1):
            raise ValueError(f"stride must be an integer >= 1, got {stride!r}")
        if not (isinstance(n_active, int) and 1 <= n_active <= n_lines):
            raise ValueError(f"n_active must be an integer in [1, {n_lines}], got {n_active!r}")
        self._ready = False
        super().__init__(model, weights, horizon, max_iter)
        from scipy import sparse

        nh, n, m = self.horizon, N_STATE, N_INPUT
        self.n_lines, self.n_active, self.stride = int(n_lines), int(n_active), int(stride)
        self.tension_max, self.tension_weight = float(tension_max), float(tension_weight)
        self.pretension = float(pretension)
        # the sampled steps (index i: z_{i+1}), counted back from the horizon's end
        steps = np.arange(nh - 1, -1, -self.stride)[::-1]
        self.steps = steps
        ns, na, nu = steps.size, self.n_active, nh * m
        rows_q = np.concatenate([np.arange(i * n + SL_Q.start, i * n + SL_Q.stop) for i in steps])
        self._rows_q = rows_q
        self._gam_q = self._gam[rows_q].reshape(ns, 3, nu)
        h = sparse.block_diag(
            [self._qp[0], sparse.identity(ns) * self.tension_weight], format="csc"
        )
        a_u = self._qp[1]
        # the tension rows' structure: the step's slack and every rate u_j with j <= i
        r_t, c_t = [], []
        for j, i in enumerate(steps):
            for k in range(na):
                row = j * na + k
                cols = np.arange((i + 1) * m)
                r_t += [row] * cols.size + [row]
                c_t += cols.tolist() + [nu + j]
        r_t, c_t = np.array(r_t), np.array(c_t)
        n_t = ns * na
        a_t = sparse.csc_matrix((np.ones(r_t.size), (r_t, c_t)), shape=(n_t, nu + ns))
        a_s = sparse.hstack([sparse.csc_matrix((ns, nu)), sparse.identity(ns)])
        a_full = sparse.vstack(
            [sparse.hstack([a_u, sparse.csc_matrix((a_u.shape[0], ns))]), a_t, a_s], format="csc"
        )
        a_full.sort_indices()
        # where each tension entry sits in the CSC data (the pattern is fixed: explicit 1s)
        cols_of = np.repeat(np.arange(a_full.shape[1]), np.diff(a_full.indptr))
        r0 = a_u.shape[0]
        sel = (a_full.indices >= r0) & (a_full.indices < r0 + n_t)
        self._t_idx = np.flatnonzero(sel)
        rr, cc = a_full.indices[sel] - r0, cols_of[sel]
        self._t_on_u = cc < nu
        self._t_at = (rr[self._t_on_u], cc[self._t_on_u])
        self._tqp = (sparse.triu(h, format="csc"), a_full)
        self._nu, self._ns, self._n_t, self._r0 = nu, ns, n_t, r0
        self._ready = True
        self.reset()

    def reset(self) -> None:
        """A fresh solver, no warm start (see :meth:`agents.mpc.CondensedMPC.reset`)."""
        if not self._ready:
            super().reset()
            return
        import osqp

        nh, ns = self.horizon, self._ns
        self._solver = osqp.OSQP()
        # copies: the solver may keep the arrays it is given and write its updates into them
        self._solver.setup(
            P=self._tqp[0].copy(),
            q=np.zeros(self._nu + ns),
            A=self._tqp[1].copy(),
            l=np.concatenate([-self._rate, -np.ones(nh * 3), np.zeros(self._n_t + ns)]),
            u=np.concatenate([self._rate, np.ones(nh * 3), np.full(self._n_t + ns, np.inf)]),
            max_iter=self._max_iter,
            **OSQP_SETTINGS,
        )
        self._x_prev = np.zeros(self._nu + ns)
        self._y_prev = np.zeros(self._tqp[1].shape[0])
        self.last_status = ""
        self.last_peak = np.zeros(ns)

    def active_lines(self, tension: np.ndarray) -> np.ndarray:
        """The indices (n_active,) of the most loaded lines (ties: the lower index)."""
        return np.argsort(-np.asarray(tension, dtype=float), kind="stable")[: self.n_active]

    def tension_rows(
        self, z0: np.ndarray, d: np.ndarray, tension: np.ndarray, jac: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The predicted tensions ``c + G U`` at the sampled steps: ``c`` (S, n), ``G`` (S, n, N m).

        Args:
            z0: (12,) the state now; d: (N, 3) the predicted disturbance.
            tension: (n,) the tensions at ``z0``'s displacement [N] (any subset of lines).
            jac: (n, 3) their Jacobian in the displacement.
        """
        d = np.asarray(d, dtype=float).reshape(self.horizon, 3)
        free = self._phi @ z0 + self._psi @ d.reshape(-1)
        q_free = free[self._rows_q].reshape(self._ns, 3)
        c = tension[None, :] + (q_free - z0[SL_Q][None, :]) @ jac.T
        g = np.einsum("kj,ijc->ikc", jac, self._gam_q)
        return c, g

    def solve_with_tension(
        self, z0: np.ndarray, d: np.ndarray, tension: np.ndarray, jac: np.ndarray
    ) -> np.ndarray:
        """The plan ``U`` (N, 3) of thrust rates [1/s] (see :meth:`CondensedMPC.solve`).

        Args:
            z0: (12,) the state now; d: (N, 3) the predicted disturbance.
            tension: (n_lines,) the line tensions at ``z0``'s displacement [N].
            jac: (n_lines, 3) their Jacobian in the displacement [N/m, N/m, N/rad].
        """
        nh, m, ns, nu = self.horizon, N_INPUT, self._ns, self._nu
        d = np.asarray(d, dtype=float).reshape(nh, 3)
        _, lin_u, lo, hi = self.bounds(z0, d)
        act = self.active_lines(tension)
        c, g = self.tension_rows(z0, d, tension[act], jac[act])
        tm = self.tension_max
        lo_t = ((c - self.pretension) / tm).reshape(-1)
        # the tension rows' values: -G / T_max on the rates (the slacks' 1s stay)
        gt = (-g / tm).reshape(self._n_t, nu)
        ax = self._tqp[1].data.copy()
        ax[self._t_idx[self._t_on_u]] = gt[self._t_at]
        self._solver.update(
            q=np.concatenate([lin_u, np.zeros(ns)]),
            l=np.concatenate([lo, lo_t, np.zeros(ns)]),
            u=np.concatenate([hi, np.full(self._n_t + ns, np.inf)]),
            Ax=ax,
        )
        x, y = self.run_solver()
        if x is None:
            u = self.lqr_plan(z0, d)
            self._x_prev = np.zeros(nu + ns)
            self._y_prev = np.zeros(self._tqp[1].shape[0])
        else:
            u = x[:nu]
            # the plan shifted by a step; the slacks and the tension rows' duals kept (the
            # sampled steps are fixed relative to now)
            self._x_prev = np.concatenate([u[m:], u[-m:], x[nu:]])
            yu, yt = y[:nu], y[nu : nu + 3 * nh]
            self._y_prev = np.concatenate(
                [yu[m:], yu[-m:], yt[3:], yt[-3:], y[nu + 3 * nh :]]
            )  # fmt: skip
        pred = c + np.einsum("ikc,c->ik", g, u)
        self.last_peak = pred.max(axis=1)
        return np.asarray(u, dtype=float).reshape(nh, N_INPUT)
