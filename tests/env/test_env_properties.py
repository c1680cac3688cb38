"""Property test of the env's settings and reset options: a named ValueError, or a finite run.

Every drawn construction (domain, ranges, scales) and reset option set either raises
ValueError naming the setting or option drawn, or resets and steps 1 s simulated with a
finite observation, reward and info. Few floe sizes (the hydrodynamic tables are reused),
small fields, bounded examples.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from iceship_env import PackIceShipEnv

BAD = st.sampled_from([math.nan, math.inf, -1.0, "abc", None, [0.3], 1j])


def maybe_bad(good: st.SearchStrategy) -> st.SearchStrategy:
    return st.one_of(good, good, good, BAD)


def kwargs(bad: bool) -> st.SearchStrategy:
    """Construction settings: good values only, or with bad ones mixed in."""
    num = maybe_bad if bad else (lambda good: good)
    domain = st.tuples(st.floats(100.0, 130.0), st.floats(62.0, 80.0))
    radar = st.integers(1, 12)
    terminate = st.one_of(st.none(), st.floats(0.5, 20.0))
    if bad:
        domain = st.one_of(
            domain, st.sampled_from([(200.0,), (50.0, 200.0), (math.nan, 60.0), "ab"])
        )
        radar = st.one_of(radar, st.sampled_from([0, 2.5, "8"]))
        terminate = st.one_of(terminate, BAD)
    return st.fixed_dictionaries(
        {
            "domain": domain,
            "current_speed_range": num(
                st.one_of(st.floats(0.0, 0.8), st.tuples(st.floats(0.0, 0.3), st.floats(0.3, 0.8)))
            ),
            "current_direction_range": num(st.floats(-0.5, 0.5)),
            "drift_turn_rate_range": num(st.floats(-0.005, 0.005)),
            "concentration_range": num(st.floats(0.1, 0.4)),
            "thickness_choices": num(st.sampled_from([0.4, 0.6, (0.4, 0.6)])),
            "floe_diameter_choices": num(st.sampled_from([5.0, 6.0])),
            "terminate_radius": terminate,
            "radar_sectors": radar,
            "mooring": st.sampled_from(["spread", "turret", "rigid"]),
        }
    )


OPTIONS = st.dictionaries(
    st.sampled_from(
        ["current_speed", "current_direction", "drift_turn_rate", "thickness", "concentration"]
    ),
    st.one_of(st.floats(-0.2, 0.8), st.sampled_from([0.4, 0.6]), BAD),
    max_size=3,
)
SETTING_NAMES = (
    "domain",
    "current_speed_range",
    "current_direction_range",
    "drift_turn_rate_range",
    "concentration_range",
    "thickness_choices",
    "floe_diameter_choices",
    "terminate_radius",
    "radar_sectors",
)
OUTCOMES: list[str] = []


@settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(st.one_of(kwargs(bad=False), kwargs(bad=True)), OPTIONS, st.integers(0, 1000))
def _settings_refused_by_name_or_run_finitely(kw, options, seed):
    try:
        env = PackIceShipEnv(**kw)
    except ValueError as e:
        assert any(n in str(e) for n in SETTING_NAMES), str(e)
        OUTCOMES.append("refused at make")
        return
    try:
        obs, info = env.reset(seed=seed, options=options)
    except ValueError as e:
        msg = str(e)
        named = any(f"option {k!r}" in msg for k in options) or "ice." in msg
        assert named, msg  # an option, or the ice it makes (e.g. floe_diameter <= thickness)
        OUTCOMES.append("refused at reset")
        return
    obs, reward, terminated, truncated, info = env.step(np.zeros(3))
    assert obs.dtype == np.float32 and np.all(np.isfinite(obs))
    assert math.isfinite(reward) and isinstance(terminated, bool)
    assert info["termination_reason"] != "sim_error", info.get("sim_error")
    assert np.all(np.isfinite(info["ice_force"])) and math.isfinite(info["offset"])
    OUTCOMES.append("ran")


def test_settings_and_options_refuse_by_name_or_run_finitely():
    OUTCOMES.clear()
    _settings_refused_by_name_or_run_finitely()
    assert OUTCOMES.count("ran") >= 5 and OUTCOMES.count("refused at make") >= 5, OUTCOMES
    assert OUTCOMES.count("refused at reset") >= 2, OUTCOMES
