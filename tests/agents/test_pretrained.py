"""The shipped policy (agents/pretrained): it loads, and acts for one short episode."""

import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401

pytest.importorskip("stable_baselines3")

from agents.evaluate import PRETRAINED_DIR, SB3Agent, make_agent, run_episode  # noqa: E402


def test_shipped_files_and_size():
    for f in ("model.zip", "vecnormalize.json", "config.json", "README.md"):
        assert (PRETRAINED_DIR / f).is_file(), f
    total = sum((PRETRAINED_DIR / f).stat().st_size for f in ("model.zip", "vecnormalize.json"))
    assert total < 5 * 2**20  # a few MB at most
    cfg = json.loads((PRETRAINED_DIR / "config.json").read_text())
    assert cfg["algo"] in ("sac", "ppo", "td3")
    assert not any(str(v).startswith("/") for v in cfg.values() if isinstance(v, str))


def test_pretrained_runs_one_short_episode(tmp_path, monkeypatch):
    cfg = json.loads((PRETRAINED_DIR / "config.json").read_text())
    env = gym.make(
        "PackIceShip-v0",
        preset=cfg["env_kwargs"].get("preset", "moderate"),
        mooring=cfg["mooring"],
        max_episode_steps=3,
    )
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pretrained").write_text("not a model")  # the reserved name wins over paths
    agent = make_agent("pretrained", env)
    assert isinstance(agent, SB3Agent) and agent.vecnorm is not None
    m = run_episode(env, agent, seed=2**31 + 5)["metrics"]
    assert m["length_s"] == 3.0 * env.unwrapped.dt
    assert np.isfinite(m["episode_return"])
