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

from .presets import Preset, broken_pack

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


#: The floes of the tiled window's levels (transit and navigation presets): thickness and
#: diameter choices [m]; "severe" draws :func:`~iceship_env.presets.broken_pack` instead.
WINDOW_FLOES: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "calm": ((0.4, 0.5, 0.6), (10.0, 15.0)),
    "moderate": ((0.6, 0.7, 0.8), (10.0, 15.0)),
    "severe": ((0.8, 1.0, 1.2), (5.0, 25.0)),
}


def window_preset(
    level: str,
    current_speed_range: tuple[float, float],
    current_direction_range: tuple[float, float],
    drift_turn_rate_range: tuple[float, float],
    concentration_range: tuple[float, float],
    domain: tuple[float, float],
) -> Preset:
    """A preset of a window in the tiled field: the floes of ``level``, the given drift.

    Args:
        level: a key of :data:`WINDOW_FLOES`.
        current_speed_range: (lo, hi) drift speed [m/s].
        current_direction_range: (lo, hi) drift direction from +x [rad].
        drift_turn_rate_range: (lo, hi) rate of turn of the drift [rad/s].
        concentration_range: (lo, hi) ice concentration [-].
        domain: (length, width) of the window [m].
    """
    thicknesses, diameters = WINDOW_FLOES[level]
    return Preset(
        current_speed_range=current_speed_range,
        current_direction_range=current_direction_range,
        drift_turn_rate_range=drift_turn_rate_range,
        thickness_choices=thicknesses,
        floe_diameter_choices=diameters,
        concentration_range=concentration_range,
        domain=domain,
        floe_distribution=broken_pack() if level == "severe" else None,
    )


#: The ice and drift of each preset (the keyword arguments of ``PackIceShipEnv``'s presets).
TRANSIT_PRESETS: dict[str, Preset] = {
    "calm": window_preset("calm", (0.0, 0.1), _DRIFT_DIR, (0.0, 0.0), (0.3, 0.5), TRANSIT_WINDOW),
    "moderate": window_preset(
        "moderate", (0.0, 0.2), _DRIFT_DIR, (-5.0e-4, 5.0e-4), (0.5, 0.7), TRANSIT_WINDOW
    ),
    "severe": window_preset(
        "severe", (0.1, 0.3), _DRIFT_DIR, (-1.0e-3, 1.0e-3), (0.65, 0.75), TRANSIT_WINDOW
    ),
}

#: The commanded speed and course of each preset.
TRANSIT_COMMANDS: dict[str, TransitCommand] = {
    "calm": TransitCommand((1.5, 2.5), (-math.radians(10.0), math.radians(10.0))),
    "moderate": TransitCommand((1.25, 2.0), (-math.radians(20.0), math.radians(20.0))),
    "severe": TransitCommand((0.75, 1.5), (-math.radians(20.0), math.radians(20.0))),
}
