"""PackIceShip-v0(ice_inflow=...): the sim's fresh inflow passes through; periodic by default."""

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401  (registers the env)


def test_default_is_periodic(small_kwargs):
    env = gym.make("PackIceShip-v0", **small_kwargs).unwrapped
    env.reset(seed=3)
    assert env.config.ice_inflow == "periodic"
    assert env.sim.scenario.domain.ice_inflow == "periodic" and env.sim.ice_window is None


def test_fresh_passes_through_and_is_deterministic(small_kwargs):
    runs = []
    for _ in range(2):
        env = gym.make("PackIceShip-v0", ice_inflow="fresh", **small_kwargs).unwrapped
        obs, _ = env.reset(seed=3)
        assert env.sim.scenario.domain.ice_inflow == "fresh"
        for _ in range(3):
            obs, *_ = env.step(np.zeros(3, np.float32))
        assert env.sim.ice_window["drift_x"] != 0.0 or env.sim.ice_window["drift_y"] != 0.0
        runs.append((obs, env.sim.positions))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert runs[0][1].tobytes() == runs[1][1].tobytes()


def test_paper_scenario_fresh():
    env = gym.make("PackIceShip-v0", scenario="paper", ice_inflow="fresh").unwrapped
    env.reset(seed=0)
    assert env.sim.scenario.domain.ice_inflow == "fresh"
    assert env.sim.scenario.domain.length == 200.0


def test_bad_inflow_refused(small_kwargs):
    with pytest.raises(ValueError, match="ice_inflow"):
        gym.make("PackIceShip-v0", ice_inflow="wrap", **small_kwargs)
