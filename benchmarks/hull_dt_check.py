"""Time-step convergence of floe-hull impacts: the check that admits a coarser env dt.

Single-floe and ten-floe impacts on the fixed reference hull (floes drifting at 0.4 m/s
into the bow), peak |F_x| over 30 s at dt = 10, 5 and 2.5 ms. Prints the relative
differences; the env's default 10 ms step is admitted because they are below 1 %.
Run: python benchmarks/hull_dt_check.py
"""

from __future__ import annotations

import sim
from sim.experiments import bow_impact


def main() -> None:
    print(
        f"{'floes':>6} {'dt=10ms [N]':>13} {'dt=5ms [N]':>13} {'dt=2.5ms [N]':>13} "
        f"{'10 vs 5':>9} {'5 vs 2.5':>9}"
    )
    for n in (1, 10):
        a, b, c = (
            bow_impact(
                sim.Scenario.paper_reference(dt=dt).replace(
                    water=sim.WaterParams(current=(0.4, 0.0))
                ),
                n,
            )[0][0]
            for dt in (0.01, 0.005, 0.0025)
        )
        print(f"{n:6d} {a:13.1f} {b:13.1f} {c:13.1f} {a / b - 1:9.2e} {b / c - 1:9.2e}")


if __name__ == "__main__":
    main()
