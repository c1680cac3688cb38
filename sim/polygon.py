"""Plane polygons (k, 2) of vertices [m]: their check and their signed area."""

from __future__ import annotations

import numpy as np


def as_polygon(name: str, poly: object) -> np.ndarray:
    """The vertices (k, 2) [m] of a polygon as a new float array, checked.

    Raises:
        ValueError: naming ``name``, unless ``poly`` is (k, 2), k >= 3, finite.
    """
    try:
        p = np.array(poly, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a (k, 2) array of polygon vertices [m]") from exc
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 3:
        raise ValueError(
            f"{name} must be a (k, 2) array of polygon vertices with k >= 3, got shape {p.shape}"
        )
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must contain finite vertex coordinates")
    return p


def polygon_area(poly: np.ndarray) -> float:
    """Signed area of a simple polygon by the shoelace formula [m^2].

    Args:
        poly: (k, 2) vertices [m], k >= 3, the last vertex joined to the first.

    Returns:
        The area, positive for counter-clockwise vertices and negative for clockwise ones.
    """
    p = as_polygon("poly", poly)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
