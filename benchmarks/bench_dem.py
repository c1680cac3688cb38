"""Cost per floe-step of the DEM for floating fields of reference floes (one core).

Fields: N = 500, 5 000, 50 000 reference floes (D = 5 m, H = 0.6 m) in a periodic domain of
aspect 200:70 sized for the concentration, no hull, current 0.4 m/s along +x.
  * "generated": 70 % as generated (jittered lattice, floes drifting with the current);
  * "compacted": 85 %, hex-packed floes touching their neighbours (1 cm overlap) with
    evenly spaced open leads (whole lattice rows removed): compact ice, ~5.6 contacts
    per floe.
Each field runs with level floes and with floes released tilted by up to 3 deg (random
azimuth; they then roll): level floes side by side take the parallel closed form of the core
distance, tilted ones the certified Newton path, so both costs are shown.
Every N is timed over the same simulated window (after 20 warm-up steps), in two parts: the
first 0.5 s, while the compacted field is still dense (~5.2 contacts per floe), and the rest
of ``--sim-seconds`` (default 2 s), after the 1 cm overlaps have pushed floes into the leads
(2.4-4.2 contacts per floe: fewer for level floes and longer windows). Prints ns per
floe-step and mean contacts per floe for both parts, each the best of ``--repeat`` runs of
the same (seeded) field: other tenants of a shared machine slow single runs by up to ~1.5x.
``--parallel`` times the threaded step on NUMBA_NUM_THREADS threads.
Run: python benchmarks/bench_dem.py
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import sim  # noqa: E402
from sim.ice.icefield import generate_ice_field  # noqa: E402
from sim.step.world_step import LOAD_SLICES  # noqa: E402


def _packed_patches(n: int, outer: float, conc: float, rng: np.random.Generator):
    """Hex-packed floes in light contact (1 cm overlap), cut by open leads to ``conc``.

    A periodic hexagonal lattice of spacing 2 R_o - 1 cm (every floe touches its six
    neighbours) fills the box; whole lattice rows are then removed, evenly spaced, until
    the floes cover ``conc`` of the area: compact ice with leads, ~5.6 contacts per floe.

    Returns:
        (positions (n', 2) [m], length [m], width [m]).
    """
    s = 2.0 * outer - 0.01
    h = s * math.sqrt(3.0) / 2.0
    keep_frac = conc / (math.pi * outer**2 / (s * h))
    rows = 2 * round(math.sqrt(n / keep_frac / (200.0 / 70.0) * s / h) / 2)
    rows = max(rows, 4)
    cols = max(4, round(n / keep_frac / rows))
    n_drop = round(rows * (1.0 - keep_frac))
    drop = set(np.round(np.linspace(0, rows, n_drop, endpoint=False)).astype(int).tolist())
    pts = []
    for j in range(rows):
        if j in drop:
            continue
        for i in range(cols):
            pts.append(((i + 0.5 * (j % 2)) * s, (j + 0.5) * h))
    xy = np.array(pts) + rng.uniform(-1e-3, 1e-3, (len(pts), 2))
    return xy, cols * s, rows * h


def _tilted(n: int, tilt: float, rng: np.random.Generator) -> np.ndarray:
    """Unit quaternions (n, 4) (w, x, y, z): tilts uniform in [0, tilt] [rad], random azimuth."""
    a = rng.uniform(0.0, tilt, n)
    az = rng.uniform(0.0, 2.0 * math.pi, n)
    q = np.zeros((n, 4))
    q[:, 0] = np.cos(0.5 * a)
    q[:, 1] = np.sin(0.5 * a) * np.cos(az)
    q[:, 2] = np.sin(0.5 * a) * np.sin(az)
    return q


def make(
    n: int,
    conc: float,
    compact: bool,
    seed: int = 0,
    tilt: float = 0.0,
    shuffle: bool = False,
    sort_interval: float | None = None,
    parallel: bool = False,
) -> sim.Simulation:
    ice = sim.IceParams(concentration=conc)
    outer = 0.5 * ice.floe_diameter
    rng = np.random.default_rng(seed)
    if compact:
        xy, length, width = _packed_patches(n, outer, conc, rng)
    else:
        area = n * math.pi * outer**2 / conc
        width = math.sqrt(area * 70.0 / 200.0)
        length = area / width
        xy = generate_ice_field(rng, length, width, outer, n_floes=n)
    if shuffle:  # floes handed over in random order (e.g. from another tool)
        xy = xy[rng.permutation(len(xy))]
    solver = sim.SolverParams(parallel=parallel)
    if sort_interval is not None:
        solver = sim.SolverParams(sort_interval=sort_interval, parallel=parallel)
    sc = sim.Scenario(
        ice=ice,
        domain=sim.DomainParams(length, width),
        water=sim.WaterParams(current=(0.4, 0.0)),
        solver=solver,
    )
    pos = np.column_stack([xy, np.full(len(xy), sc.level_floe_height)])
    vel = np.zeros_like(pos)
    vel[:, 0] = 0.4
    quat = _tilted(len(pos), tilt, rng) if tilt > 0.0 else None
    return sim.Simulation(sc, positions=pos, velocities=vel, orientations=quat)


def bench(
    n: int,
    conc: float,
    compact: bool,
    seconds: float,
    tilt: float = 0.0,
    first: float = 0.5,
    shuffle: bool = False,
    sort_interval: float | None = None,
    parallel: bool = False,
) -> tuple[float, float, float, float, int, float]:
    """Time one field: ns per floe-step and contacts per floe over [0, first] and the rest.

    Returns:
        (ns first, contacts first, ns rest, contacts rest, floes, realised concentration).
    """
    s = make(
        n, conc, compact, tilt=tilt, shuffle=shuffle, sort_interval=sort_interval,
        parallel=parallel,
    )  # fmt: skip
    s.step(20)  # compile / warm caches
    out = []
    for window in (first, seconds - first):
        steps = max(20, int(round(window / s.dt)))
        t0 = time.perf_counter()
        loads = s.step(steps)
        wall = time.perf_counter() - t0
        out += [
            wall / (steps * s.n_floes) * 1e9,
            float(loads[:, LOAD_SLICES["n_contacts"]].mean() * 2.0 / s.n_floes),
        ]
    area = math.pi * (0.5 * s.scenario.ice.floe_diameter) ** 2 * s.n_floes
    conc = area / (s.scenario.domain.length * s.scenario.domain.width)
    return out[0], out[1], out[2], out[3], s.n_floes, conc


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[500, 5000, 50000])
    p.add_argument("--sim-seconds", type=float, default=2.0)
    p.add_argument(
        "--tilt-deg",
        type=float,
        nargs="+",
        default=[0.0, 3.0],
        help="largest initial floe tilt [deg]; each value is a run (0: level floes)",
    )
    p.add_argument("--repeat", type=int, default=3, help="runs per field; the best is shown")
    p.add_argument(
        "--shuffle",
        action="store_true",
        help="hand the floes over in random order (fields of >= 10 000 floes are then "
        "re-sorted by cell at the first step, see SolverParams.sort_interval)",
    )
    p.add_argument(
        "--no-sort", action="store_true", help="never re-sort the floes by cell (sort_interval 0)"
    )
    p.add_argument(
        "--parallel",
        action="store_true",
        help="the threaded step (SolverParams.parallel) on NUMBA_NUM_THREADS threads "
        "(default 1: set it, e.g. NUMBA_NUM_THREADS=2)",
    )
    a = p.parse_args()
    import numba

    print(f"step: {'threaded' if a.parallel else 'serial'}, {numba.get_num_threads()} thread(s)")
    hdr = (
        f"{'field':>10} {'tilt':>5} {'N':>7} {'C':>6} | first 0.5 s: {'ns/floe-step':>12} "
        f"{'contacts':>8} | rest: {'ns/floe-step':>12} {'contacts':>8}"
    )
    print(hdr)
    for tilt in a.tilt_deg:
        for compact, conc, name in ((False, 0.70, "generated"), (True, 0.85, "compacted")):
            for n in a.sizes:
                runs = [
                    bench(
                        n,
                        conc,
                        compact,
                        a.sim_seconds,
                        math.radians(tilt),
                        shuffle=a.shuffle,
                        sort_interval=0.0 if a.no_sort else None,
                        parallel=a.parallel,
                    )  # fmt: skip
                    for _ in range(max(1, a.repeat))
                ]
                ns0 = min(r[0] for r in runs)
                ns1 = min(r[2] for r in runs)
                _, c0, _, c1, nf, c = runs[0]
                print(
                    f"{name:>10} {tilt:5.1f} {nf:7d} {c:6.3f} | {'':12} {ns0:12.0f} {c0:8.2f} "
                    f"| {'':5} {ns1:12.0f} {c1:8.2f}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
