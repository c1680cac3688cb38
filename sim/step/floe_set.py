"""Floes added to and removed from a running simulation, between steps (Python side).

:meth:`sim.Simulation.remove_floes` and :meth:`sim.Simulation.add_floes` call
:func:`replace_floes`: the kept floes' rows stay in their internal order (new floes go
after them), the per-floe arrays and buffers are rebuilt for the new count, the contact
histories of removed floes are dropped and the others relabelled (a monotone relabelling
keeps every pair's ``i < j`` and the (i, j) order), and the neighbour and floe-hull lists
are marked for a rebuild at the next step. Deterministic: the same calls give bitwise the
same runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..contact.broadphase import neighbour_grid
from .state import FloeProps, Floes


class NewFloes:
    """Rows of floes to append, checked, in the world frame.

    Attributes:
        pos: (m, 3) centres [m]; quat: (m, 4) unit quaternions (w, x, y, z) body -> world;
        vel: (m, 3) [m/s]; omega: (m, 3) world [rad/s]; cls: (m,) int64 floe classes.
    """

    def __init__(
        self,
        pos: np.ndarray,
        quat: np.ndarray,
        vel: np.ndarray,
        omega: np.ndarray,
        cls: np.ndarray,
    ) -> None:
        self.pos, self.quat, self.vel, self.omega, self.cls = pos, quat, vel, omega, cls

    @property
    def n(self) -> int:
        """Number of floes m."""
        return int(self.pos.shape[0])


def _class_table(sim: Any) -> FloeProps:
    """The per-floe constants of one floe of each class, in class order (fresh inflow).

    Computed once by the driver's own :meth:`_set_floe_props` (every class is present with
    fresh inflow, so a floe's kind is its class).
    """
    table = getattr(sim, "_class_props", None)
    if table is None:
        props = sim._props
        core, dil = sim.scenario.ice.class_radii()
        sim._set_floe_props(np.arange(core.size, dtype=np.int64), core, dil, core + dil)
        table = sim._props
        sim._props = props
        sim._class_props = table
    return table


def _grid(sim: Any) -> Any:
    """The neighbour list's grid for the floes now (:func:`neighbour_grid`).

    Its cost model sees only the radii's multiset: with fresh inflow (every radius a class's)
    the class counts, so the grid is kept per count.
    """
    dom, p = sim.scenario.domain, sim._prm
    r = sim._props.outer_radius
    if dom.ice_inflow != "fresh":
        return neighbour_grid(r, p.max_outer_radius, dom.length, dom.width, p.skin)
    k = sim.scenario.ice.class_radii()[0].size
    key = tuple(np.bincount(sim._props.kind, minlength=k).tolist())
    cache = getattr(sim, "_grid_cache", None)
    if cache is None:
        cache = sim._grid_cache = {}
    g = cache.get(key)
    if g is None:
        g = neighbour_grid(r, p.max_outer_radius, dom.length, dom.width, p.skin)
        if len(cache) > 256:
            cache.clear()
        cache[key] = g
    return g


def replace_floes(sim: Any, keep: np.ndarray, new: NewFloes | None) -> None:
    """Keep the internal rows ``keep`` (bool (n,)) of ``sim``'s floes and append ``new``.

    Public order: the kept floes keep their relative order, the new ones follow.
    """
    f, props, b = sim._floes, sim._props, sim._buf
    n_old = f.pos.shape[0]
    kept = np.flatnonzero(keep)
    m = 0 if new is None else new.n
    n = kept.size + m
    # internal row relabelling: old row -> new row (-1: removed)
    label = np.full(n_old, -1, np.int64)
    label[kept] = np.arange(kept.size)
    dom = sim.scenario.domain

    def cat(a: np.ndarray, extra: np.ndarray | None) -> np.ndarray:
        out = a[kept]
        if extra is not None and extra.shape[0]:
            out = np.concatenate([out, extra])
        return np.ascontiguousarray(out)

    if new is not None:
        pos = new.pos.copy()
        pos[:, 0] %= dom.length
        pos[:, 1] %= dom.width
        extra = (pos, new.quat, new.vel, new.omega)
    else:
        extra = (None, None, None, None)
    sim._floes = Floes(*(cat(a, e) for a, e in zip(f, extra, strict=True)))
    if dom.ice_inflow == "fresh":
        # every class is present (its hydro table stacked): the kept rows' constants and
        # the new floes' class rows, as _set_floe_props would compute them
        table = _class_table(sim)
        nk = None if new is None else new.cls
        rows = (cat(a, None if nk is None else t[nk]) for a, t in zip(props, table, strict=True))
        sim._props = FloeProps(*rows)
    else:
        cls = sim._class_of_kind[props.kind][kept]
        if new is not None:
            cls = np.concatenate([cls, new.cls])
        core, dil = sim.scenario.ice.class_radii()
        sim._set_floe_props(cls.astype(np.int64), core, dil, core + dil)
    # public order: kept floes by their old public rank, then the new
    ids = None  # the identity stays the identity (kept rows in order, new ones after)
    if sim._ids is not None:
        old_pub = sim._ids[kept]
        rank = np.argsort(np.argsort(old_pub, kind="stable"), kind="stable")
        ids = np.concatenate([rank, kept.size + np.arange(m)]).astype(np.int64)
    sim._ids = ids
    # run-unique floe ids: the kept floes keep theirs, the new ones take the next
    sim._uid = np.concatenate([sim._uid[kept], sim._next_uid + np.arange(m, dtype=np.int64)])
    sim._next_uid += m
    sim._rank = None
    if ids is not None:
        sim._rank = np.empty(n, np.int64)
        sim._rank[ids] = np.arange(n)
    # the step's scalars and buffers for the new count
    nlg = _grid(sim)
    sim._prm = sim._prm._replace(
        ke_max=float(sim.scenario.solver.max_kinetic_energy_per_floe * max(n, 1)),
        nl_split=nlg.r_split,
        nlx=nlg.ncx,
        nly=nlg.ncy,
        nbx=nlg.mcx,
        nby=nlg.mcy,
    )
    cap = b.pair_i.shape[0]
    nb = sim._make_buffers(
        n, cap, max(nlg.n_entries, 1), sim._hull.world_c.shape[0], b.hc_force.shape[0]
    )
    k = int(b.n_prev[0])
    ci, cj = label[b.prev_i[:k]], label[b.prev_j[:k]]
    live = (ci >= 0) & (cj >= 0)
    kk = int(live.sum())
    nb.prev_i[:kk] = ci[live]
    nb.prev_j[:kk] = cj[live]
    nb.prev_ft[:kk] = b.prev_ft[:k][live]
    nb.n_prev[0] = kk
    nb.hull_ft[: kept.size] = b.hull_ft[kept]
    h = int(b.n_hull_prev[0])
    hp = label[b.hull_prev[:h]]
    hp = hp[hp >= 0]
    nb.hull_prev[: hp.size] = hp
    nb.n_hull_prev[0] = hp.size
    sim._buf = nb._replace(hp_floes=np.zeros_like(b.hp_floes))
    sim._buf.nl_info[0] = 0  # rows changed: rebuild the neighbour list
    sim._buf.hp_info[0] = 0  # and the floe-hull list
    sim._ensure_cells()
