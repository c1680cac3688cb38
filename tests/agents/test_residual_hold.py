"""A held residual decision (agents.residual ``hold``): the training wrapper, evaluation."""

import importlib.util
import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401
from agents.residual import (
    HOLD_STEPS_KEY,
    MAX_RESIDUAL_HOLD,
    PolicyInput,
    ResidualAction,
    check_hold,
    wrap_env,
)
from agents.tasks import NAVIGATION_ENV
from agents.train import TrainConfig, check_config


def _nav(steps: int = 20) -> gym.Env:
    return gym.make(NAVIGATION_ENV, preset="calm", max_episode_steps=steps)


def _decisions(n: int) -> list[np.ndarray]:
    rng = np.random.default_rng(5)
    return [rng.uniform(-1.0, 1.0, 1).astype(np.float32) for _ in range(n)]


@pytest.mark.parametrize("hold", [1, 3])
def test_held_wrapper_is_the_env_driven_by_the_held_input(hold):
    """K env steps per decision; rewards and reward terms summed; the same commands as the
    evaluation input asked every K-th observation; the episode's end cuts a decision short."""
    steps, base = 20, "straight-speed"
    wrapped = ResidualAction(_nav(steps), base, 0.25, hold)
    raw = _nav(steps)
    pin = PolicyInput(raw, base, 0.25, 1, hold)
    acts = _decisions(steps)
    wrapped.reset(seed=7)
    o, _ = raw.reset(seed=7)
    pin.reset()
    k, held, done, n_env = 0, None, False, 0
    while not done:
        o_w, r_w, term_w, trunc_w, info_w = wrapped.step(acts[k])
        r_sum, terms, n = 0.0, {}, 0
        while True:
            pin.observe(o)
            if pin.due():
                held = acts[k]
            o, r, term, trunc, info = raw.step(pin.command(held))
            r_sum, n = r_sum + float(r), n + 1
            for name, v in info["reward_terms"].items():
                terms[name] = terms.get(name, 0.0) + float(v)
            if term or trunc or n == hold:
                break
        assert r_w == r_sum  # the same commands, summed in the same order
        assert (term_w, trunc_w) == (term, trunc)
        for key in o:  # the decision's last observation, the base's last command added
            np.testing.assert_array_equal(o_w[key], o[key])
        if hold > 1:
            assert info_w[HOLD_STEPS_KEY] == n
            assert info_w["reward_terms"] == terms
        k, n_env, done = k + 1, n_env + n, term or trunc
    assert n_env == steps and k == -(-steps // hold)  # the last decision cut short at 20


def test_hold_is_checked_and_needs_a_residual():
    assert check_hold(1, None) == 1
    assert check_hold(MAX_RESIDUAL_HOLD, "straight-speed") == MAX_RESIDUAL_HOLD
    for bad in (0, MAX_RESIDUAL_HOLD + 1, 2.0, True):
        with pytest.raises(ValueError, match="residual_hold must be an integer in"):
            check_hold(bad, "straight-speed")
    with pytest.raises(ValueError, match="residual_hold needs a residual"):
        wrap_env(_nav(3), residual_hold=2)
    with pytest.raises(ValueError, match="residual_hold needs a residual"):
        check_config(TrainConfig(env_id=NAVIGATION_ENV, residual_hold=2))
    cfg = TrainConfig(env_id=NAVIGATION_ENV, residual="straight-speed", residual_hold=4)
    check_config(cfg)
    assert cfg.wrap_kwargs()["residual_hold"] == cfg.wrap_kwargs(training=False)["residual_hold"]
    assert wrap_env(_nav(3), **cfg.wrap_kwargs()).hold == 4


def test_cli_refuses_a_hold_without_a_residual(tmp_path, capsys):
    from agents.cli import main

    rc = main(["train", "--env", NAVIGATION_ENV, "--residual-hold", "3", "--out",
               str(tmp_path / "n")])  # fmt: skip
    assert rc == 2 and "--residual-hold does nothing without --residual" in capsys.readouterr().err
    too_long = str(MAX_RESIDUAL_HOLD + 1)
    rc = main(["train", "--env", NAVIGATION_ENV, "--residual", "straight-speed",
               "--residual-hold", too_long, "--out", str(tmp_path / "m")])  # fmt: skip
    assert rc == 2 and "--residual-hold" in capsys.readouterr().err  # its bound, the CLI's


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("stable_baselines3") is None, reason="needs SB3")
def test_train_and_evaluate_with_a_hold(tmp_path):
    """Validation steps the env in held decisions; SB3Agent replays the same episode."""
    from agents.cli import main
    from agents.evaluate import make_agent
    from agents.navigation_task import run_navigation_episode
    from agents.train import load_evaluations

    out = tmp_path / "run"
    hp = {"n_steps": 16, "batch_size": 16, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}}
    assert main(["train", "--env", NAVIGATION_ENV, "--residual", "straight-speed",
                 "--residual-scale", "0.25", "--residual-hold", "4", "--algo", "ppo",
                 "--timesteps", "32", "--max-episode-steps", "18", "--preset", "calm",
                 "--eval-freq", "32", "--eval-episodes", "1", "--checkpoint-freq", "32",
                 "--hyperparams", json.dumps(hp), "--out", str(out),
                 "--no-progress-bar"]) == 0  # fmt: skip
    saved = json.loads((out / "config.json").read_text())
    assert saved["residual_hold"] == 4
    ev = load_evaluations(out)
    assert ev["ep_lengths"].tolist() == [[18]]  # env steps: 4 + 4 + 4 + 4 + 2
    env = _nav(18)
    agent = make_agent(str(out / "checkpoints" / "ppo_32_steps.zip"), env)
    assert agent.describe()["residual_hold"] == 4
    m = run_navigation_episode(env, agent, saved["validation_seeds"][0])["metrics"]
    # the same commands; the return summed per step here, per decision there
    assert m["episode_return"] == pytest.approx(ev["results"][-1][0], rel=1e-12, abs=1e-12)
