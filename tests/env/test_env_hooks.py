"""The env as a base: hooks of step and reset, the observation layout, the config, the record."""

import dataclasses
import math
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env as gym_check_env

from iceship_env import PackIceShipEnv
from iceship_env import observation as obs_mod
from iceship_env.config import EnvConfig
from iceship_env.env import checked_action
from iceship_env.observation import ObsField, index_of
from iceship_env.record import StepRecord
from iceship_env.vessel_io import ship_limits
from sim.step.world_step import LOAD_SLICES


class SurgeSwayTask(PackIceShipEnv):
    """A second task: surge and sway only, no drift, its own observation, reward and end."""

    OBS_FIELDS = (
        ObsField("pos_err_x", "error, ship x", "m", "watch_circle", quantity="pos_err", index=0),
        ObsField("pos_err_y", "error, ship y", "m", "watch_circle", quantity="pos_err", index=1),
        ObsField("u", "surge velocity", "m/s", "velocity_scale", quantity="nu", index=0),
        ObsField("v", "sway velocity", "m/s", "velocity_scale", quantity="nu", index=1),
        ObsField("cmd_surge", "surge command", "-", "1", -1.0, 1.0, quantity="command", index=0),
        ObsField("cmd_sway", "sway command", "-", "1", -1.0, 1.0, quantity="command", index=1),
    )
    RADIUS = 0.3  # [m]

    def _action_space(self):
        return spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)

    def _apply_action(self, action):
        a = checked_action(action, 2)
        self.ship.command(np.array([a[0], a[1], 0.0]))

    def _draw_conditions(self, options):
        return dataclasses.replace(super()._draw_conditions(options), current_speed=0.0)

    def _termination_reason(self, rec):
        return "left_the_spot" if rec.offset > self.RADIUS else None

    def _reward_terms(self, rec, terminated):
        return {
            "distance": -rec.offset / self.RADIUS,
            "effort": -0.1 * float(np.sum(rec.command * rec.command)),
            "end": -5.0 if terminated else 0.0,
        }


@pytest.fixture
def task_kwargs(small_kwargs):
    return dict(small_kwargs, mooring="dp")


def test_a_subclass_task_changes_spaces_reward_and_termination(task_kwargs):
    env = SurgeSwayTask(**task_kwargs)
    assert env.action_space.shape == (2,) and env.observation_space.shape == (6,)
    obs, info = env.reset(seed=0)
    assert info["conditions"]["current_speed"] == 0.0 and np.all(env.sim.current == 0.0)
    assert obs.shape == (6,) and env.observation_space.contains(obs)
    for _ in range(40):
        obs, reward, term, trunc, info = env.step(np.array([1.0, 0.5], np.float32))
        assert tuple(info["reward_terms"]) == ("distance", "effort", "end")
        assert reward == sum(info["reward_terms"].values()) and type(reward) is float
        np.testing.assert_array_equal(info["command"], [1.0, 0.5, 0.0])
        assert obs[index_of("cmd_surge", env.obs_fields)] == 1.0
        if term:
            break
    assert term is True and trunc is False and info["termination_reason"] == "left_the_spot"
    assert info["offset"] > SurgeSwayTask.RADIUS and info["reward_terms"]["end"] == -5.0
    assert info["eta"][0] < env.sim.scenario.domain.length / 2  # surged ahead: bow to -x


def test_the_subclass_task_passes_the_checkers(task_kwargs):
    if "SurgeSwayTask-v0" not in gym.registry:
        gym.register("SurgeSwayTask-v0", entry_point=SurgeSwayTask, max_episode_steps=20)
    env = gym.make(
        "SurgeSwayTask-v0", render_mode="rgb_array", render_size=(160, 96), **task_kwargs
    ).unwrapped
    assert type(env) is SurgeSwayTask
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env, skip_render_check=False)
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(SurgeSwayTask(**task_kwargs), warn=True)


def _ship(x, y, psi):
    """Ship-frame components of world x, y at heading psi (arrays or scalars)."""
    c, s = np.cos(psi), np.sin(psi)
    return c * x + s * y, -s * x + c * y


def _physical(env, rows):
    """Every default observation entry's physical value, computed apart from the env."""
    st = env.sim.vessel_state()
    eta, nu = st.eta, st.nu
    psi = eta[2]
    head = rows[:, LOAD_SLICES["eta"]][:, 2]
    f, m = rows[:, LOAD_SLICES["force"]], rows[:, LOAD_SLICES["moment"]]
    fs = np.column_stack([*_ship(f[:, 0], f[:, 1], head), f[:, 2]])
    s = env.sim
    dom = s.scenario.domain
    d = s.positions[:, :2] - eta[:2]
    d -= np.round(d / [dom.length, dom.width]) * [dom.length, dom.width]
    near = np.hypot(d[:, 0], d[:, 1]) <= env._radar.radius
    ice_v = s.velocities[near, :2].mean(axis=0) if near.any() else s.current
    ship_v = np.array([math.cos(psi) * nu[0] - math.sin(psi) * nu[1],
                       math.sin(psi) * nu[0] + math.cos(psi) * nu[1]])  # fmt: skip
    sec = env._radar.sector_of(np.column_stack(_ship(d[near, 0], d[near, 1], psi)))
    area = np.bincount(sec, minlength=env.radar_sectors) * env._radar.floe_area
    v = {
        "heading_err": (psi - st.station[2] + math.pi) % (2 * math.pi) - math.pi,
        "u": nu[0], "v": nu[1], "r": nu[2],
        "ice_mz_mean": m[:, 2].mean(),
        "ice_mz_peak": np.abs(m[:, 2]).max(),
        "tension_max": rows[:, LOAD_SLICES["max_tension"]].max(),
    }  # fmt: skip
    err = _ship(*st.offset_vector, psi)
    drift = _ship(*(ice_v - ship_v), psi)
    for k, axis in enumerate("xy"):
        v[f"pos_err_{axis}"], v[f"drift_rel_{axis}"] = err[k], drift[k]
    for k, axis in enumerate("xyz"):
        v[f"ice_f{axis}_mean"] = fs[:, k].mean()
        v[f"ice_f{axis}_peak"] = np.abs(fs[:, k]).max()
    for k, name in enumerate(("surge", "sway", "yaw")):
        v[f"thrust_{name}"] = st.thrust[k]
    for k in range(env.radar_sectors):
        v[f"radar_{k}"] = min(area[k] / env._radar.open_area[k], 1.0)
    return v


@pytest.mark.parametrize("sectors", [8, 5])
def test_every_observation_entry_is_its_physical_quantity(small_kwargs, sectors):
    env = PackIceShipEnv(return_load_history=True, radar_sectors=sectors, **small_kwargs)
    env.reset(seed=3)
    assert len(env.obs_fields) == 20 + sectors == env.observation_space.shape[0]
    for a in ([0.9, -0.6, 0.4], [-1.0, 1.0, -1.0]):
        obs, _, _, _, info = env.step(np.array(a, np.float32))
        phys = _physical(env, info["load_history"])
        assert set(phys) == {f.name for f in env.obs_fields}
        for f in env.obs_fields:
            scale = env.scales[f.scale]
            want = np.clip(phys[f.name] / scale, f.low, f.high) * scale
            got = float(obs[index_of(f.name, env.obs_fields)]) * scale
            assert got == pytest.approx(want, rel=1e-6, abs=1e-6 * scale), f.name
    assert np.any(obs[index_of("radar_0", env.obs_fields) :] > 0)  # ice seen


def test_the_layout_documents_itself():
    md = (Path(__file__).resolve().parents[2] / "docs" / "env.md").read_text()
    block = re.search(r"^\| index \| name .*?(?=\n(?!\|))", md, re.S | re.M).group(0)
    assert block == obs_mod.observation_table(fields=PackIceShipEnv.OBS_FIELDS)
    defaults = obs_mod.scale_table(*ship_limits(None))
    table = obs_mod.text_table(PackIceShipEnv.OBS_FIELDS, defaults)
    doc_lines = [x.strip() for x in PackIceShipEnv.__doc__.splitlines()]
    i = doc_lines.index(table.splitlines()[0])
    assert doc_lines[i : i + len(PackIceShipEnv.OBS_FIELDS) + 1] == table.splitlines()
    assert "{observation_table}" not in PackIceShipEnv.__doc__


def test_a_layout_is_read_by_name_not_by_position(small_kwargs):
    class Reordered(PackIceShipEnv):
        OBS_FIELDS = tuple(reversed(obs_mod.OBS_FIELDS))

    base, rev = PackIceShipEnv(**small_kwargs), Reordered(**small_kwargs)
    o1, _ = base.reset(seed=1)
    o2, _ = rev.reset(seed=1)
    for _ in range(2):
        a = np.array([0.5, -0.5, 0.2], np.float32)
        o1, o2 = base.step(a)[0], rev.step(a)[0]
    np.testing.assert_array_equal(o1, o2[::-1])
    assert [f.name for f in rev.obs_fields] == [f.name for f in reversed(base.obs_fields)]


def test_one_record_per_step_read_by_every_stage(small_kwargs):
    env = PackIceShipEnv(**small_kwargs)
    _, info = env.reset(seed=2)
    rec = env.last_step
    assert isinstance(rec, StepRecord) and rec.rows.shape[0] == 0 and rec.t == 0.0
    obs, reward, _, _, info = env.step(np.array([0.3, 0.2, -0.1], np.float32))
    rec = env.last_step
    assert rec.rows.shape[0] == env.substeps and rec.t == info["t"] == 1.0
    assert rec.offset == info["offset"] and rec.heading_error == info["heading_error"]
    np.testing.assert_array_equal(env._observation(rec), obs)
    assert env._reward_terms(rec, False) == info["reward_terms"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        rec.offset = 0.0
    info["eta"][0] = -1.0  # the info holds copies
    assert rec.eta[0] != -1.0


def test_the_config_is_frozen_and_built_apart_from_the_env(small_kwargs):
    env = PackIceShipEnv(**small_kwargs)
    cfg = env.config
    assert isinstance(cfg, EnvConfig) and cfg.dt == env.dt == 1.0 and env.substeps == 50
    assert env.domain == cfg.domain == (100.0, 60.0) and env.scenario_name == "random"
    assert env.watch_circle == cfg.watch_circle == 5.0 == env.terminate_radius
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.dem_dt = 0.01
    with pytest.raises(AttributeError):
        env.dem_dt = 0.01
    args = dict(
        scenario="random", mooring="spread", vessel=None, control_dt=1.0, dem_dt=None,
        radar_radius=40.0, radar_sectors=8, reward_weights=None, terminate_radius=None,
        return_load_history=False, render_mode=None, render_size=(800, 400), hull=None,
        preset=None, render_modes=("rgb_array", "human"),
    )  # fmt: skip
    assert EnvConfig.build(**args, **small_kwargs) == cfg
    with pytest.raises(ValueError, match="radar_sectors"):
        EnvConfig.build(**dict(args, radar_sectors=0))
