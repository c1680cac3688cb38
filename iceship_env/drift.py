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
