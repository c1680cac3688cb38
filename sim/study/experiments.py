"""Standard set-ups on the hull, shared by the tests and the benchmark scripts.

World frame (z up, water surface z = 0), the scenario's domain and hull (by default the
paper's: 200 m x 70 m, hull centred at (100, 35) m with its bow facing -x).
"""

from __future__ import annotations

import numpy as np

from ..checks import integer, positive
from ..params import Scenario
from ..step.driver import Simulation


def bow_impact(
    scenario: Scenario, n_floes: int, duration: float = 30.0
) -> tuple[np.ndarray, Simulation]:
    """A row of level floes drifting into the bow; the peak hull force.

    The row (``n_floes`` across y, spaced D + 0.4 m, centred on y = 35 m, the hull's
    centreline in the paper's domain) starts at x = 62 m at the level floating height, moving
    at the current velocity; the floes meet the bow (x = 72.5 m for the paper's hull) after
    about 20 s at 0.4 m/s.

    Args:
        scenario: the scenario (its current drives the floes; it must have a hull).
        n_floes: floes in the row, >= 1.
        duration: simulated time [s], > 0.

    Returns:
        peak |F| (3,) of the hull force per world component over the run [N], and the
        simulation at its end.
    """
    n = integer("n_floes", n_floes, 1)
    positive("duration", duration)
    if scenario.hull is None:
        raise ValueError("bow_impact needs a scenario with a hull")
    ys = 35.0 + (np.arange(n) - (n - 1) / 2) * (scenario.ice.floe_diameter + 0.4)
    pos = np.array([[62.0, y, scenario.level_floe_height] for y in ys])
    vel = np.tile([scenario.water.current[0], scenario.water.current[1], 0.0], (n, 1))
    s = Simulation(scenario, positions=pos, velocities=vel)
    return np.abs(s.run(duration).force).max(axis=0), s
