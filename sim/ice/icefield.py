"""Initial ice field: non-overlapping floe centres in a periodic domain, optionally around a hull.

Frame: world x, y horizontal (metres); the domain is the periodic box [0, L) x [0, W). All floes
are plan-view circles of one outer radius ``floe_radius``.

Method (a jittered, near-hexagonal, periodic lattice; random sequential placement jams near
55 % cover):

1. Lattice family. Rows ``j = 0 .. ny-1`` at ``v = (j + ov) dy`` with ``dy = W' / ny``; in each
   row ``nx`` sites at ``u = (i + ou + j m / ny) dx mod L'`` with ``dx = L' / nx``. The row
   shift is ``m / ny`` of a site spacing with ``m = floor(ny / 2)`` (near-hexagonal; exactly
   hexagonal rows alternate by half a spacing when ``ny`` is even) or ``m = 0`` (rectangular).
   Since ``ny m / ny`` is an integer the lattice is periodic in the box, so the minimum-image
   distance between any two sites is the length of a lattice vector. Rows run along world x
   (``u = x``, ``L' = L``, ``W' = W``) or along world y (``u = y``, ``L' = W``, ``W' = L``).
2. Spacing. The lattice's shortest nonzero vector has length
   ``d = min(dx, min_{j=1..ny} sqrt((g_j dx)^2 + (j dy)^2))`` with ``g_j`` the distance of
   ``j m / ny`` to the nearest integer. It must be ``>= D = 2 floe_radius (1 + 1e-9)`` (the
   tiny excess absorbs rounding), which bounds ``nx`` for each ``ny``, ``m`` in closed form.
3. Admissible sites: those whose circle stays outside the exclusion polygon grown by the margin
   (centre outside the polygon and at distance ``>= floe_radius + exclude_margin`` from its
   edges), checked against every periodic image of the polygon. With an exclusion, the lattice
   origin ``(ou dx, ov dy)`` is chosen on an 8 x 8 grid of cell fractions to keep the most
   sites (rows that hug the hull's edges); without one it is ``(dx / 2, dy / 2)``.
4. Choice. For ``n`` floes, each family (orientation, ``ny``, ``m``) takes the smallest ``nx``
   with at least ``n`` admissible sites; the family with the largest spacing ``d`` wins (ties:
   fewest surplus sites). The choice does not use the random generator.
5. Surplus sites are dropped spread out: farthest-point sampling on the torus from a random
   first site (with a small random tie-break).
6. Jitter. Floe ``i`` moves uniformly within a disk of radius
   ``a_i = min(min_j (|s_i - s_j| - D) / 2, c_i, (2 d - D) / 2)`` over the kept sites ``j`` within
   ``2 d`` (minimum image), with ``c_i`` the clearance of site ``i`` to the grown polygon. Then
   for any pair ``|p_i - p_j| >= |s_i - s_j| - a_i - a_j >= D``: no overlap (pairs farther than
   ``2 d`` apart have ``a_i + a_j <= 2 d - D``), and no floe enters the grown polygon.

The achievable maximum concentration (:func:`max_concentration`) is the largest admissible site
count over the lattice families, as a fraction of the open-water area ``L W - A_excl``; it is
below the infinite-plane hexagonal limit pi / (2 sqrt 3) = 0.9069 because the integer row and
site counts rarely fit the box exactly and the sites near the exclusion are lost. Measured, floe
radius 2.5 m in 200 m x 70 m: 0.8864 (632 floes); around a centred 55 m x 25 m rectangle with a
0.5 m margin: 0.8538 (549 floes). In large domains it approaches 0.90 (0.9020 in 2000 m x 700 m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import integer, nonneg, positive
from ..params import HEX_PACKING_LIMIT
from ..polygon import as_polygon, polygon_area

_SAFETY = 1.0e-9  # relative excess of the spacing over 2 floe_radius, absorbs rounding
_CHUNK = 1 << 15  # point-edge pairs per vectorised block (cache sized)


# ---------------------------------------------------------------------------------------------
# validation


def _as_points(points: object) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must be an (n, 2) array [m], got shape {p.shape}")
    return p


# ---------------------------------------------------------------------------------------------
# polygon geometry


def _signed_distance(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance to the nearest edge, negative inside (crossing number), shape (n,) [m]."""
    ax, ay = poly[:, 0], poly[:, 1]
    ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    ee = ex * ex + ey * ey
    inv_ee = np.where(ee > 0.0, 1.0 / np.where(ee > 0.0, ee, 1.0), 0.0)  # degenerate: t = 0
    inv_ey = np.where(ey != 0.0, 1.0 / np.where(ey != 0.0, ey, 1.0), 0.0)
    out = np.empty(points.shape[0])
    step = max(1, _CHUNK // poly.shape[0])
    for s in range(0, points.shape[0], step):
        qx = points[s : s + step, 0:1] - ax  # (c, k)
        qy = points[s : s + step, 1:2] - ay
        t = np.clip((qx * ex + qy * ey) * inv_ee, 0.0, 1.0)
        rx = qx - t * ex
        ry = qy - t * ey
        d = np.sqrt(np.min(rx * rx + ry * ry, axis=1))
        # crossing number: edges straddling the point's y whose crossing lies right of it
        straddle = (qy < 0.0) != (qy < ey)  # a_y > p_y differs from b_y > p_y
        right = qx < qy * ex * inv_ey  # p_x < crossing x
        inside = (np.count_nonzero(straddle & right, axis=1) % 2) == 1
        out[s : s + step] = np.where(inside, -d, d)
    return out


def polygon_distance(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance of points to a simple polygon [m]: > 0 outside, < 0 inside.

    Args:
        points: (n, 2) points [m].
        poly: (k, 2) vertices [m] of a simple polygon (either orientation).

    Returns:
        (n,) exact Euclidean distance to the nearest edge, negated for points inside (crossing
        number test).
    """
    p = _as_points(points)
    g = as_polygon("poly", poly)
    return _signed_distance(p, g)


def points_outside_polygon(points: np.ndarray, poly: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Which points lie outside the polygon grown by ``margin``.

    Args:
        points: (n, 2) points [m].
        poly: (k, 2) vertices [m] of a simple polygon (either orientation).
        margin: growth distance [m], >= 0.

    Returns:
        (n,) bool: True where the point is outside the polygon (crossing number) and at least
        ``margin`` from every edge (exact point-segment distance).
    """
    m = nonneg("margin", margin, numpy_scalars=True)
    return polygon_distance(points, poly) >= m


# ---------------------------------------------------------------------------------------------
# periodic lattices


@dataclass(frozen=True)
class _Family:
    """Rows of a periodic lattice in the lattice frame (u along the rows, v across)."""

    swap: bool  # False: u = x, v = y; True: u = y, v = x
    ny: int
    m: int
    lu: float  # period along u (the row length) [m]
    lv: float  # period along v [m]
    g: np.ndarray  # (ny,) distance of j m / ny to the nearest integer, j = 1 .. ny
    nx_max: int  # largest site count per row with spacing >= D

    @property
    def dy(self) -> float:
        return self.lv / self.ny

    def spacing(self, nx: int) -> float:
        """Shortest nonzero lattice vector (minimum-image site distance) [m]."""
        dx = self.lu / nx
        j = np.arange(1, self.ny + 1)
        return float(min(dx, np.min(np.hypot(self.g * dx, j * self.dy))))


def _families(length: float, width: float, diameter: float) -> list[_Family]:
    """All near-hexagonal and rectangular lattice families that fit spacing ``diameter``."""
    out = []
    for swap in (False, True):
        lu, lv = (width, length) if swap else (length, width)
        if lu < diameter or lv < diameter:
            continue
        for ny in range(1, int(2.0 * lv / diameter) + 1):
            dy = lv / ny
            j = np.arange(1, ny + 1)
            ms = {0, ny // 2}
            for m in sorted(ms):
                r = (j * m) % ny
                g = np.minimum(r, ny - r) / ny
                close = j * dy < diameter
                if np.any(close & (g == 0.0)):
                    continue
                need = np.sqrt(np.maximum(diameter**2 - (j[close] * dy) ** 2, 0.0)) / g[close]
                dx_min = max(diameter, float(np.max(need))) if need.size else diameter
                nx = int(math.floor(lu / dx_min * (1.0 + 1e-12)))
                fam = _Family(swap, ny, m, lu, lv, g, 0)
                while nx >= 1 and fam.spacing(nx) < diameter:
                    nx -= 1
                if nx >= 1:
                    out.append(_Family(swap, ny, m, lu, lv, g, nx))
    return out


def _points_in_box(
    fam: _Family, nx: int, box: tuple[float, float, float, float], off: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Points of the infinite periodic lattice inside a lattice-frame box.

    Args:
        fam: lattice family.
        nx: sites per row.
        box: (u0, u1, v0, v1) lattice-frame box [m], may reach beyond the periods.
        off: origin offset (ou, ov) as fractions of (dx, dy): site (i, j) sits at
            u = (i + ou + j m / ny) dx mod L', v = (j + ov) dy.

    Returns:
        (p, idx): (q, 2) unwrapped lattice-frame positions [m] and (q,) row-major site index
        ``j nx + i`` of the site each point is an image of.
    """
    u0, u1, v0, v1 = box
    ou, ov = off
    dx, dy = fam.lu / nx, fam.dy
    rows = np.arange(math.ceil(v0 / dy - ov), math.floor(v1 / dy - ov) + 1)
    if rows.size == 0:
        return np.empty((0, 2)), np.empty(0, dtype=np.int64)
    shift = ou + rows * fam.m / fam.ny
    i_lo = np.ceil(u0 / dx - shift).astype(np.int64)
    i_hi = np.floor(u1 / dx - shift).astype(np.int64)
    cnt = np.maximum(i_hi - i_lo + 1, 0)
    r = np.repeat(np.arange(rows.size), cnt)
    i_unw = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt) + i_lo[r]
    j_unw = rows[r]
    q, j = np.divmod(j_unw, fam.ny)
    i = np.mod(i_unw + q * fam.m, nx)
    p = np.column_stack(((i_unw + shift[r]) * dx, (j_unw + ov) * dy))
    return p, j * nx + i


def _offsets(n_grid: int) -> np.ndarray:
    """(n_grid^2, 2) lattice origin offsets (fractions of a cell), (1/2, 1/2) first."""
    f = np.mod(0.5 + np.arange(n_grid) / n_grid, 1.0)
    return np.stack(np.meshgrid(f, f, indexing="ij"), axis=-1).reshape(-1, 2)


class _Exclusion:
    """The exclusion polygon in a lattice frame, with its growth distance."""

    def __init__(self, poly: np.ndarray | None, grow: float, n_grid: int = 8):
        self.poly = poly
        self.grow = grow
        self.offsets = _offsets(1 if poly is None else n_grid)
        self._cache: dict[tuple[bool, int, int, int], np.ndarray] = {}

    def frame(self, swap: bool) -> np.ndarray | None:
        if self.poly is None:
            return None
        return self.poly[:, ::-1] if swap else self.poly

    def box(self, swap: bool, extra: float) -> tuple[float, float, float, float]:
        p = self.frame(swap)
        g = self.grow + extra
        return (p[:, 0].min() - g, p[:, 0].max() + g, p[:, 1].min() - g, p[:, 1].max() + g)

    def _bad(self, fam: _Family, nx: int, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Which lattice points near the polygon touch it, per origin offset.

        Returns:
            (bad, idx): (k, q) bool for the k offsets and q lattice points of the grown box,
            and (q,) their row-major site indices.
        """
        dx, dy = fam.lu / nx, fam.dy
        u0, u1, v0, v1 = self.box(fam.swap, 0.0)
        # base lattice (offset 0); an offset moves a point by up to (dx, dy)
        p, idx = _points_in_box(fam, nx, (u0 - dx, u1, v0 - dy, v1), (0.0, 0.0))
        poly = self.frame(fam.swap)
        k = offsets.shape[0]
        bad = np.zeros((k, idx.size), dtype=bool)
        if idx.size == 0:
            return bad, idx
        # the signed distance is 1-Lipschitz: a point more than h from the grown boundary at
        # the centre offset keeps its side for every offset; only the band is tested per offset
        h = 0.5 * math.hypot(dx, dy) * (1.0 + 1e-9) + 1e-12
        sd = polygon_distance(p + (0.5 * dx, 0.5 * dy), poly) - self.grow
        bad[:, sd < -h] = True
        band = np.flatnonzero(np.abs(sd) <= h)
        if band.size:
            shifted = p[band][None, :, :] + (offsets * (dx, dy))[:, None, :]  # (k, b, 2)
            d = polygon_distance(shifted.reshape(-1, 2), poly).reshape(k, -1)
            bad[:, band] = d < self.grow
        return bad, idx

    def failed_counts(self, fam: _Family, nx: int) -> np.ndarray:
        """(n_offsets,) number of sites touching the grown polygon, per origin offset."""
        key = (fam.swap, fam.ny, fam.m, nx)
        if key in self._cache:
            return self._cache[key]
        k = self.offsets.shape[0]
        if self.poly is None:
            out = np.zeros(k, dtype=np.int64)
        else:
            bad, idx = self._bad(fam, nx, self.offsets)
            n_sites = nx * fam.ny
            if np.unique(idx).size == idx.size:  # no site twice in the box
                out = np.count_nonzero(bad, axis=1)
            else:
                flat = (np.arange(k)[:, None] * n_sites + idx[None, :])[bad]
                out = np.bincount(np.unique(flat) // n_sites, minlength=k)
        self._cache[key] = out
        return out

    def failed(self, fam: _Family, nx: int, off: tuple[float, float]) -> np.ndarray:
        """Row-major indices of the sites whose circle would touch the grown polygon."""
        if self.poly is None:
            return np.empty(0, dtype=np.int64)
        bad, idx = self._bad(fam, nx, np.array([off], dtype=float))
        return np.unique(idx[bad[0]])

    def clearance(
        self, fam: _Family, nx: int, off: tuple[float, float], reach: float
    ) -> np.ndarray:
        """(nx ny,) distance of each site to the grown polygon, capped at ``reach`` [m]."""
        out = np.full(nx * fam.ny, reach)
        if self.poly is None:
            return out
        p, idx = _points_in_box(fam, nx, self.box(fam.swap, reach), off)
        if idx.size:
            c = polygon_distance(p, self.frame(fam.swap)) - self.grow
            np.minimum.at(out, idx, c)
        return out


def _setup(
    length: float,
    width: float,
    floe_radius: float,
    exclude: np.ndarray | None,
    exclude_margin: float,
) -> tuple[float, float, float, np.ndarray | None, float, float]:
    length = positive("length", length, numpy_scalars=True)
    width = positive("width", width, numpy_scalars=True)
    floe_radius = positive("floe_radius", floe_radius, numpy_scalars=True)
    exclude_margin = nonneg("exclude_margin", exclude_margin, numpy_scalars=True)
    area_excl = 0.0
    poly = None
    if exclude is not None:
        poly = as_polygon("exclude", exclude)
        area_excl = polygon_area(poly)
        if area_excl <= 0.0:
            raise ValueError(
                f"exclude must list its vertices counter-clockwise (positive area), got signed "
                f"area {area_excl:.6g} m^2"
            )
        if area_excl >= length * width:
            raise ValueError(
                f"exclude area {area_excl:.6g} m^2 must be below the domain area "
                f"{length * width:.6g} m^2"
            )
    return length, width, floe_radius, poly, exclude_margin, area_excl


def _max_sites(families: list[_Family], excl: _Exclusion) -> int:
    """Largest admissible site count over the families (nx_max and the two below it)."""
    best = 0
    for fam in sorted(families, key=lambda f: -f.nx_max * f.ny):
        if fam.nx_max * fam.ny <= best:
            break
        for nx in range(fam.nx_max, max(0, fam.nx_max - 3), -1):
            if nx * fam.ny <= best:
                break
            best = max(best, nx * fam.ny - int(excl.failed_counts(fam, nx).min()))
    return best


def _prepare(
    length: float, width: float, floe_radius: float, poly: np.ndarray | None, margin: float
) -> tuple[list[_Family], _Exclusion]:
    # strict spacing 2 R (1 + 1e-9): an exactly tight lattice (40 floes of 5 m in 200 m) would
    # put neighbours 2 R - 1 ulp apart after rounding
    families = _families(length, width, 2.0 * floe_radius * (1.0 + _SAFETY))
    return families, _Exclusion(poly, (floe_radius + margin) * (1.0 + _SAFETY))


def max_concentration(
    length: float,
    width: float,
    floe_radius: float,
    exclude: np.ndarray | None = None,
    exclude_margin: float = 0.0,
) -> float:
    """Largest concentration :func:`generate_ice_field` can place.

    Args:
        length: domain length L along x [m], > 0.
        width: domain width W along y [m], > 0.
        floe_radius: outer floe radius [m], > 0.
        exclude: optional (k, 2) counter-clockwise polygon [m] (the hull waterline) kept free.
        exclude_margin: extra clearance [m] between the floes and ``exclude``, >= 0.

    Returns:
        n_max pi floe_radius^2 / (L W - A_excl): the most floes on any of the periodic lattices
        (module docstring), as a fraction of the open-water area; below pi / (2 sqrt 3).
    """
    length, width, floe_radius, poly, margin, area_excl = _setup(
        length, width, floe_radius, exclude, exclude_margin
    )
    n_max = _max_sites(*_prepare(length, width, floe_radius, poly, margin))
    return n_max * math.pi * floe_radius**2 / (length * width - area_excl)


def _choose(
    families: list[_Family], excl: _Exclusion, n: int
) -> tuple[_Family, int, tuple[float, float]] | None:
    """Family, nx and origin offset of the widest-spaced lattice with >= n admissible sites."""
    best: tuple[float, int] | None = None
    found = None
    cands = []
    for fam in families:
        nx_lo = max(1, -(-n // fam.ny))
        if nx_lo <= fam.nx_max:
            cands.append((fam.spacing(nx_lo), nx_lo, fam))
    cands.sort(key=lambda c: -c[0])  # stable: deterministic order among equal bounds
    for bound, nx_lo, fam in cands:
        if best is not None and bound < best[0]:
            break
        for nx in range(nx_lo, fam.nx_max + 1):
            counts = excl.failed_counts(fam, nx)
            k = int(np.argmin(counts))  # the first (centred) offset among equals
            surplus = nx * fam.ny - int(counts[k]) - n
            if surplus >= 0:
                key = (fam.spacing(nx), -surplus)
                if best is None or key > best:
                    best = key
                    found = (fam, nx, (float(excl.offsets[k, 0]), float(excl.offsets[k, 1])))
                break
            if best is not None and fam.spacing(nx + 1) < best[0]:
                break
    return found


def _drop_spread(
    rng: np.random.Generator, pos: np.ndarray, n_drop: int, lx: float, ly: float, scale: float
) -> np.ndarray:
    """Indices of ``n_drop`` points chosen far apart on the torus (farthest-point sampling)."""
    if n_drop <= 0:
        return np.empty(0, dtype=np.int64)
    noise = rng.uniform(0.0, 0.25 * scale, pos.shape[0])
    first = int(rng.integers(pos.shape[0]))
    chosen = [first]
    d2 = np.full(pos.shape[0], np.inf)
    for _ in range(n_drop - 1):
        ddx = np.abs(pos[:, 0] - pos[chosen[-1], 0])
        ddy = np.abs(pos[:, 1] - pos[chosen[-1], 1])
        ddx = np.minimum(ddx, lx - ddx)
        ddy = np.minimum(ddy, ly - ddy)
        d2 = np.minimum(d2, ddx * ddx + ddy * ddy)
        key = np.sqrt(d2) + noise
        key[chosen[-1]] = -np.inf
        key[d2 == 0.0] = -np.inf
        chosen.append(int(np.argmax(key)))
    return np.array(chosen, dtype=np.int64)


def _n_target(
    concentration: float | None, n_floes: int | None, open_area: float, floe_radius: float
) -> int:
    if (concentration is None) == (n_floes is None):
        raise ValueError(
            "give exactly one of concentration and n_floes, got "
            f"concentration={concentration!r}, n_floes={n_floes!r}"
        )
    if n_floes is not None:
        return integer("n_floes", n_floes, 0)
    c = positive("concentration", concentration, numpy_scalars=True)
    return round(c * open_area / (math.pi * floe_radius**2))


def generate_ice_field(
    rng: np.random.Generator,
    length: float,
    width: float,
    floe_radius: float,
    concentration: float | None = None,
    n_floes: int | None = None,
    exclude: np.ndarray | None = None,
    exclude_margin: float = 0.0,
) -> np.ndarray:
    """Floe centres of one evenly spread, non-overlapping layer in the periodic domain.

    See the module docstring for the method (a jittered near-hexagonal periodic lattice).

    Args:
        rng: random generator; the same seed gives the identical field.
        length: domain length L along x [m], > 0.
        width: domain width W along y [m], > 0.
        floe_radius: outer radius of every floe [m], > 0.
        concentration: target areal fraction C of the open water (L W - A_excl) covered by
            floes, > 0 and at most :func:`max_concentration`; the floe count is
            n = round(C (L W - A_excl) / (pi floe_radius^2)). Give this or ``n_floes``.
        n_floes: exact floe count, >= 0 (then ``concentration`` must be None).
        exclude: optional (k, 2) counter-clockwise polygon [m] in world x, y (the hull's
            waterline outline) that no floe may overlap; its periodic images count too.
        exclude_margin: extra clearance [m] between every floe circle and ``exclude``, >= 0.

    Returns:
        (n, 2) floe centres [m], all in [0, L) x [0, W), ordered row-major by lattice site.
        Every pair is at least 2 floe_radius apart (minimum image) and every centre is at
        least floe_radius + exclude_margin outside ``exclude``.

    Raises:
        ValueError: on a bad argument (named in the message), or when the count exceeds the
            achievable maximum (the message names it and :func:`max_concentration`).
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    length, width, floe_radius, poly, margin, area_excl = _setup(
        length, width, floe_radius, exclude, exclude_margin
    )
    open_area = length * width - area_excl
    n = _n_target(concentration, n_floes, open_area, floe_radius)
    if n == 0:
        return np.empty((0, 2))

    families, excl = _prepare(length, width, floe_radius, poly, margin)
    n_max = _max_sites(families, excl)
    if n > n_max:
        c_max = n_max * math.pi * floe_radius**2 / open_area
        what = (
            f"concentration {float(concentration):.4f} needs {n} floes"
            if concentration is not None
            else f"n_floes {n}"
        )
        raise ValueError(
            f"{what} of radius {floe_radius} m, above the achievable maximum of {n_max} floes, "
            f"concentration {c_max:.4f} of the open water, in this {length} m x {width} m "
            f"periodic domain{' with the exclusion' if poly is not None else ''} "
            f"(hexagonal packing limit {HEX_PACKING_LIMIT:.4f} in an infinite plane); "
            f"concentration must be in (0, {c_max:.4f}]"
        )
    choice = _choose(families, excl, n)
    assert choice is not None  # n <= n_max guarantees a lattice
    fam, nx, off = choice
    ny, dx, dy = fam.ny, fam.lu / nx, fam.dy
    d = fam.spacing(nx)
    diameter = 2.0 * floe_radius * (1.0 + _SAFETY)  # jitter keeps this spacing

    # all sites (lattice frame), admissible mask
    n_sites = nx * ny
    jj, ii = np.divmod(np.arange(n_sites), nx)
    site = np.column_stack(
        (np.mod((ii + off[0] + jj * fam.m / ny) * dx, fam.lu), (jj + off[1]) * dy)
    )
    keep = np.ones(n_sites, dtype=bool)
    keep[excl.failed(fam, nx, off)] = False

    # drop the surplus, spread out
    adm = np.flatnonzero(keep)
    if adm.size < n:  # cannot happen: failed() and failed_counts() share one classification
        raise RuntimeError(f"internal: lattice has {adm.size} admissible sites for {n} floes")
    drop = _drop_spread(rng, site[adm], adm.size - n, fam.lu, fam.lv, d)
    keep[adm[drop]] = False

    # jitter radius: half the gap to the nearest kept site within 2 d, the polygon clearance
    reach = 2.0 * d
    a = np.full(n_sites, 0.5 * (reach - diameter))
    self_index = np.arange(n_sites)
    jmax = math.ceil(reach / dy)
    for dj in range(-jmax, jmax + 1):
        sh = dj * fam.m / ny
        q, j2 = np.divmod(jj + dj, ny)
        for di in range(math.floor(-reach / dx - sh) - 1, math.ceil(reach / dx - sh) + 2):
            dist = math.hypot((di + sh) * dx, dj * dy)
            if dist > reach or (di == 0 and dj == 0):
                continue
            k2 = j2 * nx + np.mod(ii + di + q * fam.m, nx)
            other = keep[k2] & (k2 != self_index)
            a = np.where(other, np.minimum(a, 0.5 * (dist - diameter)), a)
    a = np.maximum(np.minimum(a, excl.clearance(fam, nx, off, reach)), 0.0)

    idx = np.flatnonzero(keep)
    rad = a[idx] * np.sqrt(rng.uniform(0.0, 1.0, idx.size))
    ang = rng.uniform(0.0, 2.0 * math.pi, idx.size)
    uv = site[idx] + rad[:, None] * np.column_stack((np.cos(ang), np.sin(ang)))
    xy = uv[:, ::-1] if fam.swap else uv
    xy = np.mod(xy, (length, width))
    xy[:, 0] = np.where(xy[:, 0] >= length, 0.0, xy[:, 0])  # -1e-17 % L == L
    xy[:, 1] = np.where(xy[:, 1] >= width, 0.0, xy[:, 1])
    return np.ascontiguousarray(xy)


def floe_orientations_level(n: int) -> np.ndarray:
    """Orientations of ``n`` level floes: identity quaternions.

    Args:
        n: number of floes, >= 0.

    Returns:
        (n, 4) unit quaternions (w, x, y, z) = (1, 0, 0, 0) (body frame = world frame). A random
        yaw is pointless for axisymmetric floes.
    """
    q = np.zeros((integer("n", n, 0), 4))
    q[:, 0] = 1.0
    return q
