"""Ice drift of an episode: current speed and direction, slowly turning.

The ice is driven by a uniform current (the floes drift with it through water drag). At
``reset`` the speed, initial direction and turning rate are drawn (uniform) from their ranges;
during the episode the direction turns at the drawn rate and is reflected at the ends of the
allowed direction range (so it never leaves the sector the domain is sized for).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.checks import is_real, real_in


@dataclass
class Drift:
    """State of the current during an episode.

    Attributes:
        speed: current speed [m/s].
        direction: direction of the current from world +x [rad] (0: along +x, onto the bow
            of the default ship, heading pi).
        turn_rate: rate of change of the direction [rad/s].
        direction_range: (lo, hi) allowed directions [rad]; the direction is reflected at
            them.
    """

    speed: float
    direction: float
    turn_rate: float
    direction_range: tuple[float, float]

    @property
    def velocity(self) -> np.ndarray:
        """(2,) current velocity, world x, y [m/s]."""
        return np.array(
            [self.speed * math.cos(self.direction), self.speed * math.sin(self.direction)]
        )

    def advance(self, dt: float) -> None:
        """Turn the direction by ``turn_rate * dt``, reflecting at the range's ends.

        Args:
            dt: time [s].
        """
        if self.turn_rate == 0.0:
            return
        lo, hi = self.direction_range
        d = self.direction + self.turn_rate * dt
        if hi <= lo:
            self.direction = lo
            return
        for _ in range(4):
            if d > hi:
                d = 2.0 * hi - d
                self.turn_rate = -self.turn_rate
            elif d < lo:
                d = 2.0 * lo - d
                self.turn_rate = -self.turn_rate
            else:
                break
        self.direction = float(min(max(d, lo), hi))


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


def max_abs_sin(lo: float, hi: float) -> float:
    """The largest |sin(a)| over the directions a in [lo, hi] [rad]."""
    k = math.ceil((lo - 0.5 * math.pi) / math.pi)  # a multiple of pi/2 with sin = +-1 inside?
    if 0.5 * math.pi + k * math.pi <= hi:
        return 1.0
    return max(abs(math.sin(lo)), abs(math.sin(hi)))


def check_directions(name: str, lo: float, hi: float, length: float, width: float) -> None:
    """Refuse drift directions that the periodic domain cannot hold.

    Ice that has passed the ship comes back to it through the periodic boundaries: across
    the length after L / |cos a| of drift, across the width after W / |sin a|. The domain
    holds a direction a when the sideways return is no shorter than the lengthwise one of
    the drift along x, W / |sin a| >= L, i.e. |sin a| <= W / L (the default +-30 deg in
    200 m x 100 m is the limit).

    Args:
        name: the parameter named in the message.
        lo, hi: the directions [rad] from world +x.
        length, width: the domain [m].

    Raises:
        ValueError: naming ``name``, the domain and the widest direction it holds.
    """
    if max_abs_sin(lo, hi) > width / length + 1e-12:
        a_max = math.degrees(math.asin(min(1.0, width / length)))
        raise ValueError(
            f"{name} ({math.degrees(lo):.4g} to {math.degrees(hi):.4g} deg) is wider than the "
            f"domain {length:g} m x {width:g} m holds: |direction| <= {a_max:.4g} deg "
            "(|sin| <= width / length; widen the domain)"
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
