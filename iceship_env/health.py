"""Whether a control step of :class:`iceship_env.env.PackIceShipEnv` left a sane state.

The simulation raises :class:`sim.SimulationError` on a broken state it detects (non-finite
floes, loads or ship state, interpenetration, energy blow-up). The env checks again what it
reads (the step's load rows, the ship's state and line tensions, and the observation
assembled from them), so that no NaN or infinity reaches the agent as a number: any such
value ends the episode as ``termination_reason == "sim_error"``, with ``info["sim_error"]``
naming the quantity, and the failed step earns the termination penalty alone.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sim.step.state_check import nonfinite_quantity


def step_fault(rows: np.ndarray, state: Any, t: float) -> str | None:
    """Why a step's results are broken, or None.

    Args:
        rows: (k, LOAD_COLUMNS) the step's load rows, world frame.
        state: the ship's state after the step (a ``VesselSnapshot``: eta, nu, thrust,
            tension).
        t: simulated time [s].

    Returns:
        e.g. "vessel eta is not finite at t = 3.0000 s", or None.
    """
    what = nonfinite_quantity(rows, state)
    return None if what is None else f"{what} is not finite at t = {t:.4f} s"


def observation_fault(
    obs: np.ndarray | Mapping[str, np.ndarray], fields: Sequence[Any], t: float
) -> str | None:
    """Why an observation is broken (a non-finite entry, named by its field), or None.

    Args:
        obs: the observation: a vector, or a ``Dict`` observation's arrays by key (its
            vector the one as long as ``fields``; another array's entry is named by its key
            and flat index).
        fields: the vector's layout (``ObsField`` with a ``name``, one per entry).
        t: simulated time [s].
    """
    parts = obs.items() if isinstance(obs, Mapping) else [(None, obs)]
    for key, arr in parts:
        a = np.asarray(arr, dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(a))
        if not bad.size:
            continue
        k = int(bad[0])
        if a.ndim == 1 and a.size == len(fields):
            name = fields[k].name
        else:
            name = f"{key}[{k}]" if key is not None else str(k)
        return f"observation entry {name!r} is not finite at t = {t:.4f} s"
    return None


def failure_terms(
    terminating: Mapping[str, float], running: Mapping[str, float]
) -> dict[str, float]:
    """The reward terms of a failed step: what termination adds, and nothing else.

    Each term is its value on a terminating step less its value on a running one, of the
    same (last sane) record: for the default terms "termination" alone (-w), the others 0;
    a task's own terms (a subclass's) alike.

    Args:
        terminating: the terms of the record as a terminating step.
        running: the terms of the same record as a running step.
    """
    return {k: float(v) - float(running.get(k, 0.0)) for k, v in terminating.items()}
