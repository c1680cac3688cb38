"""Cost of the neighbour-list build on fields of equal and of unequal floes.

For each field and size the packed initial field of a :class:`sim.Simulation` (no hull) is
built, and the world's neighbour-list build (:func:`sim.step.world_step._neighbour_list`, forced to
rebuild) is called from one jitted loop, on the grid the simulation chose
(:func:`sim.contact.broadphase.neighbour_grid`; "levels" 2 when it split the floes) and, with
``--compare``, on the one-level grid with cells from the largest floe (the scheme before the
two-level grid; the same pairs). Printed per field:

  * tests/floe: candidate pairs examined (distance tests) per floe in one build;
  * visits/floe: cell entries read per floe in one build (those skipped as j <= i too);
  * kept/floe: pairs in the list (within R_o,i + R_o,j + skin) per floe;
  * build ns/floe: wall time of one build (cells and pairs) per floe, best of
    ``--repeat``; the broad phase of a step that rebuilds (the per-step displacement
    check adds ~2 ns). It depends on the load of the machine; the counts do not. It
    also depends on the storage order: fields of 10 000 floes or more are re-sorted by
    cell as at the first step; smaller packed fields keep the random order of
    ``pack_floes`` (the homogeneous field comes in the generator's order).

Fields (concentration ``--concentration``, square periodic domain sized for N floes):

  * homogeneous: the paper's floes (D = 2 (R + r) = 5 m, one size);
  * severe: the "severe" env preset's distribution (5-25 m after N(>D) ~ D^-2 in 4
    classes: 6.0-20.2 m; three thicknesses);
  * power law 5-25 m: the same law in 10 classes (5.4-23.6 m), one thickness;
  * few large: 5.1 m floes with 1 % of 24.5 m floes (classes 0 and 39 of 40 bins of
    5-25 m), one thickness.

Run: python benchmarks/broadphase_scaling.py [--sizes 500 2000 5000 20000]
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

import sim  # noqa: E402
from iceship_env.presets import preset  # noqa: E402
from sim.contact.broadphase import grid_shape  # noqa: E402
from sim.contact.forces import STATUS_OVERFLOW  # noqa: E402
from sim.ice.floe_distribution import pack_floes  # noqa: E402
from sim.step.world_step import _neighbour_list  # noqa: E402

SEVERE = preset("severe").floe_distribution
POWER = sim.FloeDistribution(d_min=5.0, d_max=25.0, alpha=2.0, size_classes=10, thicknesses=(1.0,))
FEW = sim.FloeDistribution(d_min=5.0, d_max=25.0, alpha=2.0, size_classes=40, thicknesses=(1.0,))
FEW_LARGE_FRACTION = 0.01


@njit  # not cached: a cached caller outside sim could keep an older sim kernel inlined
def _rebuild(reps, floes, props, buf, prm, scratch):
    """``reps`` forced builds of the neighbour list (timing loop without dispatch)."""
    status, n_pairs = 0, 0
    for _ in range(reps):
        buf.nl_info[0] = 0
        status, n_pairs = _neighbour_list(floes, props, buf, prm, scratch, np.empty((0, 6)))
    return status, n_pairs


def _square(area: float) -> sim.DomainParams:
    side = math.sqrt(area)
    return sim.DomainParams(side, side)


def make_field(kind: str, n: int, conc: float, seed: int) -> sim.Simulation:
    """A packed field of about ``n`` floes of ``kind`` (see the module docstring)."""
    if kind == "homogeneous":
        ice = sim.IceParams(concentration=conc)
        outer = ice.core_radius + ice.dilation_radius
        dom = _square(n * math.pi * outer**2 / conc)
        sc = sim.Scenario(ice=ice, domain=dom, n_floes=n, variant="custom")
        return sim.Simulation(sc, seed=seed)
    if kind in ("severe", "power law 5-25 m"):
        dist = SEVERE if kind == "severe" else POWER
        dom = _square(n * dist.mean_floe_area() / conc)
        sc = sim.Scenario(ice=sim.IceParams(concentration=conc, distribution=dist), domain=dom)
        return sim.Simulation(sc, seed=seed)
    if kind == "few large":
        dist = FEW
        ice = sim.IceParams(concentration=conc, distribution=dist)
        dk = dist.class_diameters
        n_big = max(1, int(round(FEW_LARGE_FRACTION * n)))
        cls = np.zeros(n, np.int64)
        cls[:n_big] = dist.size_classes - 1  # largest first, as pack_floes wants
        area = float(np.sum(math.pi / 4.0 * dk[cls] ** 2))
        dom = _square(area / conc)
        rng = np.random.default_rng(seed)
        xy = pack_floes(rng, dom.length, dom.width, dk[cls] / 2.0, dist)
        sc = sim.Scenario(ice=ice, domain=dom, variant="custom")
        pos = np.column_stack([xy, sc.class_floe_heights()[cls]])
        return sim.Simulation(sc, positions=pos, floe_classes=cls)
    raise ValueError(f"unknown field kind {kind!r}")


def one_level(s: sim.Simulation) -> None:
    """Give ``s`` the one-level neighbour grid: cells no smaller than 2 max R_o + skin."""
    prm = s._prm
    ncx, ncy = grid_shape(prm.length, prm.width, 2.0 * prm.max_outer_radius + prm.skin)
    s._prm = prm._replace(nl_split=prm.max_outer_radius, nlx=ncx, nly=ncy, nbx=0, nby=0)
    s._buf.nl_info[0] = 0


def measure(s: sim.Simulation, repeat: int) -> dict[str, float]:
    """Counts and time of one neighbour-list build on the state of ``s``."""
    if s._sort_steps and s.t == 0.0:
        s._sort_by_cell()  # the storage order of the first step (N >= sort_min_floes)
    s._ensure_cells()
    f, p, b, prm = s._floes, s._props, s._buf, s._prm
    scratch = np.zeros(3)
    n = s.n_floes
    while True:  # grow the pair buffers as the step does
        status, k = _rebuild(1, f, p, b, prm, scratch)
        if status == 0:
            break
        if status != STATUS_OVERFLOW:
            raise RuntimeError(f"neighbour-list build failed with status {status}")
        s._grow(k)
        b = s._buf
    pairs = np.stack([b.pair_i[:k], b.pair_j[:k]], axis=1)
    reps = max(3, int(2e6 / n))
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        _rebuild(reps, f, p, b, prm, scratch)
        best = min(best, time.perf_counter() - t0)
    return {
        "tests": b.nl_counts[0] / n,
        "visits": b.nl_counts[1] / n,
        "kept": k / n,
        "ns": best / (reps * n) * 1e9,
        "levels": 2 if prm.nbx > 0 else 1,
        "pairs": pairs,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 2000, 5000, 20000])
    ap.add_argument(
        "--fields",
        nargs="+",
        default=["homogeneous", "severe", "power law 5-25 m", "few large"],
    )
    ap.add_argument("--concentration", type=float, default=0.7)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--compare", action="store_true", help="also the one-level grid (cells from the largest)"
    )
    a = ap.parse_args()
    head = f"{'field':>18} {'N':>6} {'D [m]':>11} {'levels':>6} | {'tests/floe':>10}"
    print(head + f" {'visits/floe':>11} {'kept/floe':>9} {'build ns/floe':>13}", flush=True)
    for kind in a.fields:
        for n in a.sizes:
            s = make_field(kind, n, a.concentration, a.seed)
            d = s.floe_diameters
            rows = [measure(s, a.repeat)]
            if a.compare and rows[0]["levels"] == 2:
                one_level(s)
                rows.append(measure(s, a.repeat))
                if not np.array_equal(rows[0]["pairs"], rows[1]["pairs"]):
                    raise RuntimeError(f"{kind}, N = {n}: the two grids list other pairs")
            for r in rows:
                print(
                    f"{kind:>18} {s.n_floes:6d} {d.min():5.1f}-{d.max():<5.1f} {r['levels']:6d} | "
                    f"{r['tests']:10.1f} {r['visits']:11.1f} {r['kept']:9.2f} {r['ns']:13.1f}",
                    flush=True,
                )
    print(
        f"timings depend on the machine's load: load average {os.getloadavg()[0]:.2f} on "
        f"{os.cpu_count()} cores; the counts are deterministic"
    )


if __name__ == "__main__":
    main()
