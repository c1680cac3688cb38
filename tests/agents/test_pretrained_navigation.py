"""The navigation policy shipped in agents/pretrained/PackIceNavigation-v0: it loads, holds
its decisions, and reproduces the validation return it was selected by."""

import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401
from agents.tasks import NAVIGATION_ENV

pytest.importorskip("stable_baselines3")

from policy_checks import assert_shipped  # noqa: E402

from agents.evaluate import PRETRAINED_DIR, SB3Agent, make_agent, pretrained_model  # noqa: E402

SHIPPED = PRETRAINED_DIR / NAVIGATION_ENV


def _config() -> dict:
    return json.loads((SHIPPED / "config.json").read_text())


def test_shipped_files_size_and_config():
    cfg = assert_shipped(SHIPPED)
    assert cfg["env_id"] == NAVIGATION_ENV
    assert cfg["residual"] == "straight-speed" and cfg["residual_hold"] > 1
    # selected by its validation, never by the benchmark's seeds
    val = cfg["model_validation"]
    assert len(val["returns"]) == len(cfg["validation_seeds"])
    assert val["mean_return"] == pytest.approx(np.mean(val["returns"]), rel=0, abs=1e-9)


def test_pretrained_resolves_by_env_and_holds_its_decision():
    cfg = _config()
    hold = cfg["residual_hold"]
    env = gym.make(NAVIGATION_ENV, preset="severe", max_episode_steps=hold + 2)
    agent = make_agent("pretrained", env)
    assert isinstance(agent, SB3Agent) and agent.path == pretrained_model(NAVIGATION_ENV)
    assert agent.residual == "straight-speed" and agent.residual_scale == cfg["residual_scale"]
    calls = []
    predict = agent.model.predict
    agent.model.predict = lambda o, **kw: calls.append(1) or predict(o, **kw)
    obs, _ = env.reset(seed=2**31 + 7)
    agent.reset()
    for _ in range(hold + 2):
        obs, r, term, _, _ = env.step(np.asarray(agent(obs), dtype=np.float32))
        assert np.isfinite(r) and not term
    assert len(calls) == 2  # decisions at steps 0 and hold: the policy asked twice


@pytest.mark.slow
def test_pretrained_reproduces_its_first_validation_episode():
    """The first validation episode (moderate), whole: the return the model was kept at."""
    from agents.navigation_task import run_navigation_episode

    cfg = _config()
    preset = cfg["presets"][0]
    env = gym.make(NAVIGATION_ENV, preset=preset, max_episode_steps=cfg["max_episode_steps"])
    agent = make_agent("pretrained", env)
    m = run_navigation_episode(env, agent, cfg["validation_seeds"][0])["metrics"]
    assert m["success"]
    # validation summed each decision's 30 rewards first, this sums the steps: round-off only
    assert m["episode_return"] == pytest.approx(cfg["model_validation"]["returns"][0], abs=1e-9)
