"""The navigation's contact metrics: floes hit and the impulse of single collisions."""

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401
from agents.navigation import make_policy
from agents.navigation_task import ContactTally, run_navigation_episode


def _step(ids, imp):
    return {"floe_ids": np.array(ids, np.int64), "impulse": np.array(imp, float).reshape(-1, 3)}


def test_a_collision_runs_over_the_steps_a_floe_stays_on_the_hull():
    t = ContactTally()
    assert t.metrics() == {
        "floes_hit": 0, "max_contact_impulse_kNs": 0.0, "mean_contact_impulse_kNs": 0.0
    }  # fmt: skip
    t.add(_step([1, 2], [[3e3, 4e3, 9e9], [1e3, 0.0, 0.0]]))
    t.add(_step([2], [[2e3, 0.0, 0.0]]))
    t.add(_step([], []))
    t.add(_step([1], [[0.0, 1e3, 0.0]]))
    m = t.metrics()
    # floe 1: 5 kN s (horizontal), then a second collision of 1 kN s; floe 2: 1 + 2 kN s
    assert m["floes_hit"] == 2
    assert m["max_contact_impulse_kNs"] == pytest.approx(5.0)
    assert m["mean_contact_impulse_kNs"] == pytest.approx((5.0 + 3.0 + 1.0) / 3)


class _Ids(gym.Wrapper):
    """Keeps the ids of the floes each step's info names."""

    def __init__(self, env):
        super().__init__(env)
        self.ids: set[int] = set()

    def step(self, action):
        out = super().step(action)
        self.ids |= set(out[4]["hull_contacts"]["floe_ids"].tolist())
        return out


def test_a_floe_that_touches_the_hull_is_in_floes_hit():
    env = _Ids(gym.make("PackIceNavigation-v0", preset="severe", max_episode_steps=40))
    res = run_navigation_episode(env, make_policy("straight", env), seed=2)
    m = res["metrics"]
    assert len(env.ids) > 0 and m["floes_hit"] == len(env.ids)
    assert 0.0 < m["mean_contact_impulse_kNs"] <= m["max_contact_impulse_kNs"]
