"""The hull's contacts with single floes over a control step: ``info["hull_contacts"]``.

From :meth:`sim.Simulation.hull_impulses` (the floe-hull contacts the kernel records each
DEM step, :mod:`sim.step.hull_contacts`): the ids of the floes that touched the hull over
the control step and the impulse each gave it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .record import StepRecord


def hull_contacts_info(sim: Any, rec: StepRecord) -> dict[str, np.ndarray]:
    """``info["hull_contacts"]`` of a control step.

    Args:
        sim: the env's :class:`sim.Simulation`, after the step's advance.
        rec: the step's record (its ``rows`` empty at reset and after a failure: then no
            contacts).

    Returns:
        ``{"floe_ids": (k,) int64, "impulse": (k, 3) [N s]}``: each floe that touched the
        hull in the step (:attr:`sim.Simulation.floe_ids`, increasing) and its impulse on
        the hull, the sum of F dt over the step's DEM substeps, world frame.
    """
    if sim is None or not rec.rows.shape[0]:
        return {"floe_ids": np.zeros(0, np.int64), "impulse": np.zeros((0, 3))}
    ids, imp = sim.hull_impulses()
    return {"floe_ids": ids, "impulse": imp}
