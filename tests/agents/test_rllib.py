"""RLlib PPO smoke test: a few hundred steps on local Ray, checkpoint, reload, evaluate."""

import importlib.util
import json

import numpy as np
import pytest

# not imported here: Ray must be imported after sim.backends has set up a loopback-only node
HAS_RLLIB = importlib.util.find_spec("ray") is not None and (
    importlib.util.find_spec("ray.rllib") is not None
)
pytestmark = pytest.mark.skipif(
    not HAS_RLLIB, reason="ray[rllib] is not installed (pip install -e .[rllib]); .ci/run has it"
)

from agents.evaluate import EvalConfig, RLlibAgent, evaluate, is_rllib_checkpoint  # noqa: E402
from agents.train import TrainConfig  # noqa: E402

SMALL = {"domain": (100.0, 60.0)}


def test_rllib_ppo_train_checkpoint_reload_evaluate(tmp_path):
    from agents.rllib_train import train_rllib

    out = tmp_path / "rllib"
    cfg = TrainConfig(
        algo="ppo",
        timesteps=200,
        n_envs=1,
        seed=0,
        out=str(out),
        max_episode_steps=20,
        env_kwargs=SMALL,
        checkpoint_freq=100,
        progress_bar=False,
        hyperparams={
            "train_batch_size": 100,
            "minibatch_size": 50,
            "num_epochs": 1,
            "fcnet_hiddens": [16, 16],
        },
    )
    res = train_rllib(cfg)
    import ray

    assert not ray.is_initialized()  # local Ray stopped after training
    assert res["env_steps"] >= 200 and res["iterations"] >= 2
    assert is_rllib_checkpoint(out) and res["checkpoint"] == str(out.resolve())
    assert len(res["checkpoints"]) >= 2 and all(is_rllib_checkpoint(p) for p in res["checkpoints"])
    saved = json.loads((out / "config.json").read_text())
    assert saved["backend"] == "rllib" and saved["hyperparams_full"]["train_batch_size"] == 100
    assert list((out / "tb").rglob("events.out.tfevents.*"))
    assert res["final_return_mean"] is not None  # 20-step episodes ended within 200 steps

    agent = RLlibAgent(out)
    obs = np.zeros(agent.module.observation_space.shape, dtype=np.float32)
    a = agent(obs)
    assert a.shape == (3,) and a.dtype == np.float32 and np.all(np.abs(a) <= 1.0)
    np.testing.assert_array_equal(agent(obs), a)  # deterministic
    r = evaluate(
        str(out),
        EvalConfig(episodes=1, seed=1, max_steps=5, env_kwargs=SMALL),
        out=tmp_path / "ev",
        plots=False,
        quiet=True,
    )
    assert r["episodes"][0]["length_s"] == 5.0
    assert (tmp_path / "ev" / "metrics.json").exists()


def test_rllib_rejects_other_algos(tmp_path):
    from agents.rllib_train import train_rllib

    with pytest.raises(ValueError, match="rllib trains"):
        train_rllib(TrainConfig(algo="sac", out=str(tmp_path)))


def test_rllib_rejects_unknown_hyperparams(tmp_path):
    from agents.rllib_train import train_rllib

    with pytest.raises(ValueError, match="not RLlib PPO keys"):
        train_rllib(TrainConfig(algo="ppo", out=str(tmp_path), hyperparams={"n_steps": 64}))


def test_not_a_checkpoint(tmp_path):
    with pytest.raises(ValueError, match="not an RLlib checkpoint"):
        RLlibAgent(tmp_path)
