"""One whole episode of PackIceShip-v0 in process CPU time, per 100 steps.

At the conditions ``reset(seed=SEED)`` draws, random actions (``action_space.seed(SEED)``),
from reset to the episode's end; after one untimed step (the kernels loaded or compiled).
Prints one JSON line: steps, CPU seconds in all, CPU seconds at every 100th step, and the
wall time. CPU time is what a shared machine's other jobs disturb least: compare two codes
by alternating runs of this script. Run: python benchmarks/bench_episode.py [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402

import iceship_env  # noqa: E402, F401


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    env = gym.make("PackIceShip-v0")
    env.reset(seed=a.seed)
    env.action_space.seed(a.seed)
    env.step(env.action_space.sample())
    marks = []
    t0 = time.process_time()
    w0 = time.perf_counter()
    n = 0
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        n += 1
        done = term or trunc
        if n % 100 == 0:
            marks.append(time.process_time() - t0)
    cpu = time.process_time() - t0
    out = {"steps": n, "cpu_s": cpu, "cpu_s_per_100": marks, "wall_s": time.perf_counter() - w0}
    print(json.dumps(out))
    print(f"{n / cpu:.1f} env steps per CPU second; last 100: {100 / (cpu - marks[-1]):.1f}")


if __name__ == "__main__":
    main()
