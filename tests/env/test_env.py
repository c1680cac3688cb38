"""PackIceShip-v0: API, checkers, determinism, reward, pickling, render, termination."""

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_same, check_gymnasium

import iceship_env
from iceship_env import PackIceShipEnv
from iceship_env.drift import Drift
from iceship_env.reward import REWARD_TERMS
from sim.step.world_step import LOAD_COLUMNS


def test_registration_and_make(small_kwargs):
    iceship_env.register_envs()  # idempotent
    iceship_env.register_envs()
    spec = gym.spec("PackIceShip-v0")
    assert spec.max_episode_steps == 600
    for env_id in ("PackIceShip-v0", "iceship_env:PackIceShip-v0"):
        env = gym.make(env_id, **small_kwargs)
        assert env.unwrapped.dt == 1.0 and env.unwrapped.substeps == 50  # 20 ms DEM step
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        obs, info = env.reset(seed=1)
        assert env.observation_space.contains(obs)
        paper = gym.make(env_id, scenario="paper", mooring="rigid")
        assert paper.unwrapped.substeps == 200  # the paper's 5 ms
        assert set(info["conditions"]) == set(iceship_env.CONDITION_KEYS)
        env.close()


def test_gymnasium_check_env(small_kwargs):
    check_gymnasium("PackIceShip-v0", small_kwargs)


def test_sb3_check_env(small_kwargs):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = PackIceShipEnv(**small_kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(env, warn=True)


def test_same_seed_same_episode_50_steps(small_kwargs):
    kw = dict(small_kwargs, domain=(80.0, 50.0), concentration_range=0.3)
    envs = [PackIceShipEnv(**kw), PackIceShipEnv(**kw)]
    outs = [e.reset(seed=7) for e in envs]
    assert_same(outs[0][1], outs[1][1])
    np.testing.assert_array_equal(outs[0][0], outs[1][0])
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        r = [e.step(a) for e in envs]
        for x, y in zip(r[0][:4], r[1][:4], strict=True):
            if isinstance(x, np.ndarray):
                np.testing.assert_array_equal(x, y)
            else:
                assert type(x) is type(y) and x == y
        assert_same(r[0][4], r[1][4])
        assert isinstance(r[0][2], bool) and isinstance(r[0][3], bool)
        if r[0][2]:
            break


def test_reward_is_sum_of_terms_and_info(small_kwargs):
    env = PackIceShipEnv(**small_kwargs)
    env.reset(seed=3)
    for k in range(4):
        a = np.array([0.8, -0.5, 0.3 * k], dtype=np.float32)
        obs, reward, term, trunc, info = env.step(a)
        terms = info["reward_terms"]
        assert tuple(terms) == REWARD_TERMS
        total = 0.0
        for v in terms.values():
            total += v
        assert reward == total and type(reward) is float
        assert info["ice_force"].shape == (3,) and info["ice_moment"].shape == (3,)
        assert info["ice_force_peak"].shape == (3,)
        assert np.all(info["ice_force_peak"] >= np.abs(info["ice_force"]))
        assert info["line_tensions"].shape == (4,)
        assert isinstance(info["n_contacts"], int)
        assert info["t"] == pytest.approx(k + 1.0)
        assert terms["alive"] == 1.0 and terms["thrust"] < 0.0


def test_weights_are_config(small_kwargs):
    env = PackIceShipEnv(reward_weights={"thrust": 0.0, "alive": 0.5}, **small_kwargs)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.ones(3, np.float32))
    assert info["reward_terms"]["thrust"] == 0.0 and info["reward_terms"]["alive"] == 0.5
    with pytest.raises(ValueError, match="unknown reward weight"):
        PackIceShipEnv(reward_weights={"speed": 1.0})


def test_actions_nan_rejected_out_of_range_clipped(small_kwargs):
    env = PackIceShipEnv(**small_kwargs)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0, 0.0], np.float32))
    _, _, _, _, info = env.step(np.array([3.0, -7.0, 0.25], np.float32))
    np.testing.assert_array_equal(info["command"], [1.0, -1.0, 0.25])


def test_options_fix_conditions(small_kwargs):
    env = PackIceShipEnv(**dict(small_kwargs, concentration_range=(0.3, 0.5)))
    opts = {"current_speed": 0.3, "current_direction": 0.2, "drift_turn_rate": 0.0,
            "concentration": 0.35}  # fmt: skip
    _, info = env.reset(seed=5, options=opts)
    for k, v in opts.items():
        assert info["conditions"][k] == v
    np.testing.assert_allclose(env.sim.current, [0.3 * math.cos(0.2), 0.3 * math.sin(0.2)])
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(seed=5, options={"wind": 3.0})


def test_pickle_round_trip_continues_identically(small_kwargs):
    env = gym.make("PackIceShip-v0", **small_kwargs)
    env.reset(seed=11)
    rng = np.random.default_rng(1)
    for _ in range(2):
        env.step(rng.uniform(-1, 1, 3).astype(np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(3):
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        r1, r2 = env.step(a), clone.step(a)
        np.testing.assert_array_equal(r1[0], r2[0])
        assert r1[1:4] == r2[1:4]
        assert_same(r1[4], r2[4])
    # the generator travels too: the next unseeded reset is the same
    o1, i1 = env.reset()
    o2, i2 = clone.reset()
    np.testing.assert_array_equal(o1, o2)
    assert_same(i1, i2)


def test_render_rgb_array(small_kwargs):
    env = PackIceShipEnv(render_mode="rgb_array", render_size=(320, 200), **small_kwargs)
    env.reset(seed=0)
    env.step(np.zeros(3, np.float32))
    frame = env.render()
    assert frame.shape == (200, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 0
    pickle.loads(pickle.dumps(env))  # a rendering env pickles (the figure is dropped)
    env.close()


def test_termination_without_mooring(small_kwargs):
    from sim.ship.mooring import MooringParams

    loose = MooringParams(kind="spread", pretension=1.0, stiffness=0.0)
    env = PackIceShipEnv(mooring=loose, **dict(small_kwargs, concentration_range=0.6))
    env.reset(seed=2, options={"current_speed": 0.6, "current_direction": 0.0})
    for _ in range(200):
        _, reward, term, trunc, info = env.step(np.zeros(3, np.float32))
        assert trunc is False
        if term:
            break
    assert term is True and info["termination_reason"] == "excursion"
    assert info["offset"] > env.watch_circle
    assert info["reward_terms"]["termination"] == -100.0
    # pushed downstream (+x, the drift direction)
    assert info["eta"][0] > env.sim.scenario.domain.length / 2 + 0.8 * env.watch_circle


def test_termination_on_line_break(small_kwargs):
    from sim.ship.mooring import MooringParams

    weak = MooringParams(kind="spread", breaking_load=200.5e3)  # pretension 200 kN
    env = PackIceShipEnv(mooring=weak, **small_kwargs)
    env.reset(seed=2, options={"current_speed": 0.6})
    for _ in range(100):
        _, _, term, _, info = env.step(np.zeros(3, np.float32))
        if term:
            break
    assert term is True and info["termination_reason"] == "line_break"
    assert info["tension_max"] > 200.5e3


def test_rigid_mooring_never_moves(small_kwargs):
    env = PackIceShipEnv(mooring="rigid", **small_kwargs)
    obs, _ = env.reset(seed=4)
    for _ in range(3):
        obs, _, term, _, info = env.step(np.ones(3, np.float32))
    assert info["offset"] == 0.0 and not term
    assert np.all(obs[:6] == 0.0)


@pytest.mark.parametrize("kind", ["turret", "spread"])
def test_offset_is_measured_at_the_mooring_centre(small_kwargs, kind):
    # weathervane the ship 0.5 rad about its turret: the turret stays, midship swings
    env = PackIceShipEnv(mooring=kind, **small_kwargs)
    env.reset(seed=0)
    ves = env.sim._vessel
    st = ves.station.copy()
    xt = 22.0  # the default turret, 0.4 L ahead of midship
    if kind == "turret":
        assert ves.fairleads[:, 0] == pytest.approx(xt)
    a = 0.5
    ves.eta[:] = [
        st[0] + xt * (np.cos(st[2]) - np.cos(st[2] + a)),
        st[1] + xt * (np.sin(st[2]) - np.sin(st[2] + a)),
        st[2] + a,
    ]
    rec = env._measure(np.zeros((0, LOAD_COLUMNS)), None)
    offset, head = rec.offset, rec.heading_error
    obs = env._observation(rec)
    assert head == pytest.approx(a)
    midship = 2.0 * xt * np.sin(a / 2)
    if kind == "turret":
        assert offset == pytest.approx(0.0, abs=1e-9)
        assert np.abs(obs[:2]).max() < 1e-6
    else:
        assert offset == pytest.approx(midship, rel=1e-12)
        assert np.hypot(*obs[:2]) * env.watch_circle == pytest.approx(midship, rel=1e-5)


def test_random_episodes_no_exception_or_nan(small_kwargs):
    kw = dict(small_kwargs, domain=(80.0, 50.0), concentration_range=(0.2, 0.5))
    env = gym.make("PackIceShip-v0", max_episode_steps=3, **kw)
    env.action_space.seed(0)
    seeds = [0, 1, 2, 3]
    n_steps = 0
    for ep in range(100):
        # 4 ice fields (sim build cost), conditions of the drift varied by options
        rng = np.random.default_rng(ep)
        obs, info = env.reset(
            seed=seeds[ep % 4],
            options={"current_speed": float(rng.uniform(0.1, 0.8)),
                     "current_direction": float(rng.uniform(-0.5, 0.5)),
                     "drift_turn_rate": float(rng.uniform(-0.01, 0.01))},
        )  # fmt: skip
        assert np.all(np.isfinite(obs))
        done = False
        while not done:
            a = env.action_space.sample() * 2.0  # also out of range
            obs, r, term, trunc, info = env.step(a)
            n_steps += 1
            assert np.all(np.isfinite(obs)) and math.isfinite(r)
            assert env.observation_space.contains(obs)
            assert "sim_error" not in info
            done = term or trunc
    assert n_steps >= 100


def test_drift_turns_and_reflects():
    d = Drift(0.4, 0.0, 0.01, (-0.1, 0.1))
    for _ in range(15):
        d.advance(1.0)
        assert -0.1 <= d.direction <= 0.1
    assert d.turn_rate < 0  # reflected at +0.1
    assert d.direction == pytest.approx(0.05)
    np.testing.assert_allclose(np.linalg.norm(d.velocity), 0.4)


def test_observation_table_documented():
    from pathlib import Path

    doc = PackIceShipEnv.__doc__
    pos = [doc.index(f" {f.name} ") if f.name in doc else -1 for f in iceship_env.OBS_FIELDS[:20]]
    assert -1 not in pos and pos == sorted(pos)
    md = (Path(__file__).resolve().parents[2] / "docs" / "env.md").read_text()
    assert iceship_env.observation_table(8) in md


def test_hull_option(small_kwargs):
    from sim.ship.hull import HullParams

    wedge = HullParams(bow_form="wedge")
    for scenario in ("random", "paper"):
        kw = small_kwargs if scenario == "random" else {"mooring": "rigid"}
        env = PackIceShipEnv(scenario=scenario, hull=wedge, **kw)
        obs, _ = env.reset(seed=0)
        assert env.sim.scenario.hull == wedge
        assert env.sim.hull_geometry.height_overall == pytest.approx(10.0)  # no stem disks
        obs, *_ = env.step(np.zeros(3, np.float32))
        assert np.all(np.isfinite(obs))
        env.close()
    assert PackIceShipEnv(**small_kwargs).hull_params == HullParams()
    with pytest.raises(ValueError, match="hull"):
        PackIceShipEnv(hull="wedge", **small_kwargs)


# ---------------------------------------------------------------------------- bad settings
@pytest.mark.parametrize(
    "kw, name",
    [
        ({"domain": (200.0,)}, "domain"),
        ({"domain": (50.0, 200.0)}, "domain"),  # shorter than the 55 m hull
        ({"domain": (300.0, 20.0), "current_direction_range": 0.0}, "beam"),  # 20 m < 25 m
        ({"domain": (1e6, 1e6)}, "domain"),  # 3.6e10 floes: over the memory bound
        ({"domain": (200.0, 50.0), "current_direction_range": (-1.0, 1.0)}, "direction"),
        ({"dem_dt": 0}, "dem_dt"),
        ({"control_dt": -1.0}, "control_dt"),
        ({"current_speed_range": (np.nan, np.nan)}, "current_speed_range"),
        ({"current_speed_range": (-0.5, 0.2)}, "current_speed_range"),
        ({"current_speed_range": -0.3}, "current_speed_range"),
        ({"current_direction_range": 10.0}, "current_direction_range"),
        ({"drift_turn_rate_range": 5.0}, "drift_turn_rate_range"),
        ({"drift_turn_rate_range": (0.2, 0.1)}, "drift_turn_rate_range"),
        ({"concentration_range": (0.0, 0.5)}, "concentration_range"),
        ({"thickness_choices": ()}, "thickness_choices"),
        ({"terminate_radius": np.nan}, "terminate_radius"),
        ({"terminate_radius": -1.0}, "terminate_radius"),
        ({"render_size": (0, 0)}, "render_size"),
        ({"radar_sectors": 2.5}, "radar_sectors"),
        ({"radar_radius": "40"}, "radar_radius"),
    ],
)
def test_bad_settings_are_refused_at_make(kw, name):
    with pytest.raises(ValueError, match=name):
        PackIceShipEnv(**kw)


@pytest.mark.parametrize(
    "opts, name",
    [
        ({"current_speed": None}, "current_speed"),
        ({"thickness": [0.6]}, "thickness"),
        ({"concentration": "abc"}, "concentration"),
        ({"current_speed": -0.2}, "current_speed"),
        ({"current_direction": 10.0}, "current_direction"),
        ({"current_direction": 1.2}, "current_direction"),  # the 100 m x 60 m domain: 36.9 deg
        ({"drift_turn_rate": 5.0}, "drift_turn_rate"),
    ],
)
def test_bad_reset_options_name_the_option(small_kwargs, opts, name):
    env = PackIceShipEnv(**small_kwargs)
    with pytest.raises(ValueError, match=f"option '{name}'"):
        env.reset(seed=0, options=opts)


def test_no_step_after_a_simulation_failure_until_reset(small_kwargs):
    env = PackIceShipEnv(**small_kwargs)
    env.reset(seed=0)
    env.sim._floes.vel[0, 0] = np.nan
    _, _, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["termination_reason"] == "sim_error"
    t = env.sim.t
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))
    assert env.sim.t == t
    env.reset(seed=0)
    _, _, terminated, _, _ = env.step(np.zeros(3))
    assert not terminated


def test_complex_action_is_refused(small_kwargs):
    env = PackIceShipEnv(**small_kwargs)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.1 + 1j, 0.0, 0.0]))
