"""record_episode: one history row a step, the reset's and the last step's info, frames."""

import numpy as np

from agents.episode_loop import record_episode


class _Counter:
    """A 5-step env whose step k gives reward k and info t = k; render gives the step count."""

    dt = 2.0

    def __init__(self):
        self.k = 0
        self.unwrapped = self

    def reset(self, seed, options):
        self.k = 0
        return 0.0, {"seed": seed, "options": options}

    def step(self, action):
        self.k += 1
        done = self.k == 5
        info = {"t": float(self.k), "a": float(action)}
        if done:
            info["termination_reason"] = "end"
        return float(self.k), float(self.k), done, False, info

    def render(self):
        return self.k


class _Policy:
    def __init__(self):
        self.resets = 0

    def reset(self):
        self.resets += 1

    def __call__(self, obs):
        return 10.0 * obs


def test_a_recorded_episode_holds_its_rows_infos_and_frames():
    calls = []
    policy = _Policy()
    run = record_episode(
        _Counter(), policy, 3, {"x": 1.0}, 2, lambda: calls.append(1), ("t", "a", "r"),
        lambda info, r: {"t": info["t"], "a": info["a"], "r": r},
    )  # fmt: skip
    assert policy.resets == 1 and len(calls) == 5
    assert run.reset_info == {"seed": 3, "options": {"x": 1.0}}
    np.testing.assert_array_equal(run.history["t"], [1, 2, 3, 4, 5])
    np.testing.assert_array_equal(run.history["a"], [0, 10, 20, 30, 40])  # the previous obs
    assert list(run.history) == ["t", "a", "r"] and run.history["r"].dtype == np.float64
    assert run.ret == 15.0 and run.terminated and run.reason == "end" and run.dt == 2.0
    assert run.frames == [0, 2, 4]  # the reset's, then every 2 steps
    quiet = record_episode(_Counter(), policy, 0, None, 0, None, ("t",), lambda i, r: {"t": 1})
    assert quiet.frames == [] and quiet.reset_info["options"] == {}
