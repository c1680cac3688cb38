"""Train SB3 agents (SAC, PPO, TD3) on ``PackIceShip-v0``.

``train(TrainConfig(...))`` builds ``make_vec_env`` envs (``SubprocVecEnv`` when
``n_envs > 1``; each worker one numba and one torch thread), wraps them in
``VecNormalize`` (observation and reward), and trains with an ``EvalCallback`` (best model
and ``evaluations.npz``), a ``CheckpointCallback``, TensorBoard logs and a progress bar.
Written into ``out``: ``model.zip``, ``vecnormalize.pkl`` (the statistics, beside the
model, as :class:`agents.evaluate.SB3Agent` expects), ``config.json`` (the run's
configuration), ``best/best_model.zip`` (+ its ``vecnormalize.pkl``), ``checkpoints/``,
``monitor/`` (Monitor CSVs), ``eval/evaluations.npz``, ``tb/`` and ``learning_curve.png``.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ALGOS = ("sac", "ppo", "td3")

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
        timesteps: total env steps (all envs) [steps].
        n_envs: parallel envs (``SubprocVecEnv`` when > 1).
        seed: seed of the algo and the envs (env k is seeded ``seed + k``).
        out: output directory.
        max_episode_steps: control steps per training episode.
        mooring: "spread", "turret" or "rigid".
        env_kwargs: other ``gym.make`` keyword arguments.
        hyperparams: overrides of :data:`DEFAULT_HYPERPARAMS` of the algo.
        eval_freq: evaluate every this many env steps (total) [steps]; 0: no EvalCallback.
        eval_episodes: episodes per evaluation.
        eval_seed: seed of the evaluation env (its episodes are seeded from it).
        checkpoint_freq: checkpoint every this many env steps (total) [steps]; 0: none.
        progress_bar: show SB3's progress bar (needs tqdm and rich).
        tensorboard: write TensorBoard logs (needs tensorboard).
        verbose: SB3 verbosity.
    """

    algo: str = "sac"
    timesteps: int = 20_000
    n_envs: int = 1
    seed: int = 0
    out: str = "runs/train"
    max_episode_steps: int = 200
    mooring: str = "spread"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    eval_freq: int = 2000
    eval_episodes: int = 2
    eval_seed: int = 10_000
    checkpoint_freq: int = 5000
    progress_bar: bool = True
    tensorboard: bool = True
    verbose: int = 0


def _env_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    kw = {"mooring": cfg.mooring, "max_episode_steps": int(cfg.max_episode_steps)}
    kw.update(cfg.env_kwargs)
    return kw


def _worker_init() -> None:
    """One thread per worker process (numba is set by iceship_env; torch here)."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass


def make_env_fn(env_kwargs: dict[str, Any]) -> Any:
    """A picklable env constructor for ``make_vec_env`` (sets one thread per process)."""
    return _EnvFactory(dict(env_kwargs))


class _EnvFactory:
    """Picklable ``gym.make("PackIceShip-v0", **kwargs)`` for subprocess workers."""

    def __init__(self, kwargs: dict[str, Any]) -> None:
        self.kwargs = kwargs

    def __call__(self, **extra: Any) -> Any:
        _worker_init()
        import gymnasium as gym

        import iceship_env  # noqa: F401

        kw = dict(self.kwargs)
        kw.update(extra)
        return gym.make("PackIceShip-v0", **kw)


class MissingExtraError(ImportError, ValueError):
    """A package of an optional extra is not installed (a ValueError too: the CLI's exit 2)."""


def require_sb3() -> Any:
    """The ``stable_baselines3`` module, or a message naming the extra that installs it.

    Raises:
        MissingExtraError: stable-baselines3 (or torch) is missing: ``pip install -e .[train]``.
    """
    try:
        import stable_baselines3 as sb3
    except ImportError as e:
        raise MissingExtraError(
            f"training and SB3 models need the 'train' extra ({e.name or e}): "
            "pip install -e .[train]  (stable-baselines3, torch, tensorboard, rich)"
        ) from None
    return sb3


def _has(mod: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(mod) is not None


def train(cfg: TrainConfig) -> dict[str, Any]:
    """Train an agent; returns the run summary (also in ``out/config.json``).

    Args:
        cfg: the run's configuration.

    Returns:
        The saved config with ``model_path``, ``vecnormalize_path``, ``wall_s`` and
        ``final_eval`` (mean reward of the last evaluation, if any).
    """
    if cfg.algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {cfg.algo!r}")
    if cfg.timesteps < 1 or cfg.n_envs < 1:
        raise ValueError("timesteps and n_envs must be >= 1")
    sb3 = require_sb3()
    _worker_init()
    from stable_baselines3.common.callbacks import (
        CallbackList,
        CheckpointCallback,
    )
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    for sub in ("monitor", "eval", "checkpoints", "best"):
        (out / sub).mkdir(exist_ok=True)
    env_fn = make_env_fn(_env_kwargs(cfg))
    vec_cls = SubprocVecEnv if cfg.n_envs > 1 else DummyVecEnv
    vec_kw = {"start_method": "spawn"} if cfg.n_envs > 1 else None
    venv = make_vec_env(
        env_fn,
        n_envs=cfg.n_envs,
        seed=cfg.seed,
        monitor_dir=str(out / "monitor"),
        vec_env_cls=vec_cls,
        vec_env_kwargs=vec_kw,
    )
    gamma = float({**DEFAULT_HYPERPARAMS[cfg.algo], **cfg.hyperparams}.get("gamma", 0.99))
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=gamma)
    callbacks = []
    if cfg.eval_freq > 0:
        eval_env = make_vec_env(env_fn, n_envs=1, seed=cfg.eval_seed)
        eval_env = VecNormalize(eval_env, norm_obs=True, norm_reward=False, training=False)
        callbacks.append(_SyncNormEval(
            venv,
            eval_env,
            n_eval_episodes=cfg.eval_episodes,
            eval_freq=max(cfg.eval_freq // cfg.n_envs, 1),
            best_model_save_path=str(out / "best"),
            log_path=str(out / "eval"),
            deterministic=True,
            verbose=cfg.verbose,
        ))  # fmt: skip
    if cfg.checkpoint_freq > 0:
        callbacks.append(
            CheckpointCallback(
                save_freq=max(cfg.checkpoint_freq // cfg.n_envs, 1),
                save_path=str(out / "checkpoints"),
                name_prefix=cfg.algo,
                save_vecnormalize=True,
            )
        )
    hp = dict(DEFAULT_HYPERPARAMS[cfg.algo])
    hp.update(cfg.hyperparams)
    algo_cls = {"sac": sb3.SAC, "ppo": sb3.PPO, "td3": sb3.TD3}[cfg.algo]
    if cfg.algo == "td3" and "action_noise" not in hp:
        from stable_baselines3.common.noise import NormalActionNoise

        hp["action_noise"] = NormalActionNoise(np.zeros(3), 0.1 * np.ones(3))
    tb = str(out / "tb") if cfg.tensorboard and _has("tensorboard") else None
    model = algo_cls(
        "MlpPolicy",
        venv,
        seed=cfg.seed,
        tensorboard_log=tb,
        verbose=cfg.verbose,
        device="cpu",
        **hp,
    )
    config = asdict(cfg)
    config.update({
        "env_id": "PackIceShip-v0",
        "env_kwargs_full": {k: repr(v) for k, v in _env_kwargs(cfg).items()},
        "hyperparams_full": {k: repr(v) for k, v in hp.items()},
        "vec_env": vec_cls.__name__,
        "sb3_version": sb3.__version__,
        "python": platform.python_version(),
        "tensorboard_log": tb,
    })  # fmt: skip
    (out / "config.json").write_text(json.dumps(config, indent=2, default=repr) + "\n")
    t0 = time.perf_counter()
    bar = cfg.progress_bar and _has("tqdm") and _has("rich")
    model.learn(
        total_timesteps=int(cfg.timesteps),
        callback=CallbackList(callbacks) if callbacks else None,
        progress_bar=bar,
        tb_log_name=cfg.algo,
    )
    wall = time.perf_counter() - t0
    model_path = out / "model.zip"
    model.save(str(model_path))
    venv.save(str(out / "vecnormalize.pkl"))
    best = out / "best" / "best_model.zip"
    if best.exists() and not (out / "best" / "vecnormalize.pkl").exists():
        shutil.copy(out / "vecnormalize.pkl", out / "best" / "vecnormalize.pkl")
    if best.exists():
        shutil.copy(out / "config.json", out / "best" / "config.json")
    venv.close()
    config.update({
        "model_path": str(model_path),
        "vecnormalize_path": str(out / "vecnormalize.pkl"),
        "wall_s": wall,
        "steps_per_s": cfg.timesteps / wall if wall > 0 else None,
        "final_eval": _last_eval(out / "eval" / "evaluations.npz"),
    })  # fmt: skip
    (out / "config.json").write_text(json.dumps(config, indent=2, default=repr) + "\n")
    try:
        plot_learning_curve(out)
    except Exception as e:  # noqa: BLE001 - a missing plot must not lose the model
        print(f"learning curve not plotted: {e}")
    return config


class _SyncNormEval:
    """EvalCallback whose eval env uses the training env's current VecNormalize statistics.

    (SB3's EvalCallback syncs them too; this also saves them beside the best model.)
    """

    def __new__(cls, train_env: Any, eval_env: Any, **kwargs: Any) -> Any:  # noqa: D102
        from stable_baselines3.common.callbacks import EvalCallback

        class _CB(EvalCallback):
            def _on_step(self) -> bool:
                best_before = self.best_mean_reward
                ok = super()._on_step()
                if self.best_model_save_path and self.best_mean_reward > best_before:
                    train_env.save(os.path.join(self.best_model_save_path, "vecnormalize.pkl"))
                return ok

        return _CB(eval_env, **kwargs)


def _last_eval(path: Path) -> float | None:
    if not path.exists():
        return None
    d = np.load(path)
    return float(d["results"][-1].mean()) if len(d["results"]) else None


def plot_learning_curve(out: Path) -> Path:
    """learning_curve.png: Monitor episode returns (and the evaluations) vs env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps, rets, lens = [], [], []
    for f in sorted((out / "monitor").glob("*.monitor.csv")):
        rows = np.genfromtxt(f, delimiter=",", skip_header=2, ndmin=2)
        if rows.size:
            rets.append(rows[:, 0])
            lens.append(rows[:, 1])
            steps.append(rows[:, 2])
    fig, ax = plt.subplots(figsize=(7, 4))
    if rets:
        t = np.concatenate(steps)
        order = np.argsort(t)
        ln = np.concatenate(lens)[order]
        r = np.concatenate(rets)[order]
        ax.plot(np.cumsum(ln), r, ".", ms=3, alpha=0.5, label="training episodes (Monitor)")
    ev = out / "eval" / "evaluations.npz"
    if ev.exists():
        d = np.load(ev)
        res = d["results"]
        ax.errorbar(d["timesteps"], res.mean(1), yerr=res.std(1), fmt="o-", label="evaluation")
    ax.set_xlabel("env steps")
    ax.set_ylabel("episode return")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    p = out / "learning_curve.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return p
