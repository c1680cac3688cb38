"""PackIceTransit-v0: API, checkers, determinism, reward, observation, map, pickling, end."""

import math

import env_checks as ec
import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_same
from env_checks import random_steps as _steps
from gymnasium.utils import seeding

import iceship_env
from iceship_env import observation as obs_mod
from iceship_env.ice_map import IceMapParams, ice_map
from iceship_env.transit import (
    TRANSIT_OBS_FIELDS,
    TRANSIT_REWARD_TERMS,
    PackIceTransitEnv,
    TransitRecord,
)
from iceship_env.transit_presets import TRANSIT_COMMANDS, TRANSIT_PRESETS
from sim.step.world_step import LOAD_SLICES

#: A small transit: a 240 m x 130 m window, open pack of 10 m floes, a 4 x 4 map.
SMALL = ec.small_window((240.0, 130.0), 0.3, commanded_speed_range=(2.0, 3.0))
N_STATE = len(TRANSIT_OBS_FIELDS)


@pytest.fixture
def small():
    return dict(SMALL)


def test_registration_make_and_spaces(small):
    iceship_env.register_envs()  # idempotent
    assert gym.spec("PackIceTransit-v0").max_episode_steps == 600
    for env_id in ("PackIceTransit-v0", "iceship_env:PackIceTransit-v0"):
        env = gym.make(env_id, **small)
        u = env.unwrapped
        assert isinstance(u, PackIceTransitEnv) and u.dt == 1.0
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        space = env.observation_space
        assert isinstance(space, gym.spaces.Dict) and list(space) == ["ice_map", "state"]
        assert space["state"].shape == (N_STATE,) and space["ice_map"].shape == (2, 4, 4)
        obs, info = env.reset(seed=1)
        assert space.contains(obs)
        assert set(info["conditions"]) >= {*iceship_env.CONDITION_KEYS, "commanded_speed",
                                           "commanded_course"}  # fmt: skip
        assert u.sim.scenario.vessel.mooring.kind == "none"
        assert u.sim.scenario.domain.ice_inflow == "fresh"
        assert u.sim.scenario.domain.window == "follow"
        env.close()
    default = PackIceTransitEnv()
    assert default.preset == "moderate" and default.domain == (400.0, 140.0)
    assert default.observation_space["ice_map"].shape == (2, 8, 8)
    assert default.hull_params.length == 100.0


def test_gymnasium_check_env(small):
    ec.check_gymnasium("PackIceTransit-v0", small)


def test_sb3_check_env(small):
    said, others = ec.sb3_warnings(PackIceTransitEnv(**small))
    assert others == []
    assert any(m.startswith(ec.SB3_IMAGE_WARNINGS[0]) for m in said)  # the filter is needed


def test_same_seed_same_episode_bitwise(small):
    envs = [PackIceTransitEnv(**small), PackIceTransitEnv(**small)]
    first = [e.reset(seed=7) for e in envs]
    assert_same(first[0][0], first[1][0], "obs")
    assert_same(first[0][1], first[1][1])
    r0, r1 = _steps(envs[0], 40), _steps(envs[1], 40)
    assert len(r0) == 40
    ec.assert_same_steps(r0, r1)
    other = PackIceTransitEnv(**small)
    o, _ = other.reset(seed=8)
    assert not np.array_equal(o["ice_map"], first[0][0]["ice_map"])  # the seed matters


def test_the_window_s_quiet_updates_in_the_kernel_change_nothing(monkeypatch):
    """The default transit (400 m x 140 m, moderate) with every window update in Python."""
    from sim.step import window_run

    out, last_update = [], []
    for enabled in (False, True):
        monkeypatch.setattr(window_run, "ENABLED", enabled)
        env = PackIceTransitEnv()
        out.append((env.reset(seed=5), _steps(env, 30)))
        last_update.append(env.sim._inflow_done)
    (f0, r0), (f1, r1) = out
    assert_same(f0[0], f1[0], "obs")
    for a, b in zip(r0, r1, strict=True):
        assert_same(a[0], b[0], "obs")
        assert a[1:4] == b[1:4]
        assert_same(a[4], b[4])
    assert last_update[0] == last_update[1] == 30 * 50 - 5  # the one at 1500 is the next step's


def test_reward_is_the_sum_of_its_terms(small):
    env = PackIceTransitEnv(**small)
    env.reset(seed=3)
    for _, reward, term, trunc, info in _steps(env, 5):
        terms = info["reward_terms"]
        assert tuple(terms) == TRANSIT_REWARD_TERMS
        total = 0.0
        for v in terms.values():
            total += v
        assert reward == total and type(reward) is float
        assert -1.0 <= terms["course"] <= 0.0 and -1.0 <= terms["speed"] <= 0.0
        assert terms["energy"] < 0.0 and terms["alive"] == 1.0 and terms["termination"] == 0.0
        assert terms["ice_load"] == pytest.approx(-0.1 * info["ice_force_h_peak"] / 1e6)
        assert term is False and trunc is False
    w = PackIceTransitEnv(reward_weights={"energy": 0.0, "alive": 0.5}, **small)
    w.reset(seed=3)
    info = w.step(np.ones(2, np.float32))[4]
    assert info["reward_terms"]["energy"] == 0.0 and info["reward_terms"]["alive"] == 0.5
    with pytest.raises(ValueError, match="unknown reward weight"):
        PackIceTransitEnv(reward_weights={"position": 1.0}, **small)


def test_actions_clipped_nan_refused(small):
    env = PackIceTransitEnv(**small)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0], np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, np.float32))
    info = env.step(np.array([3.0, -7.0], np.float32))[4]
    np.testing.assert_array_equal(info["propulsion_command"], [1.0, -1.0])


def test_options_fix_the_command(small):
    env = PackIceTransitEnv(**small)
    opts = {"commanded_speed": 2.2, "commanded_course": 0.15, "concentration": 0.25}
    _, info = env.reset(seed=5, options=opts)
    for k, v in opts.items():
        assert info["conditions"][k] == v
    assert env.sim.vessel_state().eta[2] == pytest.approx(0.15)  # the bow on the course
    assert info["heading_error"] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(seed=5, options={"wind": 3.0})
    with pytest.raises(ValueError, match="commanded_course"):
        env.reset(seed=5, options={"commanded_course": 2.0})
    with pytest.raises(ValueError, match="commanded_speed"):
        env.reset(seed=5, options={"commanded_speed": 0.0})


def test_the_draw_follows_the_seed_and_the_preset():
    for name, cmd in TRANSIT_COMMANDS.items():
        env = PackIceTransitEnv(preset=name)
        ice = TRANSIT_PRESETS[name]
        for s in range(6):
            env._np_random, _ = seeding.np_random(s)
            c = env._draw_conditions({})
            assert cmd.speed_range[0] <= c.commanded_speed <= cmd.speed_range[1]
            assert cmd.course_range[0] <= c.commanded_course <= cmd.course_range[1]
            lo, hi = ice.concentration_range
            assert lo <= c.concentration <= hi
            assert ice.current_speed_range[0] <= c.current_speed <= ice.current_speed_range[1]
            env._np_random, _ = seeding.np_random(s)
            again = env._draw_conditions({"commanded_speed": 1.0})  # options do not shift
            assert again.commanded_course == c.commanded_course
            assert again.concentration == c.concentration
    assert PackIceTransitEnv(preset="severe").floe_distribution is not None


def _ship(x, y, psi):
    c, s = np.cos(psi), np.sin(psi)
    return c * x + s * y, -s * x + c * y


def test_every_state_entry_is_its_physical_quantity(small):
    env = PackIceTransitEnv(return_load_history=True, **small)
    _, info0 = env.reset(seed=4)
    start = env.sim.vessel_state().eta[:2].copy()
    chi = info0["conditions"]["commanded_course"]
    u_cmd = info0["conditions"]["commanded_speed"]
    for a in ([1.0, 0.5], [0.8, -1.0], [0.6, 0.2]):
        obs, _, _, _, info = env.step(np.array(a, np.float32))
        st = env.sim.vessel_state()
        eta, nu = st.eta, st.nu
        rows = info["load_history"]
        head = rows[:, LOAD_SLICES["eta"]][:, 2]
        f, m = rows[:, LOAD_SLICES["force"]], rows[:, LOAD_SLICES["moment"]]
        fs = np.column_stack([*_ship(f[:, 0], f[:, 1], head), f[:, 2]])
        vx, vy = (math.cos(eta[2]) * nu[0] - math.sin(eta[2]) * nu[1],
                  math.sin(eta[2]) * nu[0] + math.cos(eta[2]) * nu[1])  # fmt: skip
        course = math.atan2(vy + 0.05 * math.sin(eta[2]), vx + 0.05 * math.cos(eta[2]))
        wrap = obs_mod.wrap_angle
        d = eta[:2] - start
        pp = env.propulsion_params
        phys = {
            "u": nu[0], "v": nu[1], "r": nu[2],
            "course_err": wrap(course - chi), "heading_err": wrap(eta[2] - chi),
            "speed_err": vx * math.cos(chi) + vy * math.sin(chi) - u_cmd, "speed_cmd": u_cmd,
            "cross_track": -d[0] * math.sin(chi) + d[1] * math.cos(chi),
            "ice_mz_mean": m[:, 2].mean(), "ice_mz_peak": np.abs(m[:, 2]).max(),
            "prop_rate": st.propeller, "rudder_angle": st.rudder,
            "prop_thrust": st.propeller_thrust, "rudder_fy": st.rudder_force[1],
            "prop_cmd": a[0], "rudder_cmd": a[1],
        }  # fmt: skip
        for k, axis in enumerate("xyz"):
            phys[f"ice_f{axis}_mean"] = fs[:, k].mean()
            phys[f"ice_f{axis}_peak"] = np.abs(fs[:, k]).max()
        assert set(phys) == {f.name for f in env.obs_fields}
        for f in env.obs_fields:
            scale = env.scales[f.scale]
            want = np.clip(phys[f.name] / scale, f.low, f.high) * scale
            got = float(obs["state"][obs_mod.index_of(f.name, env.obs_fields)]) * scale
            assert got == pytest.approx(want, rel=1e-6, abs=1e-6 * scale), f.name
    assert env.scales["max_rudder"] == pytest.approx(math.radians(35.0))
    bollard = pp.bollard_pull / (1 - pp.thrust_deduction)
    assert env.scales["bollard_thrust"] == pytest.approx(bollard)


def test_the_map_is_the_ice_about_the_ship(small):
    env = PackIceTransitEnv(**small)
    obs, _ = env.reset(seed=2)
    for _ in range(3):
        obs = env.step(np.array([1.0, 0.0], np.float32))[0]
    s = env.sim
    eta = s.vessel_state().eta
    dom = s.scenario.domain
    want = ice_map(env.transit.ice_map, s.positions[:, :2], 0.5 * s.floe_diameters,
                   s.floe_thicknesses, eta[:2], eta[2], period=(dom.length, dom.width))  # fmt: skip
    np.testing.assert_array_equal(obs["ice_map"], want)
    assert obs["ice_map"][0].mean() == pytest.approx(0.3, abs=0.15)  # the field's 0.3
    covered = obs["ice_map"][0] > 0.05
    np.testing.assert_allclose(obs["ice_map"][1][covered], 0.4 / 2.0, rtol=1e-6)
    assert isinstance(env.last_step, TransitRecord)


def test_the_ship_gets_under_way_and_keeps_meeting_ice(small):
    env = PackIceTransitEnv(**dict(small, commanded_course_range=0.0))
    _, info = env.reset(seed=0)
    x0 = info["eta"][0]
    energy, hits = 0.0, 0
    for _ in range(60):
        _, _, term, _, info = env.step(np.array([1.0, 0.0], np.float32))
        energy += info["energy"]
        hits += info["ice_force_h_peak"] > 0
        assert not term
    assert info["speed"] > 1.0 and info["along_track"] > 40.0
    assert info["eta"][0] - x0 == pytest.approx(info["along_track"], rel=1e-9)
    assert energy > 0 and info["power"] > 0 and hits > 10
    assert info["propeller"] == pytest.approx(1.0) and info["propeller_thrust"] > 0


def test_off_track_terminates(small):
    env = PackIceTransitEnv(terminate_cross_track=10.0, **small)
    env.reset(seed=1, options={"commanded_course": 0.0})
    for _ in range(200):
        _, _, term, trunc, info = env.step(np.array([1.0, 1.0], np.float32))  # hard to port
        assert trunc is False
        if term:
            break
    assert term is True and info["termination_reason"] == "off_track"
    # the rudder to port turns the ship to port (its first kick is to starboard)
    assert info["cross_track"] > 10.0 and info["heading_error"] > 0.3
    assert info["reward_terms"]["termination"] == -100.0


def test_no_step_after_a_simulation_failure(small):
    env = PackIceTransitEnv(**small)
    env.reset(seed=0)
    env.sim._floes.vel[0, 0] = np.nan
    _, _, terminated, _, info = env.step(np.zeros(2))
    assert terminated and info["termination_reason"] == "sim_error" and "sim_error" in info
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    assert not env.step(np.zeros(2))[2]


def test_pickle_round_trip_continues_identically(small):
    env, clone = ec.pickled_clone_steps_the_same("PackIceTransit-v0", small)
    o1, i1 = env.reset()
    o2, i2 = clone.reset()
    assert_same(o1, o2, "obs")
    assert_same(i1, i2)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec(small, mode):
    ec.check_make_vec("PackIceTransit-v0", small, mode, N_STATE, (2, 4, 4))


@pytest.mark.parametrize("kind", ["dummy", "subproc"])
def test_sb3_vec_envs(small, kind):
    ec.check_sb3_vec_env("PackIceTransit-v0", small, N_STATE, kind)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"preset": "stormy"}, "preset"),
        ({"commanded_speed_range": (0.0, 2.0)}, "commanded_speed_range"),
        ({"commanded_course_range": (-1.2, 1.2)}, "commanded_course_range"),
        ({"ice_map": IceMapParams(x_max=250.0)}, "ice_map"),
        ({"ice_map": "big"}, "ice_map"),
        ({"terminate_cross_track": -1.0}, "terminate_cross_track"),
        ({"course_tolerance": 0.0}, "course_tolerance"),
        ({"domain": (400.0, 60.0)}, "domain"),  # too narrow for the 100 m ship to turn
        ({"window": "fixed"}, "window"),
    ],
)
def test_bad_settings_are_refused_at_make(kw, name):
    with pytest.raises(ValueError, match=name):
        PackIceTransitEnv(**kw)


def test_the_layout_is_documented():
    table = obs_mod.observation_table(fields=TRANSIT_OBS_FIELDS)
    assert ec.documented_layout("transit.md") == table


def test_the_window_in_x_and_y_holds_any_course(small):
    """``window="follow_xy"``: no course limit; at 60 deg the ship keeps meeting fresh ice."""
    env = PackIceTransitEnv(window="follow_xy", **dict(small, commanded_course_range=(-1.2, 1.2)))
    _, info = env.reset(seed=0, options={"commanded_course": math.radians(60.0)})
    dom = env.sim.scenario.domain
    assert dom.window == "follow_xy" and env.transit.window == "follow_xy"
    hits = 0
    for _ in range(40):
        _, _, term, _, info = env.step(np.array([1.0, 0.0], np.float32))
        hits += info["ice_force_h_peak"] > 0
        assert not term
    assert info["along_track"] > 10.0 and hits > 5  # from rest
    w = env.sim.ice_window
    # the window centred on the ship in x and y
    eta = info["eta"]
    assert w["start"] == pytest.approx(eta[0] - 0.5 * dom.length)
    assert w["start_y"] == pytest.approx(eta[1] - 0.5 * dom.width)
    assert w["inserted"] > env.sim.n_floes
