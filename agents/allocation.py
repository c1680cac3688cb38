"""Prioritised thrust allocation: the generalised force the thrusters can give, axis by axis.

The controllers ask for a generalised force at the *control point*: surge and sway force
and the yaw moment about the point whose position is held (midship; the turret, at
``x_t`` ahead of midship, for a turret mooring). The thrusters give a surge force, a sway
force and a yaw moment about midship, each within its own capacity (a box), so that the
moment about the control point is ``M_c = M_z - x_t F_y``: on the turret the sway force
that holds the turret also turns the ship about it, and the yaw thrusters must take that
moment too. When the thrust does not suffice for all three, the axes are served in order
of priority (the lexicographic or "sequential" allocation of Johansen & Fossen 2013,
"Control allocation: a survey", Automatica 49(5), sect. 2.3; DP in ice: the bow held into
the ice first, Jenssen et al. 2009, "DP in ice-covered waters", MTS DP Conference): each
axis gets the part of its demand that the capacity left by the axes before it allows.

Default order (:data:`DEFAULT_PRIORITY`): yaw, surge, sway. The heading keeps the bow into
the drift and the load small (yaw first on turret and DP); surge holds the position along
the drift, where the load is; sway is given up first.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: Axis order of the allocation, first served first: yaw (2), surge (0), sway (1).
DEFAULT_PRIORITY = (2, 0, 1)


def allocate(
    demand: np.ndarray,
    capacity: np.ndarray,
    turret_offset: float = 0.0,
    priority: Sequence[int] = DEFAULT_PRIORITY,
) -> np.ndarray:
    """The thrust command (3,) in [-1, 1] that serves ``demand`` in the order ``priority``.

    Args:
        demand: (3,) generalised force at the control point: surge [N], sway [N], yaw
            moment about the control point [N m] (body frame).
        capacity: (3,) thruster capacities [N, N, N m] (> 0).
        turret_offset: control point ahead of midship x_t [m] (0: midship).
        priority: the three axes (0 surge, 1 sway, 2 yaw) in the order they are served.

    Returns:
        The command (3,) (fractions of capacity; the yaw moment about midship
        ``M_z = M_c + x_t F_y``): every axis within [-1, 1]; an axis served before another
        gets its demand whenever the capacity allows it, whatever the later ones ask.

    Raises:
        ValueError: a bad capacity or priority.
    """
    tau = np.nan_to_num(np.asarray(demand, dtype=float).reshape(3), nan=0.0)
    cap = np.asarray(capacity, dtype=float).reshape(3)
    if not np.all(cap > 0):
        raise ValueError(f"capacity must be > 0, got {cap}")
    if sorted(priority) != [0, 1, 2]:
        raise ValueError(f"priority must order the axes 0, 1, 2, got {tuple(priority)}")
    fx, fy, mc = tau
    xt = float(turret_offset)
    out_x = out_y = out_m = None  # realised surge, sway [N] and moment about the point [N m]
    for ax in priority:
        if ax == 0:
            out_x = float(np.clip(fx, -cap[0], cap[0]))
        elif ax == 2:
            if out_y is None:  # the sway force may still be chosen: it can help the moment
                reach = cap[2] + abs(xt) * cap[1]
            else:  # M_c = M_z - x_t F_y with F_y fixed
                reach = None
            if reach is not None:
                out_m = float(np.clip(mc, -reach, reach))
            else:
                lo, hi = -cap[2] - xt * out_y, cap[2] - xt * out_y
                out_m = float(np.clip(mc, lo, hi))
        else:
            lo, hi = -cap[1], cap[1]
            if out_m is not None and xt != 0.0:
                # |M_c + x_t F_y| <= cap_yaw: the sway force the moment leaves room for
                a, b = (-cap[2] - out_m) / xt, (cap[2] - out_m) / xt
                lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
                if lo > hi:  # the moment needs sway thrust: the nearest feasible force
                    lo = hi = float(np.clip(0.5 * (a + b), -cap[1], cap[1]))
            out_y = float(np.clip(fy, lo, hi))
    mz = out_m + xt * out_y
    cmd = np.array([out_x, out_y, mz]) / cap
    return np.clip(cmd, -1.0, 1.0)
