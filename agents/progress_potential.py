"""The navigation's progress term as a potential, for training: the same returns, less noise.

The navigation's reward pays ``progress`` each step, ``w (d_t - d_(t+1)) / s`` (``d`` the
goal distance [m], ``w`` the term's weight, ``s`` the progress scale [m]): the difference
of the potential ``Phi(x) = w d(x) / s``. Potential-based shaping (Ng, Harada and Russell
1999, "Policy invariance under reward transformations", ICML) adds
``gamma Phi(x') - Phi(x)`` to every reward and leaves the optimal policies unchanged when
``Phi`` is 0 at a terminal state. With ``gamma = 1`` it cancels the progress term on every
step, and at a termination it charges the progress still to be made, ``-Phi(x_T)``:

    r'_t = r_t - progress_t - [terminated] w d_T / s,    sum r' = R - w d_0 / s,

so an episode's shaped return is its return less a constant of its start state: every
policy's ranking is kept (at the goal line ``d_T`` is the offset left from the goal point,
a few metres). A truncation (not terminal) is bootstrapped by the learner and takes no
charge: the potential telescopes into the value.

Why: the progress sums to the same ~100 on every passage that reaches the goal, whatever
the speed, but arrives at ~U/10 a step, so a slower minute shows its loss now and its
repayment only through the value of the distance left. A truncated advantage (GAE, lambda
< 1) sees the first more than the second and favours speed by the progress lost against
the penalties saved (docs/navigation.md). Without the term on every step, the rewards are
the penalties alone and a slower passage's saving is seen where it is made.

**The goal term too** (``goal=True``). The goal pays ``w_g`` on the step that reaches the
goal line: a large reward at the end of a passage that a learner's value must carry back
over the whole passage, decision by decision. Until it has, a state nearer the goal looks
better than it is, and so does a faster decision (it lands nearer), against the slower
passage the penalties favour. As a potential, ``Phi(x) = w d(x) / s + w_g`` on every state
that is not terminal (0 at a terminal one), so a termination is also charged ``w_g``:

    r'_t = r_t - progress_t - [terminated] (w d_T / s + w_g),
    sum r' = R - w d_0 / s - w_g [the episode terminated],

a constant again when every training episode ends by a termination (the goal, leaving the
channel, stuck, the hull load, or the time limit with
:class:`agents.time_limit.TimeLimitAsTermination`). At the goal the reward is then the
penalties alone, and an episode that fails pays ``w_g`` for the goal it did not reach.

Used by :func:`agents.residual.wrap_env` (``progress_potential``, ``goal_potential``), for
training only,
outermost (after :class:`agents.time_limit.TimeLimitAsTermination`, whose terminal time
limit it charges); validation, evaluation and the benchmark score the env's reward.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym

#: The ``info`` key of the env's reward, kept on every shaped step.
ENV_REWARD_KEY = "env_reward"
#: The navigation's reward term the potential replaces, and the info key of the distance.
PROGRESS_TERM = "progress"
#: The reward term paid at the goal line (its weight is the potential's constant part).
GOAL_TERM = "goal"
GOAL_DISTANCE_KEY = "goal_distance"


class ProgressPotential(gym.Wrapper):
    """The progress term (and the goal term) replaced by its potential (module notes); ``gamma`` 1.

    ``info[ENV_REWARD_KEY]`` holds the env's reward of the step.

    Args:
        env: a navigation env (its ``info["reward_terms"]["progress"]`` and
            ``info["goal_distance"]``, and the weight and scale of the term), wrapped or not.
        goal: also the goal term: ``Phi`` holds its weight on every state that is not
            terminal, so that a termination is charged it.
    """

    def __init__(self, env: gym.Env, goal: bool = False) -> None:
        super().__init__(env)
        base = env.unwrapped
        weights = getattr(base, "reward_weights", None)
        scales = getattr(base, "reward_scales", None)
        if weights is None or scales is None or PROGRESS_TERM not in weights:
            raise ValueError(
                f"progress_potential needs a navigation env (a {PROGRESS_TERM!r} reward term "
                f"and its scale), got {type(base).__name__}"
            )
        #: w / s: the potential per metre of goal distance [1/m].
        self.per_metre = float(weights[PROGRESS_TERM]) / float(scales["progress_scale"])
        #: w_g, the potential's constant part [-] (0 without the goal term).
        self.goal_weight = float(weights[GOAL_TERM]) if goal else 0.0

    def potential(self, goal_distance: float) -> float:
        """Phi = w d / s (+ w_g with the goal term) [-] for the goal distance ``d`` [m]."""
        return self.per_metre * float(goal_distance) + self.goal_weight

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """One env step; the reward less the progress term, less Phi(x_T) at a termination."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        info = dict(info)
        info[ENV_REWARD_KEY] = float(reward)
        shaped = float(reward) - float(info["reward_terms"][PROGRESS_TERM])
        if terminated:
            shaped -= self.potential(info[GOAL_DISTANCE_KEY])
        return obs, shaped, bool(terminated), bool(truncated), info
