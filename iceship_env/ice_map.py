"""A coarse ego-centric map of the ice ahead of a ship: concentration and thickness per cell.

The map is a grid of ``rows x cols`` cells fixed in the ship frame (x to the bow, y to port,
origin at the hull's reference point, midship): rows along x from ``x_min`` (row 0) to
``x_max``, columns along y from ``-half_width`` (column 0, starboard) to ``+half_width``
(port). Each floe is its plan disk (radius R + r, the outer radius, the area
``sim.Simulation.floe_diameters`` implies) and thickness H; per cell

* channel 0, concentration: the floes' plan area inside the cell / the cell's area,
  clipped to [0, 1];
* channel 1, thickness: the mean thickness of the ice in the cell, the floes' volume in it
  divided by their area in it [m] (0 in open water), divided by ``thickness_scale``.

The area of a disk inside a cell is exact (no sampling): with F(x, y) the area of the disk
left of x and below y (:func:`disk_corner_area`, closed form), the area in
[x0, x1] x [y0, y1] is F(x1, y1) - F(x0, y1) - F(x1, y0) + F(x0, y0). Everything is numpy,
vectorised over the floes that reach the map and the grid's nodes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.checks import integer, positive, real_in

from .observation import rotate_to_ship


@dataclass(frozen=True)
class IceMapParams:
    """The map's extent and resolution (ship frame, about the hull's reference point).

    Attributes:
        x_min: near edge along the ship's x (negative: abaft midship) [m].
        x_max: far edge ahead [m], > x_min.
        half_width: the map spans y in [-half_width, half_width] [m], > 0.
        rows: cells along x, >= 1.
        cols: cells along y, >= 1.
        thickness_scale: the thickness channel is the mean thickness / this [m], > 0.
    """

    x_min: float = 0.0
    x_max: float = 160.0
    half_width: float = 40.0
    rows: int = 8
    cols: int = 8
    thickness_scale: float = 2.0

    def __post_init__(self) -> None:
        real_in("ice_map.x_min", self.x_min)
        real_in("ice_map.x_max", self.x_max, self.x_min, lo_open=True)
        positive("ice_map.half_width", self.half_width)
        integer("ice_map.rows", self.rows, 1)
        integer("ice_map.cols", self.cols, 1)
        positive("ice_map.thickness_scale", self.thickness_scale)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(2, rows, cols): the map's array shape (channels, x, y)."""
        return (2, self.rows, self.cols)

    @property
    def x_edges(self) -> np.ndarray:
        """(rows + 1,) cell edges along ship x [m]."""
        return np.linspace(self.x_min, self.x_max, self.rows + 1)

    @property
    def y_edges(self) -> np.ndarray:
        """(cols + 1,) cell edges along ship y [m] (starboard to port)."""
        return np.linspace(-self.half_width, self.half_width, self.cols + 1)

    @property
    def cell_area(self) -> float:
        """Area of one cell [m^2]."""
        return (self.x_max - self.x_min) * 2.0 * self.half_width / (self.rows * self.cols)

    @property
    def reach(self) -> float:
        """Distance from the reference point to the map's farthest corner [m]."""
        return math.hypot(max(abs(self.x_min), abs(self.x_max)), self.half_width)


def _strip(s: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """int_0^s sqrt(R^2 - u^2) du for s in [-R, R] (arrays broadcast) [m^2]."""
    q = np.clip(s / radius, -1.0, 1.0)
    return 0.5 * radius * radius * (q * np.sqrt(1.0 - q * q) + np.arcsin(q))


def disk_corner_area(x: np.ndarray, y: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Area of the disk of radius R about the origin with s <= x and t <= y [m^2].

    F(x, y) = int_{-R}^{x'} (clip(y, -h, h) + h) ds with h(s) = sqrt(R^2 - s^2) and
    x' = clip(x, -R, R); for y >= 0 the integrand is h + min(y, h), which is h + h for
    |s| >= c = sqrt(R^2 - y^2) and h + y inside; for y < 0, F(x, y) = (the area left of x)
    - F(x, -y) (the reflection t -> -t).

    Args:
        x, y: corner coordinates relative to the disk's centre [m] (arrays broadcast).
        radius: R > 0 [m], broadcast with x and y.

    Returns:
        the area, shaped as the broadcast of the arguments [m^2].
    """
    r = radius
    xc = np.clip(x, -r, r)
    ya = np.abs(y)
    c = np.sqrt(np.maximum(r * r - ya * ya, 0.0))
    low = _strip(-r, r)  # -pi R^2 / 4
    left = _strip(xc, r) - low  # half the disk's area left of x
    upper = (
        left
        + _strip(np.minimum(xc, -c), r)
        - low
        + ya * (np.clip(xc, -c, c) + c)
        + _strip(np.maximum(xc, c), r)
        - _strip(c, r)
    )
    return np.where(y >= 0.0, upper, 2.0 * left - upper)


def disk_cell_areas(
    cx: np.ndarray,
    cy: np.ndarray,
    radius: np.ndarray,
    x_edges: np.ndarray,
    y_edges: np.ndarray,
) -> np.ndarray:
    """Each disk's area in each cell of a rectangular grid (exact).

    Args:
        cx, cy: (n,) disk centres [m].
        radius: (n,) disk radii [m], > 0.
        x_edges: (rows + 1,) increasing cell edges along x [m].
        y_edges: (cols + 1,) increasing cell edges along y [m].

    Returns:
        (n, rows, cols) areas [m^2].
    """
    dx = x_edges[None, :, None] - cx[:, None, None]
    dy = y_edges[None, None, :] - cy[:, None, None]
    f = disk_corner_area(dx, dy, radius[:, None, None])
    cells = f[:, 1:, 1:] - f[:, :-1, 1:] - f[:, 1:, :-1] + f[:, :-1, :-1]
    return np.maximum(cells, 0.0)  # round-off of the differences


def ice_map(
    params: IceMapParams,
    floe_xy: np.ndarray,
    floe_radius: np.ndarray,
    floe_thickness: np.ndarray,
    ref_xy: np.ndarray,
    psi: float,
    period: tuple[float, float] | None = None,
) -> np.ndarray:
    """The map (2, rows, cols) float32 of the ice about a ship (see the module notes).

    Args:
        params: the map's extent and resolution.
        floe_xy: (n, 2) floe centres, world [m].
        floe_radius: (n,) floe plan radii R + r [m], > 0.
        floe_thickness: (n,) floe thicknesses H [m].
        ref_xy: (2,) the hull's reference point, world [m].
        psi: heading [rad].
        period: (length, width) of a periodic domain [m] (the floes' minimum image about
            the ship is taken), or None.

    Returns:
        channel 0 the concentration in [0, 1], channel 1 the mean thickness of the ice in
        the cell divided by ``params.thickness_scale``.
    """
    dx = floe_xy[:, 0] - ref_xy[0]
    dy = floe_xy[:, 1] - ref_xy[1]
    if period is not None:
        dx -= np.round(dx / period[0]) * period[0]
        dy -= np.round(dy / period[1]) * period[1]
    # a floe reaches the map only if its centre is within its radius of the map's disk
    near = dx * dx + dy * dy <= (params.reach + floe_radius) ** 2
    r = np.asarray(floe_radius, dtype=np.float64)[near]
    x, y = rotate_to_ship(dx[near], dy[near], math.cos(psi), math.sin(psi))
    ex, ey = params.x_edges, params.y_edges
    inside = (x + r > ex[0]) & (x - r < ex[-1]) & (y + r > ey[0]) & (y - r < ey[-1])
    out = np.zeros(params.shape, dtype=np.float32)
    if not np.any(inside):
        return out
    cells = disk_cell_areas(x[inside], y[inside], r[inside], ex, ey)
    area = cells.sum(axis=0)
    h = np.asarray(floe_thickness, dtype=np.float64)[near][inside]
    volume = np.tensordot(h, cells, axes=1)
    out[0] = np.clip(area / params.cell_area, 0.0, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_h = np.where(area > 0.0, volume / area, 0.0)
    out[1] = mean_h / params.thickness_scale
    return out
