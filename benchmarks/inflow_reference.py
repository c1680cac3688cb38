"""The reference case with fresh ice inflow against the periodic domain (docs/paper.md).

Runs the paper's moored reference case (H = 0.6 m, the default wedge bow, 600 s, dt = 5 ms)
for each seed with ``DomainParams(ice_inflow="periodic")`` and ``"fresh"``, one run at a
time, and appends one row a run to ``<out>/inflow.csv``: the statistics of ``iceship
reproduce`` and the 20-seed tables (:func:`sim.study.paper.run_sweep_case`: F_max, F'_max
over 30 s windows, mean, per component x, y, z, in kN, and the floe count at the end).
Runs already in the table are skipped, so an interrupted job resumes. Then prints the
table of means +- sample sd per inflow.

    NUMBA_NUM_THREADS=1 python benchmarks/inflow_reference.py --seeds 5 --out ~/inflow_runs
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from sim.study.loads import sample_sd
from sim.study.outputs import write_atomic
from sim.study.paper import CaseOptions, SweepCase, run_sweep_case

KEYS = ("F_max", "F_window_peak_mean", "F_mean")


def _read(path: Path) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _write(path: Path, rows: list[dict]) -> None:
    cols = list(rows[0])
    lines = [",".join(cols)] + [",".join(str(r[c]) for c in cols) for r in rows]
    write_atomic(path, "\n".join(lines) + "\n")


def summary(rows: list[dict]) -> str:
    """A markdown table: mean +- sd over seeds of each statistic, per inflow [kN]."""
    out = ["| inflow | seeds | " + " | ".join(f"{k} {a}" for k in KEYS for a in "xyz") + " |"]
    out.append("|---" * (2 + 3 * len(KEYS)) + "|")
    for inflow in ("periodic", "fresh"):
        rs = [r for r in rows if r["ice_inflow"] == inflow]
        if not rs:
            continue
        cells = []
        for k in KEYS:
            for a in "xyz":
                v = [float(r[f"{k}_{a}_kN"]) for r in rs]
                sd = sample_sd(v) if len(v) > 1 else math.nan
                cells.append(f"{np.mean(v):.1f} ± {sd:.1f}")
        out.append(f"| {inflow} | {len(rs)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds 0 .. n-1")
    ap.add_argument("--duration", type=float, default=600.0, help="[s]")
    ap.add_argument("--out", default=str(Path.home() / "inflow_runs"))
    args = ap.parse_args()
    out = Path(args.out).expanduser()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "inflow.csv"
    rows = _read(path)
    done = {(r["ice_inflow"], int(r["seed"])) for r in rows}
    for seed in range(args.seeds):
        for inflow in ("periodic", "fresh"):
            if (inflow, seed) in done:
                continue
            case = SweepCase(
                "thickness", 0.6, seed, args.duration, 0.005, CaseOptions(ice_inflow=inflow)
            )
            row = {"ice_inflow": inflow, **run_sweep_case(case)}
            rows.append(row)
            _write(path, rows)
            print(inflow, seed, f"F_max_x {row['F_max_x_kN']:.1f} kN", flush=True)
    print(summary(rows))


if __name__ == "__main__":
    main()
