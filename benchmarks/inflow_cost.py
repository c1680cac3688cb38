"""The cost of fresh inflow and of a window that follows a towed hull, per DEM step.

CPU time (``time.process_time``, one thread) of the same steps with a periodic domain and
with ``ice_inflow="fresh"``: the moored reference case (5 ms step, drift 0.4 m/s) and a hull
towed at 2 m/s through ice at rest (periodic: the hull runs round the box; fresh: the window
follows it). The first ``--warm`` seconds are not timed (kernel compilation, first lists).

    NUMBA_NUM_THREADS=1 python benchmarks/inflow_cost.py --seconds 30
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import sim
from sim.ship.hull import HullParams


def _moored(inflow: str) -> sim.Scenario:
    sc = sim.Scenario.paper_reference()
    return sc.replace(domain=dataclasses.replace(sc.domain, ice_inflow=inflow))


def _towed(inflow: str) -> sim.Scenario:
    window = "follow" if inflow == "fresh" else "fixed"
    return sim.Scenario(
        ice=sim.IceParams(concentration=0.6),
        water=sim.WaterParams(current=(0.0, 0.0)),
        domain=sim.DomainParams(200.0, 70.0, ice_inflow=inflow, window=window),
        solver=sim.SolverParams(dt=0.005),
        hull=HullParams(),
        hull_heading=0.0,
    )


def cost(sc: sim.Scenario, seconds: float, warm: float, tow: float) -> tuple[float, int, dict]:
    """CPU time per step [ms], the floe count at the end and the window's counts."""
    s = sim.Simulation(sc, seed=0)
    if tow:
        s.set_hull_motion(velocity=(tow, 0.0))
    s.run(warm)
    n = int(round(seconds / s.dt))
    t0 = time.process_time()
    s.step(n)
    return 1e3 * (time.process_time() - t0) / n, s.n_floes, s.ice_window or {}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="timed simulated time [s]")
    ap.add_argument("--warm", type=float, default=2.0, help="untimed start [s]")
    args = ap.parse_args()
    print("| case | inflow | CPU per step [ms] | floes at the end | inserted | dropped |")
    print("|---|---|---|---|---|---|")
    for name, make, tow in (("moored", _moored, 0.0), ("towed 2 m/s", _towed, 2.0)):
        for inflow in ("periodic", "fresh"):
            ms, n, w = cost(make(inflow), args.seconds, args.warm, tow)
            ins, drop = w.get("inserted", "-"), w.get("dropped", "-")
            print(f"| {name} | {inflow} | {ms:.3f} | {n} | {ins} | {drop} |", flush=True)


if __name__ == "__main__":
    main()
