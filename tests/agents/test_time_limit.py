"""The time limit as termination (agents.time_limit) and its training option."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from agents.time_limit import TIME_LIMIT_KEY, TimeLimitAsTermination
from agents.train import TrainConfig


class _Counter(gym.Env):
    """Counts steps; terminates by itself at step ``end`` (None: never)."""

    observation_space = spaces.Box(0.0, 1e6, (1,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, end: int | None = None) -> None:
        self.end = end
        self.n = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.n = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.n += 1
        done = self.end is not None and self.n >= self.end
        return np.full(1, self.n, np.float32), float(self.n), done, False, {"n": self.n}


def _run(env: gym.Env) -> list[tuple[float, bool, bool, dict]]:
    env.reset(seed=0)
    out = []
    while True:
        _, r, term, trunc, info = env.step(np.zeros(1, np.float32))
        out.append((r, term, trunc, info))
        if term or trunc:
            return out


def test_truncation_becomes_termination_rewards_unchanged() -> None:
    plain = _run(gym.wrappers.TimeLimit(_Counter(), 5))
    wrapped = _run(TimeLimitAsTermination(gym.wrappers.TimeLimit(_Counter(), 5)))
    assert [s[0] for s in plain] == [s[0] for s in wrapped] == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert plain[-1][1:3] == (False, True)
    assert wrapped[-1][1:3] == (True, False)
    assert wrapped[-1][3][TIME_LIMIT_KEY] is True
    assert all(TIME_LIMIT_KEY not in s[3] and s[1:3] == (False, False) for s in wrapped[:-1])
    assert all(type(s[1]) is bool and type(s[2]) is bool for s in wrapped)


def test_a_termination_of_the_env_itself_is_kept_and_not_marked() -> None:
    # the env ends at step 3, before the limit of 5; and at the limit's own step
    for end, limit in ((3, 5), (5, 5)):
        steps = _run(TimeLimitAsTermination(gym.wrappers.TimeLimit(_Counter(end), limit)))
        assert len(steps) == end
        assert steps[-1][1] is True
        assert TIME_LIMIT_KEY not in steps[-1][3]


def test_training_envs_take_it_validation_envs_do_not() -> None:
    cfg = TrainConfig(env_id="PackIceNavigation-v0", time_limit_terminal=True)
    assert cfg.wrap_kwargs()["time_limit_terminal"] is True
    assert cfg.wrap_kwargs(training=False)["time_limit_terminal"] is False
    assert TrainConfig().wrap_kwargs()["time_limit_terminal"] is False


def test_the_factory_wraps_training_envs_and_the_validation_callback_does_not(tmp_path) -> None:
    pytest.importorskip("stable_baselines3")
    from agents.train import make_env_fn, validation_callback

    cfg = TrainConfig(time_limit_terminal=True, max_episode_steps=3, eval_episodes=1,
                      out=str(tmp_path))  # fmt: skip
    env = make_env_fn(cfg.make_kwargs(), cfg.wrap_kwargs(), cfg.env_id)()
    assert isinstance(env, TimeLimitAsTermination)
    env.reset(seed=0)
    steps = [env.step(np.zeros(env.action_space.shape, np.float32)) for _ in range(3)]
    assert [s[2:4] for s in steps] == [(False, False), (False, False), (True, False)]
    assert steps[-1][4][TIME_LIMIT_KEY] is True
    env.close()
    plain = make_env_fn(cfg.make_kwargs(), TrainConfig().wrap_kwargs(), cfg.env_id)()
    assert not isinstance(plain, TimeLimitAsTermination)
    plain.close()
    (tmp_path / "eval").mkdir()
    cb = validation_callback(cfg, None, tmp_path, 100, 0.0)
    assert cb.envs and not any(isinstance(e, TimeLimitAsTermination) for e in cb.envs.values())
