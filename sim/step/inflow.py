"""Fresh ice inflow: the DEM's periodic box as a window on the endless tiled field.

With ``DomainParams(ice_inflow="fresh")`` the periodic box ``[0, L) x [0, W)`` stays the
DEM's domain (kernels, broad phase and goldens unchanged) and is read as the window
``[a, a + L)`` of world x: ``a = 0`` (``window="fixed"``) or ``a = x_hull - L/2``
(``window="follow"``; the hull's reference point is unbounded in world x, the floes' DEM x
is their world x modulo L). A floe's world x is ``a + ((x - a) mod L)``; the window's seam
is the line ``x = a (mod L)``.

Every ``round(TileParams.update_interval / dt)`` steps (fixed step counts, however a run is
split into calls) :meth:`IceInflow.update`:

1. drops the floes whose disk reaches within ``seam_band / 2`` of the seam, on either side
   (the ship's wake leaving downstream or astern; contact histories go with them);
2. inserts the tiles' floes (:func:`sim.ice.tiles.tile_floes`) whose disk now lies at least
   ``seam_band / 2`` inside the window and never did before. The tiles sit in the frame of
   the undisturbed ice, which drifts with the current: a tile floe at ``xi`` is at world
   ``xi + X(t)``, ``X(t)`` the integral of the current (exact in whole steps between current
   changes). The windows so far cover one interval of that frame (``covered``): a floe is
   new when its disk lies in the window and not in ``covered`` (the window moves
   continuously, so a disk inside ``covered`` was wholly inside some earlier window).
   A fresh floe enters level, at its resting height, drifting with the current; one that
   would overlap a floe already there (disturbed ice near the seam) or the hull is skipped
   (counted in :attr:`IceInflow.skipped`).

The window stays periodic in y (the tiles span the width). Ice the ship leaves behind is
dropped for good: a ship that turns back meets open water. ``window="follow_xy"`` follows
the hull in y too (:mod:`sim.step.inflow_xy`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..contact.broadphase import min_image_inplace
from ..ice.icefield import polygon_distance
from ..ice.tiles import TileFloes, tile_floes
from ..params import Scenario
from .floe_set import NewFloes

HULL_CLEARANCE = 0.5  # [m] a fresh floe's clearance to the hull waterline (as the field's)
_PAIR_CHUNK = 1 << 20  # fresh-kept pairs tested at once


def clear_of_floes(sim: Any, keep: np.ndarray, pos: np.ndarray, rad: np.ndarray) -> np.ndarray:
    """(k,) bool: fresh floes clear of the kept ones (no floe onto disturbed ice at a seam).

    Args:
        sim: the simulation.
        keep: (n,) bool over its internal rows, the floes that stay.
        pos: (k, 3) the fresh floes' world centres [m].
        rad: (k,) their outer radii [m].

    Returns:
        (k,) True where the fresh floe's disk overlaps no kept floe's (minimum image).
    """
    dom = sim.scenario.domain
    kp, kr = sim._floes.pos[keep], sim._props.outer_radius[keep]
    out = np.ones(pos.shape[0], dtype=bool)
    step = max(1, _PAIR_CHUNK // max(kp.shape[0], 1))
    for s in range(0, pos.shape[0], step):
        e = min(s + step, pos.shape[0])
        dx = kp[None, :, 0] - pos[s:e, None, 0]
        dy = kp[None, :, 1] - pos[s:e, None, 1]
        min_image_inplace(dx, dom.length)
        min_image_inplace(dy, dom.width)
        out[s:e] = ~np.any(dx**2 + dy**2 < (kr[None, :] + rad[s:e, None]) ** 2, axis=1)
    return out


class IceInflow:
    """The window's bookkeeping: the ice frame's drift, the covered interval, the tiles.

    Args:
        scenario: the set-up (``domain.ice_inflow == "fresh"``).
        seed: the field's seed (the tiles').
    """

    def __init__(self, scenario: Scenario, seed: int) -> None:
        self.scenario = scenario
        self.seed = int(seed)
        dom = scenario.domain
        self.tiles = dom.tile_params
        self.length, self.width = float(dom.length), float(dom.width)
        self.follow = dom.window == "follow"
        self.every = max(1, int(round(self.tiles.update_interval / scenario.solver.dt)))
        core, dil = scenario.ice.class_radii()
        self.r_max = float((core + dil).max())
        self.heights = scenario.class_floe_heights()
        # the ice frame's drift X(t) = base + current * dt * steps since the last change
        self.base = np.zeros(2)
        self.steps = 0
        self.covered: tuple[float, float] | None = None  # ice-frame x interval seen
        self.inserted = 0
        self.dropped = 0
        self.skipped = 0
        self._cache: dict[int, TileFloes] = {}
        # the floes of the tiles about the window not in ``covered`` (xy, classes, radii)
        # and the ice-frame x span of those tiles (None: gather them at the next update)
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._pending_span: tuple[float, float] | None = None

    # ------------------------------------------------------------------ frame
    def drift(self, current: np.ndarray, dt: float) -> np.ndarray:
        """(2,) displacement X(t) of the undisturbed ice since the start [m]."""
        return self.base + current[:2] * (dt * self.steps)

    def rebase(self, old_current: np.ndarray, dt: float) -> None:
        """Fold the drift so far into the base before the current changes."""
        self.base = self.drift(old_current, dt)
        self.steps = 0

    def window_start(self, sim: Any) -> float:
        """World x of the window's lower edge a [m]."""
        if self.follow:
            return float(sim._hull.ref[0]) - 0.5 * self.length
        return 0.0

    def tile(self, i: int) -> TileFloes:
        """Tile ``i``'s floes (drawn once while it is near the window)."""
        t = self._cache.get(i)
        if t is None:
            t = tile_floes(self.scenario, self.seed, i)
            self._cache[i] = t
        return t

    # ------------------------------------------------------------------ fill
    def _refresh(self, lo: float, hi: float) -> None:
        """Gather the floes of the tiles about [lo, hi] (ice frame) not inside ``covered``.

        In (tile, row) order; tiles beyond them are not kept drawn.
        """
        lt = self.tiles.length
        m = max(0.25 * lt, 4.0 * self.r_max)
        i0, i1 = int(np.floor((lo - m) / lt)), int(np.floor((hi + m) / lt))
        for i in [i for i in self._cache if i < i0 or i > i1]:
            del self._cache[i]
        xy, cls, rad = [np.zeros((0, 2))], [np.zeros(0, np.int64)], [np.zeros(0)]
        for i in range(i0, i1 + 1):
            t = self.tile(i)
            xy.append(t.xy)
            cls.append(t.classes)
            rad.append(t.outer_radius)
        self._pending = (np.concatenate(xy), np.concatenate(cls), np.concatenate(rad))
        self._pending_span = (i0 * lt, (i1 + 1) * lt)
        self._drop_covered()

    def _drop_covered(self) -> None:
        """Leave out of the pending floes those whose disk lies inside ``covered``."""
        if self.covered is None:
            return
        xy, cls, rad = self._pending
        c0, c1 = self.covered
        seen = (xy[:, 0] - rad >= c0) & (xy[:, 0] + rad <= c1)
        if seen.any():
            self._pending = (xy[~seen], cls[~seen], rad[~seen])

    def _fresh(self, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The tile floes newly inside the ice-frame window [lo, hi]; updates ``covered``.

        A floe is new when its disk lies in [lo, hi] and not in ``covered``; the candidates
        are the pending floes (those of the tiles about the window not in ``covered``,
        gathered again when the window leaves their tiles), in (tile, row) order.
        """
        empty = np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0)
        c = self.covered
        if c is not None and lo >= c[0] and hi <= c[1]:
            return empty  # the window inside the ice seen: nothing new
        span = self._pending_span
        if span is None or lo < span[0] or hi > span[1]:
            self._refresh(lo, hi)
        xy, cls, rad = self._pending
        x = xy[:, 0]
        new = (x - rad >= lo) & (x + rad <= hi)
        self.covered = (lo, hi) if c is None else (min(c[0], lo), max(c[1], hi))
        out = (xy[new], cls[new], rad[new]) if new.any() else empty
        self._drop_covered()
        return out

    def _window(self, sim: Any, x0: float) -> tuple[float, float, float]:
        """(a, lo, hi): the window's world start and its insertion interval, ice frame [m].

        ``x0``: the ice frame's drift X(t) along x [m].
        """
        return self._window_from(self.window_start(sim), x0)

    def _window_from(self, a: float, x0: float) -> tuple[float, float, float]:
        """(a, lo, hi) of :meth:`_window` for the window's world start ``a`` [m]."""
        g = 0.5 * self.tiles.seam_band
        return a, a + g - x0, a + self.length - g - x0

    def pass_quiet(self, ref_x: float, steps: int, current: np.ndarray, dt: float) -> None:
        """Advance ``covered`` as an update that drops and adds nothing does.

        For an update passed in the kernel (:mod:`sim.step.window_run`), with its own
        arithmetic: the hull's reference point at world x ``ref_x`` [m] then, ``steps``
        the ice frame's steps since its last rebase, ``current`` (>= 2,) [m/s], ``dt`` [s].
        """
        c = self.covered
        d = self.base + current[:2] * (dt * steps)
        a = ref_x - 0.5 * self.length if self.follow else 0.0
        _, lo, hi = self._window_from(a, float(d[0]))
        if lo >= c[0] and hi <= c[1]:
            return
        self.covered = (min(c[0], lo), max(c[1], hi))

    def _place(
        self, xy: np.ndarray, cls: np.ndarray, d: np.ndarray, current: np.ndarray
    ) -> NewFloes:
        """Fresh floes at ice-frame ``xy`` (k, 2) with the frame's drift ``d`` (2,) [m].

        Level, at their resting height, moving with ``current`` (>= 2,) [m/s].
        """
        k = xy.shape[0]
        pos = np.zeros((k, 3))
        pos[:, 0] = xy[:, 0] + d[0]
        pos[:, 1] = np.mod(xy[:, 1] + d[1], self.width)
        pos[:, 2] = self.heights[cls]
        quat = np.zeros((k, 4))
        quat[:, 0] = 1.0
        vel = np.zeros((k, 3))
        vel[:, :2] = current[:2]
        return NewFloes(pos, quat, vel, np.zeros((k, 3)), cls.astype(np.int64))

    def _clear_of_hull(self, sim: Any, pos: np.ndarray, rad: np.ndarray) -> np.ndarray:
        """(k,) bool: the fresh floes at world ``pos`` (k, 3) clear of the hull waterline."""
        if sim.hull_geometry is None or pos.shape[0] == 0:
            return np.ones(pos.shape[0], dtype=bool)
        poly = sim.hull_waterline_world()
        ref = sim._hull.ref
        rel = pos[:, :2] - ref[:2]
        min_image_inplace(rel[:, 0], self.length)
        min_image_inplace(rel[:, 1], self.width)
        # the waterline lies in the circle of radius reach about the reference point: a
        # floe whose disk is clear of that circle (by a metre more) is clear of the hull,
        # so the exact distance is taken only for the few near it (the same answers)
        reach = float(np.sqrt(np.max(np.sum((poly - ref[:2]) ** 2, axis=1))))
        need = rad + HULL_CLEARANCE
        ok = np.hypot(rel[:, 0], rel[:, 1]) > reach + need + 1.0
        near = np.flatnonzero(~ok)
        if near.size:
            ok[near] = polygon_distance(rel[near] + ref[:2], poly) >= need[near]
        return ok

    def initial(self, sim: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The window's first ice: the tile floes inside it, clear of the hull.

        Returns:
            (positions (n, 3) [m], velocities (n, 3) [m/s], classes (n,) int64).
        """
        _, lo, hi = self._window(sim, 0.0)
        return self._first_ice(sim, *self._fresh(lo, hi))

    def update(self, sim: Any) -> tuple[np.ndarray, NewFloes | None]:
        """The floes to keep (bool (n,) over internal rows) and the fresh floes to add."""
        d = self.drift(sim._current, sim._prm.dt)
        a, lo, hi = self._window(sim, float(d[0]))
        L = self.length
        g = 0.5 * self.tiles.seam_band
        pos, r = sim._floes.pos, sim._props.outer_radius
        xw = a + np.mod(pos[:, 0] - a, L)
        keep = (xw - r >= a + g) & (xw + r <= a + L - g)
        self.dropped += int(keep.size - keep.sum())
        if self.covered is None:  # explicit floes: they are the window's ice so far
            self.covered = (lo, hi)
            self._pending_span = None
            return keep, None
        xy, cls, rad = self._fresh(lo, hi)
        return keep, self._admit(sim, keep, xy, cls, rad, d)

    # ------------------------------------------------------------------ state
    def state(self) -> dict[str, Any]:
        """What the next updates depend on (the tiles are a function of the seed)."""
        return {
            "base": self.base.copy(),
            "steps": self.steps,
            "covered": self.covered,
            "counts": (self.inserted, self.dropped, self.skipped),
        }

    def restore(self, state: dict[str, Any]) -> None:
        """Continue from :meth:`state` output."""
        self.base = np.array(state["base"], dtype=np.float64)
        self.steps = int(state["steps"])
        c = state["covered"]
        self.covered = None if c is None else (float(c[0]), float(c[1]))
        self._pending_span = None
        self.inserted, self.dropped, self.skipped = (int(v) for v in state["counts"])

    # ------------------------------------------------------------------ fresh floes
    def _first_ice(
        self, sim: Any, xy: np.ndarray, cls: np.ndarray, rad: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The fresh floes at ice-frame ``xy`` (k, 2) [m] clear of the hull, drifting.

        Args:
            sim: the simulation.
            xy: (k, 2) ice-frame positions [m]; cls: (k,) classes; rad: (k,) outer radii [m].

        Returns:
            (positions (n, 3) [m], velocities (n, 3) [m/s], classes (n,) int64).
        """
        new = self._place(xy, cls, np.zeros(2), np.array(self.scenario.water.current))
        ok = self._clear_of_hull(sim, new.pos, rad)
        self.inserted += int(ok.sum())
        return new.pos[ok], new.vel[ok], new.cls[ok]

    def _admit(
        self,
        sim: Any,
        keep: np.ndarray,
        xy: np.ndarray,
        cls: np.ndarray,
        rad: np.ndarray,
        d: np.ndarray,
    ) -> NewFloes | None:
        """The fresh floes clear of the hull and of the kept floes (None: none, or none clear).

        Args:
            sim: the simulation.
            keep: (n,) bool over internal rows, the floes kept.
            xy: (k, 2) ice-frame positions [m]; cls: (k,) classes; rad: (k,) outer radii [m].
            d: (2,) the ice frame's drift [m].
        """
        if xy.shape[0] == 0:
            return None
        new = self._place(xy, cls, d, sim._current)
        ok = self._clear_of_hull(sim, new.pos, rad)
        ok &= clear_of_floes(sim, keep, new.pos, rad)
        self.skipped += int(ok.size - ok.sum())
        self.inserted += int(ok.sum())
        if not np.any(ok):
            return None
        return NewFloes(new.pos[ok], new.quat[ok], new.vel[ok], new.omega[ok], new.cls[ok])
