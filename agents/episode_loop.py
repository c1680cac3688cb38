"""The control loop of one recorded episode, shared by the tasks' episode runners.

:func:`record_episode` resets the env with a seed, steps it with a policy to the end and
keeps one row of floats per control step (the task chooses the row); the runners of
:mod:`agents.tasks` (transit) and :mod:`agents.navigation_task` turn the record into their
metrics.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class RecordedEpisode:
    """One episode as :func:`record_episode` ran it.

    Attributes:
        history: per control step, the row's keys: (n_steps,) arrays.
        reset_info: the info of the reset.
        info: the info of the last step.
        ret: the return (the sum of the rewards).
        terminated: it ended by termination (not the time limit).
        dt: the control step [s].
        frames: ``env.render()`` at the reset and every ``frame_every`` steps (empty for 0).
    """

    history: dict[str, np.ndarray]
    reset_info: dict[str, Any]
    info: dict[str, Any]
    ret: float
    terminated: bool
    dt: float
    frames: list[Any]

    @property
    def reason(self) -> str | None:
        """The termination reason, or None."""
        return self.info.get("termination_reason")


def record_episode(
    env: Any,
    policy: Callable[[Any], np.ndarray],
    seed: int,
    options: dict[str, float] | None,
    frame_every: int,
    on_step: Callable[[], None] | None,
    keys: Sequence[str],
    row: Callable[[dict[str, Any], float], dict[str, Any]],
) -> RecordedEpisode:
    """One seeded episode of ``policy`` in ``env``, one row a control step.

    Args:
        env: the env.
        policy: ``policy(obs) -> action``; its ``reset()`` is called first if it has one.
        seed: the reset seed.
        options: reset options.
        frame_every: if > 0, ``env.render()`` every this many steps.
        on_step: called after every control step.
        keys: the history's keys, in order.
        row: ``row(info, reward)``: the step's values under ``keys`` (floats).
    """
    if hasattr(policy, "reset"):
        policy.reset()
    obs, reset_info = env.reset(seed=int(seed), options=dict(options or {}))
    dt = float(env.unwrapped.dt)
    hist: dict[str, list[float]] = {k: [] for k in keys}
    frames = [env.render()] if frame_every > 0 else []
    ret, term, trunc = 0.0, False, False
    while not (term or trunc):
        obs, r, term, trunc, info = env.step(policy(obs))
        ret += float(r)
        for k, v in row(info, r).items():
            hist[k].append(float(v))
        if on_step is not None:
            on_step()
        if frame_every > 0 and len(hist[keys[0]]) % frame_every == 0:
            frames.append(env.render())
    h = {k: np.asarray(v, dtype=float) for k, v in hist.items()}
    return RecordedEpisode(h, reset_info, info, ret, bool(term), dt, frames)
