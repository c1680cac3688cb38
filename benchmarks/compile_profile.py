"""Where a cold start's compile time goes: numba's compile per kernel, with an empty cache.

Runs the target in a fresh interpreter with ``NUMBA_CACHE_DIR`` an empty temporary
directory, and reports:

* the child's process CPU time (user + sys, ``resource.getrusage(RUSAGE_CHILDREN)``), its
  wall time and the load average before and after (on a shared machine CPU time is the
  figure that other jobs disturb least);
* per dispatcher (kernel) that compiled: its specialisations (distinct argument types),
  its compile time inclusive of the kernels it compiled in turn, and exclusive of them
  (seconds of wall time inside the child, ``numba:compile`` events);
* the compile passes' total time (``numba:run_pass`` events), e.g. type inference,
  inlining, lowering (which includes LLVM's optimisation).

Targets: ``env`` (``gym.make("PackIceShip-v0")``, ``reset(seed=0)``, one step), ``sim``
(``sim.Simulation`` of the reference case, one step), ``evaluate`` (the README's main
command, ``iceship evaluate --agent baseline --episodes 1 --max-steps 600 --gif-every 10``,
cut to ``--max-steps 3``, into a temporary directory).

Run: ``python benchmarks/compile_profile.py [--target env|sim|evaluate] [--top 25]
[--json FILE]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# runs inside the child: listens to numba's compile events, runs the target, dumps JSON
_CHILD = r"""
import json, sys, time
from collections import defaultdict
import numba.core.event as ev

stack = []          # [key, start, time of nested compiles]
incl = defaultdict(float)
excl = defaultdict(float)
sigs = defaultdict(set)
passes = defaultdict(float)
pass_start = {}


class Compiles(ev.Listener):
    def on_start(self, event):
        d = event.data["dispatcher"]
        key = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
        sigs[key].add(str(event.data["args"]))
        stack.append([key, time.perf_counter(), 0.0])

    def on_end(self, event):
        key, t0, nested = stack.pop()
        dt = time.perf_counter() - t0
        incl[key] += dt
        excl[key] += dt - nested
        if stack:
            stack[-1][2] += dt


class Passes(ev.Listener):
    def on_start(self, event):
        pass_start[id(event.data)] = time.perf_counter()

    def on_end(self, event):
        t0 = pass_start.pop(id(event.data), None)
        if t0 is not None:
            passes[event.data["name"]] += time.perf_counter() - t0


ev.register("numba:compile", Compiles())
ev.register("numba:run_pass", Passes())
marks = {}
t0 = time.perf_counter()
target = sys.argv[1]
import sim
marks["import_sim"] = time.perf_counter() - t0
if target == "sim":
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    marks["build"] = time.perf_counter() - t0
    s.step(1)
elif target == "env":
    import gymnasium as gym
    import iceship_env  # noqa: F401
    env = gym.make("PackIceShip-v0")
    env.reset(seed=0)
    marks["reset"] = time.perf_counter() - t0
    env.step(env.action_space.sample())
else:
    from agents.cli import main
    main(["evaluate", "--agent", "baseline", "--episodes", "1", "--max-steps", "3",
          "--gif-every", "10", "--out", sys.argv[2]])
marks["done"] = time.perf_counter() - t0
rows = [
    {"kernel": k, "signatures": len(sigs[k]), "inclusive_s": incl[k], "exclusive_s": excl[k]}
    for k in incl
]
rows.sort(key=lambda r: -r["exclusive_s"])
print("@@" + json.dumps({"marks": marks, "kernels": rows, "passes": dict(passes),
                          "signatures": {k: sorted(v) for k, v in sigs.items()}}))
"""


def run(target: str) -> dict:
    """Run ``target`` cold in a child and return its report (see the module docstring)."""
    with tempfile.TemporaryDirectory(prefix="cold_cache_") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
        load0 = os.getloadavg()
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        w0 = time.perf_counter()
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, target, str(Path(cache) / "out")],
            env=env,
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        wall = time.perf_counter() - w0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if out.returncode != 0:
            raise SystemExit(out.stderr[-4000:])
        line = next(x for x in out.stdout.splitlines() if x.startswith("@@"))
        rep = json.loads(line[2:])
        rep["cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        rep["wall_s"] = wall
        rep["load"] = [load0, os.getloadavg()]
        rep["stderr_head"] = out.stderr.splitlines()[:3]
        return rep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--target", choices=("env", "sim", "evaluate"), default="env")
    ap.add_argument("--top", type=int, default=25, help="kernels listed")
    ap.add_argument("--json", type=Path, help="also write the whole report here")
    a = ap.parse_args()
    rep = run(a.target)
    if a.json:
        a.json.write_text(json.dumps(rep, indent=1))
    la = rep["load"]
    print(
        f"{a.target}: CPU {rep['cpu_s']:.1f} s, wall {rep['wall_s']:.1f} s, load "
        f"{la[0][0]:.2f} -> {la[1][0]:.2f}; marks "
        + ", ".join(f"{k} {v:.1f} s" for k, v in rep["marks"].items())
    )
    for line in rep["stderr_head"]:
        print("  stderr:", line)
    total = sum(r["exclusive_s"] for r in rep["kernels"])
    print(f"{len(rep['kernels'])} kernels compiled, {total:.1f} s in compiles")
    print(f"{'kernel':64s} {'sigs':>4s} {'excl s':>7s} {'incl s':>7s}")
    for r in rep["kernels"][: a.top]:
        print(
            f"{r['kernel'][:64]:64s} {r['signatures']:4d} {r['exclusive_s']:7.2f} "
            f"{r['inclusive_s']:7.2f}"
        )
    print("passes (s):")
    for name, t in sorted(rep["passes"].items(), key=lambda kv: -kv[1])[:12]:
        print(f"  {name:40s} {t:7.2f}")


if __name__ == "__main__":
    main()
