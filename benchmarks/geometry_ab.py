"""Per-pair cost of the contact geometry against an earlier revision, timed alternately.

On a shared machine whole runs scatter by 10-40 % from one minute to the next, more than
most changes of a kernel. This script compiles ``sim/contact/geometry.py`` of the working tree and
of git revision ``--rev`` side by side in one process (both imported as modules from the
file text, uncached) and times ``contact_geometry_scalar`` over the same exact pairs
(``narrow_phase.exact_pairs``) alternately, ``--rounds`` times each, in process CPU time:
the two see the same load; a version with ``contact_geometry_warm`` starts each pair from
the warm start its contact history holds (``narrow_phase.exact_pairs_warm``; ``--cold``:
none). It prints per field the median and the minimum ns per pair of
each and the median of the paired ratios (new / old), checks that both give a finite
overlap for every pair and says whether the sums of the overlaps are bitwise equal.

Fields: the env's field after ``--env-steps`` random control steps (paper conditions, or
with ``--env-drawn`` the conditions ``reset(seed=0)`` draws), with ``--ref-time`` the
reference case and with ``--compacted N`` the compacted field tilted by up to 3 deg (N
floes, its state after 20 steps). ``sim.contact.geometry`` imports only math, numba and numpy, so
an older file loads on its own. Run:
python benchmarks/geometry_ab.py --rev HEAD~1 [--env-steps 450 --env-drawn] [--ref-time 300]
[--compacted 500]
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

import narrow_phase  # noqa: E402
import profile_step  # noqa: E402


def load_geometry(text: str, name: str, tmp: Path):
    """Import ``text`` (a version of sim/contact/geometry.py) as module ``name``, uncached."""
    path = tmp / f"{name}.py"
    path.write_text(text.replace("cache=True", "cache=False"))
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _timed_loop(mod, cold: bool):
    """``loop(rows, warm, reps)`` of ``mod``'s contact geometry: warm-started where ``mod``
    has ``contact_geometry_warm`` (and not ``cold``), else ``contact_geometry_scalar``."""
    if not cold and hasattr(mod, "contact_geometry_warm"):
        return narrow_phase.geometry_loop_warm(mod.contact_geometry_warm)
    loop = narrow_phase.geometry_loop(mod.contact_geometry_scalar)
    return lambda rows, warm, reps: loop(rows, reps)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rev", default="HEAD", help="git revision of the old sim/contact/geometry.py")
    ap.add_argument("--env-steps", type=int, default=450, help="0: no env field")
    ap.add_argument("--env-drawn", action="store_true")
    ap.add_argument("--ref-time", type=float, default=300.0, help="0: no reference case")
    ap.add_argument(
        "--compacted", type=int, default=0, help="N > 0: the compacted tilted field of N floes"
    )
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument(
        "--cold", action="store_true", help="no warm starts: contact_geometry_scalar on both sides"
    )
    a = ap.parse_args()
    if a.rounds < 1:
        ap.error(f"--rounds must be an integer >= 1, got {a.rounds}")
    old_text = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{a.rev}:sim/contact/geometry.py"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    new_text = (ROOT / "sim" / "contact" / "geometry.py").read_text()
    fields = []
    if a.env_steps > 0:
        fields += list(profile_step.fields([], [], a.env_steps, a.env_drawn))
    if a.ref_time > 0:
        fields += list(profile_step.fields([], [a.ref_time], 0))
    if a.compacted > 0:
        fields += [f for f in profile_step.fields([a.compacted], [], 0) if "compacted" in f[0]]
    with tempfile.TemporaryDirectory() as tmp:
        old_mod = load_geometry(old_text, "geometry_old", Path(tmp))
        new_mod = load_geometry(new_text, "geometry_new", Path(tmp))
        old = _timed_loop(old_mod, a.cold)
        new = _timed_loop(new_mod, a.cold)
        print(f"old: sim/contact/geometry.py at {a.rev}; new: the working tree")
        for name, s in fields:
            rows, warm = narrow_phase.exact_pairs_warm(s)
            k = rows.shape[0]
            if k == 0:
                print(f"{name}: no exact pairs")
                continue
            o1, n1 = old(rows, warm, 1), new(rows, warm, 1)
            if not (np.isfinite(o1) and np.isfinite(n1)):
                raise RuntimeError(f"{name}: a non-finite overlap")
            reps = max(1, 20000 // k)
            to, tn = [], []
            for _ in range(a.rounds):
                t = time.process_time()
                old(rows, warm, reps)
                to.append(time.process_time() - t)
                t = time.process_time()
                new(rows, warm, reps)
                tn.append(time.process_time() - t)
            f = 1e9 / (reps * k)
            to, tn = np.array(to) * f, np.array(tn) * f
            print(
                f"{name}: {k} exact pairs; ns per pair old median {np.median(to):.1f} "
                f"(min {to.min():.1f}), new median {np.median(tn):.1f} (min {tn.min():.1f}); "
                f"paired ratio new / old, median {np.median(tn / to):.3f}; the sum of the "
                f"overlaps {'bitwise equal' if o1 == n1 else f'differs by {n1 - o1:.3e} m'}"
            )


if __name__ == "__main__":
    main()
