"""The time limit as the task's end: truncation reported as termination, for training.

A learner bootstraps the value of the last state of a truncated episode (SB3 does when
``truncated``): right when the time limit is only a cut of an endless task, wrong when the
limit belongs to the task (Pardo et al. 2018, "Time Limits in Reinforcement Learning",
ICML). The navigation is such a task: the goal line is to be reached within the episode's
time, and a policy that learns the ice work and the propulsion energy saved by slowing down
(the reward's penalties fall with the speed, its progress is fixed by the distance) sees no
cost in missing the goal at the limit if the truncated state is bootstrapped. With
:class:`TimeLimitAsTermination` the episode's end at the limit is terminal: its value is
zero, the goal's reward missed. The observation holds no clock (the ship's speed and the
distance left tell the policy whether it is on time), so the value near the limit is
partially observed.

Used by :func:`agents.residual.wrap_env` (``time_limit_terminal``) for training only:
evaluation and the benchmark run the env as registered.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym

#: The ``info`` key set on the step at which the time limit ended the episode.
TIME_LIMIT_KEY = "time_limit_reached"


class TimeLimitAsTermination(gym.Wrapper):
    """Report a truncation (the time limit) as a termination; rewards and observations as is.

    ``info[TIME_LIMIT_KEY]`` is True on the step at which the episode was truncated.
    """

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """One step of the env; ``truncated`` becomes ``terminated``."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if truncated and not terminated:
            info = dict(info)
            info[TIME_LIMIT_KEY] = True
            return obs, reward, True, False, info
        return obs, reward, bool(terminated), bool(truncated), info
