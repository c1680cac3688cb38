"""The hull's contacts with single floes over a control step: ``info["hull_contacts"]``.

From :meth:`sim.Simulation.hull_impulses` (the floe-hull contacts the kernel records each
DEM step, :mod:`sim.step.hull_contacts`): the ids of the floes that touched the hull over
the control step and the impulse each gave it. A read-only mapping, not a ``dict``: its
arrays' length changes from step to step, and a vector env stacks an info ``dict`` of arrays
key by key into fixed-shape arrays, but keeps any other object whole, one per env.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from .record import StepRecord


class HullContactsInfo(Mapping[str, np.ndarray]):
    """``{"floe_ids": (k,) int64, "impulse": (k, 3) [N s]}``, read-only.

    ``floe_ids``: each floe that touched the hull in the control step
    (:attr:`sim.Simulation.floe_ids`, increasing); ``impulse``: its impulse on the hull,
    the sum of F dt over the step's DEM substeps, world frame. ``dict(info["hull_contacts"])``
    gives a plain dict.
    """

    __slots__ = ("_d",)

    def __init__(self, floe_ids: np.ndarray, impulse: np.ndarray) -> None:
        self._d = {"floe_ids": floe_ids, "impulse": impulse}

    def __getitem__(self, key: str) -> np.ndarray:
        return self._d[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, HullContactsInfo):
            return NotImplemented
        return all(
            a.dtype == b.dtype and np.array_equal(a, b)
            for a, b in zip(self._d.values(), other._d.values(), strict=True)
        )

    __hash__ = None  # type: ignore[assignment]

    def __getstate__(self) -> dict[str, np.ndarray]:
        return self._d

    def __setstate__(self, d: dict[str, np.ndarray]) -> None:
        self._d = d

    def __repr__(self) -> str:
        return f"HullContactsInfo(floe_ids={self._d['floe_ids']!r}, impulse={self._d['impulse']!r})"


def hull_contacts_info(sim: Any, rec: StepRecord) -> HullContactsInfo:
    """``info["hull_contacts"]`` of a control step (:class:`HullContactsInfo`).

    Args:
        sim: the env's :class:`sim.Simulation`, after the step's advance.
        rec: the step's record (its ``rows`` empty at reset and after a failure: then no
            contacts).
    """
    if sim is None or not rec.rows.shape[0]:
        return HullContactsInfo(np.zeros(0, np.int64), np.zeros((0, 3)))
    ids, imp = sim.hull_impulses()
    return HullContactsInfo(ids, imp)
