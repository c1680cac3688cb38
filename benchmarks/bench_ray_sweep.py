"""Sweep speedup on local Ray (and the process pool): 1 against 2 workers.

``--cases`` cases of ``--duration`` s of the paper's reference case (seeds 0, 1, ...) run
through :func:`sim.study.backends.map_cases`, for each backend and worker count. Printed per run:
the wall time of the whole map (for Ray including starting and stopping the local
instance; the numba cache is warmed once before all runs), the summed in-case wall time,
and the speedup of 2 workers over 1, and the cost of starting and stopping local Ray alone.
The machine's load average is printed too: the cores
are shared, and another process's load shows in the figures.

Run: python benchmarks/bench_ray_sweep.py [--cases 4] [--duration 60] [--backends ray process]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import sim  # noqa: E402
from sim.study.backends import import_ray, map_cases, ray_init, warm_numba  # noqa: E402


def reference_case(case: tuple[int, float]) -> dict:
    """One reference case: (seed, duration [s]) -> F_max (x) [N] and the case's wall time [s]."""
    seed, duration = case
    t0 = time.perf_counter()
    h = sim.Simulation(sim.Scenario.paper_reference(), seed=seed).run(duration)
    st = sim.study.loads.peak_statistics(h.t, h.force)
    return {"seed": seed, "F_max_x": float(st.F_max[0]), "wall_s": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=4)
    ap.add_argument("--duration", type=float, default=60.0, help="simulated time per case [s]")
    ap.add_argument("--backends", nargs="+", default=["ray", "process"])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    cases = [(s, args.duration) for s in range(args.cases)]
    print(f"python {platform.python_version()}, os.cpu_count() = {os.cpu_count()}")
    if "ray" in args.backends:
        ray = import_ray(local=True)  # not a bare import: set up the loopback-only node first
        print(f"ray {ray.__version__}")
        t0 = time.perf_counter()
        ray_init(None, 2)
        ray.shutdown()
        print(f"local Ray start + stop alone (2 CPUs): {time.perf_counter() - t0:.1f} s")
    print(f"{args.cases} cases x {args.duration:g} s simulated (reference case, seeds 0..)")
    t0 = time.perf_counter()
    warm_numba()
    print(f"numba warm-up in the driver: {time.perf_counter() - t0:.1f} s")
    results = {}
    for backend in args.backends:
        for w in args.workers:
            load = os.getloadavg()[0]
            t0 = time.perf_counter()
            rows = dict(map_cases(reference_case, cases, backend=backend, workers=w, warm=None))
            wall = time.perf_counter() - t0
            results[backend, w] = (wall, rows)
            in_case = sum(r["wall_s"] for r in rows.values())
            print(
                f"{backend:>8} workers={w}: wall {wall:6.1f} s, in-case sum {in_case:6.1f} s, "
                f"load average before {load:.2f}"
            )
        ws = sorted(args.workers)
        if len(ws) > 1:
            base = results[backend, ws[0]][0]
            for w in ws[1:]:
                sp = base / results[backend, w][0]
                print(f"{backend:>8} speedup {w} vs {ws[0]} workers: {sp:.2f}")
    # every backend and worker count gives the same loads (bitwise)
    ref = None
    for (backend, w), (_, rows) in results.items():
        f = [rows[i]["F_max_x"] for i in sorted(rows)]
        if ref is None:
            ref = f
        same = f == ref
        print(f"{backend:>8} workers={w}: F_max_x per case equal to the first run: {same}")


if __name__ == "__main__":
    main()
