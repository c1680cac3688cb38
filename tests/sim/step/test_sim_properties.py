"""Property test of the public constructors: refuse with a named ValueError, or run finitely.

Every drawn set-up (good and bad numbers, NaN, inf, text, None, wrong shapes) either raises
ValueError whose message names one of the parameters drawn, or builds a Simulation that runs
1 s simulated with finite loads and floe states. Few floe sizes, so that the hydrodynamic
tables (about 2 s each to build) are reused; bounded examples (about a minute).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sim
from sim.ship.hull import HullParams

BAD = st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, "abc", None, [1.0], 1 + 2j])


def number(good: st.SearchStrategy) -> st.SearchStrategy:
    """Mostly good values, sometimes a bad one."""
    return st.one_of(good, good, good, BAD)


def setup(bad: bool) -> st.SearchStrategy:
    """The set-up's parameters: good values only, or with bad ones mixed in."""
    num = number if bad else (lambda good: good)
    current = st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
    position = st.one_of(st.none(), st.tuples(st.floats(0.0, 140.0), st.floats(0.0, 90.0)))
    check = st.integers(1, 50)
    seed = st.integers(0, 2**31)
    if bad:
        current = st.one_of(
            current, st.sampled_from([(math.nan, 0.0), (1.0,), "ab", (0.1, 0.2, 0.3)])
        )
        position = st.one_of(position, st.sampled_from([(math.nan, 1.0), (1.0, 2.0, 3.0), "xy"]))
        check = st.one_of(check, st.sampled_from([0, -3, 10**9, 2.5]))
        seed = st.one_of(seed, st.sampled_from([-1, 1.5, "abc"]))
    return st.fixed_dictionaries(
        {
            "thickness": num(st.sampled_from([0.4, 0.6])),
            "floe_diameter": num(st.sampled_from([5.0, 6.0])),
            "concentration": num(st.floats(0.05, 0.8)),
            "density": num(st.floats(850.0, 1000.0)),
            "current": current,
            "length": num(st.floats(15.0 if bad else 40.0, 140.0)),
            "width": num(st.floats(15.0 if bad else 40.0, 90.0)),
            "dt": num(st.sampled_from([0.002, 0.005, 0.01, 0.05])),
            "check_every": check,
            "hull": st.booleans(),
            "hull_heading": num(st.one_of(st.just(math.pi), st.floats(-4.0, 4.0))),
            "hull_position": position,
            "seed": seed,
        }
    )


# the names a message may use for each drawn parameter
NAMES = {
    "thickness": ("ice.thickness", "ice.floe_diameter"),
    "floe_diameter": ("ice.floe_diameter",),
    "concentration": ("ice.concentration", "concentration"),
    "density": ("ice.density",),
    "current": ("water.current",),
    "length": ("domain",),
    "width": ("domain",),
    "dt": ("solver.dt",),
    "check_every": ("solver.check_every",),
    "hull_heading": ("hull_heading",),
    "hull_position": ("hull_position",),
    "seed": ("seed",),
}


def build(d: dict) -> sim.Simulation:
    sc = sim.Scenario(
        ice=sim.IceParams(
            thickness=d["thickness"],
            floe_diameter=d["floe_diameter"],
            concentration=d["concentration"],
            density=d["density"],
        ),
        water=sim.WaterParams(current=d["current"]),
        domain=sim.DomainParams(d["length"], d["width"]),
        solver=sim.SolverParams(dt=d["dt"], check_every=d["check_every"]),
        hull=HullParams() if d["hull"] else None,
        hull_heading=d["hull_heading"],
        hull_position=d["hull_position"],
        variant="custom",
    )
    return sim.Simulation(sc, seed=d["seed"])


OUTCOMES: list[str] = []


@settings(
    max_examples=80,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(st.one_of(setup(bad=False), setup(bad=True)))
def _refused_by_name_or_runs_finitely(d):
    try:
        s = build(d)
    except ValueError as e:
        msg = str(e)
        names = [n for k in NAMES for n in NAMES[k]]
        assert any(n in msg for n in names), msg
        OUTCOMES.append("refused")
        return
    except TypeError as e:  # a wrong type must be a ValueError naming the parameter
        raise AssertionError(f"TypeError instead of ValueError: {e}") from e
    hist = s.run(1.0)
    assert np.all(np.isfinite(hist.force)) and np.all(np.isfinite(hist.moment))
    assert np.all(np.isfinite(s.positions)) and np.all(np.isfinite(s.velocities))
    OUTCOMES.append("ran")


def test_constructors_refuse_by_name_or_run_finitely():
    OUTCOMES.clear()
    _refused_by_name_or_runs_finitely()
    # both branches were exercised; the examples hypothesis draws differ between a lone run
    # (33 ran, 47 refused of 80) and a run of the whole suite (18 ran), hence >= 10 each
    ran, refused = OUTCOMES.count("ran"), OUTCOMES.count("refused")
    assert ran >= 10 and refused >= 10, (ran, refused)
