"""Condition presets: each draws within its table, overrides, determinism, the severe field."""

import math

import numpy as np
import pytest

from iceship_env import PackIceShipEnv
from iceship_env.observation import IceRadar
from iceship_env.presets import PRESETS, preset
from iceship_env.seeds import (
    BENCHMARK_SEED_BASE,
    PRESET_ORDER,
    TRAINING_SEED_BOUND,
    benchmark_seeds,
    check_training_seed,
    validation_seeds,
)


def _within(value, rng):
    lo, hi = (rng, rng) if isinstance(rng, float) else rng
    return lo - 1e-12 <= value <= hi + 1e-12


@pytest.mark.parametrize("name", ["calm", "moderate"])
def test_one_size_presets_draw_within_their_table(name):
    p = preset(name)
    env = PackIceShipEnv(preset=name)
    assert env.preset == name and env.domain == p.domain and env.floe_distribution is None
    rng = np.random.default_rng(0)
    for _ in range(200):  # the conditions alone (no field built)
        env.np_random = np.random.default_rng(rng.integers(2**31))
        c = env._draw_conditions({})
        assert _within(c.current_speed, p.current_speed_range)
        assert _within(c.current_direction, p.current_direction_range)
        assert _within(c.drift_turn_rate, p.drift_turn_rate_range)
        assert c.thickness in p.thickness_choices and c.floe_diameter in p.floe_diameter_choices
        assert _within(c.concentration, p.concentration_range)


def test_moderate_is_the_default_and_overrides_win():
    assert PackIceShipEnv().ranges == PackIceShipEnv(preset="moderate").ranges
    env = PackIceShipEnv(preset="calm", current_speed_range=(0.5, 0.55), domain=(180.0, 100.0))
    assert env.ranges["current_speed"] == (0.5, 0.55) and env.domain == (180.0, 100.0)
    assert env.ranges["concentration"] == PRESETS["calm"].concentration_range
    with pytest.raises(ValueError, match="preset"):
        PackIceShipEnv(preset="stormy")
    with pytest.raises(ValueError, match="preset"):
        PackIceShipEnv(scenario="paper", preset="calm")
    with pytest.raises(ValueError, match="drift_direction_limits"):
        PackIceShipEnv(drift_direction_limits=(-0.1, 0.1))  # narrower than the +-30 deg start
    # floes of one size asked for replace the severe preset's distribution
    assert PackIceShipEnv(preset="severe", floe_diameter_choices=5.0).floe_distribution is None


@pytest.fixture(scope="module")
def severe():
    env = PackIceShipEnv(preset="severe")
    obs, info = env.reset(seed=benchmark_seeds("severe", 1)[0])
    return env, obs, info


def test_severe_field_and_conditions(severe):
    env, obs, info = severe
    p = PRESETS["severe"]
    c = info["conditions"]
    fd = c["floe_distribution"]
    assert _within(c["current_speed"], p.current_speed_range)
    assert _within(c["current_direction"], p.current_direction_range)
    assert _within(c["drift_turn_rate"], p.drift_turn_rate_range)
    assert _within(c["concentration"], p.concentration_range)
    s = env.sim
    assert fd["n_floes"] == s.n_floes and sum(fd["class_counts"]) == s.n_floes
    assert fd["largest_diameter_m"] == pytest.approx(s.floe_diameters.max())
    assert c["floe_diameter"] == pytest.approx(s.floe_diameters.mean())
    assert c["thickness"] == pytest.approx(s.floe_thicknesses.mean())
    assert set(np.round(s.floe_thicknesses, 9)) <= set(p.floe_distribution.thicknesses)
    assert s.floe_diameters.max() > 3 * s.floe_diameters.min()  # big and small floes
    assert env.drift.direction_range == p.drift_direction_limits
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
    with pytest.raises(ValueError, match="floe distribution"):
        env.reset(seed=1, options={"thickness": 1.0})


def test_severe_radar_counts_each_floes_own_area(severe):
    env, _, _ = severe
    s = env.sim
    ref, _ = s.hull_pose
    vel = s.velocities
    # a sector's concentration is the sum of its floes' own areas over its open area
    conc, ice_v = env._radar.scan(s.positions[:, :2], vel, ref[:2], math.pi)
    area = 0.25 * math.pi * s.floe_diameters**2
    assert np.allclose(env._radar.floe_area, area)
    assert np.all((conc >= 0) & (conc <= 1)) and conc.max() > 0.3
    # the same by hand: minimum image, the floes within the radius, their sectors
    dom = s.scenario.domain
    d = s.positions[:, :2] - ref[:2]
    d -= np.round(d / [dom.length, dom.width]) * [dom.length, dom.width]
    near = np.hypot(d[:, 0], d[:, 1]) <= env._radar.radius
    ship = np.column_stack([-d[:, 0], -d[:, 1]])  # heading pi: ship x = -world x
    sec = env._radar.sector_of(ship[near])
    by_hand = np.bincount(sec, weights=area[near], minlength=env.radar_sectors)
    np.testing.assert_allclose(conc, np.clip(by_hand / env._radar.open_area, 0, 1), rtol=1e-12)
    np.testing.assert_allclose(ice_v, vel[near, :2].mean(axis=0), rtol=1e-12)
    # no floe within the radius: no velocity
    lone = IceRadar(10.0, 4, None, 1.0, (200.0, 100.0))
    conc0, v0 = lone.scan(np.array([[50.0, 0.0]]), np.ones((1, 3)), np.zeros(2), 0.0)
    assert v0 is None and np.all(conc0 == 0.0)


def test_severe_episode_is_deterministic_per_seed(severe):
    env, _, _ = severe
    seed = benchmark_seeds("severe", 2)[1]
    runs = []
    for _ in range(2):
        obs, info = env.reset(seed=seed)
        for _ in range(5):
            obs, *_ = env.step(np.array([0.5, -0.2, 0.1], np.float32))
        runs.append((obs, env.sim.positions))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])


def test_seed_rule():
    assert PRESET_ORDER == tuple(PRESETS)
    seen = set()
    for p in PRESETS:
        b, v = benchmark_seeds(p), validation_seeds(p, 5)
        assert len(b) == 20 and min(b) >= TRAINING_SEED_BOUND and min(v) >= TRAINING_SEED_BOUND
        assert not (set(b) & set(v)) and not (set(b) & seen)
        seen |= set(b) | set(v)
    assert benchmark_seeds("calm")[0] == BENCHMARK_SEED_BASE
    assert check_training_seed(0, 4) == 0
    with pytest.raises(ValueError, match="seed"):
        check_training_seed(TRAINING_SEED_BOUND - 1, 2)
    with pytest.raises(ValueError, match="preset"):
        benchmark_seeds("stormy")
