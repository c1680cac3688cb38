"""The neighbour list and the threaded step leave results bitwise unchanged.

* the Verlet list (any skin) gives the loads and state of a list rebuilt every step
  (skin 0), and is rebuilt far less often than every step;
* the threaded step (``SolverParams.parallel``) gives the serial step's results bitwise,
  in this process (one thread, CI sets NUMBA_NUM_THREADS=1) and in a subprocess on two
  threads.
"""

import dataclasses
import hashlib
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sim

ROOT = Path(__file__).resolve().parents[3]


def packed_field(parallel=False, skin=0.5, n_side=14, tilt_deg=3.0, seed=0):
    """A hex-packed, tilted, sheared pack (every floe touching), periodic, no hull."""
    ice = sim.IceParams()
    outer = 0.5 * ice.floe_diameter
    s = 2.0 * outer - 0.02
    h = s * math.sqrt(3.0) / 2.0
    rng = np.random.default_rng(seed)
    xy = np.array(
        [((i + 0.5 * (j % 2)) * s, (j + 0.5) * h) for j in range(n_side) for i in range(n_side)]
    )
    n = len(xy)
    sc = sim.Scenario(
        ice=ice,
        domain=sim.DomainParams(n_side * s, n_side * h),
        water=sim.WaterParams(current=(0.4, 0.0)),
        solver=sim.SolverParams(neighbour_skin=skin, parallel=parallel),
    )
    pos = np.column_stack([xy, np.full(n, sc.level_floe_height)])
    vel = np.zeros((n, 3))
    vel[:, 0] = 0.4 + 0.6 * np.sin(2 * np.pi * xy[:, 1] / (n_side * h))  # shear
    a = rng.uniform(0.0, math.radians(tilt_deg), n)
    az = rng.uniform(0.0, 2 * math.pi, n)
    q = np.column_stack(
        [np.cos(a / 2), np.sin(a / 2) * np.cos(az), np.sin(a / 2) * np.sin(az), np.zeros(n)]
    )
    return sim.Simulation(sc, positions=pos, velocities=vel, orientations=q)


def fingerprint(s, steps):
    """sha256 of the per-step loads and the final state after ``steps`` steps."""
    m = hashlib.sha256()
    m.update(np.concatenate([s.step(37), s.step(steps - 37)]).tobytes())
    st = s.get_state()
    for k in ("pos", "quat", "vel", "omega", "contact_i", "contact_j", "contact_ft", "hull_ft"):
        m.update(np.ascontiguousarray(st[k]).tobytes())
    return m.hexdigest()


def reference_short(parallel=False, skin=0.5):
    sc = sim.Scenario.paper_reference()
    solver = dataclasses.replace(sc.solver, parallel=parallel, neighbour_skin=skin)
    return sim.Simulation(sc.replace(solver=solver), seed=0)


STEPS = 300


@pytest.fixture(scope="module")
def serial_packed():
    s = packed_field()
    return fingerprint(s, STEPS), s


def test_neighbour_list_skin_is_bitwise_neutral(serial_packed):
    fp, s = serial_packed
    assert s.n_contacts > 2 * s.n_floes  # a dense pack: the test exercises contacts
    assert fingerprint(packed_field(skin=0.0), STEPS) == fp
    assert fingerprint(packed_field(skin=1.5), STEPS) == fp


def test_neighbour_list_is_rebuilt_rarely(serial_packed):
    _, s = serial_packed
    builds = int(s._buf.nl_info[1])
    assert 2 <= builds < STEPS // 5  # rebuilt after moves, not every step
    s1 = packed_field(skin=0.0)
    s1.step(1)
    assert int(s1._buf.nl_info[1]) == 1  # built at the first step
    s0 = packed_field(skin=0.0)
    s0.step(10)
    assert int(s0._buf.nl_info[1]) == 10  # skin 0: every step


def test_neighbour_list_with_hull_is_bitwise_neutral():
    a = fingerprint(reference_short(skin=0.5), 400)
    assert fingerprint(reference_short(skin=0.0), 400) == a


def test_parallel_step_one_thread_equals_serial(serial_packed):
    fp, _ = serial_packed
    assert fingerprint(packed_field(parallel=True), STEPS) == fp
    a = fingerprint(reference_short(), 400)
    assert fingerprint(reference_short(parallel=True), 400) == a


CHILD = """
import sys
sys.path.insert(0, {tests!r})
import numba
from test_parallel import BIG_SIDE, STEPS, fingerprint, packed_field, reference_short
assert numba.get_num_threads() == 2, numba.get_num_threads()
print(fingerprint(packed_field(parallel=True), STEPS))
print(fingerprint(reference_short(parallel=True), 400))
print(fingerprint(packed_field(parallel=True, n_side=BIG_SIDE), STEPS))
"""

BIG_SIDE = 24  # 576 floes: three blocks of the threaded per-floe kernels (BLOCK = 256)


def test_parallel_step_two_threads_equals_serial(serial_packed):
    fp, _ = serial_packed
    env = dict(os.environ, NUMBA_NUM_THREADS="2", PYTHONPATH=str(ROOT))
    code = CHILD.format(tests=str(Path(__file__).parent))
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert r.returncode == 0, r.stderr
    packed, ref, big = r.stdout.split()
    assert packed == fp
    assert ref == fingerprint(reference_short(), 400)
    from sim.step.parallel import BLOCK

    assert BIG_SIDE**2 > 2 * BLOCK  # the blocks run on both threads
    assert big == fingerprint(packed_field(n_side=BIG_SIDE), STEPS)


def test_threaded_displacement_check_equals_serial_bitwise():
    from sim.contact.broadphase import displacement_bound
    from sim.step.parallel import BLOCK, displacement_bound_par, n_blocks

    rng = np.random.default_rng(5)
    for n in (0, 1, BLOCK - 1, BLOCK, 3 * BLOCK + 17):
        ref = rng.uniform(0.0, 100.0, (n, 3))
        pos = ref + rng.normal(0.0, 0.3, (n, 3))
        if n > 2:
            pos[1] = ref[1]  # zero displacements, and a signed zero among them
            pos[2, 0] = -0.0
            ref[2, 0] = 0.0
            pos[n // 2, 1] = np.nan  # ignored by both, as the serial min/max do
        a, b = np.empty(3), np.empty(3)
        got = displacement_bound_par(pos, ref, 100.0, 100.0, a, np.empty((n_blocks(n), 6)))
        want = displacement_bound(pos, ref, 100.0, 100.0, b)
        assert np.array_equal(np.array([got]), np.array([want]))
        assert np.array_equal(a, b) or n == 0
