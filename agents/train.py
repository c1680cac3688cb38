"""Train SB3 agents (SAC, PPO, TD3) on any of the project's envs (``PackIceShip-v0`` by default).

``train(TrainConfig(...))`` builds ``make_vec_env`` envs (``SubprocVecEnv`` when
``n_envs > 1``; each worker one numba and one torch thread) of ``cfg.env_id`` (any id of
:data:`agents.tasks.ENV_IDS`), wraps them in ``VecNormalize`` (observation and reward; a
``Dict`` observation normalised key by key, :mod:`agents.spaces`), and trains (``MlpPolicy``,
or ``MultiInputPolicy`` for a ``Dict`` observation) with an ``EvalCallback`` (best model
and ``evaluations.npz``), a ``CheckpointCallback``, TensorBoard logs and a progress bar.
Written into ``out``: ``model.zip``, ``vecnormalize.json`` (the statistics, beside the
model, as :class:`agents.evaluate.SB3Agent` expects; JSON, :mod:`agents.normalization`),
``config.json`` (the run's configuration), ``best/best_model.zip`` (+ its
``vecnormalize.json``), ``checkpoints/``,
``monitor/`` (Monitor CSVs), ``eval/evaluations.npz``, ``tb/`` and ``learning_curve.png``.
"""

from __future__ import annotations

import json
import os
import platform
import time
import zipfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sim.study.outputs import atomic_path, save_figure, writable_dir, write_atomic

from .checkpoints import (
    checkpoint_callback,
    checkpoint_file,
    checkpoint_parts,
    save_model,
    vecnormalize_candidates,
)
from .extras import has_module, require_sb3
from .normalization import STATS_FILE, load_vecnormalize, save_stats
from .residual import DEFAULT_RESIDUAL_SCALE, HOLD_STEPS_KEY, check_hold
from .spaces import batch, obs_keys, sb3_policy
from .tasks import SHIP_ENV

ALGOS = ("sac", "ppo", "td3")


def read_json(path: Path) -> Any:
    """The JSON in ``path``; a broken file is a ValueError naming it."""
    try:
        return json.loads(Path(path).read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{path} is not valid JSON: {e}") from None


#: Default hyperparameters per algo (small nets and buffers: the env is slow, ~25 steps/s).
DEFAULT_HYPERPARAMS: dict[str, dict[str, Any]] = {
    "sac": {
        "learning_rate": 3e-4,
        "buffer_size": 100_000,
        "learning_starts": 1000,
        "batch_size": 256,
        "gamma": 0.98,
        "tau": 0.02,
        "train_freq": 1,
        "gradient_steps": 1,
        "policy_kwargs": {"net_arch": [128, 128]},
    },
    "td3": {
        "learning_rate": 1e-3,
        "buffer_size": 100_000,
        "learning_starts": 1000,
        "batch_size": 256,
        "gamma": 0.98,
        "train_freq": 1,
        "gradient_steps": 1,
        "policy_kwargs": {"net_arch": [128, 128]},
    },
    "ppo": {
        "learning_rate": 3e-4,
        "n_steps": 512,
        "batch_size": 64,
        "n_epochs": 10,
        "gamma": 0.99,
        "gae_lambda": 0.95,
        "clip_range": 0.2,
        "ent_coef": 0.0,
        "policy_kwargs": {"net_arch": [64, 64]},
    },
}


@dataclass
class TrainConfig:
    """A training run.

    Attributes:
        algo: "sac", "ppo" or "td3".
        timesteps: total env steps (all envs) [steps]; a resumed run continues to it. With a
            ``residual_hold`` K > 1 SB3 counts the policy's decisions: this, ``eval_freq``,
            ``checkpoint_freq`` and the algo's ``n_steps`` are in decisions (K env steps each).
        n_envs: parallel envs (``SubprocVecEnv`` when > 1).
        seed: seed of the algo and the envs (env k is seeded ``seed + k``); with ``n_envs``
            it must keep the env seeds below :data:`iceship_env.seeds.TRAINING_SEED_BOUND`.
        out: output directory.
        max_episode_steps: control steps per training (and validation) episode; None: the
            default of the env (:func:`default_episode_steps`: 200 for ``PackIceShip-v0``,
            the registered time limit of the transit and the navigation).
        mooring: "spread", "turret", "dp" or "rigid".
        env_kwargs: other ``gym.make`` keyword arguments (``preset``, ``domain``, ...).
        hyperparams: overrides of :data:`DEFAULT_HYPERPARAMS` of the algo.
        residual: train a residual on this controller (one of the env's
            :data:`agents.residual.RESIDUAL_BASES_BY_ENV`), or None (the policy commands
            the env itself).
        residual_scale: the residual scale beta [-] (:mod:`agents.residual`).
        residual_hold: env steps per policy decision [-] (1: every step; a residual's
            action held for the steps between, :class:`agents.residual.ResidualAction`).
        frame_stack: observations stacked into the policy's input [-] (1: none).
        time_limit_terminal: the time limit ends a training episode as a termination (no
            bootstrap of its last state: :mod:`agents.time_limit`), for a task whose limit
            is part of it (the navigation's passage); validation and evaluation unchanged.
        progress_potential: the navigation's progress term replaced by its potential in the
            training envs (:mod:`agents.progress_potential`: the same return less a constant
            of the start, rewards without the progress's per-step swing); validation and
            evaluation score the env's reward.
        goal_potential: its goal term as well (:mod:`agents.progress_potential`: at a
            termination the goal's weight is charged, so the goal's reward is no longer a
            value to carry back over the passage); needs ``progress_potential``.
        eval_freq: evaluate every this many env steps (total) [steps]; 0: no evaluation.
        eval_episodes: fixed validation episodes per evaluation, the first of
            :func:`iceship_env.seeds.validation_seeds` of the preset (the same every time).
        checkpoint_freq: checkpoint every this many env steps (total) [steps]; 0: none.
        progress_bar: show SB3's progress bar (needs tqdm and rich).
        tensorboard: write TensorBoard logs (needs tensorboard).
        verbose: SB3 verbosity.
        env_id: the env (:data:`agents.tasks.ENV_IDS`); ``mooring`` applies to an env that
            takes one (:attr:`agents.tasks.Task.takes_mooring`), ``frame_stack`` to
            ``PackIceShip-v0``.
        presets: condition presets across the vector env, or empty (``env_kwargs``'s
            preset for every env): env k takes ``presets[k % len(presets)]``, so that one
            policy learns several presets at once; validation runs ``eval_episodes`` of
            each preset's validation seeds. ``n_envs`` must be a multiple of its length.
    """

    algo: str = "sac"
    timesteps: int = 20_000
    n_envs: int = 1
    seed: int = 0
    out: str = "runs/train"
    max_episode_steps: int | None = None
    mooring: str = "spread"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    residual: str | None = None
    residual_scale: float = DEFAULT_RESIDUAL_SCALE
    residual_hold: int = 1
    frame_stack: int = 1
    time_limit_terminal: bool = False
    progress_potential: bool = False
    goal_potential: bool = False
    eval_freq: int = 2000
    eval_episodes: int = 5
    checkpoint_freq: int = 5000
    progress_bar: bool = True
    tensorboard: bool = True
    verbose: int = 0
    env_id: str = "PackIceShip-v0"
    presets: tuple[str, ...] = ()

    @property
    def preset(self) -> str:
        """The condition preset of the training env (the env's default: "moderate")."""
        if self.presets:
            return str(self.presets[0])
        return str(self.env_kwargs.get("preset") or "moderate")

    def rank_preset(self, rank: int) -> str:
        """The preset of vector env ``rank``."""
        return str(self.presets[rank % len(self.presets)]) if self.presets else self.preset

    @property
    def episode_steps(self) -> int:
        """The control steps per episode: ``max_episode_steps``, or the env's default."""
        if self.max_episode_steps is None:
            return default_episode_steps(self.env_id)
        return int(self.max_episode_steps)

    def make_kwargs(self, rank: int | None = None) -> dict[str, Any]:
        """The ``gym.make`` keyword arguments of the training env (mooring, time limit, ...).

        Args:
            rank: the vector env's index, for :attr:`presets` (None: the first preset).
        """
        from .tasks import task

        kw: dict[str, Any] = {"max_episode_steps": self.episode_steps}
        if task(self.env_id).takes_mooring:
            kw["mooring"] = self.mooring
        kw.update(self.env_kwargs)
        if self.presets:
            kw["preset"] = self.rank_preset(0 if rank is None else rank)
        return kw

    def wrap_kwargs(self, training: bool = True) -> dict[str, Any]:
        """The :func:`agents.residual.wrap_env` keyword arguments (residual, frame stack).

        Args:
            training: for the learner's envs (False: the validation envs, which run the
                time limit as registered).
        """
        return {
            "residual": self.residual,
            "residual_scale": float(self.residual_scale),
            "residual_hold": int(self.residual_hold),
            "frame_stack": int(self.frame_stack),
            "time_limit_terminal": bool(self.time_limit_terminal) and training,
            "progress_potential": bool(self.progress_potential) and training,
            "goal_potential": bool(self.goal_potential) and training,
        }


#: The training episode of ``PackIceShip-v0`` [control steps] (its registered limit is 600).
SHIP_TRAINING_EPISODE_STEPS = 200


def default_episode_steps(env_id: str) -> int:
    """The default training episode [control steps] of an env.

    ``PackIceShip-v0``: :data:`SHIP_TRAINING_EPISODE_STEPS`; the transit and the navigation:
    their registered time limit (the navigation needs whole episodes, ~1400 steps to the goal).
    """
    if env_id == SHIP_ENV:
        return SHIP_TRAINING_EPISODE_STEPS
    import gymnasium as gym

    import iceship_env  # noqa: F401  (registers the envs)

    return int(gym.spec(env_id).max_episode_steps)


def _worker_init() -> None:
    """One thread per worker process (numba is set by iceship_env; torch here)."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass


def make_env_fn(
    env_kwargs: dict[str, Any], wrap: dict[str, Any] | None = None, env_id: str = "PackIceShip-v0"
) -> Any:
    """A picklable env constructor for ``make_vec_env`` (sets one thread per process).

    Args:
        env_kwargs: ``gym.make`` keyword arguments.
        wrap: :func:`agents.residual.wrap_env` keyword arguments (residual, frame stack).
        env_id: the env's Gymnasium id.
    """
    return _EnvFactory(dict(env_kwargs), dict(wrap or {}), env_id)


class _EnvFactory:
    """Picklable ``gym.make(env_id, **kwargs)`` (+ wrappers) for subprocess workers."""

    def __init__(
        self,
        kwargs: dict[str, Any],
        wrap: dict[str, Any] | None = None,
        env_id: str = "PackIceShip-v0",
    ) -> None:
        self.kwargs = kwargs
        self.wrap = dict(wrap or {})
        self.env_id = env_id

    def __call__(self, **extra: Any) -> Any:
        _worker_init()
        import gymnasium as gym

        import iceship_env  # noqa: F401

        from .residual import wrap_env

        kw = dict(self.kwargs)
        kw.update(extra)
        return wrap_env(gym.make(self.env_id, **kw), **self.wrap)


def check_config(cfg: TrainConfig) -> None:
    """Check a run's configuration before anything is built.

    Raises:
        ValueError: naming the setting and its valid range.
    """
    from iceship_env.seeds import PRESET_ORDER, check_training_seed

    from .residual import check_residual
    from .tasks import task

    task(cfg.env_id)  # a ValueError naming the known ids
    if cfg.algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {cfg.algo!r}")
    for name in ("timesteps", "n_envs", "max_episode_steps", "eval_episodes"):
        v = getattr(cfg, name)
        if name == "max_episode_steps" and v is None:
            continue  # the env's default
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {v!r}")
    for name in ("eval_freq", "checkpoint_freq"):
        v = getattr(cfg, name)
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise ValueError(f"{name} must be an integer >= 0, got {v!r}")
    if cfg.eval_episodes > 1000:
        raise ValueError(f"eval_episodes must be in [1, 1000], got {cfg.eval_episodes}")
    check_training_seed(cfg.seed, cfg.n_envs)
    check_residual(cfg.residual, cfg.residual_scale, cfg.frame_stack, cfg.env_id)
    check_hold(cfg.residual_hold, cfg.residual)
    if cfg.preset not in PRESET_ORDER:
        raise ValueError(f"preset must be one of {PRESET_ORDER}, got {cfg.preset!r}")
    if cfg.presets:
        bad = [p for p in cfg.presets if p not in PRESET_ORDER]
        if bad or len(set(cfg.presets)) != len(cfg.presets):
            raise ValueError(f"presets must be distinct names of {PRESET_ORDER}, got {cfg.presets}")
        if "preset" in cfg.env_kwargs:
            raise ValueError("give either presets or env_kwargs['preset'], not both")
        if cfg.n_envs % len(cfg.presets):
            raise ValueError(
                f"n_envs must be a multiple of len(presets) = {len(cfg.presets)}, got {cfg.n_envs}"
            )


def _config_fields() -> tuple[str, ...]:
    """The fields of a saved ``config.json`` that make up the :class:`TrainConfig` of a run."""
    from dataclasses import fields

    return tuple(f.name for f in fields(TrainConfig))


def load_config(run_dir: str | Path) -> TrainConfig:
    """The :class:`TrainConfig` a run was started with (its ``config.json``)."""
    p = Path(run_dir) / "config.json"
    if not p.is_file():
        raise ValueError(f"resume: no config.json in {run_dir}")
    saved = read_json(p)
    kw = {k: saved[k] for k in _config_fields() if k in saved}
    if isinstance(kw.get("env_kwargs", {}).get("domain"), list):
        kw["env_kwargs"]["domain"] = tuple(kw["env_kwargs"]["domain"])
    kw["presets"] = tuple(kw.get("presets", ()))
    kw["out"] = str(run_dir)
    return TrainConfig(**kw)


def latest_checkpoint(run_dir: str | Path) -> dict[str, Any] | None:
    """The newest checkpoint of a run: ``{"steps", "model", "vecnormalize", "replay_buffer"}``.

    ``CheckpointCallback`` names them ``<algo>_<steps>_steps.zip``,
    ``<algo>_vecnormalize_<steps>_steps.json`` and ``<algo>_replay_buffer_<steps>_steps.pkl``.
    """
    ck = Path(run_dir) / "checkpoints"
    best = None
    for z in ck.glob("*_steps.zip"):
        parts = checkpoint_parts(z)
        if parts is not None and (best is None or parts[1] > best[0]):
            best = (parts[1], z, parts[0])
    if best is None:
        return None
    n, z, prefix = best
    vn = checkpoint_file(ck, prefix, "vecnormalize", n)
    rb = checkpoint_file(ck, prefix, "replay_buffer", n)
    return {
        "steps": n,
        "model": z,
        "vecnormalize": vn if vn.exists() else None,
        "replay_buffer": rb if rb.exists() else None,
    }


#: What :func:`resume` may change of a run's configuration (besides ``timesteps``).
RESUME_OVERRIDES = ("progress_bar", "tensorboard", "verbose")


def resume(run_dir: str | Path, timesteps: int | None = None, **overrides: Any) -> dict[str, Any]:
    """Continue a run from its newest checkpoint up to ``timesteps`` (default: its own).

    Args:
        run_dir: the run's directory (``config.json`` and ``checkpoints/`` in it).
        timesteps: the new total [steps] (at least the checkpoint's).
        **overrides: :data:`RESUME_OVERRIDES` fields to change (how the run reports, not
            what it trains).

    Returns:
        The run summary, as :func:`train`.
    """
    cfg = load_config(run_dir)
    if timesteps is not None:
        cfg.timesteps = int(timesteps)
    bad = sorted(set(overrides) - set(RESUME_OVERRIDES))
    if bad:
        raise ValueError(f"resume can change only {RESUME_OVERRIDES}, got {bad}")
    for k, v in overrides.items():
        setattr(cfg, k, v)
    ck = latest_checkpoint(run_dir)
    if ck is None:
        raise ValueError(f"resume: no checkpoint in {Path(run_dir) / 'checkpoints'}")
    if ck["steps"] >= cfg.timesteps:
        raise ValueError(
            f"timesteps must exceed the checkpoint's {ck['steps']} steps to resume, "
            f"got {cfg.timesteps}"
        )
    return train(cfg, resume_from=ck)


def train(cfg: TrainConfig, resume_from: dict[str, Any] | None = None) -> dict[str, Any]:
    """Train an agent; returns the run summary (also in ``out/config.json``).

    Args:
        cfg: the run's configuration.
        resume_from: a checkpoint (:func:`latest_checkpoint`) to continue from (see
            :func:`resume`): the model, its VecNormalize statistics and (off-policy) its
            replay buffer are loaded, and training goes on to ``cfg.timesteps`` in total.

    Returns:
        The saved config with ``model_path``, ``vecnormalize_path``, ``wall_s`` (this
        process), ``wall_s_total`` (all segments) and ``final_eval`` (mean return of the
        last validation).
    """
    check_config(cfg)
    sb3 = require_sb3()
    _worker_init()
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from iceship_env.seeds import check_training_seed

    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    for sub in ("monitor", "eval", "checkpoints", "best"):
        (out / sub).mkdir(exist_ok=True)
    done = int(resume_from["steps"]) if resume_from else 0
    if resume_from:
        _check_resumable(resume_from, cfg.algo)  # before any env is built
    # what a resumed run recorded after its checkpoint was abandoned with that stretch
    progress = [e for e in _read_progress(out) if e[0] <= done] if resume_from else []
    wall0 = _wall_at(progress, done)
    # a resumed run seeds its envs past the steps done, not replaying its first episodes
    env_seed = check_training_seed(cfg.seed + done, cfg.n_envs)
    monitor = out / "monitor" if not done else out / "monitor" / f"from_{done}"
    monitor.mkdir(parents=True, exist_ok=True)
    vec_cls = SubprocVecEnv if cfg.n_envs > 1 else DummyVecEnv
    vec_kw = {"start_method": "spawn"} if cfg.n_envs > 1 else None
    if cfg.presets:  # make_vec_env's envs, each rank with its own preset
        raw = vec_cls(
            [_Monitored(make_env_fn(cfg.make_kwargs(k), cfg.wrap_kwargs(), cfg.env_id), k,
                        env_seed, str(monitor)) for k in range(cfg.n_envs)],
            **(vec_kw or {}),
        )  # fmt: skip
        raw.seed(env_seed)
    else:
        raw = make_vec_env(
            make_env_fn(cfg.make_kwargs(), cfg.wrap_kwargs(), cfg.env_id),
            n_envs=cfg.n_envs,
            seed=env_seed,
            monitor_dir=str(monitor),
            vec_env_cls=vec_cls,
            vec_env_kwargs=vec_kw,
        )
    hp = dict(DEFAULT_HYPERPARAMS[cfg.algo])
    hp.update(cfg.hyperparams)
    gamma = float(hp.get("gamma", 0.99))
    if resume_from:
        venv = load_vecnormalize(resume_from["vecnormalize"], raw)
        venv.training = True
    else:
        venv = VecNormalize(raw, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=gamma,
                            norm_obs_keys=obs_keys(raw.observation_space))  # fmt: skip
    algo_cls = {"sac": sb3.SAC, "ppo": sb3.PPO, "td3": sb3.TD3}[cfg.algo]
    if cfg.algo == "td3" and "action_noise" not in hp:
        from stable_baselines3.common.noise import NormalActionNoise

        n_act = int(np.prod(raw.action_space.shape))
        hp["action_noise"] = NormalActionNoise(np.zeros(n_act), 0.1 * np.ones(n_act))
    tb = str(out / "tb") if cfg.tensorboard and has_module("tensorboard") else None
    if resume_from:
        model = algo_cls.load(
            str(resume_from["model"]), env=venv, device="cpu", tensorboard_log=tb,
            verbose=cfg.verbose,
        )  # fmt: skip
        # load() re-seeds the envs with the run's own seed: seed them past the steps done
        model.set_random_seed(env_seed)
        if resume_from["replay_buffer"] is not None:
            model.load_replay_buffer(str(resume_from["replay_buffer"]))
    else:
        try:
            model = algo_cls(
                sb3_policy(venv.observation_space),
                venv,
                seed=cfg.seed,
                tensorboard_log=tb,
                verbose=cfg.verbose,
                device="cpu",
                **hp,
            )
        except (TypeError, ValueError, AssertionError) as e:  # SB3's own checks of its arguments
            venv.close()
            raise ValueError(f"--hyperparams {cfg.hyperparams}: {cfg.algo}: {e}") from None
    config = asdict(cfg)
    config.update(
        {
            "max_episode_steps": cfg.episode_steps,  # the env's default resolved
            "env_id": cfg.env_id,
            "env_kwargs_full": {k: repr(v) for k, v in cfg.make_kwargs().items()},
            "hyperparams_full": {k: repr(v) for k, v in hp.items()},
            "validation_seeds": _validation_seeds(cfg),
            "vec_env": vec_cls.__name__,
            "sb3_version": sb3.__version__,
            "python": platform.python_version(),
            "tensorboard_log": tb,
            "segments": _segments(out, done, cfg.timesteps),
        }
    )
    _write_config(out, config)
    t0 = time.perf_counter()
    every = int(cfg.checkpoint_freq or cfg.eval_freq or 1000)
    callbacks = []
    if cfg.eval_freq > 0:
        callbacks.append(
            validation_callback(
                cfg,
                venv,
                out,
                eval_freq=int(cfg.eval_freq),
                t0=t0,
                wall0=wall0,
                done=done,
            )
        )
    if cfg.checkpoint_freq > 0:
        callbacks.append(_checkpoint_callback(cfg, out))
    callbacks.append(
        _progress_callback(out, t0, wall0, progress, every, done)
    )  # after the checkpoint
    bar = cfg.progress_bar and has_module("tqdm") and has_module("rich")
    model.learn(
        total_timesteps=int(cfg.timesteps - done),
        callback=CallbackList(callbacks),
        progress_bar=bar,
        tb_log_name=cfg.algo,
        reset_num_timesteps=not resume_from,
    )
    wall = time.perf_counter() - t0
    model_path = save_model(model, out / "model.zip")
    stats = save_stats(venv, out / STATS_FILE)
    venv.close()
    _record_progress(out, progress, int(model.num_timesteps), wall0 + wall)
    config.update(
        {
            "model_path": str(model_path),
            "vecnormalize_path": str(stats),
            "steps_done": int(model.num_timesteps),
            "wall_s": wall,
            "wall_s_total": wall0 + wall,
            "steps_per_s": (int(model.num_timesteps) - done) / wall if wall > 0 else None,
            "final_eval": _last_eval(out / "eval" / "evaluations.npz"),
        }
    )
    _write_config(out, config)
    try:
        plot_learning_curve(out)
    except Exception as e:  # noqa: BLE001 - a missing plot must not lose the model
        print(f"learning curve not plotted: {e}")
    return config


def _validation_seeds(cfg: TrainConfig) -> list[int]:
    return [s for _, s in _validation_episodes(cfg)]


def _validation_episodes(cfg: TrainConfig) -> list[tuple[int, int]]:
    """The validation episodes: (the rank whose preset it is in, its reset seed)."""
    from iceship_env.seeds import validation_seeds

    if not cfg.presets:
        return [(0, s) for s in validation_seeds(cfg.preset, cfg.eval_episodes)]
    return [(k, s) for k, p in enumerate(cfg.presets)
            for s in validation_seeds(p, cfg.eval_episodes)]  # fmt: skip


class _Monitored:
    """Picklable: one rank of ``make_vec_env`` (action-space seed, ``Monitor`` CSV)."""

    def __init__(self, factory: Any, rank: int, seed: int, monitor_dir: str) -> None:
        self.factory, self.rank, self.seed, self.monitor_dir = factory, rank, seed, monitor_dir

    def __call__(self) -> Any:
        from stable_baselines3.common.monitor import Monitor

        env = self.factory()
        env.action_space.seed(self.seed + self.rank)
        os.makedirs(self.monitor_dir, exist_ok=True)
        return Monitor(env, filename=os.path.join(self.monitor_dir, str(self.rank)))


def _write_config(out: Path, config: dict[str, Any]) -> None:
    """config.json in the run, and beside every model a policy is loaded from."""
    text = json.dumps(config, indent=2, default=repr) + "\n"
    for d in (out, out / "best", out / "checkpoints"):
        d.mkdir(exist_ok=True)
        write_atomic(d / "config.json", text)


def _segments(out: Path, done: int, total: int) -> list[dict[str, int]]:
    prev = []
    p = out / "config.json"
    if done and p.exists():
        prev = list(read_json(p).get("segments", []))
    return [*prev, {"from_steps": done, "to_steps": int(total)}]


def _read_progress(out: Path) -> list[list[float]]:
    p = out / "progress.json"
    return read_json(p) if p.exists() else []


def _wall_at(progress: list[list[float]], steps: int) -> float:
    """The training wall time [s] recorded at ``steps`` (the latest entry not after it)."""
    w = [wall for s, wall in progress if s <= steps]
    return float(w[-1]) if w else 0.0


def _record_progress(out: Path, progress: list[list[float]], steps: int, wall: float) -> None:
    progress.append([int(steps), float(wall)])
    write_atomic(out / "progress.json", json.dumps(progress) + "\n")


def _prune_replay_buffers(ck: Path) -> None:
    """Keep the newest replay buffer of the checkpoints only (each is tens of MB)."""
    bufs = sorted(ck.glob("*_replay_buffer_*_steps.pkl"), key=lambda p: checkpoint_parts(p)[1])
    for p in bufs[:-1]:
        p.unlink(missing_ok=True)


def _checkpoint_callback(cfg: TrainConfig, out: Path) -> Any:
    return checkpoint_callback(
        max(cfg.checkpoint_freq // cfg.n_envs, 1),
        out / "checkpoints",
        cfg.algo,
        replay_buffer=cfg.algo in ("sac", "td3"),
    )


class _EverySteps:
    """True whenever the env-step count crosses a multiple of ``every`` (resumable)."""

    def __init__(self, every: int, done: int = 0) -> None:
        self.every = int(every)
        self.next = (int(done) // self.every + 1) * self.every

    def __call__(self, steps: int) -> bool:
        if steps < self.next:
            return False
        while self.next <= steps:
            self.next += self.every
        return True


def _progress_callback(
    out: Path, t0: float, wall0: float, progress: list, every: int, done: int
) -> Any:
    """A callback recording (env steps, cumulative training wall time [s]) every ``every`` steps."""
    from stable_baselines3.common.callbacks import BaseCallback

    class _Progress(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.due = _EverySteps(every, done)

        def _on_step(self) -> bool:
            if self.due(int(self.num_timesteps)):
                wall = wall0 + time.perf_counter() - t0
                _record_progress(out, progress, int(self.num_timesteps), wall)
                _prune_replay_buffers(out / "checkpoints")
            return True

    return _Progress()


def _check_resumable(ck: dict[str, Any], algo: str) -> None:
    """A checkpoint must hold the statistics (and, off-policy, the replay buffer) to resume."""
    if ck["vecnormalize"] is None:
        legacy = [p for p in vecnormalize_candidates(Path(ck["model"]), "pkl") if p.exists()]
        hint = f" ({legacy[0]} is a pickle: it is not loaded, see docs/agents.md)" if legacy else ""
        raise ValueError(f"resume: no VecNormalize statistics beside {ck['model']}{hint}")
    if algo in ("sac", "td3") and ck["replay_buffer"] is None:
        raise ValueError(f"resume: no replay buffer beside {ck['model']} ({algo} needs it)")


def validation_callback(*args: Any, **kwargs: Any) -> Any:
    """A :class:`ValidationCallback` (its arguments) as an SB3 callback; SB3 is imported here."""
    from stable_baselines3.common.callbacks import BaseCallback

    cls = type("ValidationCallback", (ValidationCallback, BaseCallback), {})
    return cls(*args, **kwargs)


class ValidationCallback:
    """Evaluation on the same fixed validation episodes every time.

    Whenever the env steps (all envs) reach a multiple of ``eval_freq`` (so that runs, and
    a run resumed from a checkpoint, validate at the same steps) the current policy acts
    deterministically, its observation normalised with the training env's current
    statistics, on the episodes ``env.reset(seed=s)`` for ``s`` in
    :func:`iceship_env.seeds.validation_seeds` (disjoint from every training and benchmark
    seed), each ``max_episode_steps`` long. Written to ``out/eval/evaluations.npz``:
    ``timesteps`` (E,), ``wall_s`` (E,) [s] (cumulative training wall time), ``results``
    (E, n) returns, ``ep_lengths`` (E, n) [steps], ``survived`` (E, n), ``max_offset_m``
    (E, n) [m]; the best mean return's model goes to ``out/best/`` with its statistics.
    """

    def __init__(
        self,
        cfg: TrainConfig,
        train_env: Any,
        out: Path,
        eval_freq: int,
        t0: float,
        wall0: float = 0.0,
        done: int = 0,
    ) -> None:
        super().__init__()  # BaseCallback's, in the class that validation_callback makes
        self.cfg, self.train_env, self.out, self.eval_freq = cfg, train_env, out, eval_freq
        self.t0, self.wall0 = t0, wall0
        self.episodes = _validation_episodes(cfg)
        self.seeds = [s for _, s in self.episodes]
        ranks = sorted({k for k, _ in self.episodes})
        val = cfg.wrap_kwargs(training=False)  # the time limit as registered
        self.envs = {k: make_env_fn(cfg.make_kwargs(k), val, cfg.env_id)() for k in ranks}
        self.path = out / "eval" / "evaluations.npz"
        self.log: dict[str, list] = {k: [] for k in EVAL_KEYS}
        if done and self.path.exists():
            d = np.load(self.path)
            keep = np.asarray(d["timesteps"]) <= done  # not the abandoned stretch after it
            self.log = {k: [np.asarray(x) for x in d[k][keep]] for k in EVAL_KEYS if k in d}
        self.due = _EverySteps(eval_freq, done)
        self.best = max((float(np.mean(r)) for r in self.log.get("results", [])), default=-np.inf)

    def _on_step(self) -> bool:
        if self.due(int(self.num_timesteps)):
            self.evaluate()
        return True

    def evaluate(self) -> float:
        """Run the validation episodes now; returns their mean return."""
        rets, lens, surv, offs = [], [], [], []
        for k, s in self.episodes:
            env = self.envs[k]
            obs, _ = env.reset(seed=int(s))
            ret, n, off = 0.0, 0, 0.0
            while True:
                o = self.train_env.normalize_obs(batch(obs))
                a, _ = self.model.predict(o, deterministic=True)
                act = np.asarray(a).reshape(env.action_space.shape)
                obs, r, term, trunc, info = env.step(act)
                ret += float(r)
                n += int(info.get(HOLD_STEPS_KEY, 1))  # env steps, held decisions included
                off = max(off, float(info.get("offset", 0.0)))
                if term or trunc:
                    break
            rets.append(ret)
            lens.append(n)
            surv.append(not term)
            offs.append(off)
        wall = self.wall0 + time.perf_counter() - self.t0
        row = {
            "timesteps": int(self.num_timesteps),
            "wall_s": wall,
            "results": rets,
            "ep_lengths": lens,
            "survived": surv,
            "max_offset_m": offs,
        }
        for k in EVAL_KEYS:
            self.log.setdefault(k, []).append(np.asarray(row[k]))
        with atomic_path(self.path) as tmp, open(tmp, "wb") as f:
            np.savez(f, **{k: np.asarray(v) for k, v in self.log.items()})
        mean = float(np.mean(rets))
        self.logger.record("eval/mean_reward", mean)
        self.logger.record("eval/survival", float(np.mean(surv)))
        if mean > self.best:
            self.best = mean
            save_model(self.model, self.out / "best" / "best_model.zip")
            save_stats(self.train_env, self.out / "best" / STATS_FILE)
            best = {"timesteps": int(self.num_timesteps), "mean_return": mean, "returns": rets}
            write_atomic(self.out / "best" / "best.json", json.dumps(best, indent=1) + "\n")
        if self.verbose or self.cfg.verbose:
            print(
                f"validation at {self.num_timesteps} steps: return {mean:.1f}, "
                f"survival {np.mean(surv):.2f}"
            )
        return mean


#: The arrays of ``eval/evaluations.npz`` (:class:`ValidationCallback`).
EVAL_KEYS = ("timesteps", "wall_s", "results", "ep_lengths", "survived", "max_offset_m")


def _last_eval(path: Path) -> float | None:
    if not path.exists():
        return None
    d = np.load(path)
    return float(d["results"][-1].mean()) if len(d["results"]) else None


def _monitor_episodes(out: Path) -> tuple[np.ndarray, np.ndarray]:
    """(env steps at each training episode's end, its return), all segments in order."""
    steps, rets, offset = [], [], 0.0
    dirs = [out / "monitor"] + sorted(
        (out / "monitor").glob("from_*"), key=lambda d: int(d.name.split("_")[1])
    )
    for d in dirs:
        if d.name.startswith("from_"):
            offset = float(d.name.split("_")[1])
        t, ln, r = [], [], []
        for f in sorted(d.glob("*.monitor.csv")):
            rows = np.genfromtxt(f, delimiter=",", skip_header=2, ndmin=2)
            if rows.size:
                r.append(rows[:, 0])
                ln.append(rows[:, 1])
                t.append(rows[:, 2])
        if r:
            order = np.argsort(np.concatenate(t), kind="stable")
            steps.append(offset + np.cumsum(np.concatenate(ln)[order]))
            rets.append(np.concatenate(r)[order])
    if not rets:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(steps), np.concatenate(rets)


def load_evaluations(run_dir: str | Path) -> dict[str, np.ndarray]:
    """The validation record of a run (``eval/evaluations.npz``, :data:`EVAL_KEYS`)."""
    p = Path(run_dir) / "eval" / "evaluations.npz"
    if not p.exists():
        raise ValueError(f"no validation record {p}")
    try:
        with np.load(p) as d:
            return {k: np.asarray(d[k]) for k in d.files}
    except (OSError, ValueError, zipfile.BadZipFile) as e:
        raise ValueError(f"{p} cannot be read: {e}") from None


def plot_learning_curve(out: Path) -> Path:
    """learning_curve.png: training returns (Monitor) and the fixed validation, vs env steps."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    st, ret = _monitor_episodes(Path(out))
    if ret.size:
        ax.plot(st, ret, ".", ms=3, alpha=0.5, label="training episodes (Monitor)")
    ev = Path(out) / "eval" / "evaluations.npz"
    if ev.exists():
        d = np.load(ev)
        res = d["results"]
        ax.errorbar(
            d["timesteps"],
            res.mean(1),
            yerr=res.std(1),
            fmt="o-",
            label=f"validation ({res.shape[1]} fixed episodes, mean ± sd)",
        )
    ax.set_xlabel("env steps")
    ax.set_ylabel("episode return")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    p = Path(out) / "learning_curve.png"
    save_figure(fig, p, dpi=110)
    return p


def learning_curves(run_dirs: list[str | Path]) -> dict[str, np.ndarray]:
    """Validation curves of several training seeds of one configuration, on common steps.

    Each run's curve is its mean validation return per evaluation; the runs are compared at
    the evaluation steps that they all reached (equal ``eval_freq``).

    Returns:
        ``timesteps`` (E,) [steps], ``wall_s`` (E,) mean cumulative wall time [s],
        ``mean`` and ``sd`` (E,) over the runs of the mean return, ``runs`` (R, E),
        ``survival`` (E,) mean validation survival.
    """
    if not run_dirs:
        raise ValueError("run_dirs must name at least one run")
    evs = [load_evaluations(d) for d in run_dirs]
    for d, e in zip(run_dirs, evs, strict=True):
        missing = [k for k in EVAL_KEYS if k not in e]
        if missing:
            raise ValueError(f"{d}: the validation record lacks {missing} (an older format)")
    common = sorted(set.intersection(*(set(e["timesteps"].tolist()) for e in evs)))
    if not common:
        raise ValueError("the runs share no evaluation step (different eval_freq?)")
    runs, walls, surv = [], [], []
    for e in evs:
        idx = [int(np.flatnonzero(e["timesteps"] == t)[-1]) for t in common]
        runs.append(e["results"][idx].mean(1))
        walls.append(e["wall_s"][idx])
        surv.append(e["survived"][idx].mean(1))
    r = np.asarray(runs)
    return {
        "timesteps": np.asarray(common),
        "wall_s": np.asarray(walls).mean(0),
        "mean": r.mean(0),
        "sd": r.std(0, ddof=1) if len(runs) > 1 else np.zeros(len(common)),
        "runs": r,
        "survival": np.asarray(surv).mean(0),
    }


def plot_learning_curves(
    groups: dict[str, list[str | Path]], path: str | Path, reference: dict[str, float] | None = None
) -> Path:
    """Validation return, mean ± sd over training seeds, vs env steps and vs wall time.

    Args:
        groups: label -> the run directories of that configuration (its training seeds).
        path: the PNG to write.
        reference: label -> a horizontal line (e.g. the baseline's validation return).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4))
    axs = fig.subplots(1, 2, sharey=True)
    for label, dirs in groups.items():
        c = learning_curves(list(dirs))
        n = len(dirs)
        for ax, x in zip(axs, (c["timesteps"], c["wall_s"] / 3600.0), strict=True):
            (ln,) = ax.plot(x, c["mean"], "o-", ms=3, label=f"{label} ({n} seed{'s' * (n > 1)})")
            ax.fill_between(
                x, c["mean"] - c["sd"], c["mean"] + c["sd"], color=ln.get_color(), alpha=0.2
            )
    for label, v in (reference or {}).items():
        for ax in axs:
            ax.axhline(v, ls="--", c="k", lw=0.8)
        axs[0].text(
            0.01, v, f" {label}", va="bottom", fontsize=7, transform=axs[0].get_yaxis_transform()
        )
    axs[0].set_xlabel("env steps")
    axs[1].set_xlabel("training wall time [h]")
    axs[0].set_ylabel("validation return (fixed episodes)")
    for ax in axs:
        ax.grid(alpha=0.3)
    axs[0].legend(fontsize=7)
    fig.tight_layout()
    p = Path(path)
    writable_dir(p.parent, "--out")
    save_figure(fig, p, dpi=110)
    return p


def export_policy(model: str | Path, out: str | Path, card: str | None = None) -> Path:
    """Copy a trained policy into a directory that ``SB3Agent`` loads (e.g. ``agents/pretrained``).

    Written: ``model.zip``, ``vecnormalize.json`` (the statistics the model was trained
    with, :func:`agents.checkpoints.vecnormalize_candidates`), ``config.json`` (its run's
    configuration: the residual and frame stack that make up its input; for a run's best
    model also ``model_validation``, the steps and validation returns it was kept at) and,
    if given, ``README.md`` (``card``: what it is and how it scores).

    Args:
        model: the model ``.zip`` (a run's ``model.zip``, ``best/best_model.zip`` or a
            checkpoint).
        out: the directory to write.
        card: the model card's markdown text.

    Returns:
        The written model's path.
    """
    src = Path(model)
    if not src.is_file():
        raise ValueError(f"model: no file {src}")
    cfg = src.with_name("config.json")
    if not cfg.is_file():
        raise ValueError(f"model: no config.json beside {src}")
    vn = next((c for c in vecnormalize_candidates(src) if c.exists()), None)
    if vn is None:
        raise ValueError(f"model: no VecNormalize statistics beside {src}")
    dst = Path(out)
    dst.mkdir(parents=True, exist_ok=True)
    import shutil

    with atomic_path(dst / "model.zip") as tmp:
        shutil.copyfile(src, tmp)
    with atomic_path(dst / STATS_FILE) as tmp:
        shutil.copyfile(vn, tmp)
    saved = read_json(cfg)
    for k in ("out", "model_path", "vecnormalize_path", "tensorboard_log"):
        saved.pop(k, None)  # paths of the machine it was trained on
    saved["exported_from"] = src.name
    best = src.with_name("best.json")
    if src.name == "best_model.zip" and best.is_file():
        saved["model_validation"] = read_json(best)  # its steps and returns
    write_atomic(dst / "config.json", json.dumps(saved, indent=2, default=repr) + "\n")
    if card is not None:
        write_atomic(dst / "README.md", card)
    return dst / "model.zip"
