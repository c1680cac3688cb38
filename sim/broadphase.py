"""Broad phase: uniform-grid cell list in a domain periodic in x and y, O(N).

The domain [0, L_x) x [0, L_y) is cut into n_cx x n_cy cells no smaller than the largest
interaction distance, so every pair within reach lies in the same or adjacent cells. Floes in
a cell are kept in increasing index order (stable counting sort), and the candidate pairs come
out sorted by (i, j): the order the contact history relies on, and deterministic.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def wrap_periodic(pos: np.ndarray, length: float, width: float) -> None:
    """Wrap positions (n, 3) [m] into [0, L_x) x [0, L_y) in place."""
    for i in range(pos.shape[0]):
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
    """Counting-sort floes into grid cells.

    Args:
        pos: (n, 3) floe centres [m], already wrapped into the domain.
        length, width: domain size [m].
        ncx, ncy: grid cells along x and y.
        cell_of: (n,) int64 output, cell index cx * ncy + cy of each floe.
        cell_start: (ncx * ncy + 1,) int64 output, start of each cell in ``cell_floes``.
        cell_floes: (n,) int64 output, floe indices grouped by cell, increasing within a cell.
    """
    n = pos.shape[0]
    nc = ncx * ncy
    for c in range(nc + 1):
        cell_start[c] = 0
    for i in range(n):
        cx = min(int(pos[i, 0] / length * ncx), ncx - 1)
        cy = min(int(pos[i, 1] / width * ncy), ncy - 1)
        c = cx * ncy + cy
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(nc):
        cell_start[c + 1] += cell_start[c]
    # fill in increasing floe index; cell_of is reused as a cursor afterwards
    fill = np.empty(nc, dtype=np.int64)
    for c in range(nc):
        fill[c] = cell_start[c]
    for i in range(n):
        c = cell_of[i]
        cell_floes[fill[c]] = i
        fill[c] += 1


@njit(cache=True)
def _neighbour(c0: int, a: int, nc: int, small: bool) -> int:
    """The a-th neighbour cell index of c0 along one axis of nc cells (periodic).

    A small axis (under 3 cells) lists every cell once (a itself); otherwise the
    neighbours c0 - 1, c0, c0 + 1, wrapped without an integer modulo (a division).
    """
    if small:
        return a
    c = c0 + a - 1
    if c < 0:
        return c + nc
    if c >= nc:
        return c - nc
    return c


@njit(cache=True)
def floe_pairs(
    pos: np.ndarray,
    outer_radius: np.ndarray,
    margin: float,
    length: float,
    width: float,
    ncx: int,
    ncy: int,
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

    Args:
        pos: (n, 3) floe centres [m] in the domain.
        outer_radius: (n,) bounding-sphere radii R + r [m]; the cell size must be at least
            twice the largest plus ``margin``.
        margin: skin added to the sum of the radii [m] (>= 0; 0: exactly the overlapping).
        length, width: domain size [m].
        ncx, ncy, cell_of, cell_start, cell_floes: the grid from :func:`build_cells`.
        pair_i, pair_j: (capacity,) int64 outputs.
        counts: (2,) int64 output, the work of this call: [candidate pairs examined (the
            distance tests), cell entries visited (those with j <= i included)].

    Returns:
        The number of pairs, or -(number needed) if the capacity was exceeded (the buffers
        then hold a truncated list and must be grown and the call repeated).
    """
    n = pos.shape[0]
    cap = pair_i.shape[0]
    small_x = ncx < 3
    small_y = ncy < 3
    nox = ncx if small_x else 3
    noy = ncy if small_y else 3
    local = np.empty(n, dtype=np.int64)
    count = 0
    n_tests = 0
    n_visits = 0
    for i in range(n):
        c = cell_of[i]
        cx0 = c // ncy
        cy0 = c - cx0 * ncy
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2]
        ri = outer_radius[i]
        nloc = 0
        for a in range(nox):
            cx = _neighbour(cx0, a, ncx, small_x)
            for b in range(noy):
                cc = cx * ncy + _neighbour(cy0, b, ncy, small_y)
                n_visits += cell_start[cc + 1] - cell_start[cc]
                for k in range(cell_start[cc], cell_start[cc + 1]):
                    j = cell_floes[k]
                    if j <= i:
                        continue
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
    lo0 = lo1 = lo2 = np.inf
    hi0 = hi1 = hi2 = -np.inf
    for i in range(n):
        d0 = min_image(pos[i, 0] - ref[i, 0], length)
        d1 = min_image(pos[i, 1] - ref[i, 1], width)
        d2 = pos[i, 2] - ref[i, 2]
        lo0 = min(lo0, d0)
        hi0 = max(hi0, d0)
        lo1 = min(lo1, d1)
        hi1 = max(hi1, d1)
        lo2 = min(lo2, d2)
        hi2 = max(hi2, d2)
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
    out[..., 0] -= length * np.floor(out[..., 0] / length + 0.5)
    out[..., 1] -= width * np.floor(out[..., 1] / width + 0.5)
    return out
