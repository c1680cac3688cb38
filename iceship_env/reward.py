"""Reward of :class:`iceship_env.env.PackIceShipEnv`: a dict of named, weighted terms.

Terms (in this fixed order; the reward is their Python sum in this order, so
``sum(info["reward_terms"].values()) == reward`` exactly):

=============  =====================================================  ==========
term           value                                                  weight key
=============  =====================================================  ==========
position       -w (offset / watch_circle)^2, offset [m] from station  position
heading        -w (heading_error / pi)^2                              heading
thrust         -w mean(command^2) over surge, sway, yaw               thrust
ice_load       -w peak |F_ice,horizontal| over the step / ice_scale   ice_load
mooring        -w (max line tension over the step / breaking_load)^2  mooring
alive          +w every step (keeps an early termination unattractive)  alive
termination    -w on the terminating step, else 0                     termination
=============  =====================================================  ==========

Weights are finite numbers >= 0. On a terminating step the offset enters the position term
at most at ``terminate_radius`` and the tension the mooring term at most at the breaking
load (the limit that ended the episode), so a step that overshoots by far (a light ship
flung off, a line pulled far past breaking) still earns a bounded reward. A step on which
the simulation failed (``termination_reason == "sim_error"``) earns the termination term
alone: -w_termination.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from sim.checks import real_in

REWARD_TERMS: tuple[str, ...] = (
    "position",
    "heading",
    "thrust",
    "ice_load",
    "mooring",
    "alive",
    "termination",
)

DEFAULT_REWARD_WEIGHTS: dict[str, float] = {
    "position": 1.0,
    "heading": 1.0,
    "thrust": 0.1,
    "ice_load": 0.1,
    "mooring": 0.5,
    "alive": 1.0,
    "termination": 100.0,
}


def reward_weights(overrides: Mapping[str, float] | None) -> dict[str, float]:
    """The default weights updated by ``overrides``.

    Raises:
        ValueError: an unknown key, or a weight that is not a finite number >= 0 (naming it).
    """
    w = dict(DEFAULT_REWARD_WEIGHTS)
    if overrides:
        bad = set(overrides) - set(w)
        if bad:
            raise ValueError(f"unknown reward weight(s) {sorted(bad)}; known: {list(w)}")
        for k, v in overrides.items():
            # a negative weight would turn a penalty into a bonus (or the bonus into one)
            w[k] = real_in(f"reward weight {k!r}", v, 0.0, numpy_scalars=True)
    return w


def reward_terms(
    weights: Mapping[str, float],
    offset: float,
    watch_circle: float,
    heading_error: float,
    command_sq_mean: float,
    ice_force_peak: float,
    ice_force_scale: float,
    tension_max: float,
    breaking_load: float,
    terminated: bool,
) -> dict[str, float]:
    """The named reward terms of one control step (Python floats, in :data:`REWARD_TERMS` order).

    Args:
        weights: weight per term.
        offset: horizontal distance of the mooring centre (midship; the turret for a turret
            mooring) from its station [m].
        watch_circle: watch-circle radius [m].
        heading_error: heading minus station heading, wrapped [rad].
        command_sq_mean: mean of the squared (clipped) command, in [0, 1].
        ice_force_peak: peak horizontal ice-force magnitude over the step [N].
        ice_force_scale: its scale [N].
        tension_max: largest line tension over the step [N] (0 without lines).
        breaking_load: line breaking load [N].
        terminated: whether this step terminates the episode.
    """
    return {
        "position": -weights["position"] * (offset / watch_circle) ** 2,
        "heading": -weights["heading"] * (heading_error / math.pi) ** 2,
        "thrust": -weights["thrust"] * command_sq_mean,
        "ice_load": -weights["ice_load"] * (ice_force_peak / ice_force_scale),
        "mooring": -weights["mooring"] * (tension_max / breaking_load) ** 2,
        "alive": weights["alive"],
        "termination": -weights["termination"] if terminated else 0.0,
    }


def total(terms: Mapping[str, float]) -> float:
    """The reward: the Python sum of the terms in their order (:data:`REWARD_TERMS` here).

    A task's own terms (a subclass of the env) are summed in the order it gives them.
    """
    r = 0.0
    for v in terms.values():
        r += float(v)
    return r
