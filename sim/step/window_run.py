"""The window's quiet updates in the kernel: DEM steps run through the updates that change nothing.

With fresh inflow (:mod:`sim.step.inflow`) the window is updated every
``IceInflow.every`` steps; most updates (about 8 in 10 for a ship under way at 2 m/s) drop
no floe and let none in, and then change only the window's ``covered`` interval. Each
update used to end a kernel call and cost its Python work (the update's numpy, the
driver's checks, a dispatch of :func:`sim.step.world_step.world_step` with its structures).
:func:`window_run` instead steps the kernel from one update to the next and decides in the
kernel whether the update due is *quiet*: every floe lies inside the window's keep band,
and no floe of the tiles' pending ice can enter or leave the pending set. Only then does it
go on; otherwise it returns to Python, which runs the exact update as before.

The in-kernel test is conservative (a margin of ``_EPS`` = 1 um on every comparison), so a
quiet update is one the exact update would also have found quiet; the window's interval is
then advanced in Python from the hull positions the kernel recorded at each quiet update
(:meth:`sim.step.inflow.IceInflow.pass_quiet`, the update's own arithmetic). The kernel
calls, their step counts and so the results are those of the step before, bitwise.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from ..ice.hydro import HydroTable
from ..ship.vessel import VesselKernelParams, VesselState
from .inflow import IceInflow
from .state import Buffers, FloeProps, Floes, Hull, StepParams
from .world_step import STATUS_OK, world_step

ENABLED = True  # False: the window's every update in Python (the reference path)
_EPS = 1e-6  # [m] margin of the in-kernel tests (far above their round-off)
_INF = np.inf

# why window_run returned
STOP_DONE = 0  # the steps asked for are done
STOP_UPDATE = 1  # an update is due that is not quiet (or not surely so): Python's turn
STOP_STATUS = 2  # the step's status is not ok
STOP_CHECK = 3  # a load row or the vessel is not finite: Python's checks name it


@njit(cache=True)
def quiet_update(
    ref_x: float,
    inflow_steps: int,
    win: np.ndarray,
    cov: np.ndarray,
    pend_x: np.ndarray,
    pend_r: np.ndarray,
    pos: np.ndarray,
    radius: np.ndarray,
) -> bool:
    """Whether the window update due now surely drops no floe and lets none in.

    Args:
        ref_x: the hull's reference point, world x [m] (the followed window's centre).
        inflow_steps: steps since the ice frame's drift was last rebased.
        win: (9,) [follow (1.0) or fixed (0.0), window length L [m], half seam band g
            [m], drift base x [m], current x [m/s], dt [s], the pending tiles' span lo, hi
            (ice frame) [m] (+inf, -inf: none), unused].
        cov: (2,) the covered interval (ice frame) [m]; advanced in place when quiet.
        pend_x, pend_r: (k,) the pending floes' ice-frame x [m] and outer radii [m].
        pos: (n, 3) floe centres [m] (DEM frame, x in [0, L)). radius: (n,) outer radii [m].

    Returns:
        True when quiet (every floe in the keep band, and no pending floe inside the
        interval covered after the update, the window inside the pending tiles' span or
        inside the covered interval), with ``cov`` advanced; False when the exact update
        must run (``cov`` untouched).
    """
    L = win[1]
    g = win[2]
    a = ref_x - 0.5 * L if win[0] != 0.0 else 0.0
    x0 = win[3] + win[4] * (win[5] * inflow_steps)
    lo = a + g - x0
    hi = a + L - g - x0
    for i in range(pos.shape[0]):
        xw = a + (pos[i, 0] - a) % L
        if xw - radius[i] < a + g + _EPS or xw + radius[i] > a + L - g - _EPS:
            return False
    c0 = cov[0]
    c1 = cov[1]
    if lo >= c0 + _EPS and hi <= c1 - _EPS:
        return True  # inside the ice seen: the exact update returns at once
    if lo < win[6] + _EPS or hi > win[7] - _EPS:
        return False  # the pending tiles are to be gathered anew
    n0 = min(c0, lo)
    n1 = max(c1, hi)
    for p in range(pend_x.shape[0]):
        if pend_x[p] - pend_r[p] >= n0 - _EPS and pend_x[p] + pend_r[p] <= n1 + _EPS:
            return False  # a floe enters (or leaves the pending set)
    cov[0] = n0
    cov[1] = n1
    return True


@njit(cache=True)
def _finite_rows(loads: np.ndarray, lo: int, hi: int) -> bool:
    for s in range(lo, hi):
        for c in range(loads.shape[1]):
            if not np.isfinite(loads[s, c]):
                return False
    return True


@njit(cache=True)
def _finite(a: np.ndarray) -> bool:
    for v in a.ravel():
        if not np.isfinite(v):
            return False
    return True


@njit(cache=True)
def window_run(
    n_steps: int,
    every: int,
    r0: int,
    inflow_steps: int,
    win: np.ndarray,
    cov: np.ndarray,
    pend_x: np.ndarray,
    pend_r: np.ndarray,
    upd_ref: np.ndarray,
    upd_at: np.ndarray,
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    hull: Hull,
    prm: StepParams,
    table: HydroTable,
    current: np.ndarray,
    current_accel: np.ndarray,
    loads: np.ndarray,
    stats: np.ndarray,
    vessel: VesselState,
    vprm: VesselKernelParams,
    threads: bool | None = None,
) -> tuple[int, int, int, int, int]:
    """Up to ``n_steps`` DEM steps through the window's quiet updates (see the module).

    Each stretch between two updates is one :func:`sim.step.world_step.world_step` call, as
    in the driver's loop; at an update due after a stretch, :func:`quiet_update` decides
    whether to go on. The update at the end of the ``n_steps`` is left to the next call.

    Args:
        n_steps: steps to take at most.
        every: steps between two window updates. r0: the step count modulo ``every`` now
            (an update due now is the caller's).
        inflow_steps: the ice frame's steps since its drift was last rebased.
        win, cov, pend_x, pend_r: as in :func:`quiet_update` (``cov`` advanced in place).
        upd_ref: (m,) out: the hull's world x at each quiet update passed [m].
        upd_at: (m,) int64 out: the steps done before each, m >= n_steps // every + 1.
        floes ... threads: as :func:`sim.step.world_step.world_step` (``loads`` (n_steps,
            LOAD_COLUMNS) filled row by row).

    Returns:
        (status, steps done, offending floe or -1, quiet updates passed, STOP_* reason).
    """
    done = 0
    n_upd = 0
    r = r0
    accel = current_accel
    zero3 = np.zeros(3)
    while done < n_steps:
        k = min(n_steps - done, every - r)
        h0 = buf.hc_n[0]
        status, steps, bad = world_step(
            k, floes, props, buf, hull, prm, table, current, accel, loads[done : done + k],
            stats, vessel, vprm, threads,
        )  # fmt: skip
        # the stretch's hull contacts carry its own step index: this call's is done + it
        for row in range(h0, buf.hc_n[0]):
            buf.hc_idx[row, 0] += done
        if steps > 0:
            accel = zero3
        done += steps
        r = (r + steps) % every
        if status != STATUS_OK:
            return status, done, bad, n_upd, STOP_STATUS
        if not _finite_rows(loads, done - steps, done):
            return status, done, -1, n_upd, STOP_CHECK
        if prm.has_vessel and not (
            _finite(vessel.eta) and _finite(vessel.nu) and _finite(vessel.thrust)
            and _finite(vessel.tension)
        ):  # fmt: skip
            return status, done, -1, n_upd, STOP_CHECK
        if done >= n_steps:
            break
        if not quiet_update(
            hull.ref[0], inflow_steps + done, win, cov, pend_x, pend_r, floes.pos,
            props.outer_radius,
        ):  # fmt: skip
            return STATUS_OK, done, -1, n_upd, STOP_UPDATE
        upd_ref[n_upd] = hull.ref[0]
        upd_at[n_upd] = done
        n_upd += 1
    return STATUS_OK, done, -1, n_upd, STOP_DONE


# ---------------------------------------------------------------------- Python side
def fused(sim: Any) -> bool:
    """Whether ``sim``'s window updates may run through :func:`window_run`.

    The plain window (fixed or following in x) after its first update, without the
    spread mooring's yaw check or the periodic sort that also end kernel calls.
    """
    w = sim._inflow
    return (
        ENABLED
        and type(w) is IceInflow
        and w.covered is not None
        and not sim._yaw_checked
        and not sim._sort_steps
    )


def _window_args(sim: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(win, cov, pend_x, pend_r) of :func:`quiet_update` for ``sim``'s window now."""
    w: IceInflow = sim._inflow
    span = w._pending_span
    if w._pending is None or span is None:
        s0, s1 = _INF, -_INF
        px, pr = np.zeros(0), np.zeros(0)
    else:
        s0, s1 = span
        px, pr = np.ascontiguousarray(w._pending[0][:, 0]), w._pending[2]
    cur = float(sim._current[0])
    win = np.array(
        [1.0 if w.follow else 0.0, w.length, 0.5 * w.tiles.seam_band, float(w.base[0]), cur,
         float(sim._prm.dt), s0, s1, 0.0]
    )  # fmt: skip
    return win, np.array(w.covered, dtype=np.float64), px, pr


def pass_due_update(sim: Any) -> bool:
    """Pass the update due now if it is quiet (True: done, as the exact update would)."""
    win, cov, px, pr = _window_args(sim)
    w: IceInflow = sim._inflow
    if not quiet_update(
        float(sim._hull.ref[0]), w.steps, win, cov, px, pr, sim._floes.pos,
        sim._props.outer_radius,
    ):  # fmt: skip
        return False
    w.pass_quiet(float(sim._hull.ref[0]), w.steps, sim._current, sim._prm.dt)
    sim._inflow_done = sim._step_count
    return True


def run(sim: Any, n_steps: int, loads: np.ndarray) -> tuple[int, int, int]:
    """Up to ``n_steps`` steps of ``sim`` by :func:`window_run`, the quiet updates passed.

    Advances the window's interval and ``sim._inflow_done`` for each quiet update passed
    (the caller adds the steps to the counts). Returns (status, steps, bad) as the kernel.
    """
    w: IceInflow = sim._inflow
    win, cov, px, pr = _window_args(sim)
    m = n_steps // w.every + 1
    upd_ref = np.zeros(m)
    upd_at = np.zeros(m, np.int64)
    status, steps, bad, n_upd, _ = window_run(
        n_steps, w.every, sim._step_count % w.every, w.steps, win, cov, px, pr, upd_ref,
        upd_at, sim._floes, sim._props, sim._buf, sim._hull, sim._prm, sim._table,
        sim._current, sim._current_accel, loads, sim._stats, sim._vessel, sim._vprm,
        True if sim._prm.parallel else None,
    )  # fmt: skip
    for u in range(n_upd):
        w.pass_quiet(float(upd_ref[u]), w.steps + int(upd_at[u]), sim._current, sim._prm.dt)
    if n_upd:
        sim._inflow_done = sim._step_count + int(upd_at[n_upd - 1])
    return status, steps, bad
