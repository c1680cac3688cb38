"""The transit under way against the moored env at the same number of floes: env steps/s.

``PackIceTransit-v0`` moderate at ``reset(seed=0)`` (the course keeper) and
``PackIceShip-v0`` moderate at ``reset(seed=0, options={"concentration": C})`` (its
``baseline-pid-ff``; C = 0.45 gives the transit's ~430 floes), each stepped ``--warm``
control steps from reset (the ship under way, the moored field settled) and then timed
over ``--steps``; alternated for ``--rounds`` rounds, one process, one numba thread.
Prints steps/s, the mean floe count of each and their ratio, with the load average::

    python benchmarks/transit_vs_moored.py [--concentration 0.45] [--warm 80] [--steps 100]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def timed(kind: str, concentration: float, warm: int, steps: int) -> tuple[float, float]:
    """(env steps/s, mean floes) of ``steps`` control steps after ``warm`` from reset."""
    import gymnasium as gym
    import numpy as np

    import iceship_env  # noqa: F401
    from agents.evaluate import make_agent

    if kind == "transit":
        env = gym.make("PackIceTransit-v0", preset="moderate")
        policy = make_agent("course-keeper", env)
        obs, info = env.reset(seed=0)
    else:
        env = gym.make("PackIceShip-v0", preset="moderate")
        policy = make_agent("baseline-pid-ff", env)
        obs, info = env.reset(seed=0, options={"concentration": concentration})
    policy.reset()
    for _ in range(warm):
        obs, _, _, _, info = env.step(policy(obs))
    floes = []
    t0 = time.perf_counter()
    for _ in range(steps):
        obs, _, _, _, info = env.step(policy(obs))
        floes.append(env.unwrapped.sim.n_floes)
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate, float(np.mean(floes))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--concentration", type=float, default=0.45)
    p.add_argument("--warm", type=int, default=80)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    for k in range(a.rounds):
        t, tn = timed("transit", a.concentration, a.warm, a.steps)
        m, mn = timed("moored", a.concentration, a.warm, a.steps)
        print(
            f"round {k + 1}: transit {t:.1f} steps/s ({tn:.0f} floes), moored {m:.1f} steps/s "
            f"({mn:.0f} floes), transit / moored {t / m:.2f}, load {os.getloadavg()[0]:.1f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
