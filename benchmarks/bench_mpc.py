"""Time the load-aware station keeper's step (the MPC's OSQP solve and all) on one core.

Records the observations of one episode (the PID with feedforward acting, so that every
controller meets the same states), then feeds them to a fresh ``baseline`` (MPC) keeper and
times each ``act`` call: median and 95th percentile [ms], of the thread's CPU time (what
one core spends: on a shared machine the wall time also counts the other processes'
turns) and of the wall time. The target is a median of at most
5 ms per control step. Also checks that a second pass gives the same actions (determinism).

    NUMBA_NUM_THREADS=1 python benchmarks/bench_mpc.py --mooring spread --preset severe

``--tension-weight 0`` times the keeper without the line-tension term (spread), for the
ratio of the two on the same observations.
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import iceship_env  # noqa: F401
from agents.station_keeping import make_policy


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mooring", default="spread")
    p.add_argument("--preset", default="severe")
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--seed", type=int, default=2**31 + 2000)
    p.add_argument(
        "--tension-weight",
        type=float,
        nargs="+",
        default=[1.0],
        help="the line-tension term's weight(s), timed in turn (0: without it)",
    )
    a = p.parse_args()
    env = gym.make("PackIceShip-v0", preset=a.preset, mooring=a.mooring,
                   max_episode_steps=a.steps)  # fmt: skip
    ff = make_policy("baseline-pid-ff", env)
    obs, _ = env.reset(seed=a.seed)
    seq = [obs]
    for _ in range(a.steps - 1):
        obs, _, term, trunc, _ = env.step(ff(obs))
        if term or trunc:
            break
        seq.append(obs)
    for tw in a.tension_weight:
        keeper = make_policy("baseline", env, tension_weight=tw)
        times, walls, acts = [], [], []
        for o in seq:
            t, w = time.thread_time(), time.perf_counter()
            acts.append(keeper(o))
            times.append(time.thread_time() - t)
            walls.append(time.perf_counter() - w)
        keeper.reset()
        same = all(np.array_equal(keeper(o), x) for o, x in zip(seq, acts, strict=True))
        ms, wall = 1e3 * np.array(times), 1e3 * np.array(walls)
        term = type(keeper.mpc).__name__
        print(f"{a.mooring} {a.preset} ({term}, tension weight {tw:g}): {len(seq)} control "
              f"steps, MPC horizon {keeper.horizon}: act CPU median {np.median(ms):.2f} ms, "
              f"p95 {np.percentile(ms, 95):.2f} ms, max {ms.max():.2f} ms; wall median "
              f"{np.median(wall):.2f} ms, p95 {np.percentile(wall, 95):.2f} ms; same actions "
              f"on a second pass: {same}")  # fmt: skip


if __name__ == "__main__":
    main()
