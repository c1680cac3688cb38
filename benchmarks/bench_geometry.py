"""Speed of the disk-disk contact geometry kernels (sim.contact.geometry), in ns per call.

Prints, for three configurations of 20 000 disk pairs (coplanar rim-rim, stacked face-face,
random), the time per call of ``core_closest_points`` and ``contact_geometry`` in a jitted
loop, and of ``contact_geometry`` called from Python. Run: ``python benchmarks/bench_geometry.py``.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from sim.contact.geometry import contact_geometry, core_closest_points


@numba.njit(cache=False)
def _bench(c1s, n1s, c2s, n2s, R, r, which):
    acc = 0.0
    for i in range(c1s.shape[0]):
        if which == 0:
            acc += core_closest_points(c1s[i], n1s[i], R, c2s[i], n2s[i], R)[0]
        else:
            acc += contact_geometry(c1s[i], n1s[i], R, r, c2s[i], n2s[i], R, r)[0]
    return acc


def _tilted(rng, n, tilt):
    axis = rng.normal(size=(n, 3))
    axis[:, 2] = 0.0
    axis /= np.linalg.norm(axis, axis=1)[:, None]
    ang = rng.uniform(-tilt, tilt, n)
    nxy = np.sin(ang)[:, None] * np.stack([-axis[:, 1], axis[:, 0]], 1)
    return np.column_stack([nxy, np.cos(ang)])


def main() -> None:
    """Time the kernels and print the figures."""
    rng = np.random.default_rng(0)
    R, r, n = 2.2, 0.3, 20000
    phi = rng.uniform(0, 2 * np.pi, n)
    c1 = np.zeros((n, 3))
    lat = 2 * R + rng.uniform(0.0, 2 * r, n)
    c2 = np.column_stack([lat * np.cos(phi), lat * np.sin(phi), rng.normal(0, 0.01, n)])
    cases = {"coplanar rim-rim": (c1, _tilted(rng, n, 0.02), c2, _tilted(rng, n, 0.02))}
    lat = rng.uniform(0.0, 1.5 * R, n)
    c2 = np.column_stack([lat * np.cos(phi), lat * np.sin(phi), 2 * r - rng.uniform(0, 0.1, n)])
    cases["stacked face-face"] = (c1, _tilted(rng, n, 0.02), c2, _tilted(rng, n, 0.02))
    n1 = rng.normal(size=(n, 3))
    n1 /= np.linalg.norm(n1, axis=1)[:, None]
    n2 = rng.normal(size=(n, 3))
    n2 /= np.linalg.norm(n2, axis=1)[:, None]
    cases["random"] = (c1, n1, rng.uniform(-2 * R, 2 * R, (n, 3)), n2)
    core_closest_points(c1[0], n1[0], R, c2[0], n2[0], R)
    contact_geometry(c1[0], n1[0], R, r, c2[0], n2[0], R, r)
    for name, (a, b, c, e) in cases.items():
        res = []
        for which in (0, 1):
            _bench(a[:10], b[:10], c[:10], e[:10], R, r, which)
            best = np.inf
            for _ in range(5):
                t0 = time.perf_counter()
                _bench(a, b, c, e, R, r, which)
                best = min(best, (time.perf_counter() - t0) / n)
            res.append(best * 1e9)
        t0 = time.perf_counter()
        for i in range(5000):
            contact_geometry(a[i], b[i], R, r, c[i], e[i], R, r)
        res.append((time.perf_counter() - t0) / 5000 * 1e9)
        print(
            f"{name:18s} core_closest_points {res[0]:6.0f} ns, contact_geometry {res[1]:6.0f} ns "
            f"(jitted loop); contact_geometry from Python {res[2]:6.0f} ns"
        )


if __name__ == "__main__":
    main()
