"""The shipped policy (agents/pretrained): it loads, and acts for one short episode."""

import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401

pytest.importorskip("stable_baselines3")

from policy_checks import assert_shipped  # noqa: E402

from agents.evaluate import PRETRAINED_DIR, SB3Agent, make_agent, run_episode  # noqa: E402


def test_shipped_files_and_size():
    assert assert_shipped(PRETRAINED_DIR)["env_id"] == "PackIceShip-v0"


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


#: The shipped policy's first 8 commands (spread, severe, seed 2**31 + 5), recorded with the
#: code before the MPC became "baseline": the residual keeps its base, the PID with
#: feedforward ("baseline-pid-ff"), so its actions are unchanged.
PRETRAINED_ACTIONS = [
    [-0.004527098499238491, -0.04663177952170372, 0.06848239153623581],
    [0.017903948202729225, -0.017582591623067856, 0.01583331823348999],
    [0.22982661426067352, -0.12682825326919556, -0.06729930639266968],
    [0.6637185215950012, -0.30820655822753906, -0.2676047086715698],
    [1.0, -0.45475316047668457, -0.3149004876613617],
    [0.924882709980011, -0.4141448140144348, -0.18854813277721405],
    [0.9579883217811584, -0.39990994334220886, -0.222989022731781],
    [0.796770453453064, -0.33941736817359924, -0.16761547327041626],
]


def test_pretrained_keeps_its_base_and_its_actions():
    from agents.station_keeping import BaselineController

    cfg = json.loads((PRETRAINED_DIR / "config.json").read_text())
    assert cfg["residual"] == "baseline-pid-ff"
    env = gym.make("PackIceShip-v0", preset="severe", mooring="spread", max_episode_steps=8)
    agent = make_agent("pretrained", env)
    assert type(agent.input.composer.base) is BaselineController
    obs, _ = env.reset(seed=2**31 + 5)
    agent.reset()
    acts = []
    for _ in range(8):
        a = np.asarray(agent(obs), dtype=np.float32)
        acts.append(a)
        obs, *_ = env.step(a)
    np.testing.assert_allclose(np.array(acts), np.array(PRETRAINED_ACTIONS), rtol=0, atol=1e-6)
