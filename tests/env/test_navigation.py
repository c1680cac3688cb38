"""PackIceNavigation-v0: API, checkers, determinism, reward, terminations, pickling, vectors."""

import math

import env_checks as ec
import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_same
from env_checks import random_steps as _steps

import iceship_env
from iceship_env import observation as obs_mod
from iceship_env.navigation import (
    NAVIGATION_OBS_FIELDS,
    NAVIGATION_REWARD_TERMS,
    PackIceNavigationEnv,
    hull_work,
)
from iceship_env.navigation_presets import NAVIGATION_TILES
from sim.ice.tile_features import FeatureTiles, tile_features
from sim.ice.tiles import tile_floes
from sim.step.world_step import LOAD_COLUMNS, LOAD_SLICES

#: A small navigation: a 240 m x 200 m window, open pack of 10 m floes, a 4 x 4 map.
SMALL = ec.small_window((240.0, 200.0), 0.35)
N_STATE = len(NAVIGATION_OBS_FIELDS)


@pytest.fixture
def small():
    return dict(SMALL)


def test_registration_make_and_spaces(small):
    iceship_env.register_envs()
    assert gym.spec("PackIceNavigation-v0").max_episode_steps == 1500
    env = gym.make("PackIceNavigation-v0", **small)
    u = env.unwrapped
    assert isinstance(u, PackIceNavigationEnv)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    space = env.observation_space
    assert list(space) == ["ice_map", "state"]
    assert space["state"].shape == (N_STATE,) and space["ice_map"].shape == (3, 4, 4)
    obs, info = env.reset(seed=1)
    assert space.contains(obs)
    assert isinstance(u.sim.scenario.domain.tiles, FeatureTiles)
    assert info["eta"][1] == pytest.approx(100.0) and info["channel_offset"] == pytest.approx(0)
    assert info["goal_x"] == pytest.approx(1000.0, abs=1e-9)
    assert np.all(obs["ice_map"][2] == 1.0)  # the map wholly inside the channel at the start
    default = PackIceNavigationEnv()
    assert default.domain == (400.0, 200.0)
    assert default.observation_space["ice_map"].shape == (3, 20, 14)


def test_gymnasium_check_env(small):
    ec.check_gymnasium("PackIceNavigation-v0", small)


def test_sb3_check_env(small):
    assert ec.sb3_warnings(PackIceNavigationEnv(**small))[1] == []


def test_same_seed_same_episode_bitwise(small):
    envs = [PackIceNavigationEnv(**small), PackIceNavigationEnv(**small)]
    first = [e.reset(seed=7) for e in envs]
    assert_same(first[0][0], first[1][0], "obs")
    ec.assert_same_steps(_steps(envs[0], 25), _steps(envs[1], 25))
    o, _ = PackIceNavigationEnv(**small).reset(seed=8)
    assert not np.array_equal(o["ice_map"], first[0][0]["ice_map"])


def test_reward_is_the_sum_of_its_terms(small):
    env = PackIceNavigationEnv(**small)
    env.reset(seed=3)
    steps = _steps(env, 30, lo=0.9)
    for _, reward, _, _, info in steps:
        terms = info["reward_terms"]
        assert tuple(terms) == NAVIGATION_REWARD_TERMS
        total = 0.0
        for v in terms.values():
            total += v
        assert reward == total and type(reward) is float
        assert terms["progress"] == pytest.approx(info["progress"] / 10.0)
        assert terms["ice_work"] == pytest.approx(-info["ice_work"] / 1e7)
        assert terms["energy"] == pytest.approx(-info["energy"] / 1e8) and terms["energy"] <= 0
        assert terms["goal"] == 0.0
    assert sum(i["progress"] for *_, i in steps) > 0.0


def test_hull_work_is_the_power_into_the_ice():
    rows = np.zeros((2, LOAD_COLUMNS))
    f, m = LOAD_SLICES["force"], LOAD_SLICES["moment"]
    eta, nu = LOAD_SLICES["eta"], LOAD_SLICES["nu"]
    rows[:, f] = (-1.0e5, 2.0e4, 3.0e4)  # z does not work on a ship in the plane
    rows[:, m] = (0.0, 0.0, 5.0e5)
    rows[:, eta] = (0.0, 0.0, 0.5 * math.pi)  # heading +y: body u is world +y
    rows[:, nu] = (2.0, 0.0, 0.01)
    work, impulse = hull_work(rows, 0.01)
    power = -(2.0e4 * 2.0 + 5.0e5 * 0.01)
    assert work == pytest.approx(2 * 0.01 * power)
    assert impulse == pytest.approx(2 * 0.01 * math.hypot(1.0e5, 2.0e4))
    assert hull_work(np.zeros((0, LOAD_COLUMNS)), 0.01) == (0.0, 0.0)


def test_the_goal_is_reached(small):
    env = PackIceNavigationEnv(goal_distance=40.0, **small)
    env.reset(seed=2)
    for _ in range(200):
        *_, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        if term:
            break
    assert info["termination_reason"] == "goal" and info["goal_x"] <= 0.0
    assert info["reward_terms"]["goal"] == 100.0
    with pytest.raises(RuntimeError):
        env.step(np.zeros(2))


def test_leaving_the_channel_terminates(small):
    env = PackIceNavigationEnv(channel=(88.0, 112.0), **small)
    env.reset(seed=2)
    for _ in range(300):
        *_, term, _, info = env.step(np.array([1.0, 1.0], np.float32))
        if term:
            break
    assert info["termination_reason"] == "left_channel"
    assert abs(info["channel_offset"]) > 12.0


def test_stuck_terminates(small):
    env = PackIceNavigationEnv(stuck_speed=5.0, stuck_time=3.0, stuck_grace=0.0, **small)
    env.reset(seed=2)
    reasons = [s[4]["termination_reason"] for s in _steps(env, 10)]
    assert reasons == [None, None, "stuck"]


def test_hull_load_terminates(small):
    kw = {**small, "concentration_range": 0.6}
    env = PackIceNavigationEnv(hull_load_threshold=0.5, hull_load_limit=1.0, **kw)
    env.reset(seed=4)
    for _ in range(200):
        *_, term, _, info = env.step(np.array([1.0, 0.0], np.float32))
        if term:
            break
    assert info["termination_reason"] == "hull_load" and info["ice_force_h_peak"] > 1.0
    assert info["reward_terms"]["hull_load"] < 0.0


def test_pickle_round_trip_continues_identically(small):
    ec.pickled_clone_steps_the_same("PackIceNavigation-v0", small)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec(small, mode):
    ec.check_make_vec("PackIceNavigation-v0", small, mode, N_STATE, (3, 4, 4))


def test_sb3_vec_env(small):
    ec.check_sb3_vec_env("PackIceNavigation-v0", small, N_STATE)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"preset": "stormy"}, "preset"),
        ({"channel": (50.0, 40.0)}, "channel"),
        ({"channel": (0.0, 250.0)}, "channel"),
        ({"goal_distance": 0.0}, "goal_distance"),
        ({"hull_load_threshold": 3e7}, "hull_load_threshold"),
        ({"reward_weights": {"alive": 1.0}}, "alive"),
    ],
)
def test_bad_settings_are_refused_at_make(kw, name):
    with pytest.raises(ValueError, match=name):
        PackIceNavigationEnv(**kw)


def test_reward_scales_are_the_given_ones_and_a_copy():
    env = PackIceNavigationEnv(work_scale=2e6, energy_scale=5e7)
    sc = env.reward_scales
    assert sc["work_scale"] == 2e6 and sc["energy_scale"] == 5e7 and sc["progress_scale"] > 0
    sc["work_scale"] = 1.0
    assert env.reward_scales["work_scale"] == 2e6


def test_the_layout_is_documented():
    table = obs_mod.observation_table(fields=NAVIGATION_OBS_FIELDS)
    assert ec.documented_layout("navigation.md") == table


# ---------------------------------------------------------------- tile features
def _min_gap(t, width):
    d = t.xy[:, None, :] - t.xy[None, :, :]
    d[..., 1] -= width * np.round(d[..., 1] / width)
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    return (dist - t.outer_radius[:, None] - t.outer_radius[None, :]).min()


@pytest.mark.parametrize("preset", ["calm", "moderate", "severe"])
def test_features_are_deterministic_dense_open_and_overlap_free(preset):
    env = PackIceNavigationEnv(preset=preset)
    env.reset(seed=5)
    sc = env.sim.scenario
    tiles = NAVIGATION_TILES[preset]
    width = sc.domain.width
    seen_lead = False
    bands, rests = [], []
    for i in range(12):
        t = tile_floes(sc, 5, i)
        again = tile_floes(sc, 5, i)
        assert np.array_equal(t.xy, again.xy) and np.array_equal(t.classes, again.classes)
        assert _min_gap(t, width) >= -1e-9  # no overlap (packed floes may touch, as plain)
        x, y, r = t.xy[:, 0], t.xy[:, 1], t.outer_radius
        assert np.all(x - r >= i * tiles.length) and np.all(x + r <= (i + 1) * tiles.length)
        f = tile_features(tiles, 5, i)
        if f.lead is not None:
            seen_lead = True
            assert not np.any((y + r > f.lead[0]) & (y - r < f.lead[1]))  # open water
        if f.patch is not None and f.lead is None:
            x0, x1, y0, y1 = f.patch
            gx, gy = np.meshgrid(np.arange(i * tiles.length, (i + 1) * tiles.length, 1.0),
                                 np.arange(0.0, width, 1.0), indexing="ij")  # fmt: skip
            ice = np.zeros(gx.shape, dtype=bool)
            for (cx, cy), rr in zip(t.xy, r, strict=True):
                ice |= (gx - cx) ** 2 + (gy - cy) ** 2 < rr * rr
            band = (gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1)
            bands.append(ice[band].mean())  # sampled coverage, 1 m grid
            rests.append(ice[~band].mean())
    assert seen_lead and bands
    if preset != "severe":  # severe's bands come out no denser (docs/navigation.md)
        assert np.mean(bands) > np.mean(rests)  # closer ice


def test_plain_tiles_are_unchanged_by_the_feature_hook():
    import sim

    ice = sim.IceParams(thickness=0.5, floe_diameter=10.0, concentration=0.5)
    base = sim.TileParams(length=100.0, lead_probability=0.5)
    feat = FeatureTiles(length=100.0, lead_probability=0.5)  # no features: the same floes
    for i in range(3):
        a = tile_floes(ice, 9, i, width=140.0, tiles=base)
        b = tile_floes(ice, 9, i, width=140.0, tiles=feat)
        assert np.array_equal(a.xy, b.xy) and a.lead == b.lead


def test_severe_seeds_whose_tiles_did_not_pack_now_reset_and_draw():
    """Seeds 3, 22, 24 failed at reset and seed 28's tile 4 on the way (the packer):
    each tile that does not pack is drawn again with less ice (sim.ice.tiles.REDRAWS)."""
    env = gym.make(iceship_env.NAVIGATION_ENV_ID, preset="severe")
    for seed in (3, 22, 24):
        env.reset(seed=seed)
    env.reset(seed=28)
    inflow = env.unwrapped.sim._inflow
    t = tile_floes(inflow.scenario, inflow.seed, 4)
    assert t.xy.shape[0] > 0
    env.close()
