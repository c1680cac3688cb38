"""Fair, seeded evaluation of station-keeping agents on ``PackIceShip-v0``.

Every agent sees the same episodes: episode ``k`` is ``env.reset(seed=seed + k,
options=...)``, so the ice field, the current and its turning are identical for all
agents (the conditions are drawn from the seed before any action). Metrics per episode
(:data:`METRIC_KEYS`) and their mean go to ``DIR/metrics.json`` (``{"agent": ..,
"episodes": [..], "mean": {..}}``) and ``DIR/metrics.csv``; plots to ``DIR/*.png``.

Agents: "baseline", "pid", "passive" (:mod:`agents.station_keeping`), the path of an
SB3 model ``.zip`` (its ``vecnormalize.json`` beside it normalises the observation, and a
model whose run's ``config.json`` is beside it must have one; the model acts
deterministically; loading a ``.zip`` can run code, as ``torch.load`` does: load only
models you trust) or an RLlib checkpoint directory (one
with ``rllib_checkpoint.json``, :mod:`agents.rllib_train`; its policy acts
deterministically, without Ray running).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .checkpoints import vecnormalize_candidates
from .episode_log import EpisodeLog, history_arrays, history_record
from .extras import require_sb3
from .normalization import ObsNormalizer, read_stats
from .spaces import batch, describe, is_dict, rllib_flatten, same_space
from .tasks import SHIP_ENV

#: The per-episode metrics (and the keys of the mean).
METRIC_KEYS = (
    "max_offset_m",
    "rms_offset_m",
    "p95_offset_m",
    "time_outside_watch_circle_s",
    "max_heading_error_deg",
    "rms_heading_error_deg",
    "peak_line_tension_kN",
    "mean_line_tension_kN",
    "peak_ice_force_kN",
    "mean_ice_force_kN",
    "mean_thrust_utilisation",
    "max_thrust_utilisation",
    "episode_return",
    "length_s",
    "terminated",
)
#: The columns of the printed table.
TABLE_KEYS = (
    "max_offset_m",
    "rms_offset_m",
    "p95_offset_m",
    "time_outside_watch_circle_s",
    "max_heading_error_deg",
    "peak_line_tension_kN",
    "peak_ice_force_kN",
    "mean_thrust_utilisation",
    "episode_return",
)
CLASSICAL = ("baseline", "baseline-pid-ff", "pid", "passive")


@dataclass
class EvalConfig:
    """What to evaluate on.

    Attributes:
        episodes: number of episodes.
        seed: reset seed of the first episode (episode k: seed + k).
        max_steps: control steps per episode (the env's time limit) [steps].
        mooring: "spread", "turret" or "rigid".
        turning_drift: if set, the drift turns at this rate [rad/s], the sign alternating
            with the episode (+, -, +, ...); None: the env's draw (U(-1e-3, 1e-3)).
        options: other reset options (fixed conditions, see ``docs/env.md``).
        env_kwargs: other ``gym.make`` keyword arguments.
        gif_every: if > 0, record the first episode's rendered frames every ``gif_every``
            control steps and write ``episode0.gif`` beside the metrics.
        env_id: the env (:data:`agents.tasks.ENV_IDS`); ``mooring`` applies to
            ``PackIceShip-v0`` only.
    """

    episodes: int = 10
    seed: int = 0
    max_steps: int = 180
    mooring: str = "spread"
    turning_drift: float | None = None
    options: dict[str, float] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    gif_every: int = 0
    env_id: str = "PackIceShip-v0"

    def __post_init__(self) -> None:
        from sim.checks import integer, real_in

        integer("episodes", self.episodes, 1)
        integer("seed", self.seed, 0)
        integer("max_steps", self.max_steps, 1)
        integer("gif_every", self.gif_every, 0)
        if self.mooring not in ("spread", "turret", "rigid"):
            raise ValueError(f"mooring must be 'spread', 'turret' or 'rigid', got {self.mooring!r}")
        if self.turning_drift is not None:
            real_in("turning_drift", self.turning_drift, numpy_scalars=True)

    def make_env(self, **extra: Any) -> Any:
        """The env of this evaluation (``gym.make(env_id, ...)``)."""
        import gymnasium as gym

        import iceship_env  # noqa: F401  (registers the env)

        from .tasks import task

        kw: dict[str, Any] = {"max_episode_steps": int(self.max_steps)}
        if task(self.env_id).takes_mooring:
            kw["mooring"] = self.mooring
        kw.update(self.env_kwargs)
        kw.update(extra)
        return gym.make(self.env_id, **kw)

    def reset_options(self, k: int) -> dict[str, float]:
        """The reset options of episode ``k``."""
        opts = dict(self.options)
        if self.turning_drift is not None:
            opts["drift_turn_rate"] = float(self.turning_drift) * (1.0 if k % 2 == 0 else -1.0)
        return opts


class SB3Agent:
    """An SB3 model acting deterministically, on the input it was trained on.

    ``config.json`` beside the model (written by :func:`agents.train.train`) may name the
    algo and how the policy's input and command were composed: ``residual`` (a residual on
    that controller, scale ``residual_scale``; a ``Dict`` observation gains the base's
    ``"base_action"``) and ``frame_stack`` (:class:`agents.residual.PolicyInput`, the same
    composer as in training); the observation is normalised with the
    training statistics (``vecnormalize.json`` beside the model, or the checkpoint's own;
    a pickled ``vecnormalize.pkl`` is refused, :mod:`agents.normalization`).

    Args:
        path: the model ``.zip``.
        env: the env the agent acts in (needed by a residual's base controller).
    """

    def __init__(self, path: str | Path, env: Any = None) -> None:
        from .residual import DEFAULT_RESIDUAL_SCALE, PolicyInput

        self.path = Path(path)
        if not self.path.exists():
            raise ValueError(f"no model at {self.path}")
        self.name = self.path.stem
        cfg_path = self.path.with_name("config.json")
        cfg = read_config(cfg_path) if cfg_path.exists() else {}
        self.vecnorm = load_obs_normalizer(self.path, trained_here="algo" in cfg)
        self.model = load_sb3_model(self.path)
        self.residual = cfg.get("residual")
        self.residual_scale = float(cfg.get("residual_scale") or DEFAULT_RESIDUAL_SCALE)
        self.frame_stack = int(cfg.get("frame_stack") or 1)
        if self.residual is not None and env is None:
            raise ValueError(f"{self.path} is a residual on {self.residual!r}: it needs the env")
        self.residual_hold = int(cfg.get("residual_hold") or 1)
        self.input = PolicyInput(
            env, self.residual, self.residual_scale, self.frame_stack, self.residual_hold
        )
        self._held: np.ndarray | None = None
        self.n_act = int(np.prod(self.model.action_space.shape))
        space = self.model.observation_space
        if is_dict(space):  # a Dict observation: with the base command if a residual
            if env is None:
                return
            want = env.observation_space
            if self.residual is not None and is_dict(want):
                want = self.input.composer.policy_space(want)
            if not same_space(space, want):
                raise ValueError(
                    f"{self.path} expects observations {describe(space)}, the env and its config "
                    f"give {describe(want)}"
                )
            return
        n = space.shape[0]
        if env is not None and self.input_size(env) != n:
            raise ValueError(
                f"{self.path} expects observations of {n} entries, the env and its config give "
                f"{self.input_size(env)}"
            )

    def input_size(self, env: Any) -> int:
        """The policy's input length for the env's (Box) observation."""
        if is_dict(env.observation_space):
            return -1  # not a vector: no length matches a Box model
        n = int(np.prod(env.observation_space.shape))
        return (n + (3 if self.residual is not None else 0)) * self.frame_stack

    def reset(self) -> None:
        """At an episode's start: the base controller's state and the frame history."""
        self.input.reset()
        self._held = None

    def __call__(self, obs: Any) -> np.ndarray:
        """The deterministic command (the env's action, float32 in [-1, 1]) for one observation."""
        o = self.input.observe(obs)
        if self.input.due():  # a held decision skips the policy (due at an episode's start)
            o = batch(o) if isinstance(o, dict) else o[None]
            if self.vecnorm is not None:
                o = self.vecnorm.normalize_obs(o)
            a, _ = self.model.predict(o, deterministic=True)
            self._held = np.asarray(a, dtype=np.float32).reshape(self.n_act)
        assert self._held is not None  # the first observation is always due
        return self.input.command(self._held)

    def describe(self) -> dict[str, Any]:
        """What the agent is (JSON-able)."""
        return {
            "name": self.name,
            "model": str(self.path),
            "residual": self.residual,
            "residual_scale": self.residual_scale,
            "residual_hold": self.residual_hold,
            "frame_stack": self.frame_stack,
        }


#: The file that marks a directory as an RLlib checkpoint.
RLLIB_CHECKPOINT_FILE = "rllib_checkpoint.json"


def is_rllib_checkpoint(path: str | Path) -> bool:
    """Whether ``path`` is an RLlib checkpoint directory (it holds ``rllib_checkpoint.json``)."""
    return (Path(path) / RLLIB_CHECKPOINT_FILE).is_file()


class RLlibAgent:
    """The policy of an RLlib (new API stack) checkpoint, acting deterministically.

    Only the trained RLModule is loaded (``learner_group/learner/rl_module/<module>``), in
    this process, with torch: no Ray instance is started. The action is the mode of the
    policy's distribution (the Gaussian's mean for a Box), clipped to [-1, 1].

    A ``Dict`` observation is flattened as in training (RLlib's ``FlattenObservations``
    connector, :func:`agents.spaces.rllib_flatten`): that needs the env's observation space.

    Args:
        path: the checkpoint directory (``rllib_checkpoint.json`` in it).
        module_id: the RLModule of a multi-module checkpoint (default: RLlib's
            ``"default_policy"`` of single-agent training).
        observation_space: the env's observation space (needed for a ``Dict`` one).
    """

    def __init__(
        self, path: str | Path, module_id: str = "default_policy", observation_space: Any = None
    ) -> None:
        self.path = Path(path)
        if not is_rllib_checkpoint(self.path):
            raise ValueError(f"{self.path} is not an RLlib checkpoint (no {RLLIB_CHECKPOINT_FILE})")
        from ray.rllib.core import COMPONENT_LEARNER, COMPONENT_LEARNER_GROUP, COMPONENT_RL_MODULE
        from ray.rllib.core.rl_module.rl_module import RLModule

        mod = self.path / COMPONENT_LEARNER_GROUP / COMPONENT_LEARNER / COMPONENT_RL_MODULE
        if not (mod / module_id).is_dir():
            raise ValueError(f"no RLModule {module_id!r} in {mod}")
        self.name = self.path.name
        self.module = RLModule.from_checkpoint(mod / module_id)
        self.module.eval()
        self.dist_cls = self.module.get_inference_action_dist_cls()
        self.obs_space = observation_space
        self.n_act = int(np.prod(self.module.action_space.shape))
        if observation_space is not None:
            size = int(np.prod(self.module.observation_space.shape))
            flat = gym_flatdim(observation_space)
            if flat != size:
                raise ValueError(
                    f"{self.path} expects observations of {size} entries, the env gives "
                    f"{describe(observation_space)} ({flat} entries)"
                )

    def reset(self) -> None:
        """Nothing to reset (the default PPO module is a feed-forward MLP)."""

    def __call__(self, obs: Any) -> np.ndarray:
        """The deterministic action (the env's, float32 in [-1, 1]) for one observation."""
        import torch
        from ray.rllib.core.columns import Columns

        if isinstance(obs, dict):
            if self.obs_space is None:
                raise ValueError(f"{self.path}: a Dict observation needs observation_space")
            obs = rllib_flatten(self.obs_space, obs)
        with torch.no_grad():
            o = torch.as_tensor(np.asarray(obs, dtype=np.float32)[None])
            out = self.module.forward_inference({Columns.OBS: o})
            if Columns.ACTIONS in out:
                a = out[Columns.ACTIONS]
            else:
                dist = self.dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS])
                a = dist.to_deterministic().sample()
        return np.clip(np.asarray(a, dtype=np.float32).reshape(self.n_act), -1.0, 1.0)


def gym_flatdim(space: Any) -> int:
    """The entries of an observation space flattened (a Dict: all its entries)."""
    from gymnasium.spaces.utils import flatdim

    return int(flatdim(space))


def load_sb3_model(path: Path) -> Any:
    """Load an SB3 model, the algo from ``config.json`` beside it or by trying SAC/PPO/TD3."""
    sb3 = require_sb3()

    algos = {"sac": sb3.SAC, "ppo": sb3.PPO, "td3": sb3.TD3}
    cfg = path.with_name("config.json")
    order = list(algos)
    if cfg.exists():
        algo = str(read_config(cfg).get("algo", "")).lower()
        if algo in algos:
            order.remove(algo)
            order.insert(0, algo)
    last: Exception | None = None
    for a in order:
        try:
            return algos[a].load(str(path), device="cpu")
        except Exception as e:  # noqa: BLE001 - the wrong algo class raises anything
            last = e
    raise ValueError(f"cannot load {path} as SAC, PPO or TD3: {last}")


def read_config(path: Path) -> dict[str, Any]:
    """A model's ``config.json``; a broken one is a ValueError naming the file."""
    try:
        d = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{path} is not valid JSON: {e}") from None
    if not isinstance(d, dict):
        raise ValueError(f"{path} must hold a JSON object, got {type(d).__name__}")
    return d


def load_obs_normalizer(model: Path, trained_here: bool) -> ObsNormalizer | None:
    """The observation statistics beside ``model`` (:data:`vecnormalize_candidates`), or None.

    Args:
        model: the model ``.zip``.
        trained_here: the model's run recorded its configuration (``config.json`` with its
            algo): it was trained with statistics, and their absence is an error.

    Raises:
        ValueError: only a pickled ``vecnormalize.pkl`` is there (not loaded: it can run
            code), or the statistics of a model trained with them are missing.
    """
    for cand in vecnormalize_candidates(model):
        if cand.exists():
            return ObsNormalizer(cand)
    legacy = [p for p in vecnormalize_candidates(model, "pkl") if p.exists()]
    if legacy:
        read_stats(legacy[0])  # raises, naming the file and the conversion
    if trained_here:
        raise ValueError(
            f"{model} was trained on normalised observations ({model.with_name('config.json')}),"
            f" but no statistics are beside it (one of "
            f"{', '.join(p.name for p in vecnormalize_candidates(model))})"
        )
    return None


#: The reserved name of the policies shipped with the package (:data:`PRETRAINED_DIR`).
PRETRAINED = "pretrained"
#: Where the shipped policies live: ``model.zip``, ``vecnormalize.json``, ``config.json``;
#: ``PackIceShip-v0``'s in the directory itself, any other env's in a subdirectory named by
#: its id (``agents/pretrained/PackIceNavigation-v0/``).
PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"


def pretrained_model(env_id: str = SHIP_ENV) -> Path:
    """The model file of the policy shipped for ``env_id`` (one per env).

    ``agents/pretrained/model.zip`` for ``PackIceShip-v0``,
    ``agents/pretrained/<env_id>/model.zip`` for any other env.

    Raises:
        ValueError: the package holds no policy for that env.
    """
    d = PRETRAINED_DIR if env_id == SHIP_ENV else PRETRAINED_DIR / env_id
    p = d / "model.zip"
    if not p.is_file():
        raise ValueError(f"agent 'pretrained': no policy shipped for {env_id} (no {p})")
    return p


def make_agent(agent: str, env: Any) -> Any:
    """A policy by name, an SB3 ``.zip`` or an RLlib checkpoint directory.

    Names ("baseline", "pid", "passive", and "pretrained", the env's policy shipped in
    ``agents/pretrained/``, :func:`pretrained_model`) are resolved before paths: a file
    called ``pretrained`` is not looked at. A training run's directory stands for its
    ``model.zip``.
    """
    from .tasks import task_of_env

    t = task_of_env(env)
    if agent in t.agents:
        return t.make_policy(agent, env)
    if t.env_id != SHIP_ENV and agent in CLASSICAL:
        raise ValueError(f"agent {agent!r} does not act in {t.env_id}; its agents: {t.agents}")
    if agent == PRETRAINED:
        return SB3Agent(pretrained_model(t.env_id), env)
    if is_rllib_checkpoint(agent):
        return RLlibAgent(agent, observation_space=env.observation_space)
    if Path(agent).is_dir() and (Path(agent) / "model.zip").is_file():
        return SB3Agent(Path(agent) / "model.zip", env)
    if agent.endswith(".zip") or Path(agent).is_file():
        return SB3Agent(agent, env)
    raise ValueError(
        f"unknown agent {agent!r}: baseline, pid, passive, pretrained, a model .zip or an RLlib"
        f" checkpoint directory (with {RLLIB_CHECKPOINT_FILE})"
    )


def run_episode(
    env: Any,
    policy: Callable[[np.ndarray], np.ndarray],
    seed: int,
    options: dict[str, float] | None = None,
    frame_every: int = 0,
    on_step: Callable[[], None] | None = None,
) -> dict[str, Any]:
    """One seeded episode; returns its metrics (:data:`METRIC_KEYS`) and its history.

    Args:
        env: the env.
        policy: ``policy(obs) -> action``; its ``reset()`` is called first if it has one.
        seed: the reset seed.
        options: reset options.
        frame_every: if > 0, ``env.render()`` every this many steps (an ``rgb_array`` env);
            the frames are returned under ``"frames"``.
        on_step: called after every control step (progress display).

    Returns:
        ``{"metrics": {...}, "history": {...}}``: history arrays per step of t [s], x, y
        [m] (world), offset [m], heading_error [rad], tension_max [N], ice_force [N]
        (horizontal magnitude, step mean), ice_force_peak [N], thrust_util [-], reward.
        Another env's episodes are its task's (:attr:`agents.tasks.Task.run_episode`).
    """
    from .tasks import task_of_env

    runner = task_of_env(env).run_episode
    if runner is not None:
        return runner(env, policy, seed, options, frame_every, on_step)
    if hasattr(policy, "reset"):
        policy.reset()
    obs, info = env.reset(seed=int(seed), options=dict(options or {}))
    u = env.unwrapped
    cap = np.asarray(u.capacity, dtype=float)
    watch = float(u.watch_circle)
    dt = float(u.dt)
    hist: dict[str, list[float]] = {
        k: []
        for k in (
            "t", "dx", "dy", "offset", "heading_error", "tension_max", "ice_force",
            "ice_force_peak", "thrust_util", "reward",
        )
    }  # fmt: skip
    frames = [env.render()] if frame_every > 0 else []
    ret = 0.0
    terminated = False
    reason = None
    while True:
        a = policy(obs)
        obs, r, term, trunc, info = env.step(a)
        ret += float(r)
        f = np.asarray(info["ice_force"], dtype=float)
        fp = np.asarray(info["ice_force_peak"], dtype=float)
        hist["t"].append(float(info["t"]))
        hist["dx"].append(float(info["offset_vector"][0]))
        hist["dy"].append(float(info["offset_vector"][1]))
        hist["offset"].append(float(info["offset"]))
        hist["heading_error"].append(float(info["heading_error"]))
        hist["tension_max"].append(float(info["tension_max"]))
        hist["ice_force"].append(float(math.hypot(f[0], f[1])))
        hist["ice_force_peak"].append(float(math.hypot(fp[0], fp[1])))
        hist["thrust_util"].append(float(np.max(np.abs(np.asarray(info["thrust"])) / cap)))
        hist["reward"].append(float(r))
        if on_step is not None:
            on_step()
        if frame_every > 0 and len(hist["t"]) % frame_every == 0:
            frames.append(env.render())
        if term or trunc:
            terminated = bool(term)
            reason = info.get("termination_reason")
            break
    h = {k: np.asarray(v, dtype=float) for k, v in hist.items()}
    conditions = info.get("conditions") or dict(u.conditions.as_dict())
    m = episode_metrics(h, ret, watch, dt, terminated, reason)
    m = {"seed": int(seed), **m, "conditions": conditions}
    h["watch_circle"] = np.array([watch])
    return {"metrics": m, "history": h, "frames": frames}


def episode_metrics(
    h: dict[str, np.ndarray],
    ret: float,
    watch: float,
    dt: float,
    terminated: bool,
    reason: str | None,
) -> dict[str, Any]:
    """The metrics (:data:`METRIC_KEYS`) of one episode's history.

    Args:
        h: per control step: offset [m], heading_error [rad], tension_max [N], ice_force
            and ice_force_peak [N] (horizontal magnitudes), thrust_util [-].
        ret: the episode's return (sum of rewards).
        watch: watch-circle radius [m].
        dt: control step [s].
        terminated: whether it ended by termination (not the time limit).
        reason: the termination reason, or None.
    """
    off = h["offset"]
    head = np.degrees(np.abs(h["heading_error"]))
    return {
        "max_offset_m": float(off.max()),
        "rms_offset_m": float(np.sqrt(np.mean(off**2))),
        "p95_offset_m": float(np.percentile(off, 95)),
        "time_outside_watch_circle_s": float(np.sum(off > watch) * dt),
        "max_heading_error_deg": float(head.max()),
        "rms_heading_error_deg": float(np.sqrt(np.mean(head**2))),
        "peak_line_tension_kN": float(h["tension_max"].max() / 1e3),
        "mean_line_tension_kN": float(h["tension_max"].mean() / 1e3),
        "peak_ice_force_kN": float(h["ice_force_peak"].max() / 1e3),
        "mean_ice_force_kN": float(h["ice_force"].mean() / 1e3),
        "mean_thrust_utilisation": float(h["thrust_util"].mean()),
        "max_thrust_utilisation": float(h["thrust_util"].max()),
        "episode_return": float(ret),
        "length_s": float(len(off) * dt),
        "terminated": bool(terminated),
        "termination_reason": reason,
    }


def mean_metrics(
    episodes: Sequence[dict[str, Any]], keys: Sequence[str] = METRIC_KEYS
) -> dict[str, float]:
    """The mean of ``keys`` over episodes (``terminated``: the fraction)."""
    return {k: float(np.mean([float(e[k]) for e in episodes])) for k in keys}


def evaluate(
    agent: str,
    cfg: EvalConfig,
    out: str | Path | None = None,
    plots: bool = True,
    quiet: bool = False,
    log: EpisodeLog | None = None,
    backend: str = "process",
    jobs: int = 1,
    address: str | None = None,
) -> dict[str, Any]:
    """Evaluate one agent on ``cfg.episodes`` seeded episodes.

    Args:
        agent: "baseline", "pid", "passive", a model ``.zip`` path or an RLlib checkpoint
            directory.
        cfg: the evaluation's configuration.
        out: directory for metrics.json, metrics.csv and the plots (None: nothing written).
        plots: write the plots.
        quiet: no progress output.
        log: each finished episode is written to it as it completes, and an episode it holds
            already is taken from it, not run (:mod:`agents.episode_log`).
        backend: ``"process"``: with ``jobs`` 1 the episodes run one after the other in
            this process, with more a pool of ``jobs`` processes; ``"ray"``: one Ray task
            per episode (:mod:`agents.episode_backends`). The same results either way.
        jobs: parallel workers, >= 1 (processes, or the CPUs of a local Ray instance).
        address: a running Ray cluster ``HOST:PORT`` (``backend="ray"``); None: local Ray
            on 127.0.0.1 with ``jobs`` CPUs.

    Returns:
        ``{"agent", "config", "episodes": [...], "mean": {...}}`` (as metrics.json).
    """
    from .tasks import task

    tk = task(cfg.env_id)
    gif = cfg.gif_every > 0 and out is not None
    env = cfg.make_env(render_mode="rgb_array") if gif else cfg.make_env()
    policy = make_agent(agent, env)  # here too: a bad agent fails before any episode
    from sim.checks import integer

    if backend != "process" or integer("jobs", jobs, 1) > 1 or address is not None:
        env.close()
        eps, hists = _evaluate_parallel(agent, cfg, out if gif else None, log, backend=backend,
                                        workers=jobs, address=address, quiet=quiet)  # fmt: skip
    else:
        eps, hists = _evaluate_here(agent, cfg, env, policy, out if gif else None, log, quiet)
        env.close()
    result = {
        "agent": agent,
        "config": config_record(cfg),
        "controller": policy.describe() if hasattr(policy, "describe") else None,
        "episodes": eps,
        "mean": mean_metrics(eps, tk.metric_keys or METRIC_KEYS),
    }
    if out is not None:
        write_outputs(Path(out), result, hists, plots=plots, plot=tk.plot)
    return result


def _evaluate_here(
    agent: str,
    cfg: EvalConfig,
    env: Any,
    policy: Any,
    gif_dir: str | Path | None,
    log: EpisodeLog | None,
    quiet: bool,
) -> tuple[list[dict[str, Any]], list[dict[str, np.ndarray]]]:
    """The episodes one after the other in this process, a progress bar in control steps."""
    eps = []
    hists = []
    from tqdm.auto import tqdm

    # one bar in control steps over all episodes, so that a long episode shows progress
    bar = tqdm(total=cfg.episodes * cfg.max_steps, unit="step", disable=quiet)
    for k in range(cfg.episodes):
        bar.set_description(f"evaluate {agent}: episode {k + 1}/{cfg.episodes}")
        start = bar.n
        key = episode_key(agent, cfg, k)
        done = log.get(key) if log is not None else None
        if done is not None:
            eps.append(done["metrics"])
            hists.append(history_arrays(done["history"]))
            bar.update(cfg.max_steps)
            continue
        every = cfg.gif_every if gif_dir is not None and k == 0 else 0
        r = run_episode(
            env,
            policy,
            cfg.seed + k,
            cfg.reset_options(k),
            frame_every=every,
            on_step=lambda: bar.update(1),
        )
        bar.update(cfg.max_steps - (bar.n - start))  # an episode that ended early
        if every:
            write_gif(Path(gif_dir) / "episode0.gif", r["frames"], fps=10)  # type: ignore[arg-type]
        if log is not None:
            done = log.append(
                key, {"metrics": r["metrics"], "history": history_record(r["history"])}
            )
            r = {"metrics": done["metrics"], "history": history_arrays(done["history"])}
        eps.append(r["metrics"])
        hists.append(r["history"])
    bar.close()
    return eps, hists


@dataclass(frozen=True)
class EvalEpisode:
    """One episode of ``iceship evaluate``.

    Attributes:
        agent: the agent's name or path (:func:`make_agent`).
        cfg: the evaluation (:class:`EvalConfig`).
        k: the episode's index (seed ``cfg.seed + k``, options ``cfg.reset_options(k)``).
        frame_every: if > 0, the rendered frames every this many control steps (the GIF).
    """

    agent: str
    cfg: Any
    k: int
    frame_every: int = 0


def run_eval_episode(job: EvalEpisode) -> dict[str, Any]:
    """Run one evaluation episode in this process (a worker).

    Returns:
        ``{"metrics", "history", "frames"}``: the episode's metrics, its history as lists
        (:func:`agents.episode_log.history_record`) and its frames (empty unless
        ``frame_every``).
    """
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    cfg = job.cfg
    env = cfg.make_env(render_mode="rgb_array") if job.frame_every else cfg.make_env()
    try:
        policy = make_agent(job.agent, env)
        r = run_episode(env, policy, cfg.seed + job.k, cfg.reset_options(job.k),
                        frame_every=job.frame_every)  # fmt: skip
    finally:
        env.close()
    return {"metrics": r["metrics"], "history": history_record(r["history"]),
            "frames": r["frames"]}  # fmt: skip


def _evaluate_parallel(
    agent: str,
    cfg: EvalConfig,
    gif_dir: str | Path | None,
    log: EpisodeLog | None,
    **backend: Any,
) -> tuple[list[dict[str, Any]], list[dict[str, np.ndarray]]]:
    """The episodes as parallel cases (:func:`agents.episode_backends.run_logged`).

    Each episode builds its env and agent in its worker; the first one's frames come back
    for the GIF (written here), the metrics and history go to the log as each finishes.
    """
    from .episode_backends import run_logged, worker_agent

    every = cfg.gif_every if gif_dir is not None else 0
    given = worker_agent(agent)
    cases = [EvalEpisode(given, cfg, k, every if k == 0 else 0) for k in range(cfg.episodes)]

    def record(k: int, r: dict[str, Any]) -> dict[str, Any]:
        if r["frames"]:
            write_gif(Path(gif_dir) / "episode0.gif", r["frames"], fps=10)  # type: ignore[arg-type]
        return {"metrics": r["metrics"], "history": r["history"]}

    keys = [episode_key(agent, cfg, k) for k in range(cfg.episodes)]
    done = run_logged(run_eval_episode, cases, keys, log, record=record,
                      desc=f"evaluate {agent}", **backend)  # fmt: skip
    return [d["metrics"] for d in done], [history_arrays(d["history"]) for d in done]


def config_record(cfg: EvalConfig) -> dict[str, Any]:
    """The evaluation's configuration as recorded in metrics.json."""
    return {
        "env": cfg.env_id,
        "episodes": cfg.episodes,
        "seed": cfg.seed,
        "max_steps": cfg.max_steps,
        "mooring": cfg.mooring,
        "turning_drift": cfg.turning_drift,
        "options": cfg.options,
        "env_kwargs": {k: repr(v) for k, v in cfg.env_kwargs.items()},
    }


def episode_key(agent: str, cfg: EvalConfig, k: int) -> dict[str, Any]:
    """What episode ``k``'s result depends on (its key in an episode log)."""
    c = config_record(cfg)
    c.pop("episodes")
    return {
        "agent": agent,
        "episode": k,
        "seed": cfg.seed + k,
        "config": c,
        "options": cfg.reset_options(k),
    }


def write_gif(path: Path, frames: Sequence[np.ndarray], fps: int = 10) -> None:
    """Write rendered (H, W, 3) uint8 frames as an animated GIF (Pillow)."""
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    imgs = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    if imgs:
        from sim.study.outputs import atomic_path

        with atomic_path(path) as tmp:
            imgs[0].save(tmp, format="GIF", save_all=True, append_images=imgs[1:],
                         duration=int(1000 / fps), loop=0)  # fmt: skip


def write_outputs(
    out: Path,
    result: dict[str, Any],
    hists: Sequence[dict[str, np.ndarray]],
    plots: bool = True,
    plot: Callable[[Path, Sequence[dict[str, np.ndarray]], str], None] | None = None,
) -> None:
    """Write metrics.json, metrics.csv and (optionally) the plots into ``out``.

    The columns are the keys of ``result["mean"]``; ``plot`` draws the plots (default
    :func:`plot_histories`).
    """
    from sim.study.outputs import atomic_path, write_atomic

    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "metrics.json", json.dumps(result, indent=2, sort_keys=True) + "\n")
    keys = list(result["mean"])
    cols = ["seed", *keys, "termination_reason"]
    with atomic_path(out / "metrics.csv") as tmp, open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["episode", *cols])
        for k, e in enumerate(result["episodes"]):
            w.writerow([k, *[e.get(c) for c in cols]])
        w.writerow(["mean", "", *[result["mean"][c] for c in keys], ""])
    if plots:
        (plot or plot_histories)(out, hists, result["agent"])


def plot_histories(out: Path, hists: Sequence[dict[str, np.ndarray]], title: str) -> None:
    """trajectory.png (the mooring centre's offset on the plan) and loads.png (ice force, tension).

    The mooring centre is midship, or the turret for a turret mooring (what the env measures).
    """
    from matplotlib.figure import Figure

    from sim.study.outputs import save_figure

    fig = Figure(figsize=(5, 5))
    ax = fig.subplots()
    for k, h in enumerate(hists):
        ax.plot(h["dx"], h["dy"], lw=0.8, label=f"ep {k}")
    ax.plot(0, 0, "k+")
    ax.set_aspect("equal")
    rw = float(hists[0]["watch_circle"][0]) if hists else 0.0
    half = trajectory_half_width(hists)
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    if rw > 0.0 and rw <= math.sqrt(2.0) * half:  # some of the circle is in view
        th = np.linspace(0, 2 * np.pi, 400)
        ax.plot(rw * np.cos(th), rw * np.sin(th), "k--", lw=0.8, label="watch circle")
    elif rw > 0.0:
        ax.text(
            0.02, 0.02, f"watch circle r = {rw:g} m, beyond the axes", transform=ax.transAxes,
            fontsize=7,
        )  # fmt: skip
    ax.set_xlabel("x offset, world [m]")
    ax.set_ylabel("y offset, world [m]")
    ax.set_title(f"{title}: trajectory (mooring centre)")
    if len(hists) <= 12:
        ax.legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    save_figure(fig, out / "trajectory.png", dpi=110)

    fig = Figure(figsize=(8, 7))
    axs = fig.subplots(3, 1, sharex=True)
    for h in hists:
        axs[0].plot(h["t"], h["ice_force"] / 1e3, lw=0.7)
        axs[1].plot(h["t"], h["tension_max"] / 1e3, lw=0.7)
        axs[2].plot(h["t"], h["offset"], lw=0.7)
    axs[0].set_ylabel("|F_ice| (step mean) [kN]")
    axs[1].set_ylabel("max line tension [kN]")
    axs[2].set_ylabel("offset [m]")
    axs[2].set_xlabel("t [s]")
    for a in axs:
        a.grid(alpha=0.3)
    axs[0].set_title(f"{title}: ice force, line tension, offset")
    fig.tight_layout()
    save_figure(fig, out / "loads.png", dpi=110)


def trajectory_half_width(hists: Sequence[dict[str, np.ndarray]]) -> float:
    """Half the side [m] of the square about the station that shows every path.

    The largest |dx|, |dy| of the paths plus 10 %, at least 1 mm (a path of centimetres
    stays visible instead of shrinking to a dot at the watch circle's scale).
    """
    ext = max((float(np.max(np.abs(np.r_[h["dx"], h["dy"]]), initial=0.0)) for h in hists),
              default=0.0)  # fmt: skip
    return max(1.1 * ext, 1e-3)


def format_table(results: Sequence[dict[str, Any]], keys: Sequence[str] = TABLE_KEYS) -> str:
    """A Markdown table of the mean metrics of several evaluations (one row an agent)."""
    head = "| agent | " + " | ".join(keys) + " |"
    sep = "|---|" + "---:|" * len(keys)
    rows = [
        "| " + str(r["agent"]) + " | " + " | ".join(f"{r['mean'][k]:.3g}" for k in keys) + " |"
        for r in results
    ]
    return "\n".join([head, sep, *rows])
