"""Errors raised by the simulation."""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A physically broken state: NaN/Inf, interpenetrating cores, energy blow-up, or worse.

    "Worse" here: a hull that has turned out of what the periodic domain holds.

    Attributes:
        message: what went wrong, without the time and floe (``str(error)`` has them).
        time: simulated time [s] at which it was detected.
        floe: index of the offending floe (or -1).
        reason: short machine-readable reason ("nonfinite", "interpenetration", "energy",
            "domain": a yawing ship no longer fits the periodic domain).
    """

    def __init__(self, message: str, time: float, floe: int, reason: str) -> None:
        super().__init__(f"{message} at t = {time:.4f} s (floe {floe})")
        self.message = message
        self.time = time
        self.floe = floe
        self.reason = reason

    def __reduce__(self) -> tuple[type, tuple[str, float, int, str], dict]:
        # pickle calls the class with ``self.args`` by default: one argument of four; the
        # error then could not cross a process boundary (a worker's failure would be lost)
        return type(self), (self.message, self.time, self.floe, self.reason), self.__dict__
