"""``iceship benchmark`` on local Ray and on the process pool: 1 against 2 workers.

A short benchmark (``--agent``, one preset, ``--episodes`` episodes of ``--duration`` s,
spread mooring) through :func:`agents.benchmark.benchmark` for each backend and worker
count, each into a fresh directory. Printed per run: the wall time of the whole benchmark
(for Ray including starting and stopping the local instance; the numba cache is warmed
once before all runs), the speedup of 2 workers over 1, whether ``benchmark.json`` equals
the first run's, and the machine's load average before the run (the cores are shared).

Run: python benchmarks/bench_benchmark_backends.py [--episodes 4] [--duration 60]
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from agents.benchmark import benchmark  # noqa: E402
from sim.study.backends import import_ray, warm_numba  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agent", default="baseline")
    ap.add_argument("--preset", default="calm")
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--duration", type=float, default=60.0, help="episode length [s]")
    ap.add_argument("--backends", nargs="+", default=["ray", "process"])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    print(f"python {platform.python_version()}, os.cpu_count() = {os.cpu_count()}")
    if "ray" in args.backends:  # (Ray's start + stop alone: benchmarks/bench_ray_sweep.py)
        print(f"ray {import_ray(local=True).__version__}")  # the loopback-only node first
    print(f"{args.agent}, {args.preset}, {args.episodes} episodes x {args.duration:g} s")
    t0 = time.perf_counter()
    warm_numba()
    print(f"numba warm-up in the driver: {time.perf_counter() - t0:.1f} s")
    walls, texts = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for backend in args.backends:
            for w in args.workers:
                out = Path(tmp) / f"{backend}{w}"
                load = os.getloadavg()
                t0 = time.perf_counter()
                benchmark([args.agent], [args.preset], ["spread"], out, episodes=args.episodes,
                          duration=args.duration, jobs=w, quiet=True, backend=backend)  # fmt: skip
                walls[backend, w] = time.perf_counter() - t0
                texts[backend, w] = (out / "benchmark.json").read_text()
                la = " / ".join(f"{x:.2f}" for x in load)
                print(f"{backend:>8} workers={w}: wall {walls[backend, w]:6.1f} s, "
                      f"load average before {la} (1/5/15 min)")  # fmt: skip
            ws = sorted(args.workers)
            for w in ws[1:]:
                sp = walls[backend, ws[0]] / walls[backend, w]
                print(f"{backend:>8} speedup {w} vs {ws[0]} workers: {sp:.2f}")
    first = next(iter(texts.values()))
    for key, text in texts.items():
        print(f"{key[0]:>8} workers={key[1]}: benchmark.json equal to the first run's: "
              f"{text == first}")  # fmt: skip


if __name__ == "__main__":
    main()
