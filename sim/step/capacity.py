"""What a periodic domain can hold: the hull's reach and the memory of the floe field.

Frame: world x, y horizontal in the periodic domain [0, L_x) x [0, L_y); the hull frame has
x' to the bow, y' to port (see :mod:`sim.ship.hull`).

Both checks run when a :class:`sim.Simulation` is built (and when the env is made), before
any floe is placed, so that a set-up that cannot give a meaningful result is refused with a
message instead of running on to wrong loads or exhausting the memory.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

# Memory held per floe by a running simulation [bytes]: the state, its per-floe constants
# and scratch arrays and the contact buffers (4 pairs a floe to start). Measured with
# tracemalloc: 2.95 kB at the peak of the first steps of a 35 651-floe field (1 km x 1 km,
# C = 0.7, D = 5 m); rounded up for the contact lists' growth in a compressed pack.
BYTES_PER_FLOE = 4096
# The share of the machine's physical memory a field may take.
MEMORY_FRACTION = 0.5


def physical_memory() -> int:
    """The machine's physical memory [bytes] (0 when the system does not say)."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX systems
        return 0


def max_floes(memory: int | None = None) -> int:
    """The largest floe count a simulation may hold.

    MEMORY_FRACTION of ``memory`` [bytes] (default the machine's physical memory) at
    BYTES_PER_FLOE each: on a 23 GiB machine 3.0 million floes (10^6 floes need 4.1 GB).
    """
    mem = physical_memory() if memory is None else int(memory)
    if mem <= 0:
        return 1 << 62  # unknown: no bound
    return int(MEMORY_FRACTION * mem) // BYTES_PER_FLOE


def check_field_memory(n_floes: int, what: str = "domain") -> None:
    """Refuse a field of ``n_floes`` floes whose memory would exceed :func:`max_floes`.

    Args:
        n_floes: the planned floe count.
        what: the parameter named in the message.

    Raises:
        ValueError: the field would need more than MEMORY_FRACTION of the physical memory.
    """
    n_max = max_floes()
    if n_floes > n_max:
        need = n_floes * BYTES_PER_FLOE
        raise ValueError(
            f"{what} too large: the field would hold {n_floes:.3g} floes, about "
            f"{need / 2**30:.3g} GiB at {BYTES_PER_FLOE} bytes per floe; at most {n_max} floes "
            f"({MEMORY_FRACTION:.0%} of this machine's {physical_memory() / 2**30:.3g} GiB)"
        )


def planned_floes(
    length: float, width: float, outer_radius: float, concentration: float, n_floes: int | None
) -> int:
    """The floe count a field will have (an upper bound: the hull's area is not removed).

    Args:
        length, width: the domain [m].
        outer_radius: floe radius R + r [m].
        concentration: areal fraction (used when ``n_floes`` is None).
        n_floes: an explicit count, or None.
    """
    if n_floes is not None:
        return int(n_floes)
    return round(concentration * length * width / (math.pi * outer_radius**2))


def hull_reach(geometry: Any, heading: float | None) -> tuple[float, float]:
    """Horizontal reach of the hull from its reference point [m], world x and y.

    Args:
        geometry: the built hull (``sim.ship.hull.HullGeometry``: disk centres (m, 3), R, r).
        heading: the hull's yaw [rad]; None: it can turn, the reach of every heading (the
            radius of the circle it sweeps about its reference point).

    Returns:
        (reach_x, reach_y): the largest |x|, |y| of a point of the hull about the reference
        point (each disk bounded by its horizontal radius R + r).
    """
    c = np.asarray(geometry.centres, dtype=float)
    rad = np.asarray(geometry.core_radius, dtype=float) + np.asarray(
        geometry.dilation_radius, dtype=float
    )
    if heading is None:
        r = float(np.max(np.hypot(c[:, 0], c[:, 1]) + rad))
        return r, r
    co, si = math.cos(heading), math.sin(heading)
    x = co * c[:, 0] - si * c[:, 1]
    y = si * c[:, 0] + co * c[:, 1]
    return float(np.max(np.abs(x) + rad)), float(np.max(np.abs(y) + rad))


def check_hull_fits(
    geometry: Any, heading: float | None, length: float, width: float, floe_outer: float
) -> None:
    """Refuse a domain the hull does not fit in along x or y.

    A floe touching the hull is found through its periodic image nearest the hull's
    reference point, which is unique only within half the domain: a floe touches the hull
    closer than (the hull's reach + its radius), which must not exceed L/2 along x and W/2
    along y (for a hull that can turn, in every heading).

    Args:
        geometry: the built hull.
        heading: its yaw [rad], or None when it can turn (a free vessel).
        length, width: the domain [m].
        floe_outer: the floe radius R + r [m].

    Raises:
        ValueError: naming ``domain``, the hull's size and the least domain it needs.
    """
    rx, ry = hull_reach(geometry, heading)
    need_x, need_y = 2.0 * (rx + floe_outer), 2.0 * (ry + floe_outer)
    if length < need_x or width < need_y:
        turning = "turning in any heading" if heading is None else f"at heading {heading:.4g} rad"
        raise ValueError(
            f"domain {length:g} m x {width:g} m cannot hold the hull "
            f"({float(geometry.length):.4g} m long, {float(geometry.beam):.4g} m beam, "
            f"{turning}): with {floe_outer:g} m floes it needs domain.length >= {need_x:.4g} m "
            f"and domain.width >= {need_y:.4g} m"
        )
