"""Condition presets of ``PackIceTransit-v0``: the ice, its drift, the commanded course and speed.

``gym.make("PackIceTransit-v0", preset="calm" | "moderate" | "severe")``; ``"moderate"`` is
the default. Explicit ``*_range``, ``*_choices`` and ``domain`` arguments override a
preset's. The DEM window (``domain``, length along the course x width) follows the ship
through an endless field of tiles (``sim.ice.tiles``); the ship starts on the commanded
course, along world +x within the course range. The table (docs/transit.md):

========  ===========  ==========  ==========  =======  ===========  ========  ==========
preset    speed [m/s]  course      drift [m/s] H [m]    D [m]        C [-]     window [m]
========  ===========  ==========  ==========  =======  ===========  ========  ==========
calm      1.5-2.5      +-10 deg    0-0.1       0.4-0.6  10, 15       0.3-0.5   400 x 140
moderate  1.25-2.0     +-20 deg    0-0.2       0.6-0.8  10, 15       0.5-0.7   400 x 140
severe    0.75-1.5     +-20 deg    0.1-0.3     0.8-1.2  5-25 (FSD)   0.65-0.75 400 x 140
========  ===========  ==========  ==========  =======  ===========  ========  ==========

The commanded speeds are 3-5 kn in open pack (C <= 0.5), 2.5-4 kn in close pack and 1.5-3
kn in close pack of first-year ice 0.8-1.2 m thick (WMO sea-ice nomenclature: open pack
0.4-0.6, close pack 0.7-0.8; POLARIS, MSC.1/Circ.1519, gives 3 kn for ships of lower ice
class at "elevated operational risk"), set so that the default ship (600 kN bollard pull)
can make them at full power and that the DEM holds them: faster, in thinner ice, floes the
hull pushes into their neighbours interpenetrate (a "sim_error"; docs/transit.md). The
drift is in any direction within +-20 deg of world +x (the window's y is periodic:
``|sin a| <= W / L``), at 0-0.3 m/s (sea-ice drift is typically 2 % of the wind speed,
below 0.5 m/s).
``"severe"`` is heterogeneous pack ice (:class:`sim.FloeDistribution`): diameters 5-25 m
in 4 classes after ``N(>D) ∝ D^-2`` (Rothrock & Thorndike 1984; Toyota et al. 2006) and
three thickness classes (0.8, 1.0, 1.2 m). The tiles are 100 m long
(:data:`TRANSIT_TILES`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sim

from .presets import Preset

DEFAULT_TRANSIT_PRESET = "moderate"
#: The tiles of the endless field: 100 m long (a 25 m floe's tile of 50 m packs the severe
#: concentrations only sometimes)
TRANSIT_TILES = sim.TileParams(length=100.0)
#: (length along x, width) of the DEM window [m]: 200 m ahead of and behind midship (the
#: map reaches 160 m ahead), and wide enough for a 100 m ship in any heading with 12.5 m
#: floes (width >= 2 (50 + 12.5) m).
TRANSIT_WINDOW = (400.0, 140.0)
_DRIFT_DIR = (-math.radians(20.0), math.radians(20.0))


@dataclass(frozen=True)
class TransitCommand:
    """The commanded speed and course an episode draws (uniform in the ranges).

    Attributes:
        speed_range: (lo, hi) commanded speed over ground [m/s], 0 < lo <= hi.
        course_range: (lo, hi) commanded course from world +x [rad], within +-pi/2.
    """

    speed_range: tuple[float, float]
    course_range: tuple[float, float]


#: The ice and drift of each preset (the keyword arguments of ``PackIceShipEnv``'s presets).
TRANSIT_PRESETS: dict[str, Preset] = {
    "calm": Preset(
        current_speed_range=(0.0, 0.1),
        current_direction_range=_DRIFT_DIR,
        drift_turn_rate_range=(0.0, 0.0),
        thickness_choices=(0.4, 0.5, 0.6),
        floe_diameter_choices=(10.0, 15.0),
        concentration_range=(0.3, 0.5),
        domain=TRANSIT_WINDOW,
    ),
    "moderate": Preset(
        current_speed_range=(0.0, 0.2),
        current_direction_range=_DRIFT_DIR,
        drift_turn_rate_range=(-5.0e-4, 5.0e-4),
        thickness_choices=(0.6, 0.7, 0.8),
        floe_diameter_choices=(10.0, 15.0),
        concentration_range=(0.5, 0.7),
        domain=TRANSIT_WINDOW,
    ),
    "severe": Preset(
        current_speed_range=(0.1, 0.3),
        current_direction_range=_DRIFT_DIR,
        drift_turn_rate_range=(-1.0e-3, 1.0e-3),
        thickness_choices=(0.8, 1.0, 1.2),
        floe_diameter_choices=(5.0, 25.0),
        concentration_range=(0.65, 0.75),
        domain=TRANSIT_WINDOW,
        floe_distribution=sim.FloeDistribution(
            d_min=5.0,
            d_max=25.0,
            alpha=2.0,
            size_classes=4,
            thicknesses=(0.8, 1.0, 1.2),
        ),
    ),
}

#: The commanded speed and course of each preset.
TRANSIT_COMMANDS: dict[str, TransitCommand] = {
    "calm": TransitCommand((1.5, 2.5), (-math.radians(10.0), math.radians(10.0))),
    "moderate": TransitCommand((1.25, 2.0), (-math.radians(20.0), math.radians(20.0))),
    "severe": TransitCommand((0.75, 1.5), (-math.radians(20.0), math.radians(20.0))),
}
