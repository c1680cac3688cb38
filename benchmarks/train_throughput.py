"""Env steps per second of ``iceship train`` with learning included, for planning long runs.

Runs ``python -m agents.cli train`` for each algo and env count (``--preset severe
--max-episode-steps 600``, no validation, no checkpoints, numba cache warm after the first
run) and reads the run's Monitor CSVs (each episode's length and end time). The rate is
taken between episode ends after ``--skip`` steps, so that the start (SAC's
``learning_starts``, the first PPO update, the envs' start-up) does not dominate. Prints
one row per run: steps/s, hours per 10^6 steps, process CPU time (the children's user +
sys) and the load average before and after; the runs are written under ``--out``.

Run: ``python benchmarks/train_throughput.py --out ~/throughput_runs [--timesteps 6000]
[--algos ppo sac] [--n-envs 1 2] [--skip 2000]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def episode_ends(run: Path) -> list[tuple[float, int]]:
    """(wall time since the start [s], env steps of all envs by then) at each episode's end.

    From the run's Monitor CSVs (``monitor/*.monitor.csv``: one row per episode, its length
    ``l`` and end time ``t``), all envs merged in time order.
    """
    rows = []
    for f in sorted((run / "monitor").rglob("*.monitor.csv")):
        lines = f.read_text().splitlines()[2:]  # a JSON comment, then the header r,l,t
        rows += [(float(t), int(ln)) for _, ln, t in (x.split(",")[:3] for x in lines)]
    rows.sort()
    out, n = [], 0
    for t, ln in rows:
        n += ln
        out.append((t, n))
    return out


def rate(ends: list[tuple[float, int]], skip: int) -> float:
    """Env steps per second between the first episode end at or after ``skip`` steps and the last.

    Args:
        ends: :func:`episode_ends`.
        skip: steps left out at the start.
    """
    rows = [r for r in ends if r[1] >= skip]
    if len(rows) < 2:
        raise ValueError(f"fewer than 2 episode ends after {skip} steps: {ends}")
    (t0, s0), (t1, s1) = rows[0], rows[-1]
    return (s1 - s0) / (t1 - t0)


def run(algo: str, n_envs: int, timesteps: int, out: Path, seed: int) -> dict:
    """One training run; returns its figures (see the module docstring)."""
    d = out / f"{algo}_{n_envs}env"
    cmd = [
        sys.executable, "-m", "agents.cli", "train", "--algo", algo, "--n-envs", str(n_envs),
        "--preset", "severe", "--max-episode-steps", "600", "--timesteps", str(timesteps),
        "--eval-freq", "1000000000", "--checkpoint-freq", "1000000000", "--no-progress-bar",
        "--seed", str(seed),
        "--out", str(d),
    ]  # fmt: skip
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_NUM_THREADS="1")
    load0 = os.getloadavg()[0]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cfg = json.loads((d / "config.json").read_text())
    return {
        "algo": algo,
        "n_envs": n_envs,
        "steps": int(cfg["steps_done"]),
        "train_wall_s": float(cfg["wall_s"]),
        "process_wall_s": wall,
        "cpu_s": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime),
        "steps_per_s_all": float(cfg["steps_per_s"]),
        "episode_ends": episode_ends(d),
        "load": [load0, os.getloadavg()[0]],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--timesteps", type=int, default=6000)
    ap.add_argument("--algos", nargs="+", default=["ppo", "sac"])
    ap.add_argument("--n-envs", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--skip", type=int, default=2000, help="steps left out at the start")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    print("algo envs steps steps/s (after skip) steps/s (all) h per 1e6 CPU s load")
    for algo in a.algos:
        for k in a.n_envs:
            r = run(algo, k, a.timesteps, a.out, a.seed)
            r["steps_per_s"] = rate(r["episode_ends"], a.skip)
            with open(a.out / "throughput.jsonl", "a") as fh:
                fh.write(json.dumps(r) + "\n")
            print(
                f"{algo} {k} {r['steps']} {r['steps_per_s']:.1f} {r['steps_per_s_all']:.1f} "
                f"{1e6 / r['steps_per_s'] / 3600:.1f} {r['cpu_s']:.0f} "
                f"{r['load'][0]:.1f}-{r['load'][1]:.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
