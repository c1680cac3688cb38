"""Residual RL and frame stacking: the wrappers, the evaluation agent, training and resuming."""

import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401
from agents.residual import (
    RESIDUAL_BASES,
    FrameStack,
    PolicyInput,
    ResidualAction,
    check_residual,
    wrap_env,
)
from agents.station_keeping import make_policy

SMALL = {"domain": (120.0, 80.0), "max_episode_steps": 12}


def _env():
    return gym.make("PackIceShip-v0", **SMALL)


def test_zero_residual_is_the_baseline_bitwise():
    base_env, res_env = _env(), ResidualAction(_env(), "baseline-pid-ff", 0.5)
    ctrl = make_policy("baseline-pid-ff", base_env)
    ctrl.reset()
    o1, _ = base_env.reset(seed=3)
    o2, _ = res_env.reset(seed=3)
    assert res_env.observation_space.shape == (o1.shape[0] + 3,)
    for _ in range(6):
        a = ctrl(o1)
        np.testing.assert_array_equal(o2[:-3], o1)
        np.testing.assert_array_equal(o2[-3:], a)  # the base command is appended
        o1, r1, *_ = base_env.step(a)
        o2, r2, _, _, info = res_env.step(np.zeros(3, np.float32))
        assert r1 == r2
        np.testing.assert_array_equal(info["command"], a)


def test_residual_command_is_clipped_sum():
    env = ResidualAction(_env(), "pid", 0.3)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(4):
        a = rng.uniform(-1.5, 1.5, 3).astype(np.float32)  # beyond the box: clipped first
        base = obs[-3:].copy()
        obs, *_, info = env.step(a)
        want = np.clip(base + np.float32(0.3) * np.clip(a, -1, 1), -1, 1)
        np.testing.assert_array_equal(info["command"], want)
        np.testing.assert_array_equal(info["base_action"], base)
        assert np.all(np.abs(info["command"]) <= 1.0)


def test_frame_stack_order_and_reset():
    env = FrameStack(_env(), 3)
    obs, _ = env.reset(seed=2)
    n = env.env.observation_space.shape[0]
    assert obs.shape == (3 * n,) and obs.dtype == np.float32
    np.testing.assert_array_equal(obs[:n], obs[2 * n :])  # the first observation repeated
    o_prev = obs[2 * n :].copy()
    obs2, *_ = env.step(np.zeros(3, np.float32))
    np.testing.assert_array_equal(obs2[n : 2 * n], o_prev)  # oldest first
    assert env.observation_space.contains(obs2)


def test_policy_input_rebuilds_what_training_saw():
    wrapped = wrap_env(_env(), residual="baseline-pid-ff", residual_scale=0.5, frame_stack=2)
    raw = _env()
    pin = PolicyInput(raw, "baseline-pid-ff", 0.5, 2)
    rng = np.random.default_rng(1)
    for seed in (5, 6):  # two episodes: the base controller and the history start afresh
        pin.reset()
        w_obs, _ = wrapped.reset(seed=seed)
        r_obs, _ = raw.reset(seed=seed)
        for _ in range(5):
            np.testing.assert_array_equal(pin.observe(r_obs), w_obs)
            a = rng.uniform(-1, 1, 3).astype(np.float32)
            cmd = pin.command(a)
            w_obs, *_, info = wrapped.step(a)
            np.testing.assert_array_equal(info["command"], cmd)
            r_obs, *_ = raw.step(cmd)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"base": "mpc", "scale": 0.5, "frame_stack": 1}, "residual"),
        ({"base": "baseline-pid-ff", "scale": 0.0, "frame_stack": 1}, "residual_scale"),
        ({"base": "baseline-pid-ff", "scale": 2.5, "frame_stack": 1}, "residual_scale"),
        ({"base": None, "scale": 0.5, "frame_stack": 0}, "frame_stack"),
        ({"base": None, "scale": 0.5, "frame_stack": True}, "frame_stack"),
    ],
)
def test_bad_settings_name_the_parameter(kw, match):
    with pytest.raises(ValueError, match=match):
        check_residual(**kw)


def test_cli_literal_matches():
    from agents.cli import RESIDUAL_BASES as CLI_BASES

    assert CLI_BASES == RESIDUAL_BASES


@pytest.fixture
def sb3():
    return pytest.importorskip("stable_baselines3")


def _cfg(out, **kw):
    from agents.train import TrainConfig

    base = dict(
        algo="ppo",
        timesteps=64,
        n_envs=1,
        seed=0,
        out=str(out),
        max_episode_steps=8,
        env_kwargs={"domain": (120.0, 80.0)},
        residual="baseline-pid-ff",
        frame_stack=2,
        eval_freq=32,
        eval_episodes=2,
        checkpoint_freq=32,
        progress_bar=False,
        tensorboard=False,
        hyperparams={"n_steps": 32, "batch_size": 16, "n_epochs": 1,
                     "policy_kwargs": {"net_arch": [8, 8]}},
    )  # fmt: skip
    base.update(kw)
    return TrainConfig(**base)


def test_train_resume_and_evaluate_residual(tmp_path, sb3):
    from agents.evaluate import EvalConfig, SB3Agent, evaluate, make_agent
    from agents.train import latest_checkpoint, learning_curves, load_evaluations, resume, train
    from iceship_env.seeds import validation_seeds

    out = tmp_path / "run"
    res = train(_cfg(out, checkpoint_freq=48))
    assert res["validation_seeds"] == validation_seeds("moderate", 2)
    ck = latest_checkpoint(out)
    assert ck["steps"] == 48 and ck["vecnormalize"] is not None
    ev1 = load_evaluations(out)
    assert ev1["timesteps"].tolist() == [32, 64] and ev1["results"].shape == (2, 2)
    # from the checkpoint at 48: the validation at 64 of the abandoned stretch is dropped,
    # and the resumed run validates at the same multiples of eval_freq as an unbroken one
    res2 = resume(out, timesteps=128, progress_bar=False)
    assert res2["steps_done"] >= 128
    assert [s["from_steps"] for s in res2["segments"]] == [0, 48]
    ev = load_evaluations(out)
    assert ev["timesteps"].tolist() == [32, 64, 96, 128]
    assert np.all(np.diff(ev["wall_s"]) > 0)  # wall time accumulates across the segments
    assert list((out / "monitor" / "from_48").glob("*.monitor.csv"))
    # the checkpoint at 96 is the policy and statistics that were validated at 96: the
    # evaluation agent reproduces that validation return bit for bit
    ck96 = out / "checkpoints" / "ppo_96_steps.zip"
    env8 = gym.make("PackIceShip-v0", domain=(120.0, 80.0), max_episode_steps=8)
    from agents.evaluate import run_episode

    ret = run_episode(env8, make_agent(str(ck96), env8), res2["validation_seeds"][0])
    assert ret["metrics"]["episode_return"] == ev["results"][2][0]
    saved = json.loads((out / "config.json").read_text())
    assert saved["residual"] == "baseline-pid-ff" and saved["frame_stack"] == 2
    # a checkpoint loads with its own statistics and the composed input
    env = _env()
    agent = make_agent(str(latest_checkpoint(out)["model"]), env)
    assert isinstance(agent, SB3Agent) and agent.vecnorm is not None
    assert agent.input_size(env) == (env.observation_space.shape[0] + 3) * 2
    r = evaluate(str(out / "model.zip"), EvalConfig(episodes=1, max_steps=4,
                 env_kwargs={"domain": (120.0, 80.0)}), quiet=True)  # fmt: skip
    assert r["episodes"][0]["length_s"] == 4.0 and r["controller"]["residual"] == "baseline-pid-ff"
    c = learning_curves([out, out])
    assert c["timesteps"].tolist() == [32, 64, 96, 128] and np.all(c["sd"] == 0)
    np.testing.assert_allclose(c["mean"], ev["results"].mean(1))
    with pytest.raises(ValueError, match="timesteps"):
        resume(out, timesteps=100)
    with pytest.raises(ValueError, match="resume can change only"):
        resume(out, timesteps=400, seed=3)


def test_validation_episodes_are_fixed(tmp_path, sb3):
    """Two evaluations of one policy give the same returns: the episodes do not change."""
    import time

    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.train import make_env_fn, validation_callback

    cfg = _cfg(tmp_path, residual=None, frame_stack=1)
    (tmp_path / "eval").mkdir()
    (tmp_path / "best").mkdir()
    venv = VecNormalize(make_vec_env(make_env_fn(cfg.make_kwargs(), cfg.wrap_kwargs()), seed=0))
    model = sb3.PPO("MlpPolicy", venv, n_steps=32, batch_size=16, seed=0, device="cpu",
                    policy_kwargs={"net_arch": [8, 8]})  # fmt: skip
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(None, []))
    venv.training = False
    cb = validation_callback(cfg, venv, tmp_path, eval_freq=1, t0=time.perf_counter())
    cb.init_callback(model)
    first, second = cb.evaluate(), cb.evaluate()
    d = np.load(tmp_path / "eval" / "evaluations.npz")
    np.testing.assert_array_equal(d["results"][0], d["results"][1])
    assert first == second
    assert d["results"][0][0] != d["results"][0][1]  # two seeds: two different episodes
    assert (tmp_path / "best" / "best_model.zip").exists()
    assert json.loads((tmp_path / "best" / "best.json").read_text())["mean_return"] == first


def test_training_seed_rule_enforced(tmp_path):
    from agents.train import check_config
    from iceship_env.seeds import TRAINING_SEED_BOUND

    with pytest.raises(ValueError, match="seed"):
        check_config(_cfg(tmp_path, seed=TRAINING_SEED_BOUND - 1, n_envs=2))
    with pytest.raises(ValueError, match="frame_stack"):
        check_config(_cfg(tmp_path, frame_stack=0))
