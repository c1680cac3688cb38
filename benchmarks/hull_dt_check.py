"""Time-step convergence of floe-hull impacts: the check that admits a coarser env dt.

Single-floe and ten-floe impacts on the fixed reference hull (floes drifting at 0.4 m/s
into the bow), peak |F_x| over 30 s at dt = 20, 10, 5 and 2.5 ms, for the paper's 0.6 m
floes and the 0.4 m floes of the calm and moderate presets (the lightest an env preset
draws; stability limits T_c,min / 10 = 30.2 and 24.9 ms). Prints the relative differences
of each step against the next finer one; the env's default step (20 ms,
``iceship_env.env.DEFAULT_DEM_DT_MAX``) is admitted because they are below 1 %.
Run: python benchmarks/hull_dt_check.py
"""

from __future__ import annotations

import argparse
import itertools

import sim
from sim.study.experiments import bow_impact

STEPS = (0.02, 0.01, 0.005, 0.0025)  # [s]


def main() -> None:
    head = " ".join(f"{f'dt={dt * 1e3:g}ms [N]':>14}" for dt in STEPS)
    rel = " ".join(f"{f'{a * 1e3:g} vs {b * 1e3:g}':>10}" for a, b in itertools.pairwise(STEPS))
    print(f"{'H [m]':>6} {'floes':>6} {head} {rel}")
    for h in (0.6, 0.4):
        for n in (1, 10):
            peaks = [
                bow_impact(
                    sim.Scenario.paper_reference(thickness=h, dt=dt).replace(
                        water=sim.WaterParams(current=(0.4, 0.0))
                    ),
                    n,
                )[0][0]
                for dt in STEPS
            ]
            print(
                f"{h:6.1f} {n:6d} "
                + " ".join(f"{p:14.1f}" for p in peaks)
                + " "
                + " ".join(f"{a / b - 1:10.2e}" for a, b in itertools.pairwise(peaks))
            )


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args()
    main()
