"""Tile features of a navigation field: dense bands that can be gone around, leads to follow.

:mod:`sim.ice.tiles` draws a tile's floes with its own features: a lead across the full width
at the tile's lower-x edge and a dense band over the whole tile. Neither leaves a choice of
path: a ship crosses them whatever it steers. :class:`FeatureTiles` (a :class:`TileParams`
whose tiles :func:`sim.ice.tiles.tile_floes` hands to :meth:`FeatureTiles.refine`) adds two
features of bounded extent across the route, drawn per tile from their own generator
(``SeedSequence([seed, zigzag(i), 1])``, so the floes' stream is the plain tile's):

- **a dense band**: with probability ``patch_probability`` a rectangle of close ice,
  ``patch_length`` along x (within the tile) by ``patch_width`` across, its centre y drawn
  uniformly in ``feature_y``, at ``patch_concentration``. Its floes are those of the same
  tile drawn at that concentration (the tile's own generators, so a band is the same
  whenever it is drawn) whose centre lies in the rectangle; the tile's floes whose disk
  comes within ``r_max`` of the rectangle are removed (a ring of open water at most one
  floe radius wide, so no two floes overlap).
- **a lead along the route**: with probability ``channel_lead_probability`` an open-water
  strip along x over the whole tile, ``channel_lead_width`` wide across, its centre y drawn
  uniformly in ``feature_y``: the floes whose disk reaches into it are removed.

Removing floes and taking a subset of another non-overlapping draw keep every guarantee of
:func:`~sim.ice.tiles.tile_floes` (the edge gap, no overlap, determinism). A feature's y is
not wrapped: keep ``feature_y`` (with the features' half widths) inside [0, W).

Frame: world x, y [m], as :mod:`sim.ice.tiles`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ..checks import positive, real_in
from ..params import HEX_PACKING_LIMIT, IceParams, TileParams
from .tiles import TileFloes, _zigzag, tile_floes

__all__ = ["FeatureTiles", "TileFeatures", "tile_features"]


class TileFeatures(NamedTuple):
    """The features of one tile (world frame).

    Attributes:
        patch: (x0, x1, y0, y1) the dense band's rectangle [m], or None.
        lead: (y0, y1) the lead along the route across y [m] (over the tile's x), or None.
    """

    patch: tuple[float, float, float, float] | None
    lead: tuple[float, float] | None


def _pair(name: str, v: Any, lo: float = 0.0) -> tuple[float, float]:
    if not isinstance(v, tuple) or len(v) != 2:
        raise ValueError(f"{name} must be a (min, max) tuple [m], got {v!r}")
    a = real_in(f"{name}[0]", v[0], lo, math.inf)
    b = real_in(f"{name}[1]", v[1], a, math.inf)
    return a, b


@dataclass(frozen=True)
class FeatureTiles(TileParams):
    """Tiles with dense bands of bounded width and leads along the route (module notes).

    Attributes (besides :class:`TileParams`'):
        feature_y: (lo, hi) range of the features' centre y [m] (the route's channel).
        patch_probability: chance a tile holds a dense band, in [0, 1].
        patch_length: (min, max) the band's extent along x [m], at most the tile's length
            less 2 edge gaps.
        patch_width: (min, max) its extent across, y [m].
        patch_concentration: its concentration, in (0, 0.9069] (floes of one size are
            capped at the densest lattice the tile holds, as the plain tile's).
        channel_lead_probability: chance a tile holds a lead along the route, in [0, 1].
        channel_lead_width: (min, max) its width across, y [m].
    """

    feature_y: tuple[float, float] = (0.0, 0.0)
    patch_probability: float = 0.0
    patch_length: tuple[float, float] = (20.0, 40.0)
    patch_width: tuple[float, float] = (30.0, 60.0)
    patch_concentration: float = 0.85
    channel_lead_probability: float = 0.0
    channel_lead_width: tuple[float, float] = (10.0, 20.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        _pair("tiles.feature_y", self.feature_y, -math.inf)
        real_in("tiles.patch_probability", self.patch_probability, 0.0, 1.0)
        lo, hi = _pair("tiles.patch_length", self.patch_length)
        positive("tiles.patch_length[0]", lo)
        real_in("tiles.patch_length[1]", hi, lo, self.length - 2.0 * self.edge_gap)
        positive("tiles.patch_width[0]", _pair("tiles.patch_width", self.patch_width)[0])
        real_in(
            "tiles.patch_concentration", self.patch_concentration, 0.0, HEX_PACKING_LIMIT,
            lo_open=True,
        )  # fmt: skip
        real_in("tiles.channel_lead_probability", self.channel_lead_probability, 0.0, 1.0)
        w = _pair("tiles.channel_lead_width", self.channel_lead_width)
        positive("tiles.channel_lead_width[0]", w[0])

    def plain(self, **changes: Any) -> TileParams:
        """The plain :class:`TileParams` of these tiles (their base fields), with ``changes``."""
        base = {f.name: getattr(self, f.name) for f in dataclasses.fields(TileParams)}
        base.update(changes)
        return TileParams(**base)

    def refine(self, tile: TileFloes, ice: IceParams, seed: int, width: float) -> TileFloes:
        """Tile ``tile`` (drawn plain) with this tile's band and lead (module notes)."""
        feat = tile_features(self, seed, tile.tile_index)
        xy, cls, rad = tile.xy, tile.classes, tile.outer_radius
        keep = np.ones(xy.shape[0], dtype=bool)
        add_xy, add_cls, add_rad = np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0)
        if feat.patch is not None:
            x0, x1, y0, y1 = feat.patch
            dense = tile_floes(
                ice, seed, tile.tile_index, width=width,
                tiles=self.plain(band_probability=1.0, band_concentration=self.patch_concentration),
            )  # fmt: skip
            r_max = float(np.max(dense.outer_radius)) if dense.xy.shape[0] else 0.0
            keep &= _rect_distance(xy, x0, x1, y0, y1) >= rad + r_max + self.edge_gap
            dx, dy = dense.xy[:, 0], dense.xy[:, 1]
            inside = (dx >= x0) & (dx <= x1) & (dy >= y0) & (dy <= y1)
            add_xy, add_cls, add_rad = (
                dense.xy[inside],
                dense.classes[inside],
                dense.outer_radius[inside],
            )
        xy = np.concatenate([xy[keep], add_xy])
        cls = np.concatenate([cls[keep], add_cls])
        rad = np.concatenate([rad[keep], add_rad])
        if feat.lead is not None:
            y0, y1 = feat.lead
            clear = (xy[:, 1] + rad <= y0) | (xy[:, 1] - rad >= y1)
            xy, cls, rad = xy[clear], cls[clear], rad[clear]
        return tile._replace(
            xy=np.ascontiguousarray(xy), classes=cls.astype(np.int64), outer_radius=rad
        )


def _rect_distance(xy: np.ndarray, x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    """(n,) distance of each point (n, 2) from the rectangle [x0, x1] x [y0, y1] (0 inside)."""
    dx = np.maximum(np.maximum(x0 - xy[:, 0], xy[:, 0] - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - xy[:, 1], xy[:, 1] - y1), 0.0)
    return np.hypot(dx, dy)


def tile_features(tiles: FeatureTiles, seed: int, tile_index: int) -> TileFeatures:
    """The band and the lead of tile ``tile_index`` of the field of ``seed`` (module notes)."""
    i = int(tile_index)
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), _zigzag(i), 1]))
    lt, g = tiles.length, tiles.edge_gap
    ylo, yhi = tiles.feature_y
    # every draw always taken, in a fixed order: one feature never shifts the other's
    u_patch, u_lead = rng.uniform(), rng.uniform()
    length = rng.uniform(*tiles.patch_length)
    pw = rng.uniform(*tiles.patch_width)
    px = rng.uniform(g, lt - g - length)
    py = rng.uniform(ylo, yhi)
    lw = rng.uniform(*tiles.channel_lead_width)
    ly = rng.uniform(ylo, yhi)
    patch = None
    if u_patch < tiles.patch_probability:
        x0 = i * lt + px
        patch = (float(x0), float(x0 + length), float(py - 0.5 * pw), float(py + 0.5 * pw))
    lead = None
    if u_lead < tiles.channel_lead_probability:
        lead = (float(ly - 0.5 * lw), float(ly + 0.5 * lw))
    return TileFeatures(patch, lead)
