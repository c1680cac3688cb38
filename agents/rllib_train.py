"""Train PPO with RLlib (Ray's new API stack) on any of the project's envs, locally or on a cluster.

``train_rllib(TrainConfig(algo="ppo", n_envs=K, ...), address=...)``: ``K`` env runners
(Ray actors of one CPU each) sample episodes of ``cfg.env_id``; the learner runs in this
process. The env reaches the runners through ``ray.tune.registry.register_env`` under its
Gymnasium id with :func:`make_env`, which imports :mod:`iceship_env` there (Gymnasium's
registry does not travel to Ray's workers). A ``Dict`` observation (``PackIceTransit-v0``'s)
is flattened by RLlib's ``FlattenObservations`` env-to-module connector. Without
``address`` a local Ray instance bound to 127.0.0.1 is started
(:func:`sim.study.backends.ray_init`) and stopped at the end.

Written into ``out``: the final RLlib checkpoint (``out`` itself: ``rllib_checkpoint.json``,
``learner_group/``, ``env_runner/``, ...; ``iceship evaluate --agent OUT`` runs it through
:class:`agents.evaluate.RLlibAgent`), ``checkpoints/step_<N>/`` every
``checkpoint_freq`` env steps, ``tb/`` (TensorBoard scalars of every iteration's results,
against sampled env steps) and ``config.json`` (the run's configuration and summary).
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from sim.study.outputs import write_atomic

from .extras import has_module
from .train import TrainConfig

#: The env of a run that names none (each env is registered in Ray's registry under its
#: Gymnasium id).
RLLIB_ENV = "PackIceShip-v0"
RLLIB_ALGOS = ("ppo",)

#: PPO defaults (RLlib's key names; ``train_batch_size`` is per learner, of which there is
#: one, in this process). Overridden by ``TrainConfig.hyperparams``.
RLLIB_DEFAULT_HYPERPARAMS: dict[str, Any] = {
    "train_batch_size": 4000,
    "minibatch_size": 128,
    "num_epochs": 10,
    "lr": 3e-4,
    "gamma": 0.99,
    "lambda_": 0.95,
    "clip_param": 0.2,
    "entropy_coeff": 0.0,
    "fcnet_hiddens": [64, 64],
}


def make_env(env_config: dict[str, Any], env_id: str = RLLIB_ENV) -> Any:
    """The env of one RLlib env runner: ``gym.make(env_id, **env_config)``.

    Runs in the runner's process: imports :mod:`iceship_env` (registering the envs) there.

    Args:
        env_config: the ``gym.make`` keyword arguments (RLlib's ``EnvContext``, a dict).
        env_id: the Gymnasium id (bound with ``functools.partial`` at registration).
    """
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    import gymnasium as gym

    import iceship_env  # noqa: F401  (registers the envs)

    return gym.make(env_id, **dict(env_config))


def flatten_connector(env: Any = None, spaces: Any = None, device: Any = None) -> Any:
    """The env-to-module connector of a ``Dict`` observation: RLlib's ``FlattenObservations``."""
    from ray.rllib.connectors.env_to_module import FlattenObservations

    return FlattenObservations()


def observation_is_dict(env_id: str, env_kwargs: dict[str, Any]) -> bool:
    """Whether the env's observation space is a ``Dict`` (an env made here, not reset)."""
    from .spaces import is_dict

    env = make_env(env_kwargs, env_id)
    try:
        return is_dict(env.observation_space)
    finally:
        env.close()


def rllib_hyperparams(cfg: TrainConfig) -> dict[str, Any]:
    """:data:`RLLIB_DEFAULT_HYPERPARAMS` with ``cfg.hyperparams`` applied (unknown keys raise)."""
    unknown = sorted(set(cfg.hyperparams) - set(RLLIB_DEFAULT_HYPERPARAMS))
    if unknown:
        raise ValueError(
            f"hyperparams {unknown} are not RLlib PPO keys here: "
            f"{sorted(RLLIB_DEFAULT_HYPERPARAMS)}"
        )
    hp = dict(RLLIB_DEFAULT_HYPERPARAMS)
    hp.update(cfg.hyperparams)
    return hp


def build_ppo_config(cfg: TrainConfig, dict_obs: bool = False) -> Any:
    """The RLlib ``PPOConfig`` of a run (new API stack: RLModule, Learner, EnvRunner).

    Args:
        cfg: the run.
        dict_obs: the env observes a ``Dict``: flattened by :func:`flatten_connector`.
    """
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    hp = rllib_hyperparams(cfg)
    batch = int(hp["train_batch_size"])
    runners = int(cfg.n_envs)
    flat = {"env_to_module_connector": flatten_connector} if dict_obs else {}
    return (
        PPOConfig()
        .environment(cfg.env_id, env_config=cfg.make_kwargs())
        .framework("torch")
        .env_runners(
            num_env_runners=runners,
            num_envs_per_env_runner=1,
            num_cpus_per_env_runner=1,
            # each runner's share of a batch, so that one iteration samples about `batch`
            rollout_fragment_length=max(1, math.ceil(batch / runners)),
            **flat,
        )
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=batch,
            minibatch_size=min(int(hp["minibatch_size"]), batch),
            num_epochs=int(hp["num_epochs"]),
            lr=float(hp["lr"]),
            gamma=float(hp["gamma"]),
            lambda_=float(hp["lambda_"]),
            clip_param=float(hp["clip_param"]),
            entropy_coeff=float(hp["entropy_coeff"]),
        )
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(hp["fcnet_hiddens"])))
        .debugging(seed=int(cfg.seed))
    )


def _scalars(d: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """The finite numbers of a nested result dict, keys joined with "/"."""
    out: dict[str, float] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_scalars(v, key + "/"))
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            out[key] = float(v)
    return out


def train_rllib(cfg: TrainConfig, address: str | None = None) -> dict[str, Any]:
    """Train RLlib PPO on ``cfg.env_id``; returns the run summary (also ``out/config.json``).

    Args:
        cfg: the run (``algo`` "ppo"; ``n_envs``: env runners; ``timesteps``: env steps,
            rounded up to whole iterations of ``train_batch_size``; ``checkpoint_freq``: env
            steps between checkpoints, 0: the final one only; ``hyperparams``: overrides of
            :data:`RLLIB_DEFAULT_HYPERPARAMS`). ``eval_freq`` is not used (evaluate the
            checkpoints with ``iceship evaluate --agent DIR``).
        address: a running Ray cluster (``HOST:PORT`` or ``"auto"``); None: local Ray on
            127.0.0.1 with ``n_envs`` CPUs.

    Returns:
        The saved config with ``checkpoint`` (= ``out``), ``checkpoints``, ``wall_s``,
        ``env_steps`` (sampled), ``iterations`` and ``final_return_mean`` (the mean return
        of the episodes of the last iterations, None if none ended).
    """
    if cfg.algo not in RLLIB_ALGOS:
        raise ValueError(f"--backend rllib trains {RLLIB_ALGOS} only, got algo {cfg.algo!r}")
    if cfg.timesteps < 1 or cfg.n_envs < 1:
        raise ValueError("timesteps and n_envs must be >= 1")
    hp = rllib_hyperparams(cfg)
    from .tasks import task

    task(cfg.env_id)  # a ValueError naming the known ids, before Ray starts
    from sim.study.backends import import_ray, on_loopback, ray_init

    ray = import_ray(local=on_loopback(address))  # before RLlib imports Ray
    from ray.rllib.utils.metrics import (
        ENV_RUNNER_RESULTS,
        EPISODE_RETURN_MEAN,
        NUM_ENV_STEPS_SAMPLED_LIFETIME,
    )
    from ray.tune.registry import register_env

    out = Path(cfg.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    (out / "checkpoints").mkdir(exist_ok=True)
    writer = None
    if cfg.tensorboard and has_module("tensorboard"):
        from torch.utils.tensorboard import SummaryWriter

        writer = SummaryWriter(str(out / "tb" / "ppo"))
    started = ray_init(address, cfg.n_envs)
    algo = None
    try:
        import functools

        register_env(cfg.env_id, functools.partial(make_env, env_id=cfg.env_id))
        dict_obs = observation_is_dict(cfg.env_id, cfg.make_kwargs())
        algo = build_ppo_config(cfg, dict_obs).build_algo()
        config = asdict(cfg)
        config.update({
            "backend": "rllib",
            "max_episode_steps": cfg.episode_steps,  # the env's default resolved
            "address": address,
            "env_id": cfg.env_id,
            "flatten_observations": dict_obs,
            "env_kwargs_full": {k: repr(v) for k, v in cfg.make_kwargs().items()},
            "hyperparams_full": hp,
            "ray_version": ray.__version__,
            "python": platform.python_version(),
            "tensorboard_log": str(out / "tb") if writer else None,
        })  # fmt: skip
        write_atomic(out / "config.json", json.dumps(config, indent=2, default=repr) + "\n")
        from tqdm.auto import tqdm

        bar = tqdm(total=cfg.timesteps, desc="rllib ppo", disable=not cfg.progress_bar)
        t0 = time.perf_counter()
        steps, it, last_ckpt, ret = 0, 0, 0, None
        checkpoints = []
        while steps < cfg.timesteps:
            res = algo.train()
            it += 1
            new = int(res.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, 0))
            bar.update(min(new, cfg.timesteps) - min(steps, cfg.timesteps))
            steps = new
            r = res.get(ENV_RUNNER_RESULTS, {}).get(EPISODE_RETURN_MEAN)
            if r is not None and math.isfinite(float(r)):
                ret = float(r)
            if writer is not None:
                for k, v in _scalars(res).items():
                    writer.add_scalar(k, v, steps)
            if cfg.checkpoint_freq > 0 and steps // cfg.checkpoint_freq > last_ckpt:
                last_ckpt = steps // cfg.checkpoint_freq
                p = out / "checkpoints" / f"step_{steps:09d}"
                algo.save_to_path(str(p))
                checkpoints.append(str(p))
            if cfg.verbose:
                print(f"iteration {it}: {steps} env steps, episode return mean {r}")
        bar.close()
        wall = time.perf_counter() - t0
        algo.save_to_path(str(out))
    finally:
        if writer is not None:
            writer.close()
        if algo is not None:
            algo.stop()
        if started:
            ray.shutdown()
    config.update({
        "checkpoint": str(out),
        "checkpoints": checkpoints,
        "wall_s": wall,
        "env_steps": steps,
        "iterations": it,
        "steps_per_s": steps / wall if wall > 0 else None,
        "final_return_mean": ret,
    })  # fmt: skip
    write_atomic(out / "config.json", json.dumps(config, indent=2, default=repr) + "\n")
    return config
