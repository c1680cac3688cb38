"""No broken state reaches the agent: non-finite states end the episode as sim_error, inputs
are refused naming them, and a terminated episode steps no further until reset."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401  (registers the env ids)
from iceship_env.env import PackIceShipEnv
from sim.ship.vessel import VesselParams
from sim.step.world_step import LOAD_SLICES


def _sane(obs, reward, env):
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
    assert math.isfinite(reward)


def test_a_one_kilogram_ship_ends_as_sim_error_not_as_perfect_station_keeping():
    env = gym.make("PackIceShip-v0", mooring="dp", vessel=VesselParams(mass=1.0, izz=1.0))
    obs0, _ = env.reset(seed=0, options={"concentration": 1e-9})
    obs, reward, terminated, truncated, info = env.step(np.ones(3))
    assert terminated is True and truncated is False
    assert info["termination_reason"] == "sim_error"
    assert "not finite" in info["sim_error"]
    _sane(obs, reward, env)
    assert np.array_equal(obs, obs0)  # the last finite observation, not zeros
    assert reward == -100.0  # the termination penalty alone
    assert info["reward_terms"]["termination"] == -100.0
    assert all(v == 0.0 for k, v in info["reward_terms"].items() if k != "termination")
    assert np.all(np.isfinite(info["eta"]))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.ones(3))
    env.close()


@pytest.fixture
def env(small_kwargs):
    e = PackIceShipEnv(**small_kwargs)
    e.reset(seed=0)
    yield e
    e.close()


@pytest.mark.parametrize("column, name", [("force", "ice force"), ("max_tension", "tension")])
def test_a_nan_in_the_loads_ends_the_episode_naming_it(env, monkeypatch, column, name):
    step = env.sim.step

    def broken(n):
        rows = step(n)
        rows[n // 2, LOAD_SLICES[column]] = np.nan
        return rows

    monkeypatch.setattr(env.sim, "step", broken)
    obs, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "sim_error"
    assert name in info["sim_error"] and "not finite" in info["sim_error"]
    _sane(obs, reward, env)
    assert reward == -env.reward_weights["termination"]


def test_a_nan_in_the_ship_state_ends_the_episode_naming_it(env):
    env.step(np.zeros(3))
    env.sim._vessel.eta[1] = np.nan  # poked into the running simulation
    obs, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "sim_error"
    assert "vessel eta is not finite" in info["sim_error"]
    _sane(obs, reward, env)


def test_a_nan_the_simulation_does_not_see_is_caught_by_the_env(env, monkeypatch):
    step = env.sim.step

    def then_nan(n):  # the ship's velocity goes NaN after the simulation's own check
        rows = step(n)
        env.sim._vessel.nu[1] = np.inf
        return rows

    monkeypatch.setattr(env.sim, "step", then_nan)
    obs, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "sim_error"
    assert "vessel nu is not finite" in info["sim_error"]
    _sane(obs, reward, env)


def test_a_nan_observation_entry_is_never_zero_filled(env, monkeypatch):
    measure = env._measure

    def nan_radar(rows, error):
        rec = measure(rows, error)
        return dataclasses.replace(rec, radar=np.full_like(rec.radar, np.nan))

    monkeypatch.setattr(env, "_measure", nan_radar)
    obs, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "sim_error"
    assert "observation entry 'radar_0'" in info["sim_error"]
    _sane(obs, reward, env)
    # the hook itself passes a NaN on (nothing masks it)
    rec = dataclasses.replace(env.last_step, radar=np.full_like(env.last_step.radar, np.nan))
    assert np.isnan(env._observation(rec)).any()


def test_a_simulation_error_from_the_kernel_is_a_sim_error(env):
    env.sim._floes.vel[0, 0] = np.nan
    obs, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "sim_error"
    assert "non-finite floe state" in info["sim_error"]
    _sane(obs, reward, env)


def test_no_step_after_a_termination_until_reset(small_kwargs):
    env = PackIceShipEnv(terminate_radius=1e-4, **small_kwargs)
    env.reset(seed=0, options={"current_speed": 0.6})
    _, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "excursion"
    t = env.sim.t
    with pytest.raises(RuntimeError, match=r"ended \(termination_reason 'excursion'\).*reset"):
        env.step(np.zeros(3))
    assert env.sim.t == t  # and charged nothing
    env.reset(seed=0)
    env.step(np.zeros(3))


def test_a_terminating_step_has_a_bounded_reward(env):
    rec = dataclasses.replace(env.last_step, offset=3e11, tension_max=1e15)
    w = env.reward_weights
    terms = env._reward_terms(rec, True)
    assert terms["position"] == -w["position"] * (env.terminate_radius / env.watch_circle) ** 2
    assert terms["mooring"] == -w["mooring"]
    assert terms["termination"] == -w["termination"]
    # a running step reads the record as it is (every valid step's reward unchanged)
    ok = dataclasses.replace(env.last_step, offset=0.5 * env.terminate_radius)
    assert env._reward_terms(ok, True)["position"] == env._reward_terms(ok, False)["position"]


@pytest.mark.parametrize(
    "action, match",
    [
        (np.array([np.inf, 0.0, 0.0]), r"action must be finite"),
        (np.array([0.0, -np.inf, 0.0]), r"action must be finite"),
        (np.array([np.nan, 0.0, 0.0]), r"action must be finite"),
        (np.zeros((1, 3)), r"action must have shape \(3,\), got \(1, 3\)"),
        (np.zeros(4), r"action must have shape \(3,\), got \(4,\)"),
        (0.5, r"action must have shape \(3,\), got \(\)"),
    ],
)
def test_bad_actions_are_refused_naming_the_shape(env, action, match):
    t = env.sim.t
    with pytest.raises(ValueError, match=match):
        env.step(action)
    assert env.sim.t == t


def test_finite_out_of_range_actions_are_clipped(env):
    _, _, _, _, info = env.step(np.array([3.0, -7.5, 0.25], np.float32))
    assert np.array_equal(info["command"], [1.0, -1.0, 0.25])


@pytest.mark.parametrize("weight", ["alive", "termination", "position"])
def test_negative_reward_weights_are_refused(small_kwargs, weight):
    with pytest.raises(ValueError, match=f"reward weight '{weight}' must be a finite number >= 0"):
        PackIceShipEnv(reward_weights={weight: -1.0}, **small_kwargs)


def test_a_vessel_that_is_not_vessel_params_is_refused(small_kwargs):
    with pytest.raises(ValueError, match="vessel must be a sim.ship.vessel.VesselParams"):
        PackIceShipEnv(vessel="big", **small_kwargs)


@pytest.mark.parametrize("options", ["str", ["concentration"], 3])
def test_reset_options_that_are_not_a_dict_are_refused(small_kwargs, options):
    env = PackIceShipEnv(**small_kwargs)
    with pytest.raises(ValueError, match="reset options must be a dict"):
        env.reset(seed=0, options=options)


def test_observation_fault_names_an_entry_of_a_dict_observation():
    from types import SimpleNamespace

    from iceship_env.health import observation_fault

    fields = [SimpleNamespace(name=n) for n in ("u", "v", "r")]
    ok = {"state": np.zeros(3, np.float32), "ice_map": np.zeros((2, 2, 2), np.float32)}
    assert observation_fault(ok, fields, 1.0) is None
    bad_state = dict(ok, state=np.array([0.0, np.nan, 0.0], np.float32))
    assert "'v'" in observation_fault(bad_state, fields, 1.0)
    grid = np.zeros((2, 2, 2), np.float32)
    grid[1, 0, 1] = np.inf
    assert "'ice_map[5]'" in observation_fault(dict(ok, ice_map=grid), fields, 2.0)
    assert "'r'" in observation_fault(np.array([0.0, 0.0, np.nan]), fields, 1.0)
