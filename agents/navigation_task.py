"""The episode runner, metrics and plots of ``PackIceNavigation-v0`` (:mod:`agents.tasks`).

Per episode (:data:`NAVIGATION_METRIC_KEYS`), the metrics the 2-D peers report (BenchNPIN,
AUTO-IceNav) on our 3-D model: success (the goal line reached), time, path length (the
reference point's track over ground), propulsion energy (the ideal propeller power
integrated), the mean and the largest horizontal ice force on the hull (the time mean
|F_h| and the largest control-step mean), the collision impulse (the sum of |F_h| dt over
the DEM steps, every hull contact together), the floes hit and the impulse of single
collisions (:class:`ContactTally`, from ``info["hull_contacts"]``), the work the hull did
on the ice (:func:`iceship_env.navigation.hull_work`), the peak hull load (the largest
horizontal |F_ice| of any DEM step), the return, the length and the termination reason.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .episode_loop import record_episode

#: The per-episode metrics of a navigation (the keys of the mean, in this order).
NAVIGATION_METRIC_KEYS = (
    "success",
    "time_s",
    "path_length_m",
    "propulsion_energy_MJ",
    "mean_ice_force_kN",
    "max_ice_force_kN",
    "collision_impulse_kNs",
    "floes_hit",
    "max_contact_impulse_kNs",
    "mean_contact_impulse_kNs",
    "ice_work_MJ",
    "peak_hull_load_kN",
    "max_channel_offset_m",
    "episode_return",
    "length_s",
    "terminated",
)
#: The columns of the printed table and the benchmark's statistics.
NAVIGATION_TABLE_KEYS = NAVIGATION_METRIC_KEYS[:13]

_HISTORY = (
    "t", "x", "y", "goal_x", "channel_offset", "speed", "ice_force", "hull_load_peak",
    "ice_work", "ice_impulse", "energy", "propeller", "rudder", "reward",
)  # fmt: skip


class ContactTally:
    """The floes an episode's hull touched and the impulse of each collision.

    A collision is one floe's contact with the hull over control steps in a row in which it
    touches it (``info["hull_contacts"]``: the floe's id among the step's); its impulse the
    sum of the floe's impulses on the hull over those steps (vectors, world frame), of
    which the metrics take the horizontal magnitude. A floe that leaves the hull and comes
    back within one control step counts one collision there.
    """

    def __init__(self) -> None:
        self.hit: set[int] = set()
        self._open: dict[int, np.ndarray] = {}  # floe id -> horizontal impulse so far [N s]
        self._closed: list[float] = []  # |J_h| of the collisions that ended [N s]

    def add(self, contacts: dict[str, np.ndarray]) -> None:
        """Take one control step's ``info["hull_contacts"]``."""
        ids = np.asarray(contacts["floe_ids"], dtype=np.int64)
        imp = np.asarray(contacts["impulse"], dtype=float).reshape(-1, 3)
        now: dict[int, np.ndarray] = {}
        for i, j in zip(ids.tolist(), imp[:, :2], strict=True):
            now[i] = self._open.pop(i, 0.0) + j
        self._closed.extend(float(np.hypot(*j)) for j in self._open.values())
        self._open = now
        self.hit.update(now)

    def metrics(self) -> dict[str, float | int]:
        """The contact metrics, so far.

        ``floes_hit`` (distinct floes), ``max_contact_impulse_kNs`` and
        ``mean_contact_impulse_kNs`` (the largest and the mean collision's |J_h|; 0 for none).
        """
        done = self._closed + [float(np.hypot(*j)) for j in self._open.values()]
        return {
            "floes_hit": len(self.hit),
            "max_contact_impulse_kNs": max(done) / 1e3 if done else 0.0,
            "mean_contact_impulse_kNs": sum(done) / len(done) / 1e3 if done else 0.0,
        }


def run_navigation_episode(
    env: Any,
    policy: Callable[[Any], np.ndarray],
    seed: int,
    options: dict[str, float] | None = None,
    frame_every: int = 0,
    on_step: Callable[[], None] | None = None,
) -> dict[str, Any]:
    """One seeded navigation episode; its metrics (:data:`NAVIGATION_METRIC_KEYS`), history.

    Args:
        env: a ``PackIceNavigation-v0`` env.
        policy: ``policy(obs) -> action``; its ``reset()`` is called first if it has one.
        seed: the reset seed.
        options: reset options.
        frame_every: if > 0, ``env.render()`` every this many steps (``"frames"``).
        on_step: called after every control step.

    Returns:
        ``{"metrics", "history", "frames"}``; the history per step of t [s], x, y [m]
        (world), goal_x, channel_offset [m], speed [m/s], ice_force (horizontal |F|, step
        mean), hull_load_peak [N], ice_work [J], ice_impulse [N s], energy [J], propeller
        [-], rudder [rad], reward.
    """
    tally = ContactTally()

    def row(info: dict[str, Any], r: float) -> dict[str, Any]:
        tally.add(info["hull_contacts"])
        return _row(info, r)

    run = record_episode(env, policy, seed, options, frame_every, on_step, _HISTORY, row)
    start = float(run.reset_info["eta"][0]), float(run.reset_info["eta"][1])
    m = navigation_metrics(run.history, start, run.ret, run.dt, run.terminated, run.reason, tally)
    return {"metrics": {"seed": int(seed), **m, "conditions": run.reset_info["conditions"]},
            "history": run.history, "frames": run.frames}  # fmt: skip


def _row(info: dict[str, Any], r: float) -> dict[str, Any]:
    """One control step's history row (the keys of ``_HISTORY``)."""
    f = np.asarray(info["ice_force_world"], dtype=float)
    return {
        "t": info["t"], "x": info["eta"][0], "y": info["eta"][1], "goal_x": info["goal_x"],
        "channel_offset": info["channel_offset"], "speed": info["speed"],
        "ice_force": math.hypot(f[0], f[1]), "hull_load_peak": info["ice_force_h_peak"],
        "ice_work": info["ice_work"], "ice_impulse": info["ice_impulse"],
        "energy": info["energy"], "propeller": info["propeller"], "rudder": info["rudder"],
        "reward": r,
    }  # fmt: skip


def navigation_metrics(
    h: dict[str, np.ndarray],
    start: tuple[float, float],
    ret: float,
    dt: float,
    terminated: bool,
    reason: str | None,
    contacts: ContactTally | None = None,
) -> dict[str, Any]:
    """The metrics (:data:`NAVIGATION_METRIC_KEYS`) of one navigation episode's history.

    Args:
        h: the history of :func:`run_navigation_episode`.
        start: the start's world x, y [m].
        ret: the episode's return.
        dt: control step [s].
        terminated: it ended by termination (not the time limit).
        reason: the termination reason, or None.
        contacts: the episode's hull contacts (None: none, the contact metrics 0).
    """
    x = np.concatenate([[start[0]], h["x"]])
    y = np.concatenate([[start[1]], h["y"]])
    time = float(h["t"][-1]) if h["t"].size else 0.0
    impulse = float(h["ice_impulse"].sum())
    return {
        "success": bool(reason == "goal"),
        "time_s": time,
        "path_length_m": float(np.hypot(np.diff(x), np.diff(y)).sum()),
        "propulsion_energy_MJ": float(h["energy"].sum() / 1e6),
        "mean_ice_force_kN": impulse / time / 1e3 if time > 0 else 0.0,
        "max_ice_force_kN": float(h["ice_force"].max() / 1e3),
        "collision_impulse_kNs": impulse / 1e3,
        **(contacts or ContactTally()).metrics(),
        "ice_work_MJ": float(h["ice_work"].sum() / 1e6),
        "peak_hull_load_kN": float(h["hull_load_peak"].max() / 1e3),
        "max_channel_offset_m": float(np.abs(h["channel_offset"]).max()),
        "episode_return": float(ret),
        "length_s": float(h["t"].size * dt),
        "terminated": bool(terminated),
        "termination_reason": reason,
    }


def plot_navigation(out: Path, hists: Sequence[dict[str, np.ndarray]], title: str) -> None:
    """track.png (the offset in the channel along it) and passage.png (in time)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 3.5))
    ax = fig.subplots()
    for k, h in enumerate(hists):
        ax.plot(h["x"] - h["x"][0], h["channel_offset"], lw=0.8, label=f"ep {k}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("distance along the channel [m]")
    ax.set_ylabel("offset from the centre line, to port [m]")
    ax.set_title(f"{title}: track")
    if len(hists) <= 12:
        ax.legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "track.png", dpi=110)

    fig = Figure(figsize=(8, 8))
    axs = fig.subplots(4, 1, sharex=True)
    for h in hists:
        axs[0].plot(h["t"], h["speed"], lw=0.7)
        axs[1].plot(h["t"], h["ice_force"] / 1e3, lw=0.7)
        axs[2].plot(h["t"], np.cumsum(h["ice_work"]) / 1e6, lw=0.7)
        axs[3].plot(h["t"], h["propeller"], lw=0.7)
    for a, label in zip(axs, ("speed [m/s]", "ice force [kN]", "ice work [MJ]",
                              "propeller n / n_max"), strict=True):  # fmt: skip
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axs[3].set_xlabel("t [s]")
    axs[0].set_title(f"{title}: speed, ice force, work on the ice, propeller")
    fig.tight_layout()
    fig.savefig(out / "passage.png", dpi=110)
