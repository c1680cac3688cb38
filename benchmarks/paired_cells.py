"""Benchmark cells episode by episode (resumable), and the paired table of two agents.

``iceship benchmark`` writes a cell when all its episodes are done. On a shared machine
this script runs the same episodes (:func:`agents.benchmark.run_job`, the benchmark's
seeds and duration) one at a time, round-robin over the cells, appending each episode's
metrics to ``OUT/AGENT/MOORING_PRESET.jsonl``; a rerun skips the episodes already there.
``table`` pairs two agents by seed over the episodes both have::

    python benchmarks/paired_cells.py run --agent baseline --cell spread:severe turret:calm \
        --out runs/cells
    python benchmarks/paired_cells.py import --bench runs/benchmark --out runs/cells
    python benchmarks/paired_cells.py table --agent baseline --reference pid --out runs/cells

The table: per cell the number of paired episodes, the mean score of each and the paired
difference (mean ± standard error of the per-seed difference), survival, the mean peak
line tension and its mean rise above the pretension (the same difference: the
pretension is the same for both), max offset and mean thrust utilisation.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

import numpy as np


def _path(out: Path, agent: str, cell: str) -> Path:
    m, p = cell.split(":")
    return out / agent.replace("/", "_") / f"{m}_{p}.jsonl"


def load(out: Path, agent: str, cell: str) -> dict[int, dict]:
    """The episodes done so far of one agent's cell, by seed."""
    f = _path(out, agent, cell)
    if not f.is_file():
        return {}
    eps = {}
    for line in f.read_text().splitlines():
        if line.strip():
            e = json.loads(line)
            eps[int(e["seed"])] = e
    return eps


def _scaled_job(agent: str, preset: str, mooring: str, seed: int, duration: float, scale: float):
    """One benchmark episode with the thruster capacities times ``scale`` (a probe)."""
    import gymnasium as gym

    import iceship_env  # noqa: F401
    from agents.evaluate import make_agent, run_episode
    from sim.ship.thrusters import ThrusterParams
    from sim.ship.vessel import VesselParams

    t = ThrusterParams()
    vessel = VesselParams(
        thrusters=ThrusterParams(
            max_surge=scale * t.max_surge,
            max_sway=scale * t.max_sway,
            max_yaw=scale * t.max_yaw,
            ramp_time=t.ramp_time,
        )
    )
    kw = {"preset": preset, "mooring": mooring, "vessel": vessel}
    probe = gym.make("PackIceShip-v0", **kw)
    steps = max(1, int(round(duration / probe.unwrapped.dt)))
    probe.close()
    env = gym.make("PackIceShip-v0", max_episode_steps=steps, **kw)
    m = run_episode(env, make_agent(agent, env), seed)["metrics"]
    env.close()
    m["score"] = m["episode_return"]
    m["survived"] = not m["terminated"]
    return m


def run(
    agent: str,
    cells: list[str],
    out: Path,
    episodes: int,
    duration: float,
    capacity_scale: float = 1.0,
) -> None:
    """Run the cells' missing episodes, round-robin over the cells.

    ``capacity_scale`` != 1 multiplies the thruster capacities (the episodes are filed
    under ``AGENT@capSCALE``): the probe of what the thrust capacity bounds.
    """
    from agents.benchmark import EpisodeJob, run_job
    from iceship_env.seeds import benchmark_seeds

    name = agent if capacity_scale == 1.0 else f"{agent}@cap{capacity_scale:g}"

    for j in range(episodes):
        for cell in cells:
            m, p = cell.split(":")
            seed = benchmark_seeds(p, episodes)[j]
            if seed in load(out, name, cell):
                continue
            if capacity_scale == 1.0:
                r = run_job(EpisodeJob(agent, p, m, seed, duration))
            else:
                r = _scaled_job(agent, p, m, seed, duration, capacity_scale)
            r["seed"] = seed
            f = _path(out, name, cell)
            f.parent.mkdir(parents=True, exist_ok=True)
            with open(f, "a") as fh:
                fh.write(json.dumps(r, default=float) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            print(f"{name} {cell} {seed}: score {r['score']:.1f}", flush=True)


def import_benchmark(bench: Path, out: Path) -> None:
    """Add the episodes of an ``iceship benchmark`` output (``benchmark.json``) to ``out``."""
    table = json.loads((bench / "benchmark.json").read_text())
    for m, by_agent in table.items():
        for a, by_preset in by_agent.items():
            for p, c in by_preset.items():
                cell = f"{m}:{p}"
                have = load(out, a, cell)
                f = _path(out, a, cell)
                f.parent.mkdir(parents=True, exist_ok=True)
                with open(f, "a") as fh:
                    for e in c["episodes"]:
                        if int(e["seed"]) not in have:
                            fh.write(json.dumps(e, default=float) + "\n")


def _pm(d: np.ndarray) -> str:
    se = d.std(ddof=1) / math.sqrt(d.size) if d.size > 1 else 0.0
    return f"{d.mean():+.1f} ± {se:.1f}"


def table(agent: str, reference: str, out: Path, cells: list[str], pretension: float) -> str:
    """The paired markdown table of ``agent`` against ``reference``."""
    rows = [
        f"| cell | n | score {agent} | score {reference} | score diff | survival "
        f"{agent} / {reference} | peak tension {agent} / {reference} [kN] | tension diff "
        f"[kN] | rise above pretension {agent} / {reference} [kN] | max offset {agent} / "
        f"{reference} [m] | offset diff [m] | mean thrust util. {agent} / {reference} |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for cell in cells:
        a, b = load(out, agent, cell), load(out, reference, cell)
        seeds = sorted(set(a) & set(b))
        if not seeds:
            continue

        def col(eps: dict, k: str, seeds: list[int] = seeds) -> np.ndarray:
            return np.array([float(eps[s][k]) for s in seeds])

        sa, sb = col(a, "score"), col(b, "score")
        ta, tb = col(a, "peak_line_tension_kN"), col(b, "peak_line_tension_kN")
        oa, ob = col(a, "max_offset_m"), col(b, "max_offset_m")
        ua, ub = col(a, "mean_thrust_utilisation"), col(b, "mean_thrust_utilisation")
        va, vb = col(a, "survived"), col(b, "survived")
        lines = ta.max() > 0
        pre = pretension if lines else 0.0
        rows.append(
            f"| {cell} | {len(seeds)} | {sa.mean():.1f} | {sb.mean():.1f} | {_pm(sa - sb)} | "
            f"{va.mean():.2f} / {vb.mean():.2f} | {ta.mean():.1f} / {tb.mean():.1f} | "
            f"{_pm(ta - tb) if lines else '-'} | "
            f"{ta.mean() - pre:.1f} / {tb.mean() - pre:.1f} | {oa.mean():.3f} / {ob.mean():.3f} "
            f"| {(oa - ob).mean():+.3f} ± {(oa - ob).std(ddof=1) / math.sqrt(len(seeds)) if len(seeds) > 1 else 0:.3f} "  # noqa: E501
            f"| {ua.mean():.3f} / {ub.mean():.3f} |"
        )
    return "\n".join(rows)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--agent", required=True)
    r.add_argument("--cell", nargs="+", required=True, help="MOORING:PRESET")
    r.add_argument("--episodes", type=int, default=20)
    r.add_argument("--duration", type=float, default=600.0)
    r.add_argument("--out", type=Path, required=True)
    r.add_argument(
        "--capacity-scale", type=float, default=1.0, help="thruster capacities x this (a probe)"
    )
    i = sub.add_parser("import")
    i.add_argument("--bench", type=Path, required=True)
    i.add_argument("--out", type=Path, required=True)
    t = sub.add_parser("table")
    t.add_argument("--agent", default="baseline")
    t.add_argument("--reference", default="pid")
    t.add_argument("--cell", nargs="+", default=None)
    t.add_argument("--pretension", type=float, default=200.0, help="[kN]")
    t.add_argument("--out", type=Path, required=True)
    a = p.parse_args()
    if a.cmd == "run":
        run(a.agent, a.cell, a.out, a.episodes, a.duration, a.capacity_scale)
    elif a.cmd == "import":
        import_benchmark(a.bench, a.out)
    else:
        cells = a.cell or [
            f"{m}:{pr}" for m in ("spread", "turret", "dp") for pr in ("calm", "moderate", "severe")
        ]
        print(table(a.agent, a.reference, a.out, cells, a.pretension))


if __name__ == "__main__":
    main()
