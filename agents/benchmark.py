"""The fixed evaluation protocol of ``PackIceShip-v0``: ``iceship benchmark``.

Every agent runs the same episodes: for each condition preset the first ``episodes`` of its
20 documented test seeds (:func:`iceship_env.seeds.benchmark_seeds`, kept away from any
seed that training reaches), 600 s each (``duration`` shortens them for tests), for each
mooring. The score of an episode is its return under the env's default reward weights.
Episodes run in parallel processes or as Ray tasks (``backend``, local or on a cluster,
:mod:`agents.episode_backends`); the results depend on neither the backend nor the number of
workers.

Written to ``DIR/benchmark.json``::

    {mooring: {agent: {preset: {"score_mean", "score_se", "survival_rate",
        "max_offset_m", "peak_line_tension_kN", "peak_ice_force_kN",
        "mean_thrust_utilisation", "episodes": [per-episode metrics, seed order]}}}}

(the statistics are means over the episodes of each episode's value; ``score_se`` is the
sample standard deviation over sqrt(n)), plus ``DIR/benchmark.md`` (the same as tables).
``env_id="PackIceTransit-v0"`` (``--env``) runs the transit on the same seeds, its cells
keyed ``"none"`` (the free ship) with its task's statistics (:mod:`agents.tasks`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

BENCHMARK_STAT_KEYS = (
    "max_offset_m",
    "peak_line_tension_kN",
    "peak_ice_force_kN",
    "mean_thrust_utilisation",
)


@dataclass(frozen=True)
class EpisodeJob:
    """One benchmark episode.

    Attributes:
        agent: the agent's name or path (see :func:`agents.evaluate.make_agent`).
        preset: the condition preset.
        mooring: the mooring (``"spread"``, ``"turret"``, ``"dp"``, ...).
        seed: the reset seed.
        duration: episode length [s].
        env_id: the env (:data:`agents.tasks.ENV_IDS`; ``mooring`` unused by one that
            takes none).
    """

    agent: str
    preset: str
    mooring: str
    seed: int
    duration: float
    env_id: str = "PackIceShip-v0"


def run_job(job: EpisodeJob) -> dict[str, Any]:
    """Run one benchmark episode in this process; return its metrics."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    import gymnasium as gym

    import iceship_env  # noqa: F401  (registers the env)

    from .evaluate import make_agent, run_episode
    from .tasks import task

    kw = {"preset": job.preset}
    if task(job.env_id).takes_mooring:
        kw["mooring"] = job.mooring
    probe = gym.make(job.env_id, **kw)  # the control step, before any ice is built
    steps = max(1, int(round(job.duration / probe.unwrapped.dt)))
    probe.close()
    env = gym.make(job.env_id, max_episode_steps=steps, **kw)
    policy = make_agent(job.agent, env)
    m = run_episode(env, policy, job.seed)["metrics"]
    env.close()
    m["score"] = m["episode_return"]
    # a navigation survives by reaching its goal (a termination too)
    m["survived"] = bool(m["success"]) if "success" in m else not m["terminated"]
    return m


def summarise(
    episodes: list[dict[str, Any]],
    keys: tuple[str, ...] = (*BENCHMARK_STAT_KEYS, "max_thrust_utilisation"),
) -> dict[str, Any]:
    """The benchmark statistics of one (mooring, agent, preset) cell: the mean of each key."""
    score = np.array([e["score"] for e in episodes], dtype=float)
    n = score.size
    out: dict[str, Any] = {
        "score_mean": float(score.mean()),
        "score_se": float(score.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
        "survival_rate": float(np.mean([e["survived"] for e in episodes])),
    }
    for k in keys:
        out[k] = float(np.mean([e[k] for e in episodes]))
    out["n_episodes"] = n
    out["episodes"] = episodes
    return out


#: The agent the paired comparison of :func:`paired_differences` is against by default.
REFERENCE_AGENT = "baseline"
#: The per-episode metrics the paired comparison reports (besides the score).
PAIRED_KEYS = ("max_offset_m", "peak_line_tension_kN", "peak_ice_force_kN",
               "mean_thrust_utilisation", "max_thrust_utilisation")  # fmt: skip


def paired_differences(
    cell: dict[str, Any], reference: dict[str, Any], keys: tuple[str, ...] = PAIRED_KEYS
) -> dict[str, Any]:
    """An agent against a reference agent on the same episodes (paired by seed).

    ``d_k = x_k(agent) - x_k(reference)`` per episode k (same seed: same ice and drift);
    per quantity the mean of d, its standard error ``sd(d) / sqrt(n)`` and the number of
    episodes with d > 0. ``beats`` says whether the mean score difference exceeds 2 of its
    standard errors with a survival rate no lower than the reference's (on 2 episodes at
    least: one episode has no standard error).

    Args:
        cell: the agent's benchmark cell (:func:`summarise`).
        reference: the reference agent's cell of the same mooring and preset.
        keys: the per-episode metrics compared besides the score and survival.

    Raises:
        ValueError: the two cells do not hold the same seeds.
    """
    a, b = cell["episodes"], reference["episodes"]
    if [e["seed"] for e in a] != [e["seed"] for e in b]:
        raise ValueError("paired comparison needs the same episode seeds in both cells")
    n = len(a)
    out: dict[str, Any] = {"n_episodes": n}
    for k in ("score", "survived", *keys):
        d = np.array([float(x[k]) - float(y[k]) for x, y in zip(a, b, strict=True)])
        se = float(d.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
        out[k] = {"mean": float(d.mean()), "se": se, "n_positive": int(np.sum(d > 0))}
    sc = out["score"]
    no_lower = cell["survival_rate"] >= reference["survival_rate"]
    out["beats"] = bool(n >= 2 and sc["mean"] > 2.0 * sc["se"] and no_lower)  # fmt: skip
    return out


def add_paired(
    table: dict[str, Any], reference: str = REFERENCE_AGENT, keys: tuple[str, ...] = PAIRED_KEYS
) -> None:
    """Add ``"paired_vs_<reference>"`` (:func:`paired_differences`) to every other agent's cells."""
    for by_agent in table.values():
        if reference not in by_agent:
            continue
        for a, by_preset in by_agent.items():
            if a == reference:
                continue
            for p, cell in by_preset.items():
                if p in by_agent[reference]:
                    cell[f"paired_vs_{reference}"] = paired_differences(
                        cell, by_agent[reference][p], keys
                    )


def benchmark(
    agents: list[str],
    presets: list[str],
    moorings: list[str],
    out: str | Path,
    *,
    episodes: int = 20,
    duration: float = 600.0,
    jobs: int = 1,
    quiet: bool = False,
    resume: bool = False,
    env_id: str = "PackIceShip-v0",
    backend: str = "process",
    address: str | None = None,
) -> dict[str, Any]:
    """Run the protocol and write ``benchmark.json`` and ``benchmark.md`` into ``out``.

    Each finished episode is appended to ``out/episodes.jsonl`` as it completes
    (:mod:`agents.episode_log`); with ``resume`` the episodes found there are taken, not run.
    A failed episode does not stop the others: they are kept in the log, then the failures
    are raised.

    Args:
        agents: agent names or model paths.
        presets: condition presets (``iceship_env.presets.PRESETS``).
        moorings: moorings.
        out: output directory.
        episodes: the first ``episodes`` of each preset's 20 test seeds, in [1, 20].
        duration: episode length [s], > 0 (600: the protocol; shorter for tests).
        jobs: parallel workers, >= 1 (processes, or the CPUs of a local Ray instance).
        quiet: no progress bar.
        resume: continue the benchmark whose episodes are in ``out/episodes.jsonl``.
        env_id: the env (:data:`agents.tasks.ENV_IDS`); its task's statistics.
        backend: ``"process"`` (a pool of ``jobs`` processes) or ``"ray"`` (one Ray task
            per episode, :mod:`agents.episode_backends`); the same results either way.
        address: a running Ray cluster ``HOST:PORT`` (``backend="ray"``); None: local Ray
            on 127.0.0.1 with ``jobs`` CPUs.

    Returns:
        The content of ``benchmark.json``.

    Raises:
        ValueError: without ``resume``, ``out`` holds an earlier benchmark's episodes;
            ``address`` without ``backend="ray"``.
        sim.study.backends.CasesFailed: some episodes failed (with their parameters and
            errors); the others are in the log.
    """
    from iceship_env.seeds import BENCHMARK_EPISODES, benchmark_seeds
    from sim.checks import integer, positive
    from sim.study.outputs import writable_dir, write_atomic

    from .episode_backends import run_logged, worker_agent
    from .episode_log import LOG_FILE, EpisodeLog
    from .tasks import task

    tk = task(env_id)
    episodes = integer("episodes", episodes, 1)
    if episodes > BENCHMARK_EPISODES:
        raise ValueError(f"episodes must be in [1, {BENCHMARK_EPISODES}], got {episodes}")
    duration = positive("duration", duration, numpy_scalars=True)
    jobs = integer("jobs", jobs, 1)
    out = writable_dir(out)
    cases = [
        EpisodeJob(a, p, m, s, duration, env_id)
        for m in moorings
        for a in agents
        for p in presets
        for s in benchmark_seeds(p, episodes)
    ]
    if not resume and (out / LOG_FILE).exists():
        raise ValueError(
            f"--out {str(out)!r} holds an earlier benchmark's episodes ({LOG_FILE}): "
            f"continue it with --resume {str(out)!r}, or use an empty directory"
        )
    keys = [dataclasses.asdict(c) for c in cases]
    sent = [dataclasses.replace(c, agent=worker_agent(c.agent)) for c in cases]
    results = run_logged(run_job, sent, keys, EpisodeLog(out / LOG_FILE), backend=backend,
                         workers=jobs, address=address, desc="benchmark", quiet=quiet)  # fmt: skip
    table: dict[str, Any] = {}
    for m in moorings:
        table[m] = {}
        for a in agents:
            table[m][a] = {}
            for p in presets:
                eps = [
                    r
                    for c, r in zip(cases, results, strict=True)
                    if (c.mooring, c.agent, c.preset) == (m, a, p)
                ]
                cell = (
                    summarise(eps)
                    if tk.benchmark_keys is None
                    else summarise(eps, tk.benchmark_keys)
                )
                table[m][a][p] = cell  # type: ignore[assignment]
    if tk.benchmark_keys is None:
        add_paired(table)
    else:  # another task's agents against its default agent, on its own metrics
        add_paired(table, tk.default_agent, tk.benchmark_keys)
    write_atomic(out / "benchmark.json", json.dumps(table, indent=1) + "\n")
    md = format_markdown(table, episodes, duration, env_id)
    write_atomic(out / "benchmark.md", md + "\n")
    return table


def format_markdown(
    table: dict[str, Any], episodes: int, duration: float, env_id: str = "PackIceShip-v0"
) -> str:
    """The benchmark's results as markdown tables, one per mooring (another env's: its keys)."""
    from .tasks import SHIP_ENV, format_cells, task

    keys = task(env_id).benchmark_keys
    if env_id != SHIP_ENV and keys is not None:
        return format_cells(table, episodes, duration, keys)
    lines = [
        f"Benchmark: {episodes} test episodes of {duration:g} s per preset; score = the "
        "episode return under the default reward weights (mean ± standard error).",
    ]
    for m, by_agent in table.items():
        lines += [
            "",
            f"### mooring: {m}",
            "",
            "| agent | preset | score | survival | max offset [m] | peak line tension [kN] "
            "| peak ice force [kN] | mean thrust util. |",
            "|---|---|---:|---:|---:|---:|---:|---:|",
        ]
        for a, by_preset in by_agent.items():
            for p, s in by_preset.items():
                lines.append(
                    f"| {a} | {p} | {s['score_mean']:.1f} ± {s['score_se']:.1f} | "
                    f"{s['survival_rate']:.2f} | {s['max_offset_m']:.3f} | "
                    f"{s['peak_line_tension_kN']:.1f} | {s['peak_ice_force_kN']:.1f} | "
                    f"{s['mean_thrust_utilisation']:.3f} |"
                )
        paired = [
            (a, p, s[f"paired_vs_{REFERENCE_AGENT}"])
            for a, by_preset in by_agent.items()
            for p, s in by_preset.items()
            if f"paired_vs_{REFERENCE_AGENT}" in s
        ]
        if paired:
            lines += [
                "",
                f"Paired by seed against the {REFERENCE_AGENT} (agent minus {REFERENCE_AGENT}: "
                "mean ± standard error of the per-episode difference; beats: mean score "
                "difference > 2 SE, survival no lower):",
                "",
                "| agent | preset | score | episodes better | survival | max offset [m] "
                "| peak line tension [kN] | mean thrust util. | beats |",
                "|---|---|---:|---:|---:|---:|---:|---:|---|",
            ]
            for a, p, d in paired:

                def f(k: str, fmt: str, d: dict[str, Any] = d) -> str:
                    return f"{d[k]['mean']:{fmt}} ± {d[k]['se']:{fmt}}"

                lines.append(
                    f"| {a} | {p} | {f('score', '.1f')} | {d['score']['n_positive']}/"
                    f"{d['n_episodes']} | {f('survived', '+.2f')} | {f('max_offset_m', '+.3f')} "
                    f"| {f('peak_line_tension_kN', '+.1f')} | "
                    f"{f('mean_thrust_utilisation', '+.3f')} | {'yes' if d['beats'] else 'no'} |"
                )
    return "\n".join(lines)
