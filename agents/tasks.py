"""The tasks ``iceship evaluate`` and ``iceship benchmark`` know: env id -> agents and metrics.

A :class:`Task` names an env id's classical agents (and the default one), whether the env
takes a mooring, and its per-episode metrics: those of the evaluation (``metrics.json``),
the columns of the printed table and the statistics of the benchmark, its episode runner
and its plots. ``PackIceShip-v0``'s are :mod:`agents.evaluate`'s and
:mod:`agents.benchmark`'s own (None here: this module imports neither, they import it);
``PackIceTransit-v0``'s are here (:func:`run_transit_episode`, :func:`plot_transit`).

Transit metrics per episode (:data:`TRANSIT_METRIC_KEYS`): mean speed over ground, RMS
speed error along the course, RMS course error, largest cross-track error, mean and peak
ice resistance (the ice force against the surge, -F_x ship frame: the mean over the
episode of the step means, the largest per-substep |F_x|), peak hull load (the largest
horizontal |F_ice| of any substep), propulsion energy (the ideal propeller power
integrated over the episode), distance made good along the course, return, length.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .episode_loop import record_episode

SHIP_ENV = "PackIceShip-v0"
TRANSIT_ENV = "PackIceTransit-v0"
NAVIGATION_ENV = "PackIceNavigation-v0"

#: The per-episode metrics of a transit (the keys of the mean, in this order).
TRANSIT_METRIC_KEYS = (
    "mean_speed_mps",
    "rms_speed_error_mps",
    "rms_course_error_deg",
    "max_cross_track_m",
    "mean_ice_resistance_kN",
    "peak_ice_resistance_kN",
    "peak_hull_load_kN",
    "propulsion_energy_MJ",
    "distance_m",
    "episode_return",
    "length_s",
    "terminated",
)
#: The columns of the printed transit table (and the benchmark's statistics).
TRANSIT_TABLE_KEYS = TRANSIT_METRIC_KEYS[:9] + ("episode_return",)


@dataclass(frozen=True)
class Task:
    """What the evaluation tools know of one env id.

    Attributes:
        env_id: the Gymnasium id.
        agents: the classical agents' names (``--agent``).
        default_agent: the agent of ``--agent`` left out.
        takes_mooring: the env takes ``mooring=`` (the CLI's ``--mooring``).
        policies: the module whose ``make_policy(name, env)`` builds the classical agents.
        metric_keys: the per-episode metrics (``metrics.json``, ``metrics.csv``); None: the
            evaluation's own (``agents.evaluate.METRIC_KEYS``).
        table_keys: the columns of the printed comparison table (None: the evaluation's).
        benchmark_keys: the per-episode metrics the benchmark averages per cell (None: the
            benchmark's own).
        run_episode: the episode runner ``(env, policy, seed, options, frame_every,
            on_step)``; None: ``agents.evaluate.run_episode``.
        plot: the plots of an evaluation's histories ``(out, histories, title)``; None:
            ``agents.evaluate.plot_histories``.
    """

    env_id: str
    agents: tuple[str, ...]
    default_agent: str
    takes_mooring: bool
    policies: str
    metric_keys: tuple[str, ...] | None = None
    table_keys: tuple[str, ...] | None = None
    benchmark_keys: tuple[str, ...] | None = None
    run_episode: Callable[..., dict[str, Any]] | None = None
    plot: Callable[[Path, Sequence[dict[str, np.ndarray]], str], None] | None = None

    def make_policy(self, name: str, env: Any) -> Any:
        """The classical agent ``name`` for ``env``."""
        import importlib

        return importlib.import_module(self.policies).make_policy(name, env)


#: The env ids the tools take (``--env``), the first the default.
ENV_IDS = (SHIP_ENV, TRANSIT_ENV, NAVIGATION_ENV)


def task(env_id: str) -> Task:
    """The task of an env id.

    Raises:
        ValueError: an id the tools do not know, naming the known ones.
    """
    if env_id == SHIP_ENV:
        return Task(SHIP_ENV, ("baseline", "baseline-pid-ff", "pid", "passive"), "baseline", True,
                    "agents.station_keeping")  # fmt: skip
    if env_id == TRANSIT_ENV:
        return Task(
            env_id=TRANSIT_ENV,
            agents=("course-keeper",),
            default_agent="course-keeper",
            takes_mooring=False,
            policies="agents.course_keeper",
            metric_keys=TRANSIT_METRIC_KEYS,
            table_keys=TRANSIT_TABLE_KEYS,
            benchmark_keys=TRANSIT_TABLE_KEYS[:9],
            run_episode=run_transit_episode,
            plot=plot_transit,
        )
    if env_id == NAVIGATION_ENV:
        from .navigation_task import (
            NAVIGATION_METRIC_KEYS,
            NAVIGATION_TABLE_KEYS,
            plot_navigation,
            run_navigation_episode,
        )

        return Task(
            env_id=NAVIGATION_ENV,
            agents=("straight", "planner"),
            default_agent="straight",
            takes_mooring=False,
            policies="agents.navigation",
            metric_keys=NAVIGATION_METRIC_KEYS,
            table_keys=NAVIGATION_TABLE_KEYS,
            benchmark_keys=NAVIGATION_TABLE_KEYS,
            run_episode=run_navigation_episode,
            plot=plot_navigation,
        )
    raise ValueError(f"env must be one of {ENV_IDS}, got {env_id!r}")


def task_of_env(env: Any) -> Task:
    """The task of an env (wrapped or not): the navigation's, the transit's or the ship's."""
    from iceship_env.navigation import PackIceNavigationEnv
    from iceship_env.transit import PackIceTransitEnv

    u = getattr(env, "unwrapped", env)
    if isinstance(u, PackIceNavigationEnv):
        return task(NAVIGATION_ENV)
    return task(TRANSIT_ENV if isinstance(u, PackIceTransitEnv) else SHIP_ENV)


# the runner and plots are defined below the registry that names them


# ---------------------------------------------------------------------------- transit
_TRANSIT_HISTORY = (
    "t", "x", "y", "along_track", "cross_track", "speed", "speed_error", "course_error",
    "ice_resistance", "ice_resistance_peak", "hull_load_peak", "energy", "propeller",
    "rudder", "reward",
)  # fmt: skip


def run_transit_episode(
    env: Any,
    policy: Callable[[Any], np.ndarray],
    seed: int,
    options: dict[str, float] | None = None,
    frame_every: int = 0,
    on_step: Callable[[], None] | None = None,
) -> dict[str, Any]:
    """One seeded transit episode; its metrics (:data:`TRANSIT_METRIC_KEYS`) and history.

    Args:
        env: a ``PackIceTransit-v0`` env.
        policy: ``policy(obs) -> action``; its ``reset()`` is called first if it has one.
        seed: the reset seed.
        options: reset options.
        frame_every: if > 0, ``env.render()`` every this many steps (``"frames"``).
        on_step: called after every control step.

    Returns:
        ``{"metrics", "history", "frames"}``; the history per step of t [s], x, y [m]
        (world), along_track, cross_track [m], speed, speed_error [m/s], course_error
        [rad], ice_resistance (step mean), ice_resistance_peak (peak |F_x|),
        hull_load_peak (peak horizontal |F|) [N], energy [J], propeller [-], rudder
        [rad], reward.
    """
    run = record_episode(env, policy, seed, options, frame_every, on_step, _TRANSIT_HISTORY,
                         _transit_row)  # fmt: skip
    m = transit_metrics(run.history, run.ret, run.dt, run.terminated, run.reason)
    return {"metrics": {"seed": int(seed), **m, "conditions": run.reset_info["conditions"]},
            "history": run.history, "frames": run.frames}  # fmt: skip


def _transit_row(info: dict[str, Any], r: float) -> dict[str, Any]:
    """One control step's transit history row (the keys of ``_TRANSIT_HISTORY``)."""
    return {
        "t": info["t"], "x": info["eta"][0], "y": info["eta"][1],
        "along_track": info["along_track"], "cross_track": info["cross_track"],
        "speed": info["speed"], "speed_error": info["speed_error"],
        "course_error": info["course_error"], "ice_resistance": info["ice_resistance"],
        "ice_resistance_peak": info["ice_force_peak"][0],
        "hull_load_peak": info["ice_force_h_peak"], "energy": info["energy"],
        "propeller": info["propeller"], "rudder": info["rudder"], "reward": r,
    }  # fmt: skip


def transit_metrics(
    h: dict[str, np.ndarray], ret: float, dt: float, terminated: bool, reason: str | None
) -> dict[str, Any]:
    """The metrics (:data:`TRANSIT_METRIC_KEYS`) of one transit episode's history.

    Args:
        h: the history of :func:`run_transit_episode`.
        ret: the episode's return.
        dt: control step [s].
        terminated: it ended by termination (not the time limit).
        reason: the termination reason, or None.
    """
    return {
        "mean_speed_mps": float(h["speed"].mean()),
        "rms_speed_error_mps": float(np.sqrt(np.mean(h["speed_error"] ** 2))),
        "rms_course_error_deg": float(np.degrees(np.sqrt(np.mean(h["course_error"] ** 2)))),
        "max_cross_track_m": float(np.abs(h["cross_track"]).max()),
        "mean_ice_resistance_kN": float(h["ice_resistance"].mean() / 1e3),
        "peak_ice_resistance_kN": float(h["ice_resistance_peak"].max() / 1e3),
        "peak_hull_load_kN": float(h["hull_load_peak"].max() / 1e3),
        "propulsion_energy_MJ": float(h["energy"].sum() / 1e6),
        "distance_m": float(h["along_track"][-1]),
        "episode_return": float(ret),
        "length_s": float(h["t"].size * dt),
        "terminated": bool(terminated),
        "termination_reason": reason,
    }


def plot_transit(out: Path, hists: Sequence[dict[str, np.ndarray]], title: str) -> None:
    """track.png (cross-track against distance along the course) and passage.png (in time)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 3.5))
    ax = fig.subplots()
    for k, h in enumerate(hists):
        ax.plot(h["along_track"], h["cross_track"], lw=0.8, label=f"ep {k}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("distance along the commanded course [m]")
    ax.set_ylabel("cross-track, to port [m]")
    ax.set_title(f"{title}: track")
    if len(hists) <= 12:
        ax.legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "track.png", dpi=110)

    fig = Figure(figsize=(8, 8))
    axs = fig.subplots(4, 1, sharex=True)
    for h in hists:
        axs[0].plot(h["t"], h["speed"], lw=0.7)
        axs[1].plot(h["t"], np.degrees(h["course_error"]), lw=0.7)
        axs[2].plot(h["t"], h["ice_resistance"] / 1e3, lw=0.7)
        axs[3].plot(h["t"], h["propeller"], lw=0.7)
    for a, label in zip(axs, ("speed [m/s]", "course error [deg]", "ice resistance [kN]",
                              "propeller n / n_max"), strict=True):  # fmt: skip
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axs[3].set_xlabel("t [s]")
    axs[0].set_title(f"{title}: speed, course error, ice resistance, propeller")
    fig.tight_layout()
    fig.savefig(out / "passage.png", dpi=110)


def format_cells(table: dict[str, Any], episodes: int, duration: float, keys: Sequence[str]) -> str:
    """A task's benchmark table as markdown: score, survival and the mean of each key."""
    lines = [
        f"Benchmark: {episodes} test episodes of {duration:g} s per preset; score = the "
        "episode return under the default reward weights (mean ± standard error).",
    ]
    for m, by_agent in table.items():
        head = " | ".join(k for k in keys)
        lines += ["", f"### mooring: {m}", "",
                  f"| agent | preset | score | survival | {head} |",
                  "|---|---|---:|---:|" + "---:|" * len(keys)]  # fmt: skip
        for a, by_preset in by_agent.items():
            for p, s in by_preset.items():
                vals = " | ".join(f"{s[k]:.4g}" for k in keys)
                lines.append(
                    f"| {a} | {p} | {s['score_mean']:.1f} ± {s['score_se']:.1f} | "
                    f"{s['survival_rate']:.2f} | {vals} |"
                )
        lines += _paired_lines(by_agent, keys)
    return "\n".join(lines)


def _paired_lines(by_agent: dict[str, Any], keys: Sequence[str]) -> list[str]:
    """The paired comparison's table of a mooring's cells (none without ``paired_vs_*``)."""
    rows = [(a, p, k, d) for a, by_preset in by_agent.items() for p, s in by_preset.items()
            for k, d in s.items() if k.startswith("paired_vs_")]  # fmt: skip
    if not rows:
        return []
    ref = rows[0][2].removeprefix("paired_vs_")
    head = " | ".join(keys)
    out = ["", f"Paired by seed against {ref} (agent minus {ref}: mean ± standard error of the "
           "per-episode difference; beats: mean score difference > 2 SE, survival no lower):",
           "", f"| agent | preset | score | episodes better | {head} | beats |",
           "|---|---|---:|---:|" + "---:|" * len(keys) + "---|"]  # fmt: skip
    for a, p, _, d in rows:
        vals = " | ".join(f"{d[k]['mean']:+.4g} ± {d[k]['se']:.2g}" for k in keys)
        out.append(f"| {a} | {p} | {d['score']['mean']:+.1f} ± {d['score']['se']:.1f} | "
                   f"{d['score']['n_positive']}/{d['n_episodes']} | {vals} | "
                   f"{'yes' if d['beats'] else 'no'} |")  # fmt: skip
    return out
