"""The reference-results tables of docs/benchmark.md from a benchmark's ``benchmark.json``.

``iceship benchmark --agent passive pid baseline --preset all --mooring all --out DIR``
writes ``DIR/benchmark.json``; this script prints, as Markdown:

* per (mooring, preset, agent): score (mean ± standard error), survival, the mean max
  offset and peak line tension over the episodes with the worst episode in brackets, the
  mean peak ice force and thrust utilisation (mean and max);
* the targets' view: each agent paired by seed against a reference agent (``--reference``,
  the PID by default): score and peak-line-tension differences (mean ± standard error of
  the per-seed difference), survival of both.

    python benchmarks/reference_table.py DIR/benchmark.json --reference pid
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def _mean_se(x: np.ndarray) -> tuple[float, float]:
    n = x.size
    return float(x.mean()), (float(x.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan)


def reference_rows(bench: dict[str, Any]) -> list[str]:
    """The reference table's Markdown lines (header first)."""
    out = [
        "| mooring | preset | agent | score | survival | max offset [m] (worst) "
        "| peak line tension [kN] (worst) | peak ice force [kN] | mean thrust util. "
        "| max thrust util. |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for mooring, agents in bench.items():
        presets = list(next(iter(agents.values())).keys())
        for preset in presets:
            for agent, cells in agents.items():
                c = cells[preset]
                eps = c["episodes"]
                off = np.array([e["max_offset_m"] for e in eps])
                ten = np.array([e["peak_line_tension_kN"] for e in eps])
                out.append(
                    f"| {mooring} | {preset} | {agent} | {c['score_mean']:.1f} ± "
                    f"{c['score_se']:.1f} | {c['survival_rate']:.2f} | {off.mean():.3f} "
                    f"({off.max():.2f}) | {ten.mean():.1f} ({ten.max():.1f}) | "
                    f"{c['peak_ice_force_kN']:.1f} | {c['mean_thrust_utilisation']:.3f} | "
                    f"{c['max_thrust_utilisation']:.2f} |"
                )
    return out


def paired_rows(bench: dict[str, Any], agent: str, reference: str) -> list[str]:
    """``agent`` minus ``reference`` by seed, per (mooring, preset): Markdown lines."""
    out = [
        f"| mooring | preset | n | score {agent} / {reference} | score diff | survival "
        f"{agent} / {reference} | peak line tension diff [kN] | max offset diff [m] |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for mooring, agents in bench.items():
        if agent not in agents or reference not in agents:
            continue
        for preset, c in agents[agent].items():
            a = {e["seed"]: e for e in c["episodes"]}
            r = {e["seed"]: e for e in agents[reference][preset]["episodes"]}
            seeds = sorted(set(a) & set(r))

            def diff(k: str, a=a, r=r, seeds=seeds) -> tuple[float, float]:
                return _mean_se(np.array([float(a[s][k]) - float(r[s][k]) for s in seeds]))

            ds, dt, do = diff("score"), diff("peak_line_tension_kN"), diff("max_offset_m")
            sa = np.mean([a[s]["survived"] for s in seeds])
            sr = np.mean([r[s]["survived"] for s in seeds])
            sca = np.mean([a[s]["score"] for s in seeds])
            scr = np.mean([r[s]["score"] for s in seeds])
            out.append(
                f"| {mooring} | {preset} | {len(seeds)} | {sca:.1f} / {scr:.1f} | "
                f"{ds[0]:+.1f} ± {ds[1]:.1f} | {sa:.2f} / {sr:.2f} | {dt[0]:+.1f} ± {dt[1]:.1f} "
                f"| {do[0]:+.3f} ± {do[1]:.3f} |"
            )
    return out


def main(argv: list[str] | None = None) -> None:
    """Print both tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bench", type=Path, help="a benchmark.json")
    ap.add_argument("--agent", default="baseline", help="the agent paired (default baseline)")
    ap.add_argument("--reference", default="pid", help="the agent it is paired against")
    a = ap.parse_args(argv)
    bench = json.loads(a.bench.read_text())
    print("\n".join(reference_rows(bench)))
    print()
    print("\n".join(paired_rows(bench, a.agent, a.reference)))


if __name__ == "__main__":
    main()
