"""Where a DEM step's time goes: each kernel of the world's step timed on a saved state.

For each field the simulation is advanced to a representative state, then every kernel of
:func:`sim.step.world_step.world_step` is called ``--reps`` times on that state from one jitted loop
(no Python dispatch per call) and its cost printed in ns per floe-step:

  * broad phase: per step, the neighbour-list check (and with a hull the floe-hull
    list's check); "broad rebuild" the cost of one rebuild of the list (cells and
    pairs), "hull rebuild" of the floe-hull list (cells and pairs), each counted in the
    step at the measured rebuilds per step of the run;
  * floe-floe: narrow phase, contact forces and the history merge;
  * floe-hull: candidate floes near the hull disks, combined contacts, the hull load;
  * hydro: buoyancy, drag and rotational drag from the table;
  * integration: the 6-DOF update of the floes;
  * vessel: the ship's substep and the placement of the hull disks;
  * bookkeeping: the whole step (timed over a run of ``world_step``) minus the above:
    normals, periodic wrap, load record, sanity checks, history swap.

Fields: the generated 70 % field and the compacted 85 % field (tilted <= 3 deg, the
state after 20 steps: its dense first 0.5 s) of ``bench_dem.py`` at ``--sizes``, and the
reference case (``sim.Scenario.paper_reference()``, the moored ship, states at
``--ref-times``). Every figure is the best of ``--repeat`` timings. Run: python
benchmarks/profile_step.py
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_dem  # noqa: E402

import sim  # noqa: E402
from sim.contact import broadphase as bp  # noqa: E402
from sim.ice.hydro import hydro_span  # noqa: E402
from sim.step import world_step as world  # noqa: E402
from sim.step.integrate import integrate_span  # noqa: E402


@njit  # not cached: a cached loop over a kernel argument could keep an older kernel inlined
def _repeat(f, reps, args):
    """Call the jitted kernel ``f(*args)`` ``reps`` times (timing loop without dispatch)."""
    for _ in range(reps):
        f(*args)


CLOCK = time.perf_counter  # --clock cpu: time.process_time (robust to other tenants)


def _best(fn, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = CLOCK()
        fn()
        best = min(best, CLOCK() - t0)
    return best


def _copy_sim(s: sim.Simulation) -> sim.Simulation:
    c = sim.Simulation.from_state(s.scenario, s.get_state())
    c._sort_steps = 0  # timing copies never re-sort
    return c


def profile(s: sim.Simulation, reps: int, repeat: int, steps: int) -> dict[str, float]:
    """ns per floe-step of each kernel of the step at the state of ``s`` (not advanced)."""
    n = s.n_floes
    out: dict[str, float] = {}
    for name, f, args in step_kernels(_copy_sim(s)):
        _repeat(f, 1, args)  # compile
        t = _best(lambda f=f, args=args: _repeat(f, reps, args), repeat)
        out[name] = out.get(name, 0.0) + t / (reps * n) * 1e9

    def whole() -> None:
        c = _copy_sim(s)
        c.step(1)  # the first step builds the neighbour list
        k0, h0 = int(c._buf.nl_info[1]), int(c._buf.hp_info[1])
        t0 = CLOCK()
        c.step(steps)
        whole.t = CLOCK() - t0
        whole.rate = (int(c._buf.nl_info[1]) - k0) / steps
        whole.hull_rate = (int(c._buf.hp_info[1]) - h0) / steps

    best = math.inf
    for _ in range(repeat):
        whole()
        best = min(best, whole.t)
    out["step (whole)"] = best / (steps * n) * 1e9
    out["rebuilds/step"] = whole.rate
    if s._prm.has_hull:
        out["hull rebuilds/step"] = whole.hull_rate
    return out


from bench_env import NOMINAL as ENV_NOMINAL  # noqa: E402  (the paper's conditions)


def step_kernels(c: sim.Simulation) -> list[tuple[str, object, tuple]]:
    """(part, kernel, arguments) of one step of :func:`sim.step.world_step.world_step` on ``c``.

    The arguments are those the step passes (same arrays). Where the step calls an inlined
    kernel on its structures (e.g. :func:`sim.contact.broadphase.neighbour_cells`), the
    array kernel it calls is timed: what the step pays (a call of the inlined kernel from
    here would add a reference-count round trip per array of the structures). Kernels
    that move the state
    (integration, vessel) get copies so that repeated calls stay near the saved state.
    """
    c._ensure_cells()
    f, p, b, h, prm, t = c._floes, c._props, c._buf, c._hull, c._prm, c._table
    world.normals_into(f.quat, b.normals)
    grid = (prm.length, prm.width, prm.nlx, prm.nly, prm.nbx, prm.nby, b.cell_of)
    grid += (b.nl_cell_start, b.nl_floes)
    cells = (f.pos, p.outer_radius, prm.skin, prm.nl_split, *grid)
    pairs = (f.pos, p.outer_radius, prm.skin, prm.nl_split, *grid, b.pair_i, b.pair_j)
    pairs += (b.nl_counts,)
    bp.build_level_cells(*cells)
    n_pairs = bp.floe_pairs(*pairs)
    bp.index_pairs(
        b.pair_i, b.pair_j, n_pairs, f.pos.shape[0], b.par_i_start, b.par_j_start, b.par_j_pairs
    )
    check = (f.pos, f.pos.copy(), prm.length, prm.width, np.zeros(3))
    hcells = (f.pos, prm.length, prm.width, prm.ncx, prm.ncy, b.cell_of, b.cell_start)
    hcells += (b.cell_floes,)
    n = f.pos.shape[0]
    hydro = (0, n, f.pos, b.normals, f.vel, f.omega, p.kind, c._current, t.h0, t.dh)
    hydro += (t.dalpha, t.vma, t.rot_len, prm.rho_w, prm.gravity)
    hydro += (prm.drag_coef, b.force, b.torque, b.v_sub, b.par_drag)
    prev = world.ContactList(b.prev_i, b.prev_j, b.prev_ft, b.prev_warm)
    new = world.ContactList(b.new_i, b.new_j, b.new_ft, b.new_warm)
    ff = (f, p, b, prm, n_pairs, prev, new, c._stats)
    out = [
        ("broad rebuild", bp.build_level_cells, cells),
        ("broad rebuild", bp.floe_pairs, pairs),
        ("broad phase", world.displacement_bound, check),
        ("hydro", hydro_span, hydro),
        ("hydro", world.drag_total_into, (b.par_drag, n, np.empty(3))),
        ("floe-floe", world.floe_floe_contacts, ff),
    ]
    if prm.has_hull:
        # the list is valid after the copy's first step: the check of every step
        hl = (f, p, b, h, prm)
        world._hull_list(*hl)
        out.append(("broad phase", world._hull_list, hl))
        hp = (f.pos, p.outer_radius, prm.max_outer_radius, prm.skin, prm.length, prm.width)
        hp += (prm.ncx, prm.ncy, b.cell_start, b.cell_floes, h.world_c, h.core, h.dil, h.ref)
        hp += (b.hp_start, b.hp_floes)
        out.append(("hull rebuild", bp.build_cells, hcells))
        out.append(("hull rebuild", bp.hull_pairs, hp))
        fh = (f, p, b, h, prm, np.zeros(6), c._stats)
        out.append(("floe-hull", world.floe_hull_contacts, fh))
    integ = (0, n, f.pos.copy(), f.quat.copy(), f.vel.copy(), f.omega.copy(), b.normals, p.mass)
    integ += (p.inertia, b.force, b.torque, b.v_sub, prm.added_mass_coef, prm.rho_w)
    integ += (np.zeros(3), prm.gravity, prm.dt)
    out.append(("integration", integrate_span, integ))
    if prm.has_vessel:
        ves = type(c._vessel)(*(a.copy() for a in c._vessel))
        out.append(
            ("vessel", world.vessel_substep, (ves, c._vprm, np.zeros(6), c._current, prm.dt))
        )
        out.append(("vessel", world.place_hull, (h,)))
    return out


def fields(sizes: list[int], ref_times: list[float], env_steps: int, env_drawn: bool = False):
    """(name, simulation at its representative state) of the profiled fields.

    The env field is ``PackIceShip-v0`` after ``env_steps`` random control steps, at the
    paper's conditions, or with ``env_drawn`` at the conditions its ``reset(seed=0)`` draws.
    """
    if env_steps > 0:
        import gymnasium as gym

        import iceship_env  # noqa: F401

        env = gym.make("PackIceShip-v0")
        env.reset(seed=0, options=None if env_drawn else ENV_NOMINAL)
        env.action_space.seed(0)
        for _ in range(env_steps):
            env.step(env.action_space.sample())
        s = env.unwrapped.sim
        tag = "env drawn" if env_drawn else "env"
        yield f"{tag} t={s.t:g}s N={s.n_floes}", s
    for n in sizes:
        s = bench_dem.make(n, 0.70, False)
        s.step(20)
        yield f"generated N={s.n_floes}", s
    for n in sizes:
        s = bench_dem.make(n, 0.85, True, tilt=math.radians(3.0))
        s.step(20)
        yield f"compacted tilt3 N={s.n_floes}", s
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    for t in sorted(ref_times):
        s.run(t - s.t)
        yield f"reference t={t:g}s N={s.n_floes}", s


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[500, 5000, 50000])
    p.add_argument("--reps", type=int, default=0, help="kernel calls per timing (0: auto)")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--steps", type=int, default=100, help="steps of the whole-step timing")
    p.add_argument(
        "--env-steps",
        type=int,
        default=0,
        help="also profile PackIceShip-v0 (paper conditions) after this many random steps",
    )
    p.add_argument(
        "--env-drawn",
        action="store_true",
        help="the env field at the conditions reset(seed=0) draws, not the paper's",
    )
    p.add_argument(
        "--ref-times",
        type=float,
        nargs="+",
        default=[20.0, 300.0],
        help="times [s] of the reference case's profiled states (the ice piles up at the "
        "hull as the run goes on: later states cost more)",
    )
    p.add_argument(
        "--clock",
        choices=("wall", "cpu"),
        default="wall",
        help="wall: perf_counter; cpu: process CPU time (one thread; less sensitive to "
        "other processes on a shared machine)",
    )
    a = p.parse_args()
    global CLOCK
    CLOCK = time.process_time if a.clock == "cpu" else time.perf_counter
    order = [
        "broad phase",
        "broad rebuild",
        "floe-floe",
        "floe-hull",
        "hydro",
        "integration",
        "vessel",
        "bookkeeping",
        "step (whole)",
        "rebuilds/step",
        "hull rebuild",
        "hull rebuilds/step",
    ]
    print(f"{'field':>30} | " + " ".join(f"{k:>12}" for k in order) + "   [ns per floe-step]")
    for name, s in fields(a.sizes, a.ref_times, a.env_steps, a.env_drawn):
        reps = a.reps or max(5, int(2e6 / s.n_floes))
        steps = a.steps
        r = profile(s, reps, a.repeat, steps)
        skip = ("step (whole)", "broad rebuild", "rebuilds/step")
        skip += ("hull rebuild", "hull rebuilds/step")
        parts = sum(v for k, v in r.items() if k not in skip)
        parts += r["rebuilds/step"] * r["broad rebuild"]
        parts += r.get("hull rebuilds/step", 0.0) * r.get("hull rebuild", 0.0)
        r["bookkeeping"] = r["step (whole)"] - parts
        cells = " ".join(f"{r[k]:12.1f}" if k in r else f"{'-':>12}" for k in order)
        print(f"{name:>30} | {cells}", flush=True)
    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
