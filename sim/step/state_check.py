"""Checks of a saved simulation state and of each step's results: nothing broken gets in or out.

:func:`check_state` validates a :meth:`sim.Simulation.get_state` dict before
:meth:`sim.Simulation.from_state` restores it (every key: type, shape, finite values, index
ranges), so that a broken state is a ``ValueError`` naming its key rather than a failure deep
in the kernel step. :func:`nonfinite_quantity` names the first non-finite quantity among a
step's load rows and the vessel's state, which the driver turns into a
:class:`sim.SimulationError`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..checks import integer
from ..ship.vessel import VesselState
from .hull_contacts import check_floe_uid
from .world_step import LOAD_COLUMNS, LOAD_SLICES

# a hull's state in get_state: key -> shape
_HULL_KEYS = {"hull_ref": (3,), "hull_quat": (4,), "hull_vel": (3,), "hull_omega": (3,)}
# the load columns, as the failure names them
_LOAD_NAMES = {
    "force": "the hull's ice force",
    "moment": "the hull's ice moment",
    "drag": "the floes' water drag",
    "n_contacts": "the contact count",
    "eta": "vessel eta",
    "nu": "vessel nu",
    "thrust": "vessel thrust",
    "max_tension": "the largest line tension",
}
# the vessel's arrays checked after each call of the step, as the failure names them
_VESSEL_NAMES = {
    "eta": "vessel eta",
    "nu": "vessel nu",
    "thrust": "vessel thrust",
    "tension": "the line tensions",
}


def _key(name: str) -> str:
    return f"state[{name!r}]"


def _floats(name: str, value: Any, shape: tuple[int | None, ...], finite: bool = True) -> int:
    """Check a real array of ``shape`` (None: any length) and return its first length."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be an array of real numbers, got dtype {arr.dtype}")
    if arr.ndim != len(shape) or any(
        s is not None and s != a for s, a in zip(shape, arr.shape, strict=True)
    ):
        dims = ", ".join("n" if s is None else str(s) for s in shape)
        want = f"({dims}{',' * (len(shape) == 1)})"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return int(arr.shape[0]) if arr.ndim else 0


def _indices(name: str, value: Any, n: int) -> np.ndarray:
    """Check a 1-D integer array of indices in [0, n) and return it as int64."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "iu" or arr.ndim != 1:
        raise ValueError(
            f"{name} must be a 1-D array of integers, got dtype {arr.dtype}, shape {arr.shape}"
        )
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        raise ValueError(
            f"{name} must hold floe indices in [0, {n}), got values in [{arr.min()}, {arr.max()}]"
        )
    return arr.astype(np.int64)


def check_state(state: dict[str, Any]) -> None:
    """Validate every key of a saved state that :meth:`sim.Simulation.from_state` restores.

    Args:
        state: a :meth:`sim.Simulation.get_state` dict (the keys' presence checked before).

    Raises:
        ValueError: a key of the wrong type or shape, with non-finite values, or with
            indices out of range; the message names the key.
    """
    integer(_key("step_count"), state["step_count"], 0)
    n = _floats(_key("pos"), state["pos"], (None, 3))
    _floats(_key("quat"), state["quat"], (n, 4))
    _floats(_key("vel"), state["vel"], (n, 3))
    _floats(_key("omega"), state["omega"], (n, 3))
    ci = _indices(_key("contact_i"), state["contact_i"], n)
    cj = _indices(_key("contact_j"), state["contact_j"], n)
    if ci.size != cj.size:
        raise ValueError(
            f"state['contact_i'] and state['contact_j'] must have the same length, got "
            f"{ci.size} and {cj.size}"
        )
    if np.any(ci >= cj):
        raise ValueError("state['contact_i'] must be below state['contact_j'] in every contact")
    _floats(_key("contact_ft"), state["contact_ft"], (ci.size, 3))
    if state.get("contact_warm") is not None:  # absent in a state saved before warm starts
        _floats(_key("contact_warm"), state["contact_warm"], (ci.size, 4))
        side = np.asarray(state["contact_warm"])[:, 0]
        if not np.all(np.isin(side, (0.0, 1.0, 2.0))):
            raise ValueError("state['contact_warm'][:, 0] must be 0, 1 or 2 (the warm circle)")
    _floats(_key("hull_ft"), state["hull_ft"], (n, 3))
    for name, shape in _HULL_KEYS.items():
        _floats(_key(name), state[name], shape)
    _floats(_key("current"), state["current"], (3,))
    _floats(_key("current_accel"), state["current_accel"], (3,))
    _floats(_key("stats"), state["stats"], (4,))
    _floats(_key("last"), state["last"], (LOAD_COLUMNS,))
    ids = state.get("floe_ids")
    if ids is not None:
        arr = _indices(_key("floe_ids"), ids, n)
        if arr.size != n or np.unique(arr).size != n:
            raise ValueError(f"state['floe_ids'] must be a permutation of the {n} floe indices")
    if state.get("floe_uid") is not None:  # absent in a state saved before floe ids
        check_floe_uid(state["floe_uid"], state.get("next_floe_uid"), n)
    ves = state.get("vessel")
    if ves is not None:
        required = set(VesselState._fields) - set(LATER_VESSEL_FIELDS)
        if not isinstance(ves, dict) or not required <= set(ves) <= set(VesselState._fields):
            raise ValueError(
                f"state['vessel'] must be a dict of the keys {list(VesselState._fields)} "
                f"({', '.join(LATER_VESSEL_FIELDS)} may be absent: a state saved before them)"
            )
        for k, a in ves.items():
            _floats(f"state['vessel'][{k!r}]", a, (None,) * np.ndim(a))


#: Vessel state fields added after the first saved states (the propulsion's); a state
#: without them restores with their fresh values.
LATER_VESSEL_FIELDS = ("prop_command", "prop", "prop_load")


def check_vessel_shapes(vessel: dict[str, Any], built: VesselState) -> None:
    """Check a saved vessel state's shapes against the vessel the scenario builds.

    Raises:
        ValueError: a shape differs (e.g. another number of mooring lines), naming the key.
    """
    for k, a in built._asdict().items():
        if k not in vessel and k in LATER_VESSEL_FIELDS:
            continue
        if np.shape(vessel[k]) != a.shape:
            raise ValueError(
                f"state['vessel'][{k!r}] must have shape {a.shape} (the scenario's vessel), "
                f"got {np.shape(vessel[k])}"
            )


def _finite(a: Any) -> np.ndarray:
    return np.nan_to_num(np.asarray(a, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)


def finite_copy(state: dict[str, Any]) -> dict[str, Any]:
    """A copy of a state with every non-finite value replaced (0; identity quaternions).

    Only to build the shell of a failed simulation, which then takes the real (broken) state
    and never steps again.
    """
    out = dict(state)
    for k in ("pos", "vel", "omega", "contact_ft", "hull_ft", "current", "current_accel",
              "stats", "last", *_HULL_KEYS):  # fmt: skip
        out[k] = _finite(state[k])
    q = np.array(state["quat"], dtype=np.float64)
    q[~np.all(np.isfinite(q), axis=1)] = (1.0, 0.0, 0.0, 0.0)
    out["quat"] = q
    if state.get("vessel") is not None:
        out["vessel"] = {k: _finite(a) for k, a in state["vessel"].items()}
    return out


def nonfinite_quantity(rows: np.ndarray, vessel: VesselState | None) -> str | None:
    """The first non-finite quantity of a step's results, or None.

    Args:
        rows: (k, LOAD_COLUMNS) the load rows of the steps done (world frame).
        vessel: the vessel's state after them (None: no vessel).

    Returns:
        e.g. "vessel eta" or "the hull's ice force", or None when all are finite.
    """
    if vessel is not None:
        for k, name in _VESSEL_NAMES.items():
            if not np.all(np.isfinite(getattr(vessel, k))):
                return name
    if not np.all(np.isfinite(rows)):
        for k, name in _LOAD_NAMES.items():
            if not np.all(np.isfinite(rows[:, LOAD_SLICES[k]])):
                return name
    return None
