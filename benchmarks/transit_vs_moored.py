"""The transit under way against the moored env at the same number of floes: env steps/s.

Four runs alternated in each round, one process, one numba thread:

* ``transit``: ``PackIceTransit-v0`` moderate at ``reset(seed=0)`` (the course keeper);
* ``transit-py``: the same with every window update run in Python
  (``sim.step.window_run.ENABLED = False``: the step before the quiet updates were passed in
  the kernel; bitwise the same episode);
* ``moored``: ``PackIceShip-v0`` moderate at ``reset(seed=0, options={"concentration": C})``
  (its ``baseline-pid-ff``; C = 0.45 gives the transit's ~430 floes);
* ``moored-drift``: the same with the ice drifting at ``--drift`` m/s along x (1.0 m/s
  makes about the transit's contacts: the like-for-like DEM load; ``--drift 0`` skips it).

Each is stepped ``--warm`` control steps from reset (the ship under way, the moored field
settled) and then timed over ``--steps``. Per run: wall steps/s, the CPU time per env
step (``time.thread_time``: the robust figure on a shared machine), the DEM kernel's CPU
time per env step, the mean floe count, floe-floe and hull contacts; per round the ratios
and the load average::

    python benchmarks/transit_vs_moored.py [--concentration 0.45] [--drift 1.0] [--warm 80]
        [--steps 100] [--rounds 3]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def timed(kind: str, concentration: float, drift: float, warm: int, steps: int) -> dict:
    """Rates and counts of ``steps`` control steps after ``warm`` from reset."""
    import gymnasium as gym
    import numpy as np

    import iceship_env  # noqa: F401
    import sim.step.driver as driver
    import sim.step.window_run as window_run
    from agents.evaluate import make_agent

    window_run.ENABLED = kind != "transit-py"
    if kind.startswith("transit"):
        env = gym.make("PackIceTransit-v0", preset="moderate")
        policy = make_agent("course-keeper", env)
        obs, info = env.reset(seed=0)
    else:
        env = gym.make("PackIceShip-v0", preset="moderate")
        policy = make_agent("baseline-pid-ff", env)
        opts: dict = {"concentration": concentration}
        if kind == "moored-drift":
            opts.update(current_speed=drift, current_direction=0.0)
        obs, info = env.reset(seed=0, options=opts)
    policy.reset()
    s = env.unwrapped.sim
    for _ in range(warm):
        obs, _, _, _, info = env.step(policy(obs))
    in_kernel = [0.0]
    kernels = (driver.world_step, window_run.window_run)

    def clocked(f):
        def g(*args):
            t = time.thread_time()
            out = f(*args)
            in_kernel[0] += time.thread_time() - t
            return out

        return g

    driver.world_step, window_run.window_run = (clocked(f) for f in kernels)
    floes, pairs, hull = [], [], []
    try:
        t0, c0 = time.perf_counter(), time.thread_time()
        for _ in range(steps):
            obs, _, term, _, info = env.step(policy(obs))
            floes.append(s.n_floes)
            pairs.append(int(s._buf.n_prev[0]))
            hull.append(s.n_contacts - pairs[-1])
            if term:
                raise RuntimeError(f"{kind}: terminated ({info.get('termination_reason')})")
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    finally:
        driver.world_step, window_run.window_run = kernels
        window_run.ENABLED = True
    env.close()
    return {
        "rate": steps / wall,
        "cpu": cpu / steps * 1e3,
        "kernel": in_kernel[0] / steps * 1e3,
        "floes": float(np.mean(floes)),
        "pairs": float(np.mean(pairs)),
        "hull": float(np.mean(hull)),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--concentration", type=float, default=0.45)
    p.add_argument("--drift", type=float, default=1.0, help="moored-drift's ice speed [m/s]")
    p.add_argument("--warm", type=int, default=80)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    kinds = ["transit", "transit-py", "moored"] + (["moored-drift"] if a.drift > 0 else [])
    for k in range(a.rounds):
        r = {kind: timed(kind, a.concentration, a.drift, a.warm, a.steps) for kind in kinds}
        for kind, v in r.items():
            print(
                f"round {k + 1} {kind:>12}: {v['rate']:6.1f} steps/s, {v['cpu']:5.2f} ms CPU per "
                f"step (kernel {v['kernel']:5.2f}), {v['floes']:.0f} floes, {v['pairs']:.0f} "
                f"floe-floe and {v['hull']:.1f} hull contacts",
                flush=True,
            )
        t, m = r["transit"], r["moored"]
        line = (
            f"round {k + 1}: transit / moored {t['rate'] / m['rate']:.2f} by wall rate, "
            f"{m['cpu'] / t['cpu']:.2f} by CPU (before: {m['cpu'] / r['transit-py']['cpu']:.2f})"
        )
        if "moored-drift" in r:
            line += f"; / moored at {a.drift:g} m/s drift {r['moored-drift']['cpu'] / t['cpu']:.2f}"
        print(line + f"; load {os.getloadavg()[0]:.1f}", flush=True)


if __name__ == "__main__":
    main()
