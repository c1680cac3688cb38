"""Where the floe-floe narrow phase spends its time: the paths the pairs take, and their cost.

For the pairs that reach the exact geometry (bounding spheres overlapping and the cheap
lower bound below r_i + r_j, as in ``sim.contact.forces.pair_span``) of three fields (the
compacted 85 % field tilted by up to 3 deg after 20 steps, the env's field after
``--env-steps`` random control steps at the paper's conditions or, with ``--env-drawn``, at
those ``reset(seed=0)`` draws, and with ``--ref-time`` the reference case), prints

* the census of the paths through ``sim.contact.geometry._closest``: the side-by-side rim-rim
  Newton (accepted or not), the circle-disk minimisations (the face-rim certificate, the
  side-by-side Newton, the sampled search), the parallel closed form, the intersection;
* the number of Newton updates the rim-rim path takes from the facing points;
* ns per pair of ``sim.contact.geometry.contact_geometry_scalar`` and of its rim-rim part, called
  from one jitted loop (best of 5), and of the same loop with two independent pairs per
  iteration (if the kernel were bound by the latency of its dependency chain rather than by
  its instruction count, the second loop would be faster per pair).

The census runs the kernels' Python forms (``py_func``) with counting wrappers around their
callees; the timings run the compiled kernels. Run:
python benchmarks/narrow_phase.py [--env-steps 100] [--env-drawn] [--ref-time 300]
"""

from __future__ import annotations

import argparse
import collections
import functools
import math
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_dem  # noqa: E402
import profile_step  # noqa: E402

import sim  # noqa: E402
from sim.contact import geometry as g  # noqa: E402
from sim.contact.broadphase import min_image  # noqa: E402


def exact_pairs(s: sim.Simulation) -> np.ndarray:
    """(k, 16) rows (c1, n1, R1, r1, c2, n2, R2, r2) of the pairs the exact geometry sees."""
    return exact_pairs_warm(s)[0]


def exact_pairs_warm(s: sim.Simulation) -> tuple[np.ndarray, np.ndarray]:
    """:func:`exact_pairs` and (k, 4) the warm start each pair has from the contact history.

    The warm start (``ContactList.warm``: the circle holding last step's closest rim point,
    1 or 2, and that point relative to its centre [m]) of the pairs in the simulation's
    contact list, zeros for the others.
    """
    s._ensure_cells()
    b0 = s._buf
    k0 = int(b0.n_prev[0])
    pairs = zip(b0.prev_i[:k0], b0.prev_j[:k0], strict=True)
    hist = {(int(i), int(j)): q for q, (i, j) in enumerate(pairs)}
    warm = []
    f, p, b, prm = s._floes, s._props, s._buf, s._prm
    sim.step.world_step.normals_into(f.quat, b.normals)
    pos, nrm = f.pos, b.normals
    rows = []
    for i in range(pos.shape[0]):
        for j in range(i + 1, pos.shape[0]):
            dx = min_image(pos[j, 0] - pos[i, 0], prm.length)
            dy = min_image(pos[j, 1] - pos[i, 1], prm.width)
            dz = pos[j, 2] - pos[i, 2]
            rr = p.outer_radius[i] + p.outer_radius[j]
            if dx * dx + dy * dy + dz * dz >= rr * rr:
                continue
            c1 = pos[i].copy()
            c2 = np.array([pos[i, 0] + dx, pos[i, 1] + dy, pos[j, 2]])
            lb = g.core_distance_lower_bound(
                c1, nrm[i], p.core_radius[i], c2, nrm[j], p.core_radius[j]
            )
            if lb >= p.dil_radius[i] + p.dil_radius[j]:
                continue
            rows.append(
                [*c1, *nrm[i], p.core_radius[i], p.dil_radius[i]]
                + [*c2, *nrm[j], p.core_radius[j], p.dil_radius[j]]
            )
            q = hist.get((i, j))
            warm.append(np.zeros(4) if q is None else b0.prev_warm[q].copy())
    return np.array(rows).reshape(-1, 16), np.array(warm).reshape(-1, 4)


def census(
    rows: np.ndarray, warm: np.ndarray | None = None
) -> tuple[collections.Counter, collections.Counter]:
    """(paths taken, rim-rim Newton updates) over the pairs, from the kernels' py_funcs.

    With ``warm`` ((k, 4), :func:`exact_pairs_warm`) the pairs start from their warm starts.
    """
    paths: collections.Counter = collections.Counter()
    updates: collections.Counter = collections.Counter()
    names = ("_closest_warm", "_rim_rim_apart", "_circle_disk", "_circle_disk_apart")
    names += ("_closest_parallel", "_rotate_small", "_sampled_starts")
    saved = {n: getattr(g, n) for n in names}
    count = {"rot": 0, "where": ""}

    def rim_rim(*a):
        count["rot"] = 0
        out = saved["_rim_rim_apart"].py_func(*a)
        paths["rim-rim Newton, " + ("accepted" if out[0] else "not certified")] += 1
        if out[0]:
            updates[count["rot"] // 2] += 1
        return out

    def circle_disk(*a):
        count["where"] = "face-rim certificate"
        count["sampled"] = False
        out = saved["_circle_disk"].py_func(*a)
        where = count["where"]
        if where == "sampled search" and a[14]:
            where = "sampled search, warm start uncertified" if count["sampled"] else "warm start"
        if out[7]:
            where += " (closest pair certified)"
        paths["circle-disk: " + where] += 1
        return out

    def sampled_starts(*a):
        count["sampled"] = True
        return saved["_sampled_starts"](*a)

    def circle_disk_apart(*a):
        out = saved["_circle_disk_apart"](*a)
        count["where"] = "side-by-side Newton" if out[0] else "sampled search"
        return out

    def closest_parallel(*a):
        paths["parallel closed form"] += 1
        return saved["_closest_parallel"](*a)

    def rotate_small(*a):
        count["rot"] += 1
        return saved["_rotate_small"](*a)

    wrappers = {
        "_closest_warm": saved["_closest_warm"].py_func,
        "_rim_rim_apart": rim_rim,
        "_circle_disk": circle_disk,
        "_circle_disk_apart": circle_disk_apart,
        "_closest_parallel": closest_parallel,
        "_rotate_small": rotate_small,
        "_sampled_starts": sampled_starts,
    }
    # compile the kernels the Python forms call (for these argument types) before the
    # wrappers replace some of the names their compilation would resolve
    try:
        g._circle_disk = saved["_circle_disk"].py_func
        g._rim_rim_apart = saved["_rim_rim_apart"].py_func
        for k, row in enumerate(rows):
            w = np.zeros(4) if warm is None else warm[k]
            g._closest_warm.py_func(*row[0:7], *row[8:15], int(w[0]), *w[1:4])
    finally:
        for n, f in saved.items():
            setattr(g, n, f)
    try:
        for n, w in wrappers.items():
            setattr(g, n, w)
        for k, row in enumerate(rows):
            before = sum(paths.values())
            w = np.zeros(4) if warm is None else warm[k]
            out = g._closest_warm(*row[0:7], *row[8:15], int(w[0]), *w[1:4])
            if sum(paths.values()) == before:  # no callee: decided in _closest itself
                paths["cores intersecting" if out[7] else "other"] += 1
    finally:
        for n, f in saved.items():
            setattr(g, n, f)
    return paths, updates


def geometry_loop(kernel):
    """A jitted ``loop(rows, reps)``: the sum of ``kernel(row)[0]`` over rows (m, 16), reps times.

    ``kernel`` takes a pair's 16 scalars (c1, n1, R1, r1, c2, n2, R2, r2) and returns the
    overlap first (``contact_geometry_scalar`` of this or of another version of
    ``sim.contact.geometry``). The scalars are read in place: a row view would cost a
    reference-count round trip.
    """

    @njit
    def delta(rows, k):
        return kernel(
            rows[k, 0], rows[k, 1], rows[k, 2], rows[k, 3], rows[k, 4], rows[k, 5], rows[k, 6],
            rows[k, 7], rows[k, 8], rows[k, 9], rows[k, 10], rows[k, 11], rows[k, 12],
            rows[k, 13], rows[k, 14], rows[k, 15],
        )[0]  # fmt: skip

    @njit
    def loop(rows, reps):
        acc = 0.0
        for _ in range(reps):
            for k in range(rows.shape[0]):
                acc += delta(rows, k)
        return acc

    loop.delta = delta
    return loop


def geometry_loop_warm(kernel):
    """:func:`geometry_loop` of ``contact_geometry_warm``: ``loop(rows, warm, reps)``.

    Each pair starts from its row of ``warm`` (k, 4) (:func:`exact_pairs_warm`).
    """

    @njit
    def loop(rows, warm, reps):
        acc = 0.0
        for _ in range(reps):
            for k in range(rows.shape[0]):
                acc += kernel(
                    rows[k, 0], rows[k, 1], rows[k, 2], rows[k, 3], rows[k, 4], rows[k, 5],
                    rows[k, 6], rows[k, 7], rows[k, 8], rows[k, 9], rows[k, 10], rows[k, 11],
                    rows[k, 12], rows[k, 13], rows[k, 14], rows[k, 15],
                    int(warm[k, 0]), warm[k, 1], warm[k, 2], warm[k, 3],
                )[0]  # fmt: skip
        return acc

    return loop


_geometry_loop = geometry_loop(g.contact_geometry_scalar)
_geometry_loop_warm = geometry_loop_warm(g.contact_geometry_warm)
_delta = _geometry_loop.delta


@njit
def _geometry_loop2(rows, reps):
    acc = 0.0
    h = rows.shape[0] // 2
    for _ in range(reps):
        for k in range(h):
            acc += _delta(rows, k)
            acc += _delta(rows, k + h)
    return acc


@njit
def _rim_rim_loop(rows, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(rows.shape[0]):
            r = rows[k]
            s2 = r[3] * (r[8] - r[0]) + r[4] * (r[9] - r[1]) + r[5] * (r[10] - r[2])
            out = g._rim_rim_apart(
                r[0], r[1], r[2], r[3], r[4], r[5], r[6],
                r[8], r[9], r[10], r[11], r[12], r[13], r[14], s2,
            )  # fmt: skip
            acc += out[1]
    return acc


def _warm_loop(rows: np.ndarray, reps: int, warm: np.ndarray) -> float:
    return _geometry_loop_warm(rows, warm, reps)


def _ns_per_pair(fn, rows: np.ndarray, pairs: int) -> float:
    reps = max(1, 200_000 // max(1, pairs))
    fn(rows, 1)
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        fn(rows, reps)
        best = min(best, time.perf_counter() - t0)
    return best / reps / pairs * 1e9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env-steps", type=int, default=100, help="0: no env field")
    ap.add_argument(
        "--env-drawn",
        action="store_true",
        help="the env field at the conditions reset(seed=0) draws, not the paper's",
    )
    ap.add_argument("--ref-time", type=float, default=0.0, help="> 0: the reference case")
    args = ap.parse_args()
    fields = []
    c = bench_dem.make(500, 0.85, True, tilt=math.radians(3.0))
    c.step(20)
    fields.append((f"compacted tilt3 N={c.n_floes}", c))
    if args.env_steps > 0:
        fields += list(profile_step.fields([], [], args.env_steps, args.env_drawn))
    if args.ref_time > 0:
        fields += list(profile_step.fields([], [args.ref_time], 0))
    for name, s in fields:
        rows, warm = exact_pairs_warm(s)
        k = rows.shape[0]
        print(f"{name}: {k} pairs reach the exact geometry ({k / s.n_floes:.2f} per floe)")
        if k == 0:
            continue
        t_all = _ns_per_pair(_geometry_loop, rows, k)
        t_warm = _ns_per_pair(functools.partial(_warm_loop, warm=warm), rows, k)
        t_two = _ns_per_pair(_geometry_loop2, rows, 2 * (k // 2))
        print(f"  {int((warm[:, 0] > 0).sum())} pairs have a warm start (in contact last step)")
        for label, w in (("from scratch", None), ("warm-started", warm)):
            paths, updates = census(rows, w)
            print(f"  paths {label} (calls per pair; a pair may run both circle-disk halves):")
            for p, m in paths.most_common():
                print(f"    {p:44s} {m:6d}  {100.0 * m / k:5.1f} %")
        if updates:
            tot = sum(updates.values())
            hist = ", ".join(f"{u}: {100.0 * m / tot:.1f} %" for u, m in sorted(updates.items()))
            print(f"  rim-rim Newton updates from the facing points: {hist}")
        t_rr = _ns_per_pair(_rim_rim_loop, rows, k)
        print(f"  contact_geometry_scalar: {t_all:6.1f} ns per pair; warm-started {t_warm:.1f};")
        print("    two pairs per iteration:")
        print(f"    {t_two:.1f}; the rim-rim Newton alone (every pair): {t_rr:.1f}")
    la = Path("/proc/loadavg")
    if la.exists():
        print(f"load average: {la.read_text().split()[0]} on 2 cores")


if __name__ == "__main__":
    main()
