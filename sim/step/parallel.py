"""Threaded variants of the world step's per-floe and per-pair kernels (numba ``prange``).

Results are bitwise those of the serial step, for any thread count: the threaded loops run
the serial kernels' own span functions (:func:`hydro_block`,
:func:`sim.step.integrate.integrate_block`, :func:`sim.contact.forces.pair_span`,
:func:`sim.contact.forces.gather_span`) on blocks of floes or pairs, each floe's and pair's
arithmetic on its own, and nothing is summed across threads: the floe-floe forces are
written per pair, then gathered per floe in the order of the sorted pair list; sums over
all floes (the total drag) and the contact-list compaction stay serial, in index order.
The neighbour list's displacement check takes per-block minima and maxima, combined in
block order (exact), and the periodic wrap runs on each block after its integration.

:func:`hydro_block` is also the serial step's call of the hydro span on the step's
structures: here, where both steps reach it, so that :mod:`sim.ice` need not know them.

Separate functions from the serial kernels (numba's cache can load a stale variant when
the decorator options of one function differ). The thread count is numba's
(``NUMBA_NUM_THREADS``, ``numba.set_num_threads``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..contact.broadphase import bound_of_range, displacement_range, wrap_span
from ..contact.forces import gather_span, pair_span
from ..ice.hydro import HydroTable, hydro_span
from ..rotation import normal_of
from .integrate import integrate_block
from .state import Buffers, ContactList, FloeProps, Floes, StepParams

# floes (or pairs) per block of a threaded loop: one kernel call, whose array arguments
# cost a reference-count round trip each, per block instead of per floe
BLOCK = 256


@njit(cache=True)
def n_blocks(n: int) -> int:
    """Blocks of ``BLOCK`` items that cover n items."""
    return (n + BLOCK - 1) // BLOCK


@njit(cache=True, parallel=True)
def normals_into_par(quat: np.ndarray, out: np.ndarray) -> None:
    """Threaded :func:`sim.rotation.normals_into`."""
    for i in prange(quat.shape[0]):
        nx, ny, nz = normal_of(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        out[i, 0] = nx
        out[i, 1] = ny
        out[i, 2] = nz


@njit(cache=True, inline="always")  # a call would pay for each array of the structures
def hydro_block(
    lo: int, hi: int, floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams,
    table: HydroTable, current: np.ndarray,
) -> None:  # fmt: skip
    """:func:`sim.ice.hydro.hydro_span` of floes lo .. hi - 1 on the step's structures.

    Reads ``buf.normals``; overwrites the floes' rows of ``buf.force``, ``buf.torque``,
    ``buf.v_sub`` and ``buf.par_drag`` (their drag [N]). ``current``: (3,) [m/s]. The serial
    step calls it on all floes.
    """
    hydro_span(
        lo, hi, floes.pos, buf.normals, floes.vel, floes.omega, props.kind, current, table.h0,
        table.dh, table.dalpha, table.vma, table.rot_len, prm.rho_w, prm.gravity,
        prm.drag_coef, buf.force, buf.torque, buf.v_sub, buf.par_drag,
    )  # fmt: skip


@njit(cache=True, parallel=True)
def hydro_loads_par(
    floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams, table: HydroTable,
    current: np.ndarray,
) -> None:  # fmt: skip
    """Threaded :func:`hydro_block` over all floes, in blocks of ``BLOCK``."""
    n = floes.pos.shape[0]
    for b in prange(n_blocks(n)):
        hydro_block(b * BLOCK, min(n, (b + 1) * BLOCK), floes, props, buf, prm, table, current)


@njit(cache=True, parallel=True)
def integrate_floes_par(
    floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams, current_accel: np.ndarray
) -> None:
    """Threaded :func:`sim.step.integrate.integrate_block`, then the periodic wrap, in blocks.

    Each block's floes are wrapped (:func:`sim.contact.broadphase.wrap_span`) right after their
    integration: per floe the same operations as the serial integration of all floes
    followed by :func:`sim.contact.broadphase.wrap_periodic`.
    """
    n = floes.pos.shape[0]
    for b in prange(n_blocks(n)):
        lo = b * BLOCK
        hi = min(n, (b + 1) * BLOCK)
        integrate_block(lo, hi, floes, props, buf, prm, current_accel)
        wrap_span(lo, hi, floes.pos, prm.length, prm.width)


@njit(cache=True, parallel=True)
def displacement_bound_par(
    pos: np.ndarray,
    ref: np.ndarray,
    length: float,
    width: float,
    out: np.ndarray,
    part: np.ndarray,
) -> float:
    """Threaded :func:`sim.contact.broadphase.displacement_bound`: block ranges, combined in order.

    The per-axis minima and maxima of the blocks (:func:`sim.contact.broadphase.displacement_range`)
    are combined in block order with the same ``min``/``max``, which gives the bits of the
    serial range (both keep the first of equal values and ignore NaN). ``part``:
    (>= :func:`n_blocks` (n), 6) scratch of the block ranges [m].
    """
    n = pos.shape[0]
    if n == 0:
        return 0.0
    nb = n_blocks(n)
    for b in prange(nb):
        r = displacement_range(b * BLOCK, min(n, (b + 1) * BLOCK), pos, ref, length, width)
        for a in range(6):
            part[b, a] = r[a]
    lo0 = lo1 = lo2 = np.inf
    hi0 = hi1 = hi2 = -np.inf
    for b in range(nb):
        lo0 = min(lo0, part[b, 0])
        hi0 = max(hi0, part[b, 1])
        lo1 = min(lo1, part[b, 2])
        hi1 = max(hi1, part[b, 3])
        lo2 = min(lo2, part[b, 4])
        hi2 = max(hi2, part[b, 5])
    return bound_of_range(lo0, hi0, lo1, hi1, lo2, hi2, out)


@njit(cache=True, parallel=True)
def pair_forces_par(
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    prm: StepParams,
    prev: ContactList,
    n_pairs: int,
) -> None:
    """Threaded :func:`sim.contact.forces.pair_span` over all candidate pairs, in blocks."""
    for b in prange(n_blocks(n_pairs)):
        pair_span(b * BLOCK, min(n_pairs, (b + 1) * BLOCK), floes, props, buf, prm, prev)


@njit(cache=True, parallel=True)
def gather_pair_forces_par(buf: Buffers) -> None:
    """Threaded :func:`sim.contact.forces.gather_span` over all floes, in blocks."""
    n = buf.force.shape[0]
    for b in prange(n_blocks(n)):
        gather_span(b * BLOCK, min(n, (b + 1) * BLOCK), buf)
