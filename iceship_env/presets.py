"""Condition presets of ``PackIceShip-v0``: the ranges an episode's ice and drift are drawn from.

``gym.make("PackIceShip-v0", preset="calm" | "moderate" | "severe")``; ``"moderate"`` is the
default (the draw of the env's first release). Explicit ``*_range``, ``*_choices`` and
``domain`` arguments override a preset's. The table (docs/env.md):

========  ============  ==========  =============  ===========  ==========  ========  =========
preset    drift [m/s]   direction   turn [rad/s]   H [m]        D [m]       C [-]     domain [m]
========  ============  ==========  =============  ===========  ==========  ========  =========
calm      0.1-0.3       +-30 deg    +-5e-4         0.4, 0.6     5, 6        0.4-0.6   200 x 100
moderate  0.2-0.6       +-30 deg    +-1e-3         0.4-0.8      5, 6        0.5-0.8   200 x 100
severe    0.35-0.65     +-30 deg *  +-2.6e-3       0.8-1.2 (3)  5-25 (FSD)  0.7-0.8   250 x 250
========  ============  ==========  =============  ===========  ==========  ========  =========

``"severe"`` is heterogeneous pack ice (:class:`sim.FloeDistribution`): floe diameters from
5 to 25 m in 4 classes after ``N(>D) ∝ D^-2`` (Rothrock & Thorndike 1984; Toyota et al.
2006), three thickness classes (0.8, 1.0, 1.2 m, equally frequent) and dense bands 125 m
apart (relative amplitude 0.2) across the initial drift; its drift starts within +-30 deg
of the bow and turns at up to 2.6e-3 rad/s, i.e. up to 90 deg in 10 minutes (ice-drift
reversals), within +-90 deg (* ``drift_direction_limits``), so the square domain is as long
across as along the drift. Its ranges are set so that, over the benchmark's 20 seeds on the
spread mooring, passive mooring leaves the watch circle in at least half of the episodes and
the baseline controller holds in at least 80 % (docs/benchmark.md); the drift speed is the
setting that moves both (0.3-0.6 m/s: passive lost 3 of 8 test episodes; 0.4-0.7 m/s: the
baseline lost 2 of 8; 0.5-0.8 m/s: it lost 5 of 6).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import sim

DEFAULT_PRESET = "moderate"
SEVERE_TURN_RATE = 0.5 * math.pi / 600.0  # [rad/s]: 90 deg in 10 minutes


@dataclass(frozen=True)
class Preset:
    """The condition ranges of a preset (the env's keyword arguments of the same names).

    Attributes:
        current_speed_range: (lo, hi) drift speed [m/s].
        current_direction_range: (lo, hi) drift direction from +x [rad] (also the range it
            turns within).
        drift_turn_rate_range: (lo, hi) rate of turn of the drift direction [rad/s].
        thickness_choices: ice thicknesses [m] (floes of one size).
        floe_diameter_choices: floe diameters [m] (floes of one size).
        concentration_range: (lo, hi) ice concentration [-].
        domain: (length, width) of the periodic domain [m].
        floe_distribution: a heterogeneous field (then the thickness and diameter choices
            are unused), or None.
        drift_direction_limits: (lo, hi) directions [rad] the drift turns within, wider
            than the initial ``current_direction_range``; None: that range.
    """

    current_speed_range: tuple[float, float]
    current_direction_range: tuple[float, float]
    drift_turn_rate_range: tuple[float, float]
    thickness_choices: tuple[float, ...]
    floe_diameter_choices: tuple[float, ...]
    concentration_range: tuple[float, float]
    domain: tuple[float, float]
    floe_distribution: sim.FloeDistribution | None = None
    drift_direction_limits: tuple[float, float] | None = None

    def kwargs(self) -> dict[str, Any]:
        """The preset as env keyword arguments (without ``floe_distribution``)."""
        return {
            "current_speed_range": self.current_speed_range,
            "current_direction_range": self.current_direction_range,
            "drift_turn_rate_range": self.drift_turn_rate_range,
            "thickness_choices": self.thickness_choices,
            "floe_diameter_choices": self.floe_diameter_choices,
            "concentration_range": self.concentration_range,
            "domain": self.domain,
            "drift_direction_limits": self.drift_direction_limits,
        }


def broken_pack(**bands: float) -> sim.FloeDistribution:
    """The severe presets' heterogeneous ice: diameters 5-25 m, 4 classes, 0.8-1.2 m thick.

    ``N(>D) ∝ D^-2`` (Rothrock & Thorndike 1984; Toyota et al. 2006), three equally frequent
    thickness classes 0.8, 1.0, 1.2 m.

    Args:
        bands: the dense bands (``band_spacing`` [m], ``band_contrast`` [-]); none: none.
    """
    return sim.FloeDistribution(
        d_min=5.0, d_max=25.0, alpha=2.0, size_classes=4, thicknesses=(0.8, 1.0, 1.2), **bands
    )


PRESETS: dict[str, Preset] = {
    "calm": Preset(
        current_speed_range=(0.1, 0.3),
        current_direction_range=(-math.pi / 6, math.pi / 6),
        drift_turn_rate_range=(-5.0e-4, 5.0e-4),
        thickness_choices=(0.4, 0.6),
        floe_diameter_choices=(5.0, 6.0),
        concentration_range=(0.4, 0.6),
        domain=(200.0, 100.0),
    ),
    "moderate": Preset(
        current_speed_range=(0.2, 0.6),
        current_direction_range=(-math.pi / 6, math.pi / 6),
        drift_turn_rate_range=(-1.0e-3, 1.0e-3),
        thickness_choices=(0.4, 0.6, 0.8),
        floe_diameter_choices=(5.0, 6.0),
        concentration_range=(0.5, 0.8),
        domain=(200.0, 100.0),
    ),
    "severe": Preset(
        current_speed_range=(0.35, 0.65),
        current_direction_range=(-math.pi / 6, math.pi / 6),
        drift_turn_rate_range=(-SEVERE_TURN_RATE, SEVERE_TURN_RATE),
        thickness_choices=(0.8, 1.0, 1.2),
        floe_diameter_choices=(5.0, 25.0),
        concentration_range=(0.7, 0.8),
        domain=(250.0, 250.0),
        floe_distribution=broken_pack(band_spacing=125.0, band_contrast=0.2),
        drift_direction_limits=(-0.5 * math.pi, 0.5 * math.pi),
    ),
}


def preset(name: str, presets: Mapping[str, Preset] | None = None) -> Preset:
    """The preset called ``name`` (of ``presets``; None: :data:`PRESETS`).

    Raises:
        ValueError: naming ``preset`` and the valid names.
    """
    table = PRESETS if presets is None else presets
    if not isinstance(name, str) or name not in table:
        raise ValueError(f"preset must be one of {tuple(table)}, got {name!r}")
    return table[name]
