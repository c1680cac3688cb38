"""The hull's contacts with the floes, one by one, and the impulse each floe gave (Python side).

The kernel step records every floe-hull contact of every DEM step (one combined contact per
touching floe, :func:`sim.contact.forces.floe_hull_contacts`) into ``Buffers.hc_idx``,
``Buffers.hc_force``: the floe's row, the hull disk of its largest overlap and the force on
the hull, the very terms that the step sums, in their order, into the hull's ice force.
:func:`take_contacts` reads the record after each kernel call (the floe rows turned into the
floes' run-unique ids, the steps into the run's step count) and resets it;
:class:`HullContacts` holds those of one :meth:`sim.Simulation.step` call and
:func:`floe_impulses` sums them per floe into the impulse sum F dt [N s].

Floe ids (:attr:`sim.Simulation.floe_ids`): each floe gets an integer at its creation, from
a counter of the run (``0 .. n - 1`` for the floes of the start; a floe let in by the fresh
ice window, or added, the next free value); a floe keeps its id however the storage is
sorted or the window drops and inserts others, and an id is never given twice in a run.
The ids and the counter are part of the saved state (``get_state``: ``floe_uid``,
``next_floe_uid``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .state import Buffers

#: The initial rows of the contacts' record (grown on demand, kept across floe updates).
RECORD_ROWS = 1024


class HullContacts(NamedTuple):
    """The floe-hull contacts of some DEM steps, one row per floe touching the hull per step.

    Rows are in step order, and within a step in the order the hull load sums them (by
    the floes' storage rows): ``force`` summed over a step's rows in this order, from zero,
    is that step's load-row force (``LOAD_SLICES["force"]``) bitwise.

    Attributes:
        step: (k,) int64 the DEM step of the run (``Simulation`` step count before it: the
            load row of step s is at t = (s + 1) dt).
        floe_id: (k,) int64 the floe's run-unique id (:attr:`sim.Simulation.floe_ids`).
        disk: (k,) int64 the hull disk of the floe's largest overlap (the contact is one
            combined contact over all the disks the floe overlaps).
        force: (k, 3) the contact's force on the hull [N], world frame.
    """

    step: np.ndarray
    floe_id: np.ndarray
    disk: np.ndarray
    force: np.ndarray


def no_contacts() -> HullContacts:
    """An empty :class:`HullContacts`."""
    z = np.zeros(0, np.int64)
    return HullContacts(z, z.copy(), z.copy(), np.zeros((0, 3)))


def record_buffers(rows: int) -> dict[str, np.ndarray]:
    """Fresh arrays of the contacts' record with ``rows`` rows (the ``Buffers.hc_*`` fields)."""
    return {
        "hc_idx": np.zeros((rows, 3), np.int64),
        "hc_force": np.zeros((rows, 3)),
        "hc_n": np.zeros(1, np.int64),
    }


def grown_record(buf: Buffers, needed: int) -> Buffers:
    """``buf`` with a record of at least ``needed`` rows (its rows written kept)."""
    rows = max(int(needed * 1.5) + 16, 2 * buf.hc_force.shape[0])
    k = int(buf.hc_n[0])
    new = record_buffers(rows)
    new["hc_idx"][:k] = buf.hc_idx[:k]
    new["hc_force"][:k] = buf.hc_force[:k]
    new["hc_n"][0] = k
    return buf._replace(**new)


def take_contacts(buf: Buffers, floe_uid: np.ndarray, step0: int) -> HullContacts | None:
    """The contacts recorded in ``buf`` since the last take (None: none); the record reset.

    Args:
        buf: the step's buffers after a kernel call.
        floe_uid: (n,) int64 the id of each storage row during that call.
        step0: the run's step count at the start of the call.
    """
    k = int(buf.hc_n[0])
    if k == 0:
        return None
    idx = buf.hc_idx[:k]
    out = HullContacts(
        step=idx[:, 0] + np.int64(step0),
        floe_id=floe_uid[idx[:, 1]],
        disk=idx[:, 2].copy(),
        force=buf.hc_force[:k].copy(),
    )
    buf.hc_n[0] = 0
    return out


def join_contacts(parts: list[HullContacts]) -> HullContacts:
    """The contacts of several kernel calls, in call order."""
    if not parts:
        return no_contacts()
    if len(parts) == 1:
        return parts[0]
    return HullContacts(*(np.concatenate(cols) for cols in zip(*parts, strict=True)))


def floe_impulses(contacts: HullContacts, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The impulse on the hull of each floe that touched it: the sum of F dt over its contacts.

    Args:
        contacts: the contacts (e.g. of one control step).
        dt: the DEM time step [s].

    Returns:
        (floe_ids (u,) int64 increasing, impulse (u, 3) [N s] world frame, on the hull);
        each floe's sum runs over its contacts in step order (deterministic).
    """
    ids, inv = np.unique(contacts.floe_id, return_inverse=True)
    inv = inv.reshape(-1)
    f = contacts.force * dt
    imp = np.empty((ids.size, 3))
    for a in range(3):  # bincount adds in row order
        imp[:, a] = np.bincount(inv, weights=f[:, a], minlength=ids.size)
    return ids, imp


def check_floe_uid(uid: object, next_uid: object, n: int) -> None:
    """Check a saved state's floe ids: (n,) distinct integers >= 0, all below the counter.

    Raises:
        ValueError: naming ``state['floe_uid']`` or ``state['next_floe_uid']``.
    """
    a = np.asarray(uid)
    if a.dtype.kind not in "iu" or a.shape != (n,):
        raise ValueError(
            f"state['floe_uid'] must be ({n},) integers, got dtype {a.dtype}, shape {a.shape}"
        )
    if a.size and (a.min() < 0 or np.unique(a).size != n):
        raise ValueError("state['floe_uid'] must hold distinct integers >= 0")
    if next_uid is None:
        return
    if isinstance(next_uid, bool) or not isinstance(next_uid, int | np.integer):
        raise ValueError(f"state['next_floe_uid'] must be an integer, got {next_uid!r}")
    if a.size and int(next_uid) <= int(a.max()):
        raise ValueError(
            f"state['next_floe_uid'] must be above every floe id ({int(a.max())}), got {next_uid}"
        )
