"""Fixtures of the environment tests.

Building a :class:`sim.Simulation` (the hull's disks and the ice field) costs 1-3 s, which
dominates short test episodes. ``fast_sim_build`` (session, autouse) memoises the two pure
builders for this test session: ``sim.ship.hull.build_hull`` by its (frozen) parameters and
``sim.step.driver.generate_ice_field`` by its arguments and the generator's initial state.
Both are deterministic, so results are bitwise those of the unpatched functions.
"""

import os
import pickle

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import sim  # noqa: E402
import sim.ship.hull  # noqa: E402
import sim.step.driver  # noqa: E402

SMALL = dict(
    domain=(100.0, 60.0),
    concentration_range=0.4,
    thickness_choices=0.6,
    floe_diameter_choices=5.0,
)


@pytest.fixture(scope="session", autouse=True)
def fast_sim_build():
    mp = pytest.MonkeyPatch()
    hulls = {}
    fields = {}
    orig_hull = sim.ship.hull.build_hull
    orig_field = sim.step.driver.generate_ice_field

    def build_hull(params=None, *a, **k):
        key = (params, a, tuple(sorted(k.items())))
        if key not in hulls:
            hulls[key] = orig_hull(params, *a, **k)
        return hulls[key]

    def generate_ice_field(rng, *a, **k):
        key = pickle.dumps((rng.bit_generator.state, a, sorted(k.items())))
        if key not in fields:
            fields[key] = (orig_field(rng, *a, **k), rng.bit_generator.state)
        xy, state = fields[key]
        rng.bit_generator.state = state
        return np.array(xy, copy=True)

    mp.setattr(sim.ship.hull, "build_hull", build_hull)
    mp.setattr(sim.step.driver, "generate_ice_field", generate_ice_field)
    yield
    mp.undo()


@pytest.fixture
def small_kwargs():
    return dict(SMALL)
