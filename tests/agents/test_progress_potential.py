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
    assert rc == 2 and "--goal-potential need --backend sb3" in capsys.readouterr().err
    rc = main(["train", "--env", NAV, "--goal-potential", "--out", str(tmp_path / "g")])
    err = capsys.readouterr().err
    assert rc == 2 and "--goal-potential does nothing without --progress-potential" in err


def test_the_goal_term_as_a_potential_charges_every_termination() -> None:
    """goal=True: Phi = w d / s + w_g off the terminal states: sum r' = R - w d_0 / s - w_g."""
    plain = _nav(12)
    shaped = ProgressPotential(TimeLimitAsTermination(_nav(12)), goal=True)
    d0 = plain.reset(seed=4)[1]["goal_distance"]
    r_env, i_env, *_ = _episode(plain, 4)
    r_sh, i_sh, term, _ = _episode(shaped, 4)
    assert term  # the time limit, terminal here: the goal not reached pays its weight
    w_g = plain.unwrapped.reward_weights["goal"]
    assert shaped.goal_weight == w_g == 100.0
    assert shaped.potential(0.0) == w_g
    assert [i[ENV_REWARD_KEY] for i in i_sh] == r_env
    assert r_sh[:-1] == pytest.approx(
        [r - i["reward_terms"]["progress"] for r, i in zip(r_env[:-1], i_env[:-1], strict=True)],
        abs=1e-12,
    )
    assert sum(r_sh) == pytest.approx(sum(r_env) - 0.1 * d0 - w_g, abs=1e-9)


def test_at_the_goal_line_the_goal_and_its_charge_cancel(monkeypatch) -> None:
    """A goal step (terminated, the goal paid): r' is its penalties less w d_T / s."""
    shaped = ProgressPotential(_nav(3), goal=True)
    shaped.reset(seed=1)
    terms = {"progress": 0.3, "ice_work": -0.4, "energy": -0.1, "hull_load": 0.0, "goal": 100.0}
    info = {"reward_terms": terms, "goal_distance": 2.0}
    r_env = sum(terms.values())
    monkeypatch.setattr(shaped.env, "step", lambda a: (None, r_env, True, False, info))
    _, r, term, trunc, out = shaped.step(np.zeros(2, np.float32))
    assert term and not trunc and out[ENV_REWARD_KEY] == r_env
    assert r == pytest.approx(-0.4 - 0.1 - 0.1 * 2.0, abs=1e-12)


def test_goal_potential_needs_the_progress_potential() -> None:
    with pytest.raises(ValueError, match="goal_potential needs progress_potential"):
        wrap_env(_nav(3), goal_potential=True)
    cfg = TrainConfig(env_id=NAV, progress_potential=True, goal_potential=True)
    assert cfg.wrap_kwargs()["goal_potential"] is True
    assert cfg.wrap_kwargs(training=False)["goal_potential"] is False
    env = wrap_env(_nav(3), **cfg.wrap_kwargs())
    assert isinstance(env, ProgressPotential) and env.goal_weight == 100.0
    assert ProgressPotential(_nav(3)).goal_weight == 0.0
