"""Shared by the benchmark scripts: floes drifting into the bow of the fixed reference hull."""

from __future__ import annotations

import numpy as np

import sim
from sim.hydro import level_draft


def impact_peak(sc: sim.Scenario, n_floes: int, duration: float = 30.0) -> float:
    """Peak |F_x| [N] on the hull when a row of level floes drifts into the bow.

    The row (n_floes across y, spaced D + 0.4 m, centred on the hull's centreline y = 35 m)
    starts at x = 62 m at the level floating height, moving at the current velocity; the
    hull is the scenario's (its bow at x = 72.5 m in the paper's 200 m x 70 m domain).

    Args:
        sc: the scenario (its current drives the floes).
        n_floes: floes in the row.
        duration: simulated time [s].
    """
    ice = sc.ice
    z = ice.dilation_radius - level_draft(
        ice.core_radius, ice.dilation_radius, ice.density, sc.water.density
    )
    ys = 35.0 + (np.arange(n_floes) - (n_floes - 1) / 2) * (ice.floe_diameter + 0.4)
    pos = np.array([[62.0, y, z] for y in ys])
    vel = np.tile([sc.water.current[0], sc.water.current[1], 0.0], (n_floes, 1))
    s = sim.Simulation(sc, positions=pos, velocities=vel)
    return float(np.abs(s.run(duration).force[:, 0]).max())
