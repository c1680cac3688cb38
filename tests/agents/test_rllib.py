"""RLlib PPO smoke test: a few hundred steps on local Ray, checkpoint, reload, evaluate.

The argument checks run without Ray (they fail before Ray is imported).
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

# found, not imported (find_spec("ray.rllib") would import ray): Ray is imported by
# train_rllib, after sim.study.backends has set up a loopback-only node
_RAY = importlib.util.find_spec("ray")
HAS_RLLIB = (
    _RAY is not None
    and any((Path(p) / "rllib").is_dir() for p in _RAY.submodule_search_locations or ())
    and importlib.util.find_spec("tree") is not None  # dm_tree: of the rllib extra only
)
needs_rllib = pytest.mark.skipif(
    not HAS_RLLIB, reason="ray[rllib] is not installed (pip install -e .[rllib]); .ci/run has it"
)

from agents.cli import main  # noqa: E402
from agents.evaluate import RLlibAgent, is_rllib_checkpoint  # noqa: E402
from agents.rllib_train import train_rllib  # noqa: E402  (imports Ray lazily)
from agents.train import TrainConfig  # noqa: E402

SMALL = {"domain": (100.0, 60.0)}


@needs_rllib
def test_rllib_ppo_train_checkpoint_reload_evaluate(tmp_path):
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
    # `iceship evaluate --agent DIR` recognises the checkpoint and runs it
    ev = tmp_path / "ev"
    rc = main(["evaluate", "--agent", str(out), "--episodes", "1", "--max-steps", "5",
               "--domain", "100", "60", "--out", str(ev), "--no-plots", "--quiet"])  # fmt: skip
    assert rc == 0
    m = json.loads((ev / "metrics.json").read_text())
    assert m["agent"] == str(out) and m["episodes"][0]["length_s"] == 5.0


def test_rllib_rejects_other_algos(tmp_path):
    with pytest.raises(ValueError, match="rllib trains"):
        train_rllib(TrainConfig(algo="sac", out=str(tmp_path)))


def test_rllib_rejects_unknown_hyperparams(tmp_path):
    with pytest.raises(ValueError, match="not RLlib PPO keys"):
        train_rllib(TrainConfig(algo="ppo", out=str(tmp_path), hyperparams={"n_steps": 64}))


def test_not_a_checkpoint(tmp_path):
    with pytest.raises(ValueError, match="not an RLlib checkpoint"):
        RLlibAgent(tmp_path)
