"""The fresh-ice window in x and y: the DEM's periodic box follows the hull over the plane.

With ``DomainParams(ice_inflow="fresh", window="follow_xy")`` the periodic box ``[0, L) x
[0, W)`` is read as the window ``[a, a + L) x [b, b + W)`` of the world, ``(a, b)`` = the
hull's reference point minus ``(L/2, W/2)``: the window follows the ship in x and y, and the
ice beyond it is the endless field of square tiles of the plane
(:func:`sim.ice.tiles.tile_floes_xy`, tile (i, j) = ``[i L_t, (i + 1) L_t) x [j L_t, (j + 1)
L_t)``), in the frame of the undisturbed ice, which drifts with the current (as the strip
window's, :mod:`sim.step.inflow`). A floe's world position is ``a + ((x - a) mod L)``, ``b +
((y - b) mod W)``; the window's seams are the lines ``x = a`` and ``y = b`` (mod L, W).

Every window update (the strip window's schedule):

1. drops the floes whose disk reaches within ``seam_band / 2`` of a seam, on any of the 4
   sides (the wake the ship leaves; contact histories go with them);
2. inserts the tile floes whose disk now lies at least ``seam_band / 2`` inside the window
   and that never did before. The windows so far cover a union of rectangles of the ice
   frame, kept as the set of tile floes ever inside one (:attr:`IceInflowXY.seen`, a bool
   mask per tile): a floe is marked when its disk first lies inside a window, whether it is
   inserted or skipped (it would overlap a floe there, disturbed ice, or the hull), so no
   floe is inserted twice and the ice met ahead is never ice the ship passed.

The unseen floes of the tiles near the window are kept in one array
(:attr:`IceInflowXY.pending`, in (tile, row) order), refreshed when the window leaves the
rectangle it was built for: an update tests only them. Insertions come in (i, j, row) order
whatever that rectangle, so a run split into calls or restored from
:meth:`sim.Simulation.get_state` is bitwise the same (the masks are in the state, the
pending array and the tiles are rebuilt from them and the seed).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..ice.tiles import TileFloes, tile_floes_xy
from ..params import Scenario
from .floe_set import NewFloes
from .inflow import IceInflow

Rect = tuple[float, float, float, float]  # (x0, x1, y0, y1) [m]


class IceInflowXY(IceInflow):
    """The 2-D window's bookkeeping: the ice frame's drift, the floes seen, the tiles.

    Args:
        scenario: the set-up (``domain.ice_inflow == "fresh"``, ``window == "follow_xy"``).
        seed: the field's seed (the tiles').
    """

    def __init__(self, scenario: Scenario, seed: int) -> None:
        super().__init__(scenario, seed)
        # per tile (i, j): which of its floes were ever inside a window
        self.seen: dict[tuple[int, int], np.ndarray] = {}
        self.started = False  # the first window's floes are marked
        self._tiles_xy: dict[tuple[int, int], TileFloes] = {}
        # the unseen floes of the tiles about _pending_rect (ice frame), (tile, row) order
        self._pending_rect: Rect | None = None
        self.pending: dict[str, np.ndarray] = {}
        self.margin = max(0.25 * self.tiles.length, 4.0 * self.r_max)

    # ------------------------------------------------------------------ frame
    def window_origin(self, sim: Any) -> tuple[float, float]:
        """World (a, b) of the window's lower corner [m]."""
        ref = sim._hull.ref
        return float(ref[0]) - 0.5 * self.length, float(ref[1]) - 0.5 * self.width

    def window_start(self, sim: Any) -> float:
        """World x of the window's lower edge a [m]."""
        return self.window_origin(sim)[0]

    def tile_xy(self, i: int, j: int) -> TileFloes:
        """Tile (i, j)'s floes (drawn once while it is near the window)."""
        t = self._tiles_xy.get((i, j))
        if t is None:
            t = tile_floes_xy(self.scenario, self.seed, i, j)
            self._tiles_xy[(i, j)] = t
        return t

    def _rect(self, sim: Any, d: np.ndarray) -> tuple[float, float, Rect]:
        """(a, b, insertion rectangle in the ice frame) for the frame's drift ``d`` (2,) [m]."""
        a, b = self.window_origin(sim)
        g = 0.5 * self.tiles.seam_band
        x0, y0 = a - float(d[0]), b - float(d[1])
        return a, b, (x0 + g, x0 + self.length - g, y0 + g, y0 + self.width - g)

    # ------------------------------------------------------------------ fill
    def _refresh(self, rect: Rect) -> None:
        """Gather the unseen floes of the tiles about ``rect`` (grown by the margin)."""
        m = self.margin
        big = (rect[0] - m, rect[1] + m, rect[2] - m, rect[3] + m)
        lt = self.tiles.length
        i0, i1 = math.floor(big[0] / lt), math.floor(big[1] / lt)
        j0, j1 = math.floor(big[2] / lt), math.floor(big[3] / lt)
        keys = [(i, j) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1)]
        # tiles the window has left are drawn again if it comes back (their masks stay)
        for k in [k for k in self._tiles_xy if k not in keys]:
            del self._tiles_xy[k]
        parts: dict[str, list[np.ndarray]] = {n: [] for n in ("xy", "cls", "rad", "tile", "row")}
        for n, (i, j) in enumerate(keys):
            t = self.tile_xy(i, j)
            seen = self.seen.get((i, j))
            rows = np.arange(t.xy.shape[0]) if seen is None else np.flatnonzero(~seen)
            parts["xy"].append(t.xy[rows])
            parts["cls"].append(t.classes[rows])
            parts["rad"].append(t.outer_radius[rows])
            parts["tile"].append(np.full(rows.size, n, np.int64))
            parts["row"].append(rows)
        self.pending = {k: np.concatenate(v) for k, v in parts.items()}
        self.pending["keys"] = np.array(keys, dtype=np.int64).reshape(-1, 2)
        self._pending_rect = big

    def _fresh(self, rect: Rect) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # type: ignore[override]
        """The tile floes newly inside the ice-frame rectangle ``rect``; marks them seen.

        Returns:
            (xy (k, 2) ice frame [m], classes (k,), outer radii (k,) [m]), (i, j, row) order.
        """
        pr = self._pending_rect
        if pr is None or rect[0] < pr[0] or rect[1] > pr[1] or rect[2] < pr[2] or rect[3] > pr[3]:
            self._refresh(rect)
        p = self.pending
        x, y, r = p["xy"][:, 0], p["xy"][:, 1], p["rad"]
        inside = (x - r >= rect[0]) & (x + r <= rect[1]) & (y - r >= rect[2]) & (y + r <= rect[3])
        if not inside.any():
            return np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0)
        tiles, rows = p["tile"][inside], p["row"][inside]
        for n in np.unique(tiles):
            i, j = (int(v) for v in p["keys"][n])
            mask = self.seen.get((i, j))
            if mask is None:
                mask = np.zeros(self.tile_xy(i, j).xy.shape[0], dtype=bool)
                self.seen[(i, j)] = mask
            mask[rows[tiles == n]] = True
        out = (p["xy"][inside], p["cls"][inside], p["rad"][inside])
        keep = ~inside
        self.pending = {k: (v if k == "keys" else v[keep]) for k, v in p.items()}
        return out

    def initial(self, sim: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The window's first ice: the tile floes inside it, clear of the hull.

        Returns:
            (positions (n, 3) [m], velocities (n, 3) [m/s], classes (n,) int64).
        """
        _, _, rect = self._rect(sim, np.zeros(2))
        xy, cls, rad = self._fresh(rect)
        self.started = True
        return self._first_ice(sim, xy, cls, rad)

    def keep_mask(self, sim: Any, a: float, b: float) -> np.ndarray:
        """(n,) bool over internal rows: the floes clear of the seam band on all 4 sides."""
        g = 0.5 * self.tiles.seam_band
        L, W = self.length, self.width
        pos, r = sim._floes.pos, sim._props.outer_radius
        xw = np.mod(pos[:, 0] - a, L)
        yw = np.mod(pos[:, 1] - b, W)
        return (xw - r >= g) & (xw + r <= L - g) & (yw - r >= g) & (yw + r <= W - g)

    def update(self, sim: Any) -> tuple[np.ndarray, NewFloes | None]:
        """The floes to keep (bool (n,) over internal rows) and the fresh floes to add."""
        d = self.drift(sim._current, sim._prm.dt)
        a, b, rect = self._rect(sim, d)
        keep = self.keep_mask(sim, a, b)
        self.dropped += int(keep.size - keep.sum())
        xy, cls, rad = self._fresh(rect)
        if not self.started:  # explicit floes: they are the window's ice so far
            self.started = True
            return keep, None
        return keep, self._admit(sim, keep, xy, cls, rad, d)

    # ------------------------------------------------------------------ state
    def state(self) -> dict[str, Any]:
        """What the next updates depend on (the tiles are a function of the seed)."""
        return {
            "base": self.base.copy(),
            "steps": self.steps,
            "seen": {k: v.copy() for k, v in sorted(self.seen.items())},
            "started": self.started,
            "counts": (self.inserted, self.dropped, self.skipped),
        }

    def restore(self, state: dict[str, Any]) -> None:
        """Continue from :meth:`state` output."""
        self.base = np.array(state["base"], dtype=np.float64)
        self.steps = int(state["steps"])
        self.seen = {
            (int(k[0]), int(k[1])): np.array(v, dtype=bool) for k, v in state["seen"].items()
        }
        self.started = bool(state["started"])
        self._pending_rect = None  # rebuilt from the masks at the next update
        self.inserted, self.dropped, self.skipped = (int(v) for v in state["counts"])
