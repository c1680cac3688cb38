"""Termination of :class:`iceship_env.env.PackIceShipEnv`.

The episode terminates (``terminated=True``) when

* the hull reference point is farther than ``terminate_radius`` [m] from its station
  (default: the watch circle radius; "excursion beyond the watch circle"), or
* a mooring line tension exceeds its breaking load (any step of the control step), or
* the simulation fails (:class:`sim.SimulationError`; ``info["sim_error"]`` says why).

Truncation (``truncated=True``) is only the time limit (``max_episode_steps``, applied by
Gymnasium's ``TimeLimit`` wrapper). Both flags are Python ``bool``.
"""

from __future__ import annotations


def termination_reason(
    offset: float, terminate_radius: float, tension_max: float, breaking_load: float
) -> str | None:
    """Why the episode ends now, or None.

    Args:
        offset: distance of the mooring centre from its station [m].
        terminate_radius: largest allowed offset [m] (``inf`` disables the check).
        tension_max: largest line tension over the control step [N].
        breaking_load: line breaking load [N].

    Returns:
        "excursion", "line_break" or None.
    """
    if tension_max > breaking_load:
        return "line_break"
    if offset > terminate_radius:
        return "excursion"
    return None
