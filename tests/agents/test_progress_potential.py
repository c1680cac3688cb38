"""The progress term as a potential (agents.progress_potential) and its training option."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401  (registers the envs)
from agents.progress_potential import ENV_REWARD_KEY, ProgressPotential
from agents.residual import wrap_env
from agents.time_limit import TimeLimitAsTermination
from agents.train import TrainConfig

NAV = "PackIceNavigation-v0"


def _nav(steps: int) -> gym.Env:
    return gym.make(NAV, preset="calm", max_episode_steps=steps)


def _episode(env: gym.Env, seed: int) -> tuple[list[float], list[dict], bool, bool]:
    env.reset(seed=seed)
    rewards, infos = [], []
    while True:
        a = np.array([0.6, 0.1], np.float32)
        _, r, term, trunc, info = env.step(a)
        rewards.append(float(r))
        infos.append(info)
        if term or trunc:
            return rewards, infos, term, trunc


def test_shaped_rewards_drop_the_progress_and_telescope_to_a_constant() -> None:
    """r' = r - progress; at a termination also -w d_T / s: sum r' = R - w d_0 / s."""
    plain, shaped = _nav(12), ProgressPotential(TimeLimitAsTermination(_nav(12)))
    d0 = plain.reset(seed=4)[1]["goal_distance"]
    r_env, i_env, *_ = _episode(plain, 4)
    r_sh, i_sh, term, trunc = _episode(shaped, 4)
    assert term and not trunc  # the time limit is terminal here
    w = plain.unwrapped.reward_weights["progress"] / plain.unwrapped.reward_scales["progress_scale"]
    assert shaped.per_metre == w == pytest.approx(0.1)
    assert [i[ENV_REWARD_KEY] for i in i_sh] == r_env  # the env's reward kept, bit for bit
    for k, (r, r0, info) in enumerate(zip(r_sh, r_env, i_env, strict=True)):
        want = r0 - info["reward_terms"]["progress"]
        if k == len(r_sh) - 1:
            want -= w * info["goal_distance"]
        assert r == pytest.approx(want, abs=1e-12)
    assert sum(i["reward_terms"]["progress"] for i in i_env) > 1e-3  # the ship got under way
    assert sum(r_sh) == pytest.approx(sum(r_env) - w * d0, abs=1e-9)


def test_a_truncation_is_not_charged() -> None:
    """Bootstrapped at the limit (not terminal): sum r' = R - Phi(x_0) + Phi(x_T)."""
    plain, shaped = _nav(8), ProgressPotential(_nav(8))
    d0 = plain.reset(seed=2)[1]["goal_distance"]
    r_env, i_env, *_ = _episode(plain, 2)
    r_sh, _, term, trunc = _episode(shaped, 2)
    assert trunc and not term
    dt = i_env[-1]["goal_distance"]
    assert sum(r_sh) == pytest.approx(sum(r_env) - 0.1 * (d0 - dt), abs=1e-9)


def test_it_needs_a_navigation_env() -> None:
    with pytest.raises(ValueError, match="progress_potential needs a navigation env"):
        ProgressPotential(gym.make("PackIceTransit-v0", max_episode_steps=3))
    with pytest.raises(ValueError, match="progress_potential applies to PackIceNavigation-v0"):
        wrap_env(gym.make("PackIceTransit-v0", max_episode_steps=3), progress_potential=True)


def test_training_envs_take_it_validation_envs_do_not() -> None:
    cfg = TrainConfig(env_id=NAV, progress_potential=True)
    assert cfg.wrap_kwargs()["progress_potential"] is True
    assert cfg.wrap_kwargs(training=False)["progress_potential"] is False
    env = wrap_env(_nav(3), **cfg.wrap_kwargs())
    assert isinstance(env, ProgressPotential)
    both = wrap_env(_nav(3), time_limit_terminal=True, progress_potential=True)
    assert isinstance(both, ProgressPotential) and isinstance(both.env, TimeLimitAsTermination)


def test_cli_refuses_it_off_the_navigation(tmp_path, capsys) -> None:
    from agents.cli import main

    rc = main(["train", "--env", "PackIceTransit-v0", "--progress-potential", "--out",
               str(tmp_path / "t")])  # fmt: skip
    err = capsys.readouterr().err
    assert rc == 2 and "--progress-potential applies to PackIceNavigation-v0" in err
    rc = main(["train", "--backend", "rllib", "--env", NAV, "--progress-potential", "--out",
               str(tmp_path / "r")])  # fmt: skip
    assert rc == 2 and "--progress-potential need --backend sb3" in capsys.readouterr().err
