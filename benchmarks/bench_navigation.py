"""Speed of PackIceNavigation-v0 and of its planner on one core.

* replan: the planner's ``replan`` (map cost + grid A* + the path to the channel frame) on
  the observations of a seeded episode of each preset (the straight course keeper drives),
  median and largest time over ``--steps`` control steps [ms];
* env steps/s: the same episode's control steps per second of wall time (the DEM, the
  window's updates, the map), excluding the reset, with the floe count in the window.

Run: python benchmarks/bench_navigation.py [--steps 120] [--preset calm moderate severe]
     [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=120)
    ap.add_argument("--preset", nargs="+", default=["calm", "moderate", "severe"])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    import gymnasium as gym
    import numpy as np

    import iceship_env  # noqa: F401
    from agents.navigation import make_policy

    for preset in args.preset:
        env = gym.make("PackIceNavigation-v0", preset=preset)
        straight, planner = make_policy("straight", env), make_policy("planner", env)
        obs, info = env.reset(seed=args.seed)
        straight.reset()
        planner.reset()
        replans, floes = [], []
        t0 = time.perf_counter()
        env_time = 0.0
        for _ in range(args.steps):
            x = planner.nav.state(obs)
            t = time.perf_counter()
            planner.replan(x, obs["ice_map"])
            replans.append(time.perf_counter() - t)
            a = straight(obs)
            t = time.perf_counter()
            obs, _, term, trunc, info = env.step(a)
            env_time += time.perf_counter() - t
            floes.append(info["n_floes"])
            if term or trunc:
                break
        n = len(replans)
        ms = 1e3 * np.array(replans)
        wall = time.perf_counter() - t0
        print(f"{preset}: {n} steps, env {n / env_time:.2f} steps/s (wall {wall:.1f} s), "
              f"floes {int(np.mean(floes))} (max {max(floes)}), replan median "
              f"{np.median(ms):.2f} ms, max {ms.max():.2f} ms")  # fmt: skip
        env.close()


if __name__ == "__main__":
    main()
