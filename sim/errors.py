"""Errors raised by the simulation."""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A physically broken state: NaN/Inf, interpenetrating cores, energy blow-up, or worse.

    "Worse" here: a hull that has turned out of what the periodic domain holds.

    Attributes:
        time: simulated time [s] at which it was detected.
        floe: index of the offending floe (or -1).
        reason: short machine-readable reason ("nonfinite", "interpenetration", "energy",
            "domain": a yawing ship no longer fits the periodic domain).
    """

    def __init__(self, message: str, time: float, floe: int, reason: str) -> None:
        super().__init__(f"{message} at t = {time:.4f} s (floe {floe})")
        self.time = time
        self.floe = floe
        self.reason = reason
