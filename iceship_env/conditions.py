"""An episode's conditions: the ice and the drift, their bounds, and drawing them from ranges.

An env's ranges (a fixed number, a (lo, hi) range or a tuple of choices per condition) are
checked once against :data:`CONDITION_BOUNDS`; each ``reset`` draws one :class:`Conditions`
from them with the env's generator. SI units: [m/s], [rad], [rad/s], [m], [-].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

import sim
from sim.checks import is_real, real_in

CONDITION_KEYS = (
    "current_speed",
    "current_direction",
    "drift_turn_rate",
    "thickness",
    "floe_diameter",
    "concentration",
)

# the values an episode's conditions may take (ranges, choices and reset options): (lo, hi)
CONDITION_BOUNDS: dict[str, tuple[float, float]] = {
    "current_speed": (0.0, 5.0),  # [m/s]; sea-ice drift is below ~1 m/s
    "current_direction": (-math.pi, math.pi),  # [rad] from +x
    "drift_turn_rate": (-0.01, 0.01),  # [rad/s]: at most a full turn in 10.5 min
    "thickness": (0.0, math.inf),  # [m], > 0
    "floe_diameter": (0.0, math.inf),  # [m], > 0
    "concentration": (0.0, sim.params.HEX_PACKING_LIMIT),  # > 0
}


@dataclass(frozen=True)
class Conditions:
    """The ice and drift of an episode (drawn at ``reset``; ``reset(options=...)`` fixes any).

    Attributes:
        current_speed: current (ice drift) speed [m/s].
        current_direction: initial direction of the current from world +x [rad].
        drift_turn_rate: rate of turn of the current's direction [rad/s].
        thickness: ice thickness H [m] (a floe distribution: the floes' mean).
        floe_diameter: floe diameter D [m] (a floe distribution: the floes' mean).
        concentration: ice concentration (areal fraction of the open water) [-].
        floe_distribution: for a heterogeneous field, what was drawn: ``n_floes``,
            ``class_counts`` (per ``sim.IceParams.class_radii`` class), ``diameters_m`` and
            ``thicknesses_m`` of the classes, ``largest_diameter_m``, the size law's
            ``d_min_m``, ``d_max_m``, ``alpha``, the bands' ``band_spacing_m`` and
            ``band_contrast``; None for floes of one size.
    """

    current_speed: float
    current_direction: float
    drift_turn_rate: float
    thickness: float
    floe_diameter: float
    concentration: float
    floe_distribution: dict[str, Any] | None = None

    def as_dict(self) -> dict[str, Any]:
        """The conditions as a plain dict (floats; ``floe_distribution`` when drawn)."""
        d: dict[str, Any] = {k: float(getattr(self, k)) for k in CONDITION_KEYS}
        if self.floe_distribution is not None:
            d["floe_distribution"] = dict(self.floe_distribution)
        return d


def paper_conditions() -> dict[str, float]:
    """The conditions of the paper's moored-ship reference case (``sim.params.PAPER_CONDITIONS``).

    Returns:
        every key of :data:`CONDITION_KEYS`: the drift along +x at the paper's speed, not
        turning, and the paper's ice.
    """
    p = sim.params.PAPER_CONDITIONS
    return {
        "current_speed": p["speed"],
        "current_direction": 0.0,
        "drift_turn_rate": 0.0,
        "thickness": p["thickness"],
        "floe_diameter": p["floe_diameter"],
        "concentration": p["concentration"],
    }


def check_range(
    name: str, value: object, lo: float, hi: float, lo_open: bool = False
) -> float | tuple[float, float]:
    """Check a fixed number or a (lo, hi) range of an episode setting against its bounds.

    Args:
        name: the parameter's name in the message.
        value: a number or a pair (lo, hi) with lo <= hi.
        lo, hi: the bounds every value must lie in.
        lo_open: exclude ``lo``.

    Returns:
        the float, or the (lo, hi) pair of floats.

    Raises:
        ValueError: naming ``name`` and the bounds.
    """
    if is_real(value, numpy_scalars=True):
        return real_in(name, value, lo, hi, lo_open=lo_open, numpy_scalars=True)
    if isinstance(value, (str, bytes)) or np.shape(value) != (2,):
        raise ValueError(f"{name} must be a number or a (lo, hi) pair, got {value!r}")
    a = real_in(f"{name}[0]", value[0], lo, hi, lo_open=lo_open, numpy_scalars=True)  # type: ignore[index]
    b = real_in(f"{name}[1]", value[1], lo, hi, lo_open=lo_open, numpy_scalars=True)  # type: ignore[index]
    if b < a:
        raise ValueError(f"{name} must be (lo, hi) with lo <= hi, got {value!r}")
    return a, b


def check_choices(name: str, value: object, lo: float, hi: float) -> float | tuple[float, ...]:
    """Check a fixed number > lo or a non-empty tuple of them (each at most ``hi``).

    Raises:
        ValueError: naming ``name`` and the bounds.
    """
    if is_real(value, numpy_scalars=True):
        return real_in(name, value, lo, hi, lo_open=True, numpy_scalars=True)
    if isinstance(value, (str, bytes)) or np.ndim(value) != 1 or len(value) == 0:  # type: ignore[arg-type]
        raise ValueError(f"{name} must be a number or a non-empty tuple of numbers, got {value!r}")
    return tuple(
        real_in(f"{name}[{k}]", v, lo, hi, lo_open=True, numpy_scalars=True)
        for k, v in enumerate(value)  # type: ignore[arg-type]
    )


def draw(
    rng: np.random.Generator,
    value_or_range: float | tuple[float, float],
) -> float:
    """Draw a float uniformly from a (lo, hi) range, or return a fixed number.

    Args:
        rng: the environment's generator (``env.np_random``).
        value_or_range: a number (fixed) or a (lo, hi) pair.
    """
    if isinstance(value_or_range, (int, float)):
        return float(value_or_range)
    lo, hi = (float(v) for v in value_or_range)
    if hi < lo:
        raise ValueError(f"range must be (lo, hi) with lo <= hi, got {value_or_range!r}")
    if hi == lo:
        return lo
    return float(rng.uniform(lo, hi))


def choose(rng: np.random.Generator, choices: float | tuple[float, ...]) -> float:
    """Pick one value uniformly from a tuple of choices, or return a fixed number."""
    if isinstance(choices, (int, float)):
        return float(choices)
    c = tuple(float(v) for v in choices)
    if not c:
        raise ValueError("choices must not be empty")
    if len(c) == 1:
        return c[0]
    return c[int(rng.integers(len(c)))]
