"""Training smoke test: a few hundred PPO steps, save, load, evaluate one short episode."""

import json

import pytest

pytest.importorskip("stable_baselines3")

from agents.evaluate import EvalConfig, SB3Agent, evaluate  # noqa: E402
from agents.train import TrainConfig, train  # noqa: E402

SMALL = {"domain": (120.0, 80.0)}


def test_train_save_load_evaluate(tmp_path):
    out = tmp_path / "ppo"
    cfg = TrainConfig(
        algo="ppo",
        timesteps=128,
        n_envs=1,
        seed=0,
        out=str(out),
        max_episode_steps=20,
        env_kwargs=SMALL,
        eval_freq=128,
        eval_episodes=1,
        checkpoint_freq=64,
        progress_bar=False,
        hyperparams={
            "n_steps": 64,
            "batch_size": 32,
            "n_epochs": 1,
            "policy_kwargs": {"net_arch": [16, 16]},
        },
    )
    res = train(cfg)
    model = out / "model.zip"
    assert model.exists() and (out / "vecnormalize.json").exists()
    saved = json.loads((out / "config.json").read_text())
    assert saved["algo"] == "ppo" and saved["timesteps"] == 128 and "wall_s" in saved
    assert res["final_eval"] is not None
    assert (out / "eval" / "evaluations.npz").exists()
    assert list((out / "checkpoints").glob("*.zip"))
    assert list((out / "monitor").glob("*.monitor.csv"))
    assert (out / "learning_curve.png").exists()
    agent = SB3Agent(model)
    assert agent.vecnorm is not None
    r = evaluate(
        str(model),
        EvalConfig(episodes=1, seed=1, max_steps=5, env_kwargs=SMALL),
        out=tmp_path / "ev",
        plots=False,
        quiet=True,
    )
    assert r["episodes"][0]["length_s"] == 5.0
    assert (tmp_path / "ev" / "metrics.json").exists()


def test_bad_algo(tmp_path):
    with pytest.raises(ValueError, match="algo"):
        train(TrainConfig(algo="dqn", out=str(tmp_path)))
