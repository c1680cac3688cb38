"""An endless ice field: tiles of floes, a deterministic function of the seed and of position.

The ocean is cut along world x into tiles ``[i L_t, (i + 1) L_t)`` (``L_t`` =
:attr:`TileParams.length`), each as wide as the DEM's domain (periodic in y). Tile i's floes
are drawn by the existing generators (:func:`sim.ice.icefield.generate_ice_field` for
floes of one size, :func:`sim.ice.floe_distribution.draw_floes` and
:func:`~sim.ice.floe_distribution.pack_floes` for a size distribution with its thickness
classes and bands) from the generator seeded by ``numpy.random.SeedSequence([seed,
zigzag(i), 0])``: the same seed gives the same ice at the same place, and a tile is the same
whether drawn before or after its neighbours.

No floe straddles a tile edge: the tile is drawn in its own periodic box ``L_t x W`` around an
excluded strip at its lower-x edge (``edge_gap`` wide, and a lead's width more when the tile
holds one), so every floe's disk stays at least ``edge_gap / 2`` inside the tile and two
floes on either side of a tile edge are at least ``edge_gap`` apart.

Tile-level features (:class:`TileParams`):

- **leads**: with probability ``lead_probability`` a tile opens with an open-water channel
  across the full width at its lower-x edge, of a width drawn uniformly in ``lead_width``;
  the rest of the tile holds the ice's concentration.
- **dense bands**: with probability ``band_probability`` a tile is a dense band, at
  ``band_concentration`` instead of the ice's concentration. Floes of one size are capped
  at the densest lattice the tile holds (about 0.76 for 5 m floes in a 50 m x 70 m tile).
  A distribution's own sinusoidal bands (``FloeDistribution.band_spacing``) run in each
  tile's local x; they are continuous across tiles when ``L_t`` is a whole multiple of the
  band spacing.

Frame: world x, y horizontal [m], the tile's floes in ``[i L_t, (i + 1) L_t) x [0, W)``.

**The plane's tiles** (:func:`tile_floes_xy`, for the window that follows the ship in x and
y, ``DomainParams(window="follow_xy")``): squares ``[i L_t, (i + 1) L_t) x [j L_t, (j + 1)
L_t)`` indexed (i, j), drawn by the same generators in their own periodic ``L_t x L_t`` box
around an excluded cross at the lower-x and lower-y edges (so every disk stays ``edge_gap /
2`` inside its tile on all four sides), from ``SeedSequence([seed, zigzag(i), zigzag(j),
1])``; a lead runs along y at the tile's lower-x edge, a dense band fills the tile.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..checks import integer, positive
from ..params import IceParams, Scenario, TileParams
from ..polygon import polygon_area
from .floe_distribution import draw_floes, pack_floes
from .icefield import generate_ice_field, max_concentration

__all__ = ["TileFloes", "TileParams", "tile_floes", "tile_floes_xy", "tile_rng", "tile_rng_xy"]

_Y_PAD = 1.0  # [m] the excluded strip reaches past the box's y edges (periodic images)


class TileFloes(NamedTuple):
    """The floes of one tile.

    Attributes:
        xy: (n, 2) floe centres, world x, y [m], x in the tile, y in [0, W).
        classes: (n,) int64 floe class (``IceParams.class_radii`` order; 0 for one size).
        outer_radius: (n,) plan-view outer radius R + r of each floe [m].
        tile_index: the tile's index i (x in ``[i L_t, (i + 1) L_t)``), or (i, j) for a
            tile of the plane (:func:`tile_floes_xy`).
        lead: (x_start, x_end) world x of the tile's lead [m], or None.
        dense: whether the tile is a dense band.
    """

    xy: np.ndarray
    classes: np.ndarray
    outer_radius: np.ndarray
    tile_index: int
    lead: tuple[float, float] | None
    dense: bool


def _zigzag(i: int) -> int:
    """A non-negative integer for any integer (0, -1, 1, -2, ... -> 0, 1, 2, 3, ...)."""
    return 2 * i if i >= 0 else -2 * i - 1


def tile_rng(seed: int, tile_index: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The two generators of a tile: its features (lead, band) and its floes.

    Args:
        seed: the field's seed, >= 0.
        tile_index: the tile's index i along x (any integer).

    Returns:
        (features, floes) generators from ``SeedSequence([seed, zigzag(i), 0]).spawn(2)``.
    """
    ss = np.random.SeedSequence([integer("seed", seed, 0), _zigzag(int(tile_index)), 0])
    a, b = ss.spawn(2)
    return np.random.default_rng(a), np.random.default_rng(b)


def tile_floes(
    ice: Scenario | IceParams,
    seed: int,
    tile_index: int,
    *,
    width: float | None = None,
    tiles: TileParams | None = None,
) -> TileFloes:
    """The floes of tile ``tile_index`` of the endless field of ``seed``.

    A pure function of its arguments: the same tile whenever, and in whatever order, it is
    drawn.

    Args:
        ice: the scenario (its ice, its domain's width and tiles) or its ``IceParams``.
        seed: the field's seed, >= 0.
        tile_index: the tile's index i along x (any integer): x in ``[i L_t, (i + 1) L_t)``.
        width: the tile's width W [m] (the domain's); default the scenario's.
        tiles: the tiles' parameters; default the scenario's (``domain.tile_params``), or
            the defaults for ``IceParams``.

    Returns:
        the tile's :class:`TileFloes`, every pair (minimum image in y) and every floe and
        tile edge at least ``edge_gap / 2`` apart.

    Raises:
        ValueError: a bad argument (named), or ``width`` missing with ``IceParams``; a tile
            shorter than 2 largest floe diameters.
    """
    ice, width, tiles, cls_outer = _resolve(ice, width, tiles, need_width=True)
    i = int(tile_index)
    lt = tiles.length
    feat, rng = tile_rng(seed, i)
    lead_w, dense, conc = _features(feat, tiles, ice.concentration)
    g = 0.5 * tiles.edge_gap
    x_hi = lead_w + g
    # the excluded strip x in [-g, lead_w + g] over the full width; its periodic image at
    # x = L_t keeps floes off the tile's upper edge too
    strip = np.array([[-g, -_Y_PAD], [x_hi, -_Y_PAD], [x_hi, width + _Y_PAD], [-g, width + _Y_PAD]])
    ice_area = conc * (lt - lead_w - 2.0 * g) * width
    xy, cls = _draw(rng, ice, cls_outer, lt, width, strip, ice_area)
    xy[:, 0] += i * lt
    out = TileFloes(
        xy=xy,
        classes=cls,
        outer_radius=cls_outer[cls].copy(),
        tile_index=i,
        lead=(i * lt, i * lt + lead_w) if lead_w > 0.0 else None,
        dense=dense,
    )
    # features of bounded extent (sim.ice.tile_features.FeatureTiles) refine the plain tile
    refine = getattr(tiles, "refine", None)
    return out if refine is None else refine(out, ice, seed, width)


def _resolve(
    ice: Scenario | IceParams,
    width: float | None,
    tiles: TileParams | None,
    *,
    need_width: bool,
) -> tuple[IceParams, float, TileParams, np.ndarray]:
    """The checked ice, width (0 when not needed), tiles and (k,) class outer radii [m]."""
    if isinstance(ice, Scenario):
        sc = ice
        ice = sc.ice
        width = sc.domain.width if width is None else width
        tiles = sc.domain.tile_params if tiles is None else tiles
    elif not isinstance(ice, IceParams):
        raise ValueError(f"ice must be a sim.Scenario or sim.IceParams, got {ice!r}")
    if need_width:
        if width is None:
            raise ValueError("width must be given with IceParams (the domain's width [m])")
        width = positive("width", width, numpy_scalars=True)
    tiles = TileParams() if tiles is None else tiles
    if not isinstance(tiles, TileParams):
        raise ValueError(f"tiles must be a sim.TileParams or None, got {tiles!r}")
    lt = tiles.length
    core, dil = ice.class_radii()
    cls_outer = core + dil
    if lt < 4.0 * float(cls_outer.max()):
        raise ValueError(
            f"tiles.length must be >= 2 largest floe diameters ({4 * cls_outer.max():.3g} m), "
            f"got {lt} m"
        )
    return ice, float(width or 0.0), tiles, cls_outer


def _features(
    feat: np.random.Generator, tiles: TileParams, concentration: float
) -> tuple[float, bool, float]:
    """(lead width [m] (0: none), dense, concentration) of a tile, from its own generator.

    Features first, from their own generator: a lead's and a band's draws never shift the
    floes' stream.
    """
    has_lead = bool(feat.uniform() < tiles.lead_probability)
    lead_w = float(feat.uniform(*tiles.lead_width)) if has_lead else 0.0
    dense = bool(feat.uniform() < tiles.band_probability)
    return lead_w, dense, tiles.band_concentration if dense else concentration


#: Redraws of a size-distribution tile that does not pack, and the ice area's factor per
#: redraw: at most 6, to 0.95^6 = 0.74 of the target area (the packer separates floes of
#: 5-25 m to ~0.6-0.7 of a 200 m tile with a lead, not always to the preset's 0.65).
REDRAWS = 6
REDRAW_FACTOR = 0.95


def _draw(
    rng: np.random.Generator,
    ice: IceParams,
    cls_outer: np.ndarray,
    lx: float,
    ly: float,
    strip: np.ndarray,
    ice_area: float,
) -> tuple[np.ndarray, np.ndarray]:
    """A tile's floes in its periodic box ``lx x ly`` [m] around the excluded ``strip``.

    Args:
        rng: the tile's floe generator.
        ice: the ice (one size, or a distribution).
        cls_outer: (k,) outer radius of each class [m].
        lx, ly: the box [m].
        strip: (m, 2) counter-clockwise polygon kept free (its periodic images too) [m].
        ice_area: the floes' plan area to aim at [m^2]; a size distribution's draw that
            does not pack is drawn again with ``REDRAW_FACTOR`` times less, up to
            ``REDRAWS`` times.

    Returns:
        (xy (n, 2) in the box [m], classes (n,) int64).
    """
    dist = ice.distribution
    if dist is None:
        r = float(cls_outer[0])
        n = int(round(ice_area / (math.pi * r * r)))
        try:  # refused before it draws from rng when n is above the lattice's maximum
            xy = generate_ice_field(rng, lx, ly, r, n_floes=n, exclude=strip)
        except ValueError:
            # at most as tight as the tile's lattice allows (a small tile, a dense band)
            c_max = max_concentration(lx, ly, r, exclude=strip)
            open_area = lx * ly - polygon_area(strip)
            cap = int(math.floor(c_max * open_area / (math.pi * r * r) + 1e-9))
            if cap >= n:
                raise
            xy = generate_ice_field(rng, lx, ly, r, n_floes=cap, exclude=strip)
        cls = np.zeros(xy.shape[0], dtype=np.int64)
    else:
        # a draw the packer cannot separate round the tile's strip (a dense draw of large
        # floes beside a lead) is drawn again from the same generator with less ice: still
        # a pure function of (seed, tile); a tile that packs at the first draw is unchanged
        for k in range(REDRAWS + 1):
            _, _, cls = draw_floes(rng, dist, ice_area * REDRAW_FACTOR**k)
            try:
                xy = pack_floes(rng, lx, ly, cls_outer[cls], dist, strip)
                break
            except ValueError:
                if k == REDRAWS:
                    raise
    return np.ascontiguousarray(xy, dtype=np.float64), cls


def tile_rng_xy(seed: int, i: int, j: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The two generators of tile (i, j) of the plane: its features and its floes.

    Args:
        seed: the field's seed, >= 0.
        i, j: the tile's indices along x and y (any integers).

    Returns:
        (features, floes) generators from ``SeedSequence([seed, zigzag(i), zigzag(j),
        1]).spawn(2)`` (never a strip tile's: their entropy has 3 words).
    """
    ss = np.random.SeedSequence([integer("seed", seed, 0), _zigzag(int(i)), _zigzag(int(j)), 1])
    a, b = ss.spawn(2)
    return np.random.default_rng(a), np.random.default_rng(b)


def tile_floes_xy(
    ice: Scenario | IceParams,
    seed: int,
    i: int,
    j: int,
    *,
    tiles: TileParams | None = None,
) -> TileFloes:
    """The floes of tile (i, j) of the endless field of ``seed`` over the plane.

    The tile is the square ``[i L_t, (i + 1) L_t) x [j L_t, (j + 1) L_t)`` (``L_t`` =
    ``tiles.length``), drawn in its own periodic box around an excluded cross at its
    lower-x and lower-y edges (``edge_gap`` wide, and a lead's width more along x when the
    tile holds one): every floe's disk stays ``edge_gap / 2`` inside the tile on all four
    sides. A lead is an open-water channel along y at the tile's lower-x edge. A pure
    function of its arguments: the same tile whenever, and in whatever order, it is drawn.

    Args:
        ice: the scenario (its ice and its domain's tiles) or its ``IceParams``.
        seed: the field's seed, >= 0.
        i, j: the tile's indices along x and y (any integers).
        tiles: the tiles' parameters; default the scenario's (``domain.tile_params``), or
            the defaults for ``IceParams``.

    Returns:
        the tile's :class:`TileFloes` (``tile_index`` = (i, j)): world x, y in the tile.

    Raises:
        ValueError: a bad argument (named); a tile shorter than 2 largest floe diameters.
    """
    ice, _, tiles, cls_outer = _resolve(ice, None, tiles, need_width=False)
    i, j = int(i), int(j)
    lt = tiles.length
    feat, rng = tile_rng_xy(seed, i, j)
    lead_w, dense, conc = _features(feat, tiles, ice.concentration)
    g = 0.5 * tiles.edge_gap
    h = lead_w + g
    # excluded: x in [-g, h] over all y and y in [-g, g] over all x. The lattice checks every
    # periodic image itself, so an L just past the box does (its cost grows with the
    # polygon's edges and bounding box); the packing takes each disk's image about the
    # polygon's vertex mean, so there a cross centred on the corner, a tile each way
    if ice.distribution is None:
        e = lt + _Y_PAD
        strip = np.array([[-g, -g], [e, -g], [e, g], [h, g], [h, e], [-g, e]])
    else:
        strip = np.array(
            [[-g, -lt], [h, -lt], [h, -g], [lt, -g], [lt, g], [h, g],
             [h, lt], [-g, lt], [-g, g], [-lt, g], [-lt, -g], [-g, -g]]
        )  # fmt: skip
    ice_area = conc * (lt - lead_w - 2.0 * g) * (lt - 2.0 * g)
    xy, cls = _draw(rng, ice, cls_outer, lt, lt, strip, ice_area)
    xy[:, 0] += i * lt
    xy[:, 1] += j * lt
    return TileFloes(
        xy=xy,
        classes=cls,
        outer_radius=cls_outer[cls].copy(),
        tile_index=(i, j),  # type: ignore[arg-type]
        lead=(i * lt, i * lt + lead_w) if lead_w > 0.0 else None,
        dense=dense,
    )
