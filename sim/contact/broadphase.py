"""Broad phase: uniform-grid cell lists in a domain periodic in x and y, O(N).

The domain [0, L_x) x [0, L_y) is cut into n_cx x n_cy cells no smaller than the interaction
distance, so every pair within reach lies in the same or adjacent cells. Floes in a cell are
kept in increasing index order (stable counting sort), and the candidate pairs come out
sorted by (i, j): the order the contact history relies on, and deterministic.

With floes of unequal size the neighbour list uses two levels (:func:`neighbour_grid`
chooses them): cells sized for the small floes, a coarse grid for the few large ones, and
each large floe's footprint (the fine cells within its reach), so that the floes examined
per floe do not grow with the ratio of the largest to the smallest floe.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..step.state import Buffers, FloeProps, Floes, Hull, StepParams


@njit(cache=True)
def wrap_periodic(pos: np.ndarray, length: float, width: float) -> None:
    """Wrap positions (n, 3) [m] into [0, L_x) x [0, L_y) in place."""
    wrap_span(0, pos.shape[0], pos, length, width)


@njit(cache=True)
def wrap_span(lo: int, hi: int, pos: np.ndarray, length: float, width: float) -> None:
    """Wrap the positions of floes lo .. hi - 1 (see :func:`wrap_periodic`) in place."""
    for i in range(lo, hi):
        x = pos[i, 0]
        y = pos[i, 1]
        # most floes stay inside (where % is the identity): skip the float modulo there
        if not 0.0 <= x < length:
            x = x % length
            # a tiny negative input can round to exactly the period
            pos[i, 0] = x if x < length else 0.0
        if not 0.0 <= y < width:
            y = y % width
            pos[i, 1] = y if y < width else 0.0


@njit(cache=True)
def min_image(d: float, period: float) -> float:
    """Minimum-image component of a displacement d [m] in a period [m]."""
    h = 0.5 * period
    if -h <= d < h:
        return d  # the common case, without the division (the formula gives the same)
    return d - period * np.floor(d / period + 0.5)


@njit(cache=True)
def grid_shape(length: float, width: float, cell_size: float) -> tuple[int, int]:
    """Cells along x and y for a minimum cell size [m] (at least 1 each)."""
    ncx = max(1, int(np.floor(length / cell_size)))
    ncy = max(1, int(np.floor(width / cell_size)))
    return ncx, ncy


@njit(cache=True)
def footprint(x: float, reach: float, cell: float, nc: int) -> tuple[int, int]:
    """The cells along one periodic axis that the interval [x - reach, x + reach] touches.

    The interval is padded by 1e-6 cell against the round-off of a cell index. The count
    depends on ``reach``, ``cell`` and ``nc`` alone (not on x): floor(2 reach / cell) + 2,
    at most nc, so the cells a floe's footprint needs are known from its radius.

    Args:
        x: centre [m] in [0, nc cell). reach: half-width [m]. cell: cell size [m].
        nc: cells along the axis.

    Returns:
        (first cell in [0, nc), count <= nc); with count == nc the first is 0.
    """
    pad = reach + 1e-6 * cell
    k = int(np.floor(2.0 * pad / cell)) + 2
    if k >= nc:
        return 0, nc
    return int(np.floor((x - pad) / cell)) % nc, k


@njit(cache=True)
def _block_cell(x0: int, y0: int, ky: int, ncx: int, ncy: int, q: int) -> int:
    """Cell index of the q-th cell (row-major, ky a row) of a block from (x0, y0), periodic."""
    a = q // ky
    gx = x0 + a
    if gx >= ncx:
        gx -= ncx
    gy = y0 + q - a * ky
    if gy >= ncy:
        gy -= ncy
    return gx * ncy + gy


@njit(cache=True)
def level_cells(ncx: int, ncy: int, mcx: int, mcy: int) -> int:
    """Cells of the two-level layout of :func:`build_level_cells`.

    The fine grid (ncx x ncy), the coarse grid (mcx x mcy; 0 x 0 without large floes)
    and, with a coarse grid, one cover list per fine cell.
    """
    nf = ncx * ncy
    nb = mcx * mcy
    return nf + nb + (nf if nb > 0 else 0)


@njit(cache=True)
def build_level_cells(
    pos: np.ndarray,
    outer_radius: np.ndarray,
    margin: float,
    r_split: float,
    length: float,
    width: float,
    ncx: int,
    ncy: int,
    mcx: int,
    mcy: int,
    cell_of: np.ndarray,
    cell_start: np.ndarray,
    cell_floes: np.ndarray,
) -> int:
    """Counting-sort floes into the cells of a two-level grid.

    Small floes (R_o <= ``r_split``) go to the fine grid, whose cells are no smaller than
    2 r_split + margin; large floes (R_o > r_split, only when mcx mcy > 0) to the coarse
    grid (cells no smaller than 2 max R_o + margin), and each large floe is also listed in
    the cover list of every fine cell of its footprint: the cells touched by the square of
    half-width R_o + r_split + margin about its centre (:func:`footprint`). Every list is in
    increasing floe index. Cell c of the layout: c < nf = ncx ncy fine cell (cx ncy + cy);
    nf <= c < nf + mcx mcy coarse cell nf + (cx mcy + cy); then the cover list of fine cell
    c - nf - mcx mcy. With mcx mcy = 0 this is the one-level grid of :func:`build_cells`
    (``outer_radius`` is then not read).

    Args:
        pos: (n, 3) floe centres [m], already wrapped into the domain.
        outer_radius: (n,) bounding-sphere radii R + r [m].
        margin: the neighbour-list skin [m] (>= 0).
        r_split: the largest radius of a small floe [m].
        length, width: domain size [m].
        ncx, ncy: fine cells along x and y; mcx, mcy: coarse cells (0, 0: one level).
        cell_of: (n,) int64 output, each floe's cell (fine, or coarse for a large floe).
        cell_start: (level_cells(...) + 1,) int64 output, start of each cell's list in
            ``cell_floes``.
        cell_floes: (capacity,) int64 output, the floe indices of each cell's list; needs
            n plus the footprint cells of the large floes.

    Returns:
        The number of entries, or -(number needed) if ``cell_floes`` is too small (then
        nothing is written to it).
    """
    n = pos.shape[0]
    nf = ncx * ncy
    nb = mcx * mcy
    nc = level_cells(ncx, ncy, mcx, mcy)
    cover0 = nf + nb
    csx = length / ncx
    csy = width / ncy
    for c in range(nc + 1):
        cell_start[c] = 0
    for i in range(n):
        if nb > 0 and outer_radius[i] > r_split:
            cx = min(int(pos[i, 0] / length * mcx), mcx - 1)
            cy = min(int(pos[i, 1] / width * mcy), mcy - 1)
            c = nf + cx * mcy + cy
            reach = outer_radius[i] + r_split + margin
            x0, kx = footprint(pos[i, 0], reach, csx, ncx)
            y0, ky = footprint(pos[i, 1], reach, csy, ncy)
            for q in range(kx * ky):
                cell_start[cover0 + _block_cell(x0, y0, ky, ncx, ncy, q) + 1] += 1
        else:
            cx = min(int(pos[i, 0] / length * ncx), ncx - 1)
            cy = min(int(pos[i, 1] / width * ncy), ncy - 1)
            c = cx * ncy + cy
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(nc):
        cell_start[c + 1] += cell_start[c]
    total = cell_start[nc]
    if total > cell_floes.shape[0]:
        return -total
    # fill in increasing floe index
    fill = np.empty(nc, dtype=np.int64)
    for c in range(nc):
        fill[c] = cell_start[c]
    for i in range(n):
        c = cell_of[i]
        cell_floes[fill[c]] = i
        fill[c] += 1
        if c >= nf:
            reach = outer_radius[i] + r_split + margin
            x0, kx = footprint(pos[i, 0], reach, csx, ncx)
            y0, ky = footprint(pos[i, 1], reach, csy, ncy)
            for q in range(kx * ky):
                cc = cover0 + _block_cell(x0, y0, ky, ncx, ncy, q)
                cell_floes[fill[cc]] = i
                fill[cc] += 1
    return total


@njit(cache=True)
def build_cells(
    pos: np.ndarray,
    length: float,
    width: float,
    ncx: int,
    ncy: int,
    cell_of: np.ndarray,
    cell_start: np.ndarray,
    cell_floes: np.ndarray,
) -> None:
    """Counting-sort floes into the cells of a one-level grid (:func:`build_level_cells`).

    Args:
        pos: (n, 3) floe centres [m], already wrapped into the domain.
        length, width: domain size [m].
        ncx, ncy: grid cells along x and y.
        cell_of: (n,) int64 output, cell index cx * ncy + cy of each floe.
        cell_start: (ncx * ncy + 1,) int64 output, start of each cell in ``cell_floes``.
        cell_floes: (n,) int64 output, floe indices grouped by cell, increasing within a cell.
    """
    build_level_cells(
        pos, np.empty(0), 0.0, 0.0, length, width, ncx, ncy, np.int64(0), np.int64(0), cell_of,
        cell_start, cell_floes,
    )  # fmt: skip


@njit(cache=True)
def floe_pairs(
    pos: np.ndarray,
    outer_radius: np.ndarray,
    margin: float,
    r_split: float,
    length: float,
    width: float,
    ncx: int,
    ncy: int,
    mcx: int,
    mcy: int,
    cell_of: np.ndarray,
    cell_start: np.ndarray,
    cell_floes: np.ndarray,
    pair_i: np.ndarray,
    pair_j: np.ndarray,
    counts: np.ndarray,
) -> int:
    """Candidate pairs whose bounding spheres, grown by ``margin``, overlap, sorted by (i, j).

    A pair is listed when |c_i - c_j| < R_o,i + R_o,j + margin (minimum image). With a
    margin (the neighbour-list skin) the list stays a superset of the overlapping pairs
    while every floe has moved less than margin / 2 relative to a common drift, see
    :func:`displacement_bound`.

    Each floe i examines the floes j > i of: the 3 x 3 cells around its own in its grid
    (small-small pairs are within 2 r_split + margin, large-large within 2 max R_o +
    margin: one cell of the fine, resp. coarse grid); with large floes, also a small
    floe's cover list (the large floes whose footprint holds its cell) and a large floe's
    footprint in the fine grid (the small floes within R_o + r_split + margin). A
    small-large pair is thus examined once, by its lower index, and the floes examined per
    floe stay those of cells sized for the small floes however large the largest.

    Args:
        pos: (n, 3) floe centres [m] in the domain.
        outer_radius: (n,) bounding-sphere radii R + r [m].
        margin: skin added to the sum of the radii [m] (>= 0; 0: exactly the overlapping).
        r_split: the largest radius of a small floe [m]; the fine cells must be at least
            2 r_split + margin, the coarse ones 2 max R_o + margin (one level: r_split >=
            max R_o, mcx = mcy = 0).
        length, width: domain size [m].
        ncx, ncy, mcx, mcy, cell_of, cell_start, cell_floes: the grid from
            :func:`build_level_cells` (same ``r_split`` and ``margin``).
        pair_i, pair_j: (capacity,) int64 outputs.
        counts: (2,) int64 output, the work of this call: [candidate pairs examined (the
            distance tests), cell entries read (the tests and the j <= i that ends a list)].

    Returns:
        The number of pairs, or -(number needed) if the capacity was exceeded (the buffers
        then hold a truncated list and must be grown and the call repeated).
    """
    n = pos.shape[0]
    cap = pair_i.shape[0]
    nf = ncx * ncy
    nb = mcx * mcy
    cover0 = nf + nb
    csx = length / ncx
    csy = width / ncy
    local = np.empty(n, dtype=np.int64)
    count = 0
    n_tests = 0
    n_visits = 0
    for i in range(n):
        c = cell_of[i]
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = outer_radius[i]
        nloc = 0
        for part in range(2 if nb > 0 else 1):
            # a block of kx x ky cells from (x0, y0) of a grid gnx x gny at offset off
            if part == 0:  # the 3 x 3 cells around the floe's own
                off, gnx, gny = (0, ncx, ncy) if c < nf else (nf, mcx, mcy)
                cx0 = (c - off) // gny
                cy0 = c - off - cx0 * gny
                x0, kx = (0, gnx) if gnx < 3 else ((cx0 - 1) % gnx, 3)
                y0, ky = (0, gny) if gny < 3 else ((cy0 - 1) % gny, 3)
            elif c < nf:  # small floe: the large floes covering its cell
                off, gnx, gny = cover0, ncx, ncy
                x0, kx = c // ncy, 1
                y0, ky = c - x0 * ncy, 1
            else:  # large floe: the small floes of its footprint
                off, gnx, gny = 0, ncx, ncy
                reach = ri + r_split + margin
                x0, kx = footprint(xi, reach, csx, ncx)
                y0, ky = footprint(yi, reach, csy, ncy)
            for a in range(kx):
                gx = x0 + a
                if gx >= gnx:
                    gx -= gnx
                for b in range(ky):
                    gy = y0 + b
                    if gy >= gny:
                        gy -= gny
                    cc = off + gx * gny + gy
                    # a list is increasing: read it from its end down to the first j <= i
                    lo = cell_start[cc]
                    k = cell_start[cc + 1] - 1
                    while k >= lo:
                        j = cell_floes[k]
                        n_visits += 1
                        if j <= i:
                            break
                        k -= 1
                        n_tests += 1
                        dx = min_image(pos[j, 0] - xi, length)
                        dy = min_image(pos[j, 1] - yi, width)
                        dz = pos[j, 2] - zi
                        rr = ri + outer_radius[j] + margin
                        if dx * dx + dy * dy + dz * dz < rr * rr:
                            # insertion keeps the local list sorted by j
                            p = nloc
                            while p > 0 and local[p - 1] > j:
                                local[p] = local[p - 1]
                                p -= 1
                            local[p] = j
                            nloc += 1
        for p in range(nloc):
            if count < cap:
                pair_i[count] = i
                pair_j[count] = local[p]
            count += 1
    counts[0] = n_tests
    counts[1] = n_visits
    if count > cap:
        return -count
    return count


@njit(cache=True)
def max_displacement(pos: np.ndarray, ref: np.ndarray, length: float, width: float) -> float:
    """The largest minimum-image displacement of any floe since ``ref`` [m].

    The floe-hull list needs the absolute displacement (the hull does not drift with the
    pack), unlike :func:`displacement_bound`.

    Args:
        pos: (n, 3) floe centres now [m]; ref: (n, 3) centres at the last build [m].
        length, width: domain size [m].

    Returns:
        max_i |d_i| [m] (0 for no floes).
    """
    m2 = 0.0
    for i in range(pos.shape[0]):
        d0 = min_image(pos[i, 0] - ref[i, 0], length)
        d1 = min_image(pos[i, 1] - ref[i, 1], width)
        d2 = pos[i, 2] - ref[i, 2]
        m2 = max(m2, d0 * d0 + d1 * d1 + d2 * d2)
    return np.sqrt(m2)


@njit(cache=True)
def hull_pairs(
    pos: np.ndarray,
    outer_radius: np.ndarray,
    r_floe_max: float,
    margin: float,
    length: float,
    width: float,
    ncx: int,
    ncy: int,
    cell_start: np.ndarray,
    cell_floes: np.ndarray,
    hull_c: np.ndarray,
    hull_core: np.ndarray,
    hull_dil: np.ndarray,
    hull_ref: np.ndarray,
    hp_start: np.ndarray,
    hp_floes: np.ndarray,
) -> int:
    """The floe-hull candidate pairs: floes within reach + margin of each hull disk.

    Floe i is listed for disk h when the image of its centre nearest the hull's reference
    point lies closer to the disk centre than R_o,i + R_h + r_h + margin (the bounding-sphere
    test of :func:`sim.contact.forces.floe_hull_contacts`, widened by the margin). While no floe
    and no disk has moved by more than the margin in sum, every floe-disk pair that passes
    the unwidened test is listed (triangle inequality).

    Args:
        pos: (n, 3) floe centres [m], wrapped into the domain.
        outer_radius: (n,) floe bounding radii R + r [m].
        r_floe_max: the largest of ``outer_radius`` [m].
        margin: the list's skin [m] (0: exactly the pairs within reach now).
        length, width: domain size [m].
        ncx, ncy, cell_start, cell_floes: the one-level grid (:func:`build_cells`, cells no
            smaller than 2 r_floe_max).
        hull_c: (m, 3) hull disk centres, world frame [m]; hull_core, hull_dil: (m,) their
            R and r [m]; hull_ref: (3,) the hull's reference point [m].
        hp_start: (m + 1,) int64 output, the start of each disk's floes in ``hp_floes``.
        hp_floes: (capacity,) int64 output, the listed floes grouped by disk (increasing
            disk index; within a disk in cell order).

    Returns:
        the number of pairs listed, or -(pairs needed) when ``hp_floes`` is too short.
    """
    csx = length / ncx
    csy = width / ncy
    cap = hp_floes.shape[0]
    k_out = 0
    for h in range(hull_c.shape[0]):
        hp_start[h] = k_out
        chx = hull_c[h, 0]
        chy = hull_c[h, 1]
        chz = hull_c[h, 2]
        reach = hull_core[h] + hull_dil[h] + r_floe_max + margin
        x_lo = int(np.floor((chx - reach) / csx))
        x_hi = int(np.floor((chx + reach) / csx))
        y_lo = int(np.floor((chy - reach) / csy))
        y_hi = int(np.floor((chy + reach) / csy))
        if x_hi - x_lo + 1 >= ncx:
            x_lo, x_hi = 0, ncx - 1
        if y_hi - y_lo + 1 >= ncy:
            y_lo, y_hi = 0, ncy - 1
        for gx in range(x_lo, x_hi + 1):
            cx = gx % ncx
            for gy in range(y_lo, y_hi + 1):
                cc = cx * ncy + gy % ncy
                for k in range(cell_start[cc], cell_start[cc + 1]):
                    i = cell_floes[k]
                    dx = hull_ref[0] + min_image(pos[i, 0] - hull_ref[0], length) - chx
                    dy = hull_ref[1] + min_image(pos[i, 1] - hull_ref[1], width) - chy
                    dz = pos[i, 2] - chz
                    rr = outer_radius[i] + hull_core[h] + hull_dil[h] + margin
                    if dx * dx + dy * dy + dz * dz >= rr * rr:
                        continue
                    if k_out < cap:
                        hp_floes[k_out] = i
                    k_out += 1
    hp_start[hull_c.shape[0]] = k_out
    if k_out > cap:
        return -k_out
    return k_out


@njit(cache=True)
def displacement_bound(
    pos: np.ndarray, ref: np.ndarray, length: float, width: float, out: np.ndarray
) -> float:
    """Bound on every floe's displacement since ``ref`` relative to a common drift [m].

    With d_i the minimum-image displacement of floe i since the list was built and u the
    centre of the box spanned by all d_i (per axis), |d_i - u| <= b = |half ranges| for
    every i, so any pair's distance changed by at most |d_i - d_j| <= 2 b: a list built
    with skin s still holds every pair within reach while 2 b < s. The common drift (u)
    does not count, so a pack drifting with the current keeps its list.

    Args:
        pos: (n, 3) floe centres now [m]; ref: (n, 3) centres at the last build [m].
        length, width: domain size [m].
        out: (3,) scratch (the half ranges [m]).

    Returns:
        b [m].
    """
    n = pos.shape[0]
    if n == 0:
        return 0.0
    lo0, hi0, lo1, hi1, lo2, hi2 = displacement_range(0, n, pos, ref, length, width)
    return bound_of_range(lo0, hi0, lo1, hi1, lo2, hi2, out)


@njit(cache=True)
def displacement_range(
    lo: int, hi: int, pos: np.ndarray, ref: np.ndarray, length: float, width: float
) -> tuple[float, float, float, float, float, float]:
    """Per-axis (min, max) of the displacements of floes lo .. hi - 1 since ``ref`` [m].

    ``min(m, d)`` keeps the first of equal values and ignores a NaN ``d``, so ranges of
    consecutive blocks combined in block order with the same ``min``/``max`` give the
    bits of one range over all floes (the threaded check relies on it).

    Returns:
        (lo_x, hi_x, lo_y, hi_y, lo_z, hi_z) [m]; (inf, -inf, ...) for an empty span.
    """
    lo0 = lo1 = lo2 = np.inf
    hi0 = hi1 = hi2 = -np.inf
    for i in range(lo, hi):
        d0 = min_image(pos[i, 0] - ref[i, 0], length)
        d1 = min_image(pos[i, 1] - ref[i, 1], width)
        d2 = pos[i, 2] - ref[i, 2]
        lo0 = min(lo0, d0)
        hi0 = max(hi0, d0)
        lo1 = min(lo1, d1)
        hi1 = max(hi1, d1)
        lo2 = min(lo2, d2)
        hi2 = max(hi2, d2)
    return lo0, hi0, lo1, hi1, lo2, hi2


@njit(cache=True)
def bound_of_range(
    lo0: float, hi0: float, lo1: float, hi1: float, lo2: float, hi2: float, out: np.ndarray
) -> float:
    """The bound b [m] of :func:`displacement_bound` from the per-axis ranges [m].

    ``out`` (3,) receives the half ranges [m].
    """
    out[0] = 0.5 * (hi0 - lo0)
    out[1] = 0.5 * (hi1 - lo1)
    out[2] = 0.5 * (hi2 - lo2)
    return np.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2)


@njit(cache=True)
def index_pairs(
    pair_i: np.ndarray,
    pair_j: np.ndarray,
    n_pairs: int,
    n: int,
    i_start: np.ndarray,
    j_start: np.ndarray,
    j_pairs: np.ndarray,
) -> None:
    """Index an (i, j)-sorted pair list by floe (counting sort, serial).

    Args:
        pair_i, pair_j, n_pairs: the list.
        n: number of floes.
        i_start: (n + 1,) int64 output; pairs i_start[x] .. i_start[x + 1] - 1 have i = x.
        j_start: (n + 1,) int64 output; j_pairs[j_start[x] .. j_start[x + 1] - 1] are the
            pairs with j = x, in increasing list order (hence increasing i).
        j_pairs: (capacity,) int64 output.
    """
    for x in range(n + 1):
        i_start[x] = 0
        j_start[x] = 0
    for k in range(n_pairs):
        i_start[pair_i[k] + 1] += 1
        j_start[pair_j[k] + 1] += 1
    for x in range(n):
        i_start[x + 1] += i_start[x]
        j_start[x + 1] += j_start[x]
    fill = j_start[:n].copy()
    for k in range(n_pairs):
        x = pair_j[k]
        j_pairs[fill[x]] = k
        fill[x] += 1


# The step's calls of the kernels above, on its structures (sim.step.state). Inlined: a
# call taking whole structures pays a reference-count round trip for each of their arrays.
@njit(cache=True, inline="always")
def neighbour_cells(floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams) -> int:
    """:func:`build_level_cells` of the neighbour list's grid, margin ``prm.skin``.

    The grid is ``prm.nl_split``, ``prm.nlx``, ``prm.nly``, ``prm.nbx``, ``prm.nby``; the
    cells go to ``buf.cell_of``, ``buf.nl_cell_start`` and ``buf.nl_floes``.

    Returns:
        The cell entries written, or minus the entries needed on overflow.
    """
    return build_level_cells(
        floes.pos, props.outer_radius, prm.skin, prm.nl_split, prm.length, prm.width,
        prm.nlx, prm.nly, prm.nbx, prm.nby, buf.cell_of, buf.nl_cell_start, buf.nl_floes,
    )  # fmt: skip


@njit(cache=True, inline="always")
def neighbour_pairs(floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams) -> int:
    """:func:`floe_pairs` on the cells of :func:`neighbour_cells`, margin ``prm.skin``.

    The pairs go to ``buf.pair_i``, ``buf.pair_j``, the build's work to ``buf.nl_counts``.

    Returns:
        The number of pairs, or minus the pairs needed on overflow.
    """
    return floe_pairs(
        floes.pos, props.outer_radius, prm.skin, prm.nl_split, prm.length, prm.width,
        prm.nlx, prm.nly, prm.nbx, prm.nby, buf.cell_of, buf.nl_cell_start, buf.nl_floes,
        buf.pair_i, buf.pair_j, buf.nl_counts,
    )  # fmt: skip


@njit(cache=True, inline="always")
def index_neighbour_pairs(buf: Buffers, n_pairs: int, n: int) -> None:
    """:func:`index_pairs` of the neighbour list (``n_pairs`` pairs, n floes) into ``buf.par_*``."""
    index_pairs(
        buf.pair_i, buf.pair_j, n_pairs, n, buf.par_i_start, buf.par_j_start, buf.par_j_pairs
    )


@njit(cache=True, inline="always")
def hull_candidates(
    floes: Floes, props: FloeProps, buf: Buffers, hull: Hull, prm: StepParams, margin: float
) -> int:
    """The floe-hull list: :func:`build_cells` on the contact grid, then :func:`hull_pairs`.

    The cells go to ``buf.cell_of``, ``buf.cell_start``, ``buf.cell_floes``; the floes of
    each disk of ``hull`` (world frame), within reach + ``margin`` [m], to ``buf.hp_start``,
    ``buf.hp_floes``.

    Returns:
        The number of pairs, or minus the pairs needed on overflow.
    """
    build_cells(
        floes.pos, prm.length, prm.width, prm.ncx, prm.ncy, buf.cell_of, buf.cell_start,
        buf.cell_floes,
    )  # fmt: skip
    return hull_pairs(
        floes.pos, props.outer_radius, prm.max_outer_radius, margin, prm.length, prm.width,
        prm.ncx, prm.ncy, buf.cell_start, buf.cell_floes, hull.world_c, hull.core, hull.dil,
        hull.ref, buf.hp_start, buf.hp_floes,
    )  # fmt: skip


def brute_force_pairs(
    pos: np.ndarray, outer_radius: np.ndarray, length: float, width: float
) -> np.ndarray:
    """All pairs (i < j) whose bounding spheres overlap, by brute force (test reference).

    Returns:
        (k, 2) int array sorted by (i, j).
    """
    d = min_image_xy(pos[None, :, :] - pos[:, None, :], length, width)
    dist2 = np.einsum("ijk,ijk->ij", d, d)
    rr = outer_radius[:, None] + outer_radius[None, :]
    ii, jj = np.nonzero(np.triu(dist2 < rr * rr, k=1))
    return np.stack([ii, jj], axis=1)


def min_image_xy(d: np.ndarray, length: float, width: float) -> np.ndarray:
    """Periodic minimum image of world offsets, the array form of :func:`min_image`.

    Args:
        d: (..., k >= 2) offsets [m]; components 0 (x) and 1 (y) are wrapped, the rest kept.
        length, width: the domain [m].

    Returns:
        a new array: d - L floor(d / L + 1/2) per horizontal component, in [-L/2, L/2).
    """
    out = np.array(d, dtype=np.float64, copy=True)
    min_image_inplace(out[..., 0], length)
    min_image_inplace(out[..., 1], width)
    return out


def min_image_inplace(a: np.ndarray, period: float) -> None:
    """Periodic minimum image of offsets along one axis, in place: a -= P floor(a / P + 1/2).

    Args:
        a: float64 array (or a view) of offsets along one axis [m], overwritten.
        period: the domain's length along that axis [m].
    """
    a -= period * np.floor(a / period + 0.5)


class NeighbourGrid(NamedTuple):
    """The two-level grid of the neighbour list (:func:`neighbour_grid`).

    Attributes:
        r_split: largest outer radius of a small floe [m] (the largest floe's with one
            level).
        ncx, ncy: fine cells along x and y (no smaller than 2 r_split + skin).
        mcx, mcy: coarse cells for the large floes (no smaller than 2 max R_o + skin);
            0, 0 with one level.
        n_cells: cells of the layout (:func:`level_cells`).
        n_entries: cell entries needed: one a floe, plus the footprint cells of the large.
    """

    r_split: float
    ncx: int
    ncy: int
    mcx: int
    mcy: int
    n_cells: int
    n_entries: int


def _grid_cost(
    outer_radius: np.ndarray, r_split: float, r_max: float, length: float, width: float,
    skin: float,
) -> tuple[float, NeighbourGrid]:  # fmt: skip
    """Estimated cell entries and cells visited by one build with small floes up to r_split.

    Uniform density assumed: a cell of a grid of c cells holding m floes holds m / c.
    """
    n = outer_radius.size
    ncx, ncy = grid_shape(length, width, 2.0 * r_split + skin)
    nf = ncx * ncy
    large = outer_radius > r_split
    n_l = int(np.count_nonzero(large))
    n_s = n - n_l
    cost = n_s * min(3, ncx) * min(3, ncy) * (1.0 + n_s / nf)  # fine 3 x 3 blocks
    mcx = mcy = 0
    n_fp = 0
    if n_l:
        mcx, mcy = grid_shape(length, width, 2.0 * r_max + skin)
        cost += n_l * min(3, mcx) * min(3, mcy) * (1.0 + n_l / (mcx * mcy))
        csx, csy = length / ncx, width / ncy
        radii, mult = np.unique(outer_radius[large], return_counts=True)
        for r, m in zip(radii, mult, strict=True):
            reach = float(r) + r_split + skin  # as the kernels compute it
            n_fp += int(m) * footprint(0.0, reach, csx, ncx)[1] * footprint(0.0, reach, csy, ncy)[1]
        cost += n_fp * (1.0 + n_s / nf)  # the footprints' cells and small floes
        cost += n_s * (1.0 + n_fp / nf)  # each small floe's cover list
    grid = NeighbourGrid(
        float(r_split), int(ncx), int(ncy), int(mcx), int(mcy),
        int(level_cells(ncx, ncy, mcx, mcy)), int(n + n_fp),
    )  # fmt: skip
    return cost, grid


def neighbour_grid(
    outer_radius: np.ndarray, r_max: float, length: float, width: float, skin: float
) -> NeighbourGrid:
    """The neighbour list's grid for these floes: one level, or two for unequal floes.

    Tries as split radius each distinct outer radius (at most 65 quantiles of them when
    there are more) and keeps the one whose estimated build visits the fewest cell entries
    and cells (:func:`_grid_cost`); ties and a field of equal floes keep one level with
    cells from the largest floe, the grid of the single-level list.

    Args:
        outer_radius: (n,) floe outer radii R + r [m].
        r_max: the largest outer radius any floe may have [m] (>= outer_radius).
        length, width: domain size [m].
        skin: neighbour-list skin [m].
    """
    r = np.asarray(outer_radius, dtype=np.float64)
    best_cost, best = _grid_cost(r, r_max, r_max, length, width, skin)
    cand = np.unique(r)
    if cand.size > 65:
        cand = np.unique(np.quantile(r, np.linspace(0.0, 1.0, 65), method="lower"))
    for rc in cand[::-1]:
        if rc >= r_max or not np.any(r > rc):
            continue  # one level: the grid above
        cost, grid = _grid_cost(r, float(rc), r_max, length, width, skin)
        if cost < best_cost:
            best_cost, best = cost, grid
    return best
