"""Heterogeneous pack ice: a floe size distribution, thickness classes and concentration bands.

Observed pack ice holds floes of many sizes: the number of floes larger than ``D`` falls as a
power law, ``N(>D) ∝ D^-alpha`` with ``alpha`` near 2 (Rothrock & Thorndike 1984, J. Geophys.
Res. 89(C4); Toyota et al. 2006, Geophys. Res. Lett. 33), and the ice gathers in dense bands
separated by leads. This module draws such a field for the DEM: each floe a dilated disk of
diameter ``D`` (the outer diameter, ``2 (R + r)``) and thickness ``H = 2 r``.

Sizes come in classes (a hydrodynamic table is built once per (diameter, thickness) pair, so
the number of distinct floes must stay small): the range ``[d_min, d_max]`` is cut into
``size_classes`` bins of equal ratio; a floe's bin is drawn with the bin's probability under the
truncated power law, and its diameter is the bin's area-weighted representative
``D_k = sqrt(E[D^2 | bin])``, so the expected ice area is that of the continuous law.

Frame: world x, y horizontal [m], the periodic domain ``[0, L) x [0, W)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..checks import positive, real_in
from ..params import FloeDistribution
from .icefield import polygon_distance

__all__ = ["FloeDistribution", "draw_floes", "pack_floes"]


def draw_floes(
    rng: np.random.Generator, dist: FloeDistribution, ice_area: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Draw floes until their plan area reaches ``ice_area``.

    Floes are drawn one at a time (class, then thickness); the count is the one whose total
    area is nearest ``ice_area``. Returned largest first.

    Args:
        rng: random generator (the same seed gives the same floes).
        dist: the distribution.
        ice_area: target total plan area [m^2], >= 0.

    Returns:
        (diameters (n,) [m], thicknesses (n,) [m], class index (n,) int: the row of the
        (size class, thickness class) pair, ``size * n_thicknesses + thickness``).
    """
    ice_area = real_in("ice_area", ice_area, 0.0, numpy_scalars=True)
    p = dist.class_probabilities
    dk = dist.class_diameters
    nt = len(dist.thicknesses)
    # enough draws for the target in one block (a 20 % margin plus 5 sd), then trim
    m = ice_area / dist.mean_floe_area()
    n_draw = int(math.ceil(1.2 * m + 5.0 * math.sqrt(m + 1.0))) + 8
    size = rng.choice(dist.size_classes, size=n_draw, p=p)
    thick = rng.choice(nt, size=n_draw, p=dist.weights)
    area = np.cumsum(math.pi / 4.0 * dk[size] ** 2)
    n = int(np.searchsorted(area, ice_area))  # area[n - 1] < ice_area <= area[n]
    if n < n_draw and (n == 0 or area[n] - ice_area < ice_area - area[n - 1]):
        n += 1  # n + 1 floes come nearer the target than n
    size, thick = size[:n], thick[:n]
    order = np.lexsort((np.arange(n), -dk[size]))  # largest first, stable
    size, thick = size[order], thick[order]
    h = np.array(dist.thicknesses, dtype=float)
    return dk[size].copy(), h[thick].copy(), (size * nt + thick).astype(np.int64)


@njit(cache=True)
def _cell_span(x, r, s, nc):
    """First cell and number of cells (<= nc) of the interval [x - r, x + r] on a ring."""
    lo = int(math.floor((x - r) / s))
    hi = int(math.floor((x + r) / s))
    return lo, min(hi - lo + 1, nc)


@njit(cache=True)
def _separate(xy, rad, length, width, ncx, ncy, sweeps):
    """Push overlapping disks apart (periodic, minimum image); 0 when none was moved.

    Each disk is listed in every cell of an ``ncx x ncy`` grid that its bounding square
    touches, so two overlapping disks share a cell (the cell of a common point) whatever
    their sizes: the work per sweep grows with the number of disks, not with the largest
    disk's area (a grid sized by the largest floe would multiply the pairs). Gauss-Seidel
    over the cells' pairs: each overlapping pair moves apart along its centre line, the
    larger disk by the smaller share (``r_j^2 / (r_i^2 + r_j^2)`` for disk i). Returns the
    largest overlap of the last sweep [m], or 0 when that sweep moved no disk (then every
    pair is apart).
    """
    n = xy.shape[0]
    sx, sy = length / ncx, width / ncy
    nc = ncx * ncy
    start = np.zeros(nc + 1, np.int64)
    worst = 0.0
    moved = 0
    for _ in range(sweeps):
        worst = 0.0
        moved = 0
        start[:] = 0
        for i in range(n):  # count, then fill (CSR lists of the cells)
            x0, kx = _cell_span(xy[i, 0], rad[i], sx, ncx)
            y0, ky = _cell_span(xy[i, 1], rad[i], sy, ncy)
            for a in range(ky):
                for b in range(kx):
                    start[((y0 + a) % ncy) * ncx + (x0 + b) % ncx + 1] += 1
        for c in range(nc):
            start[c + 1] += start[c]
        items = np.empty(start[nc], np.int64)
        fill = start[:nc].copy()
        for i in range(n):
            x0, kx = _cell_span(xy[i, 0], rad[i], sx, ncx)
            y0, ky = _cell_span(xy[i, 1], rad[i], sy, ncy)
            for a in range(ky):
                for b in range(kx):
                    c = ((y0 + a) % ncy) * ncx + (x0 + b) % ncx
                    items[fill[c]] = i
                    fill[c] += 1
        for c in range(nc):
            for p in range(start[c], start[c + 1]):
                i = items[p]
                for q in range(p + 1, start[c + 1]):
                    j = items[q]
                    if j == i:
                        continue
                    dx = xy[j, 0] - xy[i, 0]
                    dy = xy[j, 1] - xy[i, 1]
                    dx -= length * math.floor(dx / length + 0.5)
                    dy -= width * math.floor(dy / width + 0.5)
                    d = math.sqrt(dx * dx + dy * dy)
                    contact = rad[i] + rad[j]
                    # hysteresis: pairs nearer than (1 + 1e-9) contact move apart to
                    # (1 + 1e-6) contact, so round-off cannot leave a touching pair
                    if d < contact * (1.0 + 1e-9):
                        gap = contact * (1.0 + 1e-6) - d
                        worst = max(worst, contact - d)
                        moved += 1
                        if d < 1e-12:  # coincident: split along x
                            dx, dy, d = 1.0, 0.0, 1.0
                        ai, aj = rad[i] * rad[i], rad[j] * rad[j]
                        si = aj / (ai + aj) * gap
                        sj = ai / (ai + aj) * gap
                        xy[i, 0] = (xy[i, 0] - si * dx / d) % length
                        xy[i, 1] = (xy[i, 1] - si * dy / d) % width
                        xy[j, 0] = (xy[j, 0] + sj * dx / d) % length
                        xy[j, 1] = (xy[j, 1] + sj * dy / d) % width
        if moved == 0:
            break
    return worst if moved else 0.0


def _band_weight(xy: np.ndarray, dist: FloeDistribution) -> np.ndarray:
    """Relative local concentration ``1 + b sin(2 pi s / spacing)`` at points (n, 2) [-]."""
    if dist.band_spacing <= 0.0 or dist.band_contrast == 0.0:
        return np.ones(xy.shape[0])
    c, s = math.cos(dist.band_direction), math.sin(dist.band_direction)
    along = xy[:, 0] * c + xy[:, 1] * s
    return 1.0 + dist.band_contrast * np.sin(2.0 * math.pi * along / dist.band_spacing)


def _push_out(
    xy: np.ndarray,
    rad: np.ndarray,
    poly: np.ndarray,
    margin: float,
    length: float,
    width: float,
) -> float:
    """Move disks that reach into the polygon grown by ``margin`` out of it; the intrusion.

    A disk closer than its radius + margin moves along the distance gradient (central
    differences) to radius + margin + 1 cm: the extra clearance lets the pair sweeps nudge
    it back a little without a new intrusion, so the two projections do not cycle. Periodic
    images: the disk's minimum image about the polygon's centre. Returns the largest
    intrusion [m] (0: none).
    """
    centre = poly.mean(axis=0)
    rel = xy - centre
    rel[:, 0] -= length * np.floor(rel[:, 0] / length + 0.5)
    rel[:, 1] -= width * np.floor(rel[:, 1] / width + 0.5)
    p = rel + centre
    reach = np.max(np.abs(poly - centre), axis=0) + rad.max() + margin
    near = np.flatnonzero(np.all(np.abs(rel) <= reach, axis=1))
    if near.size == 0:
        return 0.0
    q = p[near]
    d = polygon_distance(q, poly)
    need = rad[near] + margin + 0.01 - d
    bad = d < (rad[near] + margin) * (1.0 + 1e-9)
    if not np.any(bad):
        return 0.0
    q, need, idx = q[bad], need[bad], near[bad]
    h = 1e-4
    gx = (polygon_distance(q + (h, 0.0), poly) - polygon_distance(q - (h, 0.0), poly)) / (2 * h)
    gy = (polygon_distance(q + (0.0, h), poly) - polygon_distance(q - (0.0, h), poly)) / (2 * h)
    g = np.hypot(gx, gy)
    g = np.where(g > 1e-9, g, 1.0)
    xy[idx, 0] = (xy[idx, 0] + need * gx / g) % length
    xy[idx, 1] = (xy[idx, 1] + need * gy / g) % width
    return float(need.max() - 0.01)


def pack_floes(
    rng: np.random.Generator,
    length: float,
    width: float,
    radii: np.ndarray,
    dist: FloeDistribution | None = None,
    exclude: np.ndarray | None = None,
    exclude_margin: float = 0.0,
    max_rounds: int = 400,
) -> np.ndarray:
    """Non-overlapping centres for disks of the given radii in the periodic domain.

    Collective rearrangement: the disks start at random positions (denser in the bands of
    ``dist``) shrunk to a quarter of the target cover, then grow in steps to full size while
    Gauss-Seidel sweeps push overlapping pairs apart (the larger disk moving less) and the
    disks reaching into ``exclude`` are moved out of it. Reaches the concentrations of dense
    pack ice (0.85 for 5-25 m floes with alpha = 2, where random sequential placement jams
    near 0.55).

    Args:
        rng: random generator (the same seed gives the same field).
        length: domain length L along x [m].
        width: domain width W along y [m].
        radii: (n,) plan-view outer radii D/2 [m], largest first.
        dist: the distribution whose bands bias the start (None: uniform).
        exclude: optional (k, 2) polygon [m] (the hull's waterline) no disk may overlap.
        exclude_margin: clearance [m] between a disk and ``exclude``.
        max_rounds: limit of relaxation rounds at full size.

    Returns:
        (n, 2) centres [m] in [0, L) x [0, W), every pair at least r_i + r_j apart (minimum
        image) and every disk at least its radius + margin outside ``exclude``.

    Raises:
        ValueError: when the disks cannot be separated (the cover is too high).
    """
    length = positive("length", length, numpy_scalars=True)
    width = positive("width", width, numpy_scalars=True)
    rad = np.ascontiguousarray(radii, dtype=float)
    n = rad.size
    if n == 0:
        return np.empty((0, 2))
    # start: uniform, thinned by the band weight (rejection), so dense bands get more disks
    b = 0.0 if dist is None else dist.band_contrast
    xy = np.empty((n, 2))
    filled = 0
    while filled < n:
        cand = rng.uniform(0.0, 1.0, (2 * (n - filled) + 16, 2)) * (length, width)
        w = np.ones(len(cand)) if dist is None else _band_weight(cand, dist)
        keep = cand[rng.uniform(0.0, 1.0 + b, len(cand)) < w]
        take = min(n - filled, len(keep))
        xy[filled : filled + take] = keep[:take]
        filled += take
    # cells of the smallest disks' diameter: a small disk in a few cells, a large in many
    cell = 2.0 * float(rad.min())
    ncx, ncy = max(1, int(length // cell)), max(1, int(width // cell))
    poly = None if exclude is None else np.asarray(exclude, dtype=float)
    cover = math.pi * float(np.sum(rad * rad)) / (length * width)
    start = min(1.0, math.sqrt(0.25 / max(cover, 1e-12)))
    for s in np.linspace(start, 1.0, 12):
        _separate(xy, rad * s, length, width, ncx, ncy, 20)
        if poly is not None:
            _push_out(xy, rad * s, poly, exclude_margin, length, width)
    for _ in range(max_rounds):
        worst = _separate(xy, rad, length, width, ncx, ncy, 10)
        intr = 0.0 if poly is None else _push_out(xy, rad, poly, exclude_margin, length, width)
        if worst == 0.0 and intr == 0.0:
            return xy
    raise ValueError(
        f"{n} floes covering {cover:.3f} of the {length} m x {width} m domain could not be "
        f"separated in {max_rounds} rounds (largest overlap {worst:.3g} m, intrusion "
        f"{intr:.3g} m): lower the concentration or widen the size range"
    )
