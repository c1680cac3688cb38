"""The straight course keeper held at other speeds: what the navigation's score rewards.

Runs ``PackIceNavigation-v0`` under the ``straight`` baseline (agents.navigation) with its
speed over ground set to each ``--speeds`` value, on training seeds (not the benchmark's),
and prints per episode and per speed: success, time, ice work, propulsion energy and the
two penalties of the reward they give (the env's weights and scales: by default ice work /
10 MJ + energy / 100 MJ).

Run: python benchmarks/navigation_speed.py --preset moderate --speeds 1.5 1.0 0.7
     [--seeds 101 202 303]
"""

from __future__ import annotations

import argparse
import json
import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402

import iceship_env  # noqa: E402, F401
from agents.navigation import NavigationKeeper, Straight  # noqa: E402
from agents.navigation_task import run_navigation_episode  # noqa: E402
from iceship_env.seeds import TRAINING_SEED_BOUND  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="moderate", choices=("calm", "moderate", "severe"))
    ap.add_argument("--speeds", type=float, nargs="+", default=[1.5, 1.0, 0.7])
    ap.add_argument("--seeds", type=int, nargs="+", default=[101, 202, 303])
    a = ap.parse_args()
    if any(not 0 <= s < TRAINING_SEED_BOUND for s in a.seeds):
        ap.error(f"--seeds must be training seeds in [0, {TRAINING_SEED_BOUND})")
    if any(not 0.0 < v <= 5.0 for v in a.speeds):
        ap.error("--speeds must be in (0, 5] m/s")
    for speed in a.speeds:
        rows = []
        for seed in a.seeds:
            env = gym.make("PackIceNavigation-v0", preset=a.preset)
            nav = NavigationKeeper.from_env(env)
            nav.speed = speed
            m = run_navigation_episode(env, Straight(nav), seed)["metrics"]
            u = env.unwrapped  # the reward's own weights and scales [J]
            w, sc = u.navigation.reward_weights, u.reward_scales
            env.close()
            row = {k: m[k] for k in ("seed", "success", "time_s", "ice_work_MJ",
                                     "propulsion_energy_MJ")}  # fmt: skip
            row["penalties"] = (
                w["ice_work"] * m["ice_work_MJ"] * 1e6 / sc["work_scale"]
                + w["energy"] * m["propulsion_energy_MJ"] * 1e6 / sc["energy_scale"]
            )
            rows.append(row)
            print(json.dumps({"speed_mps": speed, **row}), flush=True)
        n = len(rows)
        print(
            f"{a.preset} {speed:.2f} m/s: goal {sum(r['success'] for r in rows)}/{n}, "
            f"time {sum(r['time_s'] for r in rows) / n:.0f} s, ice work "
            f"{sum(r['ice_work_MJ'] for r in rows) / n:.1f} MJ, energy "
            f"{sum(r['propulsion_energy_MJ'] for r in rows) / n:.0f} MJ, penalties "
            f"{sum(r['penalties'] for r in rows) / n:.1f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
