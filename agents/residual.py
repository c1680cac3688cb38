"""Residual RL on a classical controller, and frame stacking, for training and evaluation.

Residual policy learning (Silver et al. 2018, "Residual Policy Learning", arXiv:1812.06298;
Johannink et al. 2019, "Residual Reinforcement Learning for Robot Control", ICRA): the
command sent to the thrusters is

    a = clip(a_base(o) + beta * pi(o'), -1, 1)

with ``a_base`` a classical controller of the env (:data:`RESIDUAL_BASES_BY_ENV`: the
station keepers of :mod:`agents.station_keeping`, the transit's course keeper, the
navigation's ``straight`` and ``planner``; stateful: reset at an episode's start and run
once on every observation), ``beta`` the residual scale and ``pi`` the learnt policy, over
the env's actions (3 thrusts, or propeller and rudder). ``pi`` sees ``o'``: the env's
observation with the base command ``a_base(o)`` added, so that it can tell where the base
saturates: appended to a ``Box`` vector, or under the key ``"base_action"`` (a ``Box(-1, 1,
(n_act,))`` entry) of a ``Dict`` observation. With ``pi = 0`` the agent is the base
controller: learning starts from its performance.

A residual can move a keeper's setpoints instead of its command (:data:`SETPOINT_BASES`,
:class:`SetpointComposer`): on ``straight-setpoint`` the policy's two actions set the speed
and the course the navigation's course keeper holds,

    U_d = U_0 max(0, 1 + beta pi_0(o')),    chi_d = beta chi_max pi_1(o')

(U_0 the preset's speed, chi_max = :data:`COURSE_SPAN` from the channel axis), and the
keeper's PI and LOS loops track them. A command residual on a PI speed loop is undone by its
integrator (a held cut in propeller lowers the speed, the error winds the integral up and the
base command rises to restore it), so a slower passage needs an ever larger residual; a
setpoint residual says "hold 0.8 U_0" with one constant action. The policy sees the last
command sent under ``"base_action"`` (zeros at an episode's start) and U_0 under
``"nominal_speed"`` (the presets' U_0 differ, and the action is a fraction of it).
``straight-speed`` moves the speed alone (one action, ``U_d`` as above, the course on the
channel's axis): with ``beta`` 0.25 its setpoint spans 0.75-1.25 U_0, whose slowest passage
still reaches the goal line within the time limit in moderate and severe
(docs/navigation.md: the course keeper at 0.75 U_0 took 933 and 1381 s of the 1500 s).

A decision can be held (``hold`` K > 1): the policy acts every K env steps and its residual
stays for the K steps in between, while the base controller runs on every observation; the
training wrapper steps the env K times per action and returns the sum of the rewards (and
of ``info["reward_terms"]``), the evaluation input asks the policy every K-th observation.
A ship answers a change of its speed setpoint over tens of seconds, so a 1 s decision rate
spreads the effect of one action thinly over many; with K steps a decision, the passage is
K times fewer decisions to assign credit over (the action repeat of Mnih et al. 2015,
"Human-level control through deep reinforcement learning", Nature).

Frame stacking (``PackIceShip-v0`` only, a flat ``Box`` observation): ``o'' = [o'_(t-K+1),
..., o'_t]`` (oldest first; at an episode's start the first observation repeated), for a
policy that needs history to anticipate.

The same composition (:class:`ResidualComposer`, :class:`FrameHistory`) serves the training
wrappers (:class:`ResidualAction`, :class:`FrameStack`) and the evaluation agent
(:class:`agents.evaluate.SB3Agent`), so that a trained policy acts on exactly what it saw.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np

from .tasks import SHIP_ENV  # the flat-Box env, the only one that takes a frame stack

#: Controllers a residual can be trained on in ``PackIceShip-v0``: the PID with ice-load
#: feedforward (the base of the shipped residual policy) and the plain PID.
RESIDUAL_BASES = ("baseline-pid-ff", "pid")
#: The bases of a residual per env (``agents.tasks.ENV_IDS``): each a classical agent of it.
RESIDUAL_BASES_BY_ENV: dict[str, tuple[str, ...]] = {
    SHIP_ENV: RESIDUAL_BASES,
    "PackIceTransit-v0": ("course-keeper",),
    "PackIceNavigation-v0": ("straight", "planner", "straight-setpoint", "straight-speed"),
}
#: Bases whose setpoints the residual moves (:class:`SetpointComposer`): name -> the agent.
SETPOINT_BASES = {"straight-setpoint": "straight", "straight-speed": "straight"}
#: The setpoints each of :data:`SETPOINT_BASES` moves, in the policy's action order.
SETPOINT_ACTIONS: dict[str, tuple[str, ...]] = {
    "straight-setpoint": ("speed", "course"),
    "straight-speed": ("speed",),
}
#: chi_max: the course setpoint's span per unit of ``beta pi_1`` [rad] (30 deg).
COURSE_SPAN = float(np.pi / 6.0)
#: Every base of any env (the CLI's ``--residual`` choices), in the table's order.
ALL_RESIDUAL_BASES = tuple(dict.fromkeys(b for v in RESIDUAL_BASES_BY_ENV.values() for b in v))
#: The env whose progress term a training run can take as a potential (:func:`wrap_env`).
POTENTIAL_ENV = "PackIceNavigation-v0"
#: The key of the base command in a ``Dict`` observation.
BASE_ACTION_KEY = "base_action"
#: The key of a setpoint base's nominal speed U_0 [m/s] in a ``Dict`` observation.
NOMINAL_SPEED_KEY = "nominal_speed"
#: The nominal speed entry's upper bound [m/s].
NOMINAL_SPEED_MAX = 10.0
#: Default residual scale beta [-] (of the normalised command).
DEFAULT_RESIDUAL_SCALE = 0.5
#: The largest residual hold [env steps] (a policy decision at least every 10 min).
MAX_RESIDUAL_HOLD = 600
#: The ``info`` key of the env steps a held decision took (:class:`ResidualAction`).
HOLD_STEPS_KEY = "env_steps"


def check_hold(hold: int, residual: str | None) -> int:
    """The residual hold [env steps], checked: in [1, :data:`MAX_RESIDUAL_HOLD`].

    Above 1 only with a residual (``residual``: its base, or None).
    """
    ok = not isinstance(hold, bool) and isinstance(hold, (int, np.integer))
    if not ok or not 1 <= int(hold) <= MAX_RESIDUAL_HOLD:
        raise ValueError(
            f"residual_hold must be an integer in [1, {MAX_RESIDUAL_HOLD}], got {hold!r}"
        )
    if int(hold) > 1 and residual is None:
        raise ValueError(f"residual_hold needs a residual, got {hold} without one")
    return int(hold)


def check_residual(
    base: str | None, scale: float, frame_stack: int, env_id: str = SHIP_ENV
) -> None:
    """Check the residual and frame-stack settings for the env ``env_id``.

    Raises:
        ValueError: naming the setting and its valid range (the env's bases).
    """
    bases = RESIDUAL_BASES_BY_ENV.get(env_id)
    if bases is None:
        raise ValueError(f"env must be one of {tuple(RESIDUAL_BASES_BY_ENV)}, got {env_id!r}")
    if base is not None and base not in bases:
        raise ValueError(f"residual for {env_id} must be one of {bases} or None, got {base!r}")
    if not (isinstance(scale, (int, float)) and 0.0 < float(scale) <= 2.0):
        raise ValueError(f"residual_scale must be in (0, 2], got {scale!r}")
    if (
        isinstance(frame_stack, bool)
        or not isinstance(frame_stack, int)
        or not (1 <= frame_stack <= 64)
    ):
        raise ValueError(f"frame_stack must be an integer in [1, 64], got {frame_stack!r}")
    if frame_stack != 1 and env_id != SHIP_ENV:
        raise ValueError(
            f"frame_stack applies to {SHIP_ENV} only (a flat Box observation), not {env_id}: "
            f"got {frame_stack}"
        )


def env_id_of(env: Any) -> str:
    """The Gymnasium id of an env's task (wrapped or not; :func:`agents.tasks.task_of_env`)."""
    from .tasks import task_of_env

    return task_of_env(env).env_id


def policy_space(space: gym.Space, n_act: int) -> gym.Space:
    """The residual policy's observation space: the env's ``space`` with the base command.

    Args:
        space: the env's observation space (a ``Box`` vector or a ``Dict``).
        n_act: the env's actions (the base command's length).

    Returns:
        A ``Box`` (n + n_act,) (the base command appended, bounds [-1, 1]), or the ``Dict``
        with a ``"base_action"`` entry ``Box(-1, 1, (n_act,))``.
    """
    one = np.ones(n_act)
    if isinstance(space, gym.spaces.Dict):
        if BASE_ACTION_KEY in space.spaces:
            raise ValueError(f"the observation already has a {BASE_ACTION_KEY!r} entry")
        return gym.spaces.Dict({**space.spaces, BASE_ACTION_KEY: _box(-one, one)})
    return _box(np.concatenate([space.low, -one]), np.concatenate([space.high, one]))


class ResidualComposer:
    """The base controller and the residual sum ``clip(a_base + beta * a, -1, 1)``.

    Args:
        base: the base controller's name (one of the env's :data:`RESIDUAL_BASES_BY_ENV`).
        env: the env the controller is designed for (its scales, control step, ship).
        scale: the residual scale beta [-].
    """

    def __init__(self, base: str, env: Any, scale: float = DEFAULT_RESIDUAL_SCALE) -> None:
        from .tasks import task

        env_id = env_id_of(env)
        check_residual(base, scale, 1, env_id)
        self.base_name = base
        self.scale = float(scale)
        self.base = task(env_id).make_policy(base, env)
        self.n_act = int(np.prod(env.action_space.shape))
        self.n_policy = self.n_act  # the policy's actions: one per command entry
        self.base_action = np.zeros(self.n_act, dtype=np.float32)

    def policy_space(self, space: gym.Space) -> gym.Space:
        """The policy's observation space: the env's ``space`` with the base command."""
        return policy_space(space, self.n_act)

    def reset(self) -> None:
        """Clear the base controller's state (at an episode's start)."""
        self.base.reset()

    def observe(self, obs: Any) -> Any:
        """Run the base on ``obs``; the policy's input :func:`policy_space`.

        A ``Box`` observation gives ``[obs, a_base]`` (n + n_act,) float32; a ``Dict`` the
        same dict with ``"base_action"`` (n_act,) float32 added.
        """
        self.base_action = np.asarray(self.base(obs), dtype=np.float32).reshape(self.n_act)
        if isinstance(obs, dict):
            return {**obs, BASE_ACTION_KEY: self.base_action.copy()}
        return np.concatenate([np.asarray(obs, dtype=np.float32), self.base_action])

    def command(self, residual: np.ndarray) -> np.ndarray:
        """The command (n_act,) float32 in [-1, 1] for the residual ``residual`` (n_act,)."""
        r = np.clip(np.asarray(residual, dtype=np.float32).reshape(self.n_act), -1.0, 1.0)
        return np.clip(self.base_action + np.float32(self.scale) * r, -1.0, 1.0)


class SetpointComposer:
    """A residual on a course keeper's speed and course setpoints (module notes).

    The same interface as :class:`ResidualComposer`: :meth:`observe` then :meth:`command`
    once a step; the keeper runs once a step, in :meth:`command`, on the setpoints the
    residual gives. The policy's actions are :data:`SETPOINT_ACTIONS` of the base
    (:attr:`n_policy`); a setpoint the base does not move stays at the keeper's own (the
    preset's speed, the channel's axis).

    Args:
        base: a name of :data:`SETPOINT_BASES`.
        env: the env (a navigation env; its keeper, speed and scales).
        scale: the residual scale beta [-].
    """

    def __init__(self, base: str, env: Any, scale: float = DEFAULT_RESIDUAL_SCALE) -> None:
        from .tasks import task

        env_id = env_id_of(env)
        check_residual(base, scale, 1, env_id)
        if base not in SETPOINT_BASES:
            raise ValueError(f"base must be one of {tuple(SETPOINT_BASES)}, got {base!r}")
        self.base_name = base
        self.scale = float(scale)
        self.base = task(env_id).make_policy(SETPOINT_BASES[base], env)
        self.speed0 = float(self.base.nav.speed)
        self.names = SETPOINT_ACTIONS[base]
        self.n_act = int(np.prod(env.action_space.shape))
        self.n_policy = len(self.names)
        self.base_action = np.zeros(self.n_act, dtype=np.float32)
        self._obs: Any = None

    def reset(self) -> None:
        """Clear the keeper's state and the last command (at an episode's start)."""
        self.base.reset()
        self.base_action = np.zeros(self.n_act, dtype=np.float32)
        self._obs = None

    def policy_space(self, space: gym.Space) -> gym.Space:
        """The policy's observation space: ``space`` (a ``Dict``) with the last command and U_0.

        ``"nominal_speed"`` ``Box(0, 10, (1,))``: U_0 [m/s], the speed a zero residual holds,
        which the policy's speed action scales (the presets' U_0 differ: 2.0, 1.5, 1.0 m/s).
        """
        if not isinstance(space, gym.spaces.Dict):
            raise ValueError(
                f"a setpoint base needs a Dict observation, got {type(space).__name__}"
            )
        sp = policy_space(space, self.n_act)
        one = np.ones(1)
        return gym.spaces.Dict(
            {**sp.spaces, NOMINAL_SPEED_KEY: _box(0.0 * one, NOMINAL_SPEED_MAX * one)}
        )

    def observe(self, obs: Any) -> Any:
        """Keep ``obs`` for the next command; the policy's input (:meth:`policy_space`)."""
        self._obs = obs
        u0 = np.full(1, self.speed0, dtype=np.float32)
        return {**obs, BASE_ACTION_KEY: self.base_action.copy(), NOMINAL_SPEED_KEY: u0}

    def setpoints(self, residual: np.ndarray) -> tuple[float, float]:
        """(U_d [m/s], chi_d [rad]) for the residual (n_policy,) (clipped to [-1, 1])."""
        r = np.clip(np.asarray(residual, dtype=np.float64).reshape(self.n_policy), -1.0, 1.0)
        a = dict(zip(self.names, (float(x) for x in r), strict=True))
        speed = self.speed0 * max(0.0, 1.0 + self.scale * a.get("speed", 0.0))
        return speed, self.scale * COURSE_SPAN * a.get("course", 0.0)

    def command(self, residual: np.ndarray) -> np.ndarray:
        """The keeper's command (n_act,) float32 holding the residual's setpoints."""
        if self._obs is None:
            raise RuntimeError("command() before observe(): reset the env and observe first")
        speed, course = self.setpoints(residual)
        self.base_action = np.asarray(
            self.base.steer(self._obs, course, speed), dtype=np.float32
        ).reshape(self.n_act)
        return self.base_action.copy()


def make_composer(
    base: str, env: Any, scale: float = DEFAULT_RESIDUAL_SCALE
) -> ResidualComposer | SetpointComposer:
    """The composer of a residual on ``base``: on its setpoints or on its command."""
    if base in SETPOINT_BASES:
        return SetpointComposer(base, env, scale)
    return ResidualComposer(base, env, scale)


class FrameHistory:
    """The last ``k`` observations, concatenated oldest first.

    Args:
        k: frames [-] (1: the observation itself).
    """

    def __init__(self, k: int) -> None:
        check_residual(None, 1.0, k)
        self.k = int(k)
        self._frames: deque[np.ndarray] = deque(maxlen=self.k)

    def reset(self, obs: np.ndarray) -> np.ndarray:
        """Start an episode: the first observation ``k`` times; the stacked (k n,) float32."""
        self._frames.clear()
        for _ in range(self.k):
            self._frames.append(np.asarray(obs, dtype=np.float32))
        return self.stacked()

    def push(self, obs: np.ndarray) -> np.ndarray:
        """Add an observation; the stacked (k n,) float32."""
        self._frames.append(np.asarray(obs, dtype=np.float32))
        return self.stacked()

    def stacked(self) -> np.ndarray:
        """The concatenated frames (k n,) float32, oldest first."""
        return np.concatenate(list(self._frames))  # float32 frames: float32


def _box(low: np.ndarray, high: np.ndarray) -> gym.spaces.Box:
    return gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)


class ResidualAction(gym.Wrapper):
    """Train a residual on a base controller: see the module docstring.

    The observation is ``[o, a_base(o)]`` (n + n_act,), or the ``Dict`` with
    ``"base_action"`` (:func:`policy_space`); the action the residual in [-1, 1]^n_act;
    ``info["base_action"]`` and ``info["command"]`` give what the base asked and what was
    sent (on a setpoint base, :class:`SetpointComposer`: the last command and this one).
    Rewards, termination and the env's info are the env's.

    Args:
        env: an env of :data:`RESIDUAL_BASES_BY_ENV` (``gym.make``).
        base: the base controller (one of the env's :data:`RESIDUAL_BASES_BY_ENV`).
        scale: the residual scale beta [-].
    """

    def __init__(
        self,
        env: gym.Env,
        base: str = "baseline-pid-ff",
        scale: float = DEFAULT_RESIDUAL_SCALE,
        hold: int = 1,
    ) -> None:
        super().__init__(env)
        self.composer = make_composer(base, env, scale)
        self.hold = check_hold(hold, base)
        self.observation_space = self.composer.policy_space(env.observation_space)
        n = self.composer.n_policy
        self.action_space = gym.spaces.Box(-1.0, 1.0, (n,), dtype=np.float32)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        """Reset the env and the base controller."""
        obs, info = self.env.reset(**kwargs)
        self.composer.reset()
        return self.composer.observe(obs), info

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Send ``clip(a_base + beta * action, -1, 1)`` (on a setpoint base: its command).

        With ``hold`` K > 1 the action acts for K env steps (fewer if the episode ends): the
        reward and ``info["reward_terms"]`` are their sums, ``info[HOLD_STEPS_KEY]`` their
        number, the rest of ``info`` (``base_action`` and ``command`` of the first) the last
        step's.
        """
        base = self.composer.base_action.copy()
        cmd = self.composer.command(action)
        obs, r, term, trunc, info = self.env.step(cmd)
        info = dict(info)
        info["base_action"] = base
        info["command"] = cmd
        if self.hold == 1:
            return self.composer.observe(obs), r, term, trunc, info
        total, steps = float(r), 1
        terms = dict(info.get("reward_terms") or {})
        while steps < self.hold and not (term or trunc):
            self.composer.observe(obs)
            obs, r, term, trunc, nxt = self.env.step(self.composer.command(action))
            total, steps = total + float(r), steps + 1
            for k, v in (nxt.get("reward_terms") or {}).items():
                terms[k] = terms.get(k, 0.0) + float(v)
            info = {**nxt, "base_action": base, "command": cmd}
        if terms:
            info["reward_terms"] = terms
        info[HOLD_STEPS_KEY] = steps
        return self.composer.observe(obs), total, term, trunc, info


class FrameStack(gym.ObservationWrapper):
    """The last ``k`` observations concatenated, oldest first (a flat float32 Box).

    Args:
        env: the env.
        k: frames [-].
    """

    def __init__(self, env: gym.Env, k: int) -> None:
        super().__init__(env)
        self.history = FrameHistory(k)
        sp = env.observation_space
        self.observation_space = _box(np.tile(sp.low, k), np.tile(sp.high, k))

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the env; the first observation fills the history."""
        obs, info = self.env.reset(**kwargs)
        return self.history.reset(obs), info

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """The stacked observation (k n,) float32."""
        return self.history.push(observation)


def wrap_env(
    env: gym.Env,
    residual: str | None = None,
    residual_scale: float = DEFAULT_RESIDUAL_SCALE,
    frame_stack: int = 1,
    time_limit_terminal: bool = False,
    progress_potential: bool = False,
    residual_hold: int = 1,
    goal_potential: bool = False,
) -> gym.Env:
    """The training env: ``env`` with the residual (if any), then the frame stack (if k > 1).

    ``time_limit_terminal``: the time limit's truncation reported as a termination
    (:class:`agents.time_limit.TimeLimitAsTermination`); ``progress_potential``: the
    navigation's progress term as a potential (:class:`agents.progress_potential.
    ProgressPotential`, ``PackIceNavigation-v0`` only), outermost; ``goal_potential``: its
    goal term as well (needs ``progress_potential``); ``residual_hold``: env steps per
    policy decision (:class:`ResidualAction`; needs a residual).
    """
    env_id = env_id_of(env)
    check_residual(residual, residual_scale, frame_stack, env_id)
    if progress_potential and env_id != POTENTIAL_ENV:
        raise ValueError(f"progress_potential applies to {POTENTIAL_ENV} only, not {env_id}")
    if goal_potential and not progress_potential:
        raise ValueError("goal_potential needs progress_potential (the one potential holds both)")
    check_hold(residual_hold, residual)
    if residual is not None:
        env = ResidualAction(env, residual, residual_scale, residual_hold)
    if frame_stack > 1:
        env = FrameStack(env, frame_stack)
    if time_limit_terminal:
        from .time_limit import TimeLimitAsTermination

        env = TimeLimitAsTermination(env)
    if progress_potential:
        from .progress_potential import ProgressPotential

        env = ProgressPotential(env, goal=goal_potential)
    return env


class PolicyInput:
    """What a trained policy sees, rebuilt from the env's observation for evaluation.

    Args:
        env: the env (for the base controller; None without a residual: a ship's id assumed).
        residual: the base controller, or None.
        residual_scale: beta [-].
        frame_stack: frames [-].
        hold: env steps per policy decision [-] (:class:`ResidualAction`): the policy is
            asked on every ``hold``-th observation (:meth:`due`), its action held between.
    """

    def __init__(
        self,
        env: Any,
        residual: str | None,
        residual_scale: float,
        frame_stack: int,
        hold: int = 1,
    ) -> None:
        env_id = SHIP_ENV if env is None else env_id_of(env)
        check_residual(residual, residual_scale, frame_stack, env_id)
        self.hold = check_hold(hold, residual)
        self.composer = None if residual is None else make_composer(residual, env, residual_scale)
        self.history = FrameHistory(frame_stack) if frame_stack > 1 else None
        self._started = False
        self._steps = 0

    def reset(self) -> None:
        """At an episode's start."""
        if self.composer is not None:
            self.composer.reset()
        self._started = False
        self._steps = 0

    def due(self) -> bool:
        """Whether the policy decides on this step's observation (every ``hold``-th)."""
        return self._steps % self.hold == 0

    def observe(self, obs: Any) -> Any:
        """The policy's input for the env's observation ``obs`` (a vector or a dict)."""
        if self.composer is not None:
            o = self.composer.observe(obs)
        elif isinstance(obs, dict):
            o = obs
        else:
            o = np.asarray(obs, dtype=np.float32)
        if self.history is not None:
            o = self.history.push(o) if self._started else self.history.reset(o)
        self._started = True
        return o

    def command(self, action: np.ndarray) -> np.ndarray:
        """The env's command for the policy's action (n_act,); one env step on."""
        self._steps += 1
        if self.composer is not None:
            return self.composer.command(action)
        return np.clip(np.asarray(action, dtype=np.float32).reshape(-1), -1.0, 1.0)
