"""Speed of PackIceShip-v0 on one core: env steps per second and the warm start.

* steps/s: the default ``gym.make("PackIceShip-v0")`` at the paper's conditions (C = 0.7,
  D = 5 m, H = 0.6 m, 0.4 m/s; ``--random-conditions`` for a drawn set), its field printed
  (domain, floe count, DEM dt, substeps per control step), random actions, after a short
  warm-up, excluding resets; also the raw DEM cost of the same field for comparison.
* a full episode: steps/s over one whole episode from reset (``max_episode_steps``
  control steps, the same actions), overall and per 100 steps. The first ``--steps`` from
  reset are the episode's cheapest part: the floes start level and at rest, so the hydro
  table takes its 1-D lookup and the free rotation is skipped, and the ice has not yet piled
  up at the bow; later every floe carries some tilt and spin and the bow holds a pile, so
  an RL run's rate is the episode's, not the first window's (``--no-episode`` skips it).
* ``--num-envs K``: K copies in ``gym.make_vec(..., vectorization_mode="async")`` (one
  process and one numba thread each), one episode each from reset: total env steps/s,
  the throughput an RL run gets from K cores.
* warm start: ``gym.make`` + ``reset`` in a fresh interpreter with the numba cache filled
  (a first run fills it), including the imports, median of ``--warm-runs`` runs.

``--preset calm|moderate|severe`` times that condition preset instead, at the conditions
drawn for ``--seed`` (the severe preset's heterogeneous field included).

``--env PackIceTransit-v0`` times the transit (its presets, at drawn conditions; any
``--policy`` but random is the course keeper, so that the ship is under way and the window
moves; ``PackIceNavigation-v0`` likewise): also the window's size, the floes in it, its
updates (those run in Python, which drop the wake or let the tiles' fresh ice in, and the
quiet ones passed in the kernel, :mod:`sim.step.window_run`) and their share of the step.

Run: python benchmarks/bench_env.py [--steps 100] [--warm-runs 3] [--preset NAME]
     [--no-episode] [--num-envs K]
     [--env PackIceShip-v0|PackIceTransit-v0|PackIceNavigation-v0]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from iceship_env.conditions import paper_conditions  # noqa: E402 (after the thread count)

# the paper's conditions on the default 200 m x 100 m domain
NOMINAL = paper_conditions()

WARM = r"""
import os, time
os.environ["NUMBA_NUM_THREADS"] = "1"
t0 = time.perf_counter()
import gymnasium as gym
import iceship_env
env = gym.make("{env_id}")
env.reset(seed=0)
print(time.perf_counter() - t0)
"""


def warm_start(runs: int, env_id: str) -> list[float]:
    out = []
    code = WARM.replace("{env_id}", env_id)
    for _ in range(runs + 1):  # the first fills the numba cache (if it is not yet)
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(r.stderr)
        out.append(float(r.stdout.strip().splitlines()[-1]))
    return out[1:]


def episode(env, seed: int, opts, act, obs: list, restart=None) -> None:
    """Print steps/s over one whole episode from reset, overall and per 100 steps.

    ``act()`` gives the next action (it may read ``obs[0]``, the last observation);
    ``restart()``, if given, resets the policy's state with the episode.
    """
    first, _ = env.reset(seed=seed, options=opts)
    obs[0] = first
    env.action_space.seed(seed)
    if restart is not None:
        restart()

    limit = env.spec.max_episode_steps or 600
    marks = []
    n = 0
    t0 = tl = time.perf_counter()
    while n < limit:
        ob, _, term, trunc, _ = env.step(act())
        obs[0] = ob
        n += 1
        if n % 100 == 0:
            now = time.perf_counter()
            marks.append(100.0 / (now - tl))
            tl = now
        if term or trunc:
            break
    wall = time.perf_counter() - t0
    print(
        f"full episode from reset: {n / wall:8.1f} env steps/s ({n} steps, {wall:.2f} s"
        f"{'' if n == limit else ', ended early'}); per 100 steps: "
        + ", ".join(f"{m:.1f}" for m in marks)
    )


def vectorised(k: int, seed: int, opts, preset: str | None, env_id: str) -> None:
    """Print the total env steps/s of ``k`` async copies, one episode each."""
    import gymnasium as gym
    import numpy as np

    kw = {} if preset is None else {"preset": preset}
    envs = gym.make_vec(env_id, num_envs=k, vectorization_mode="async", **kw)
    try:
        envs.reset(seed=[seed + i for i in range(k)], options=opts)
        envs.action_space.seed(seed)
        limit = envs.spec.max_episode_steps or 600
        done = np.zeros(k, dtype=bool)
        n = 0
        t0 = time.perf_counter()
        for _ in range(limit):  # no copy finishes before the limit unless terminated
            _, _, term, trunc, _ = envs.step(envs.action_space.sample())
            n += int(np.count_nonzero(~done))
            done |= term | trunc
            if done.all():
                break
        wall = time.perf_counter() - t0
    finally:
        envs.close()
    print(
        f"{k} async copies, one episode each: {n / wall:8.1f} env steps/s in all "
        f"({n} steps, {wall:.2f} s; {n / wall / k:.1f} per copy)"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--steps", type=int, default=100, help="timed env steps")
    p.add_argument("--warm-runs", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--random-conditions",
        dest="nominal",
        action="store_false",
        help="time the conditions drawn for --seed instead of the paper's (nominal) ones",
    )
    p.add_argument("--preset", default=None, help="a condition preset, at drawn conditions")
    p.add_argument(
        "--policy",
        choices=["random", "baseline", "baseline-pid-ff"],
        default="random",
        help="the actions: random (default), the baseline controller (the MPC station "
        "keeper) or baseline-pid-ff (the PID with ice-load feedforward); a controller keeps "
        "the ship in the watch circle, so a severe episode is timed over all --steps",
    )
    p.add_argument(
        "--no-episode",
        dest="episode",
        action="store_false",
        help="skip the full-episode figure",
    )
    p.add_argument(
        "--num-envs",
        type=int,
        default=0,
        help="also time K async copies (one process each), one episode each (0: skip)",
    )
    p.add_argument(
        "--env",
        choices=["PackIceShip-v0", "PackIceTransit-v0", "PackIceNavigation-v0"],
        default="PackIceShip-v0",
    )
    a = p.parse_args()
    if a.num_envs < 0:
        p.error(f"--num-envs must be an integer >= 0, got {a.num_envs}")

    import gymnasium as gym

    import iceship_env  # noqa: F401

    transit = a.env in ("PackIceTransit-v0", "PackIceNavigation-v0")
    if a.preset is not None or transit:
        a.nominal = False
    env = gym.make(a.env, **({} if a.preset is None else {"preset": a.preset}))
    opts = NOMINAL if a.nominal else None
    t0 = time.perf_counter()
    first_obs, _ = env.reset(seed=a.seed, options=opts)
    t_reset_first = time.perf_counter() - t0
    u = env.unwrapped
    s = u.sim
    c = u.conditions
    print(
        f"field: domain {s.scenario.domain.length:g} m x {s.scenario.domain.width:g} m, "
        f"{s.n_floes} floes (C = {c.concentration:.3f}, D = {c.floe_diameter:g} m, "
        f"H = {c.thickness:g} m), drift {c.current_speed:.2f} m/s, DEM dt = {u.dem_dt:g} s, "
        f"{u.substeps} substeps per {u.dt:g} s control step, mooring "
        f"{s.scenario.vessel.mooring.kind if s.scenario.vessel else 'fixed'}"
    )
    env.action_space.seed(a.seed)
    controlled = a.policy != "random"
    if controlled:
        from agents.course_keeper import CourseKeeper
        from agents.station_keeping import make_policy

        ctrl = CourseKeeper.from_env(env) if transit else make_policy(a.policy, env)
        ctrl.reset()
        obs = [first_obs]

        def act():
            return ctrl(obs[0])
    else:
        obs = [None]

        def act():
            return env.action_space.sample()

    for _ in range(5):
        obs[0] = env.step(act())[0]
    # the DEM kernel's share: time sim.step.world_step.world_step as the Simulation calls it
    import sim.step.driver as sim_simulation

    # and the window's steps through its quiet updates (sim.step.window_run.window_run)
    import sim.step.window_run as window_run

    kernel, fused_kernel = sim_simulation.world_step, window_run.window_run
    in_kernel = [0.0]

    def timed(f):
        def g(*args):
            t = time.perf_counter()
            out = f(*args)
            in_kernel[0] += time.perf_counter() - t
            return out

        return g

    sim_simulation.world_step, window_run.window_run = timed(kernel), timed(fused_kernel)
    update = sim_simulation.Simulation._update_window
    in_window = [0.0]
    n_python = [0]

    def timed_update(self):
        t = time.perf_counter()
        update(self)
        in_window[0] += time.perf_counter() - t
        n_python[0] += 1

    sim_simulation.Simulation._update_window = timed_update
    rebuild = sim_simulation.replace_floes
    rebuilds = [0, 0.0]

    def timed_rebuild(*args):
        t = time.perf_counter()
        rebuild(*args)
        rebuilds[0] += 1
        rebuilds[1] += time.perf_counter() - t

    sim_simulation.replace_floes = timed_rebuild
    upd0 = s._step_count // s._inflow.every if s._inflow is not None else 0
    t0 = time.perf_counter()
    n = 0
    counts = []
    try:
        for _ in range(a.steps):
            ob, _, term, trunc, _ = env.step(act())
            obs[0] = ob
            n += 1
            counts.append(s.n_floes)
            if term or trunc:
                break
    finally:
        sim_simulation.world_step = kernel
        window_run.window_run = fused_kernel
        sim_simulation.Simulation._update_window = update
        sim_simulation.replace_floes = rebuild
    wall = time.perf_counter() - t0
    print(f"env steps/s: {n / wall:8.1f}   ({n} steps, {wall:.2f} s; 1 step = {u.dt:g} s sim)")
    rest = wall - in_kernel[0] - in_window[0]
    print(
        f"per env step: the DEM kernel (world_step) {in_kernel[0] / n * 1e3:.2f} ms, "
        f"the window's updates {in_window[0] / n * 1e3:.2f} ms, "
        f"the rest (env, observation, reward, vessel snapshot) {rest / n * 1e3:.2f} ms; "
        f"floes {min(counts)}-{max(counts)}"
    )
    if s._inflow is not None:
        n_upd = s._step_count // s._inflow.every - upd0
        dom = s.scenario.domain
        print(
            f"window: {dom.length:g} m x {dom.width:g} m, {sum(counts) / n:.0f} floes in it; "
            f"{n_upd} updates, {n_python[0]} of them in Python "
            f"({in_window[0] / max(n_python[0], 1) * 1e3:.3f} ms each; the others quiet, "
            f"passed in the kernel), {rebuilds[0]} dropped or added floes (the arrays rebuilt, "
            f"{rebuilds[1] / max(rebuilds[0], 1) * 1e3:.2f} ms each); the window's updates "
            f"{in_window[0] / wall * 100:.1f} % of the step time; window at "
            f"{s.ice_window.get('start', 0.0):.1f} m, {s._inflow.inserted} floes let in so far"
        )
    t0 = time.perf_counter()
    s2 = s  # the same field, raw DEM only
    s2.step(u.substeps * 10)
    raw = (time.perf_counter() - t0) / 10
    print(f"raw Simulation.step of one control step: {raw * 1e3:7.1f} ms "
          f"({1.0 / raw:.1f} /s)")  # fmt: skip
    if a.episode:
        episode(env, a.seed, opts, act, obs, ctrl.reset if controlled else None)
    if a.num_envs > 0:
        vectorised(a.num_envs, a.seed, opts, a.preset, a.env)
    t0 = time.perf_counter()
    for k in range(3):
        env.reset(seed=a.seed + 1 + k, options=opts)
    print(f"reset (same process, hydro tables warm): {(time.perf_counter() - t0) / 3:.2f} s; "
          f"first reset in this process {t_reset_first:.2f} s")  # fmt: skip
    ws = warm_start(a.warm_runs, a.env) if a.warm_runs > 0 else []
    if ws:
        print(
            f"warm start (fresh python: import + gym.make + reset, numba cache filled): "
            f"median {statistics.median(ws):.2f} s (runs: {', '.join(f'{w:.2f}' for w in ws)})"
        )
    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
