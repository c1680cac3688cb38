"""Every env the tools know trains on SB3 and on RLlib, and its model loads in ``iceship evaluate``.

The ids come from :data:`agents.tasks.ENV_IDS` (and every env :mod:`iceship_env` registers
must be among them), so a new env is covered when it is added. Each run is tiny: a few
hundred env steps of short episodes on a small domain, then one short evaluated episode.
The RLlib runs need ``ray[rllib]`` (``.ci/run``'s second venv); without it they skip.
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from agents.cli import ENV_IDS as CLI_ENV_IDS
from agents.cli import main
from agents.tasks import ENV_IDS

_RAY = importlib.util.find_spec("ray")
HAS_RLLIB = (
    _RAY is not None
    and any((Path(p) / "rllib").is_dir() for p in _RAY.submodule_search_locations or ())
    and importlib.util.find_spec("tree") is not None
)
needs_rllib = pytest.mark.skipif(
    not HAS_RLLIB, reason="ray[rllib] is not installed (pip install -e .[rllib]); .ci/run has it"
)
needs_sb3 = pytest.mark.skipif(
    importlib.util.find_spec("stable_baselines3") is None,
    reason="stable-baselines3 is not installed (pip install -e .[train])",
)

#: A small domain per env (an env not listed: its default).
DOMAINS = {"PackIceShip-v0": (120.0, 80.0), "PackIceTransit-v0": (340.0, 130.0)}


def _domain_flags(env_id):
    d = DOMAINS.get(env_id)
    return [] if d is None else ["--domain", f"{d[0]:g}", f"{d[1]:g}"]


def _evaluate(env_id, agent, out):
    """``iceship evaluate --env ID --agent AGENT``, one 4-step episode; its metrics.json."""
    rc = main(["evaluate", "--env", env_id, "--agent", str(agent), "--episodes", "1",
               "--max-steps", "4", *_domain_flags(env_id), "--out", str(out), "--no-plots",
               "--quiet"])  # fmt: skip
    assert rc == 0
    return json.loads((out / "metrics.json").read_text())


def test_every_registered_env_is_known_to_the_tools():
    import gymnasium as gym

    import iceship_env  # noqa: F401

    ours = {k for k, s in gym.registry.items() if str(s.entry_point).startswith("iceship_env")}
    assert ours and ours <= set(ENV_IDS) and CLI_ENV_IDS == ENV_IDS


@needs_sb3
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_trains_every_env_and_evaluates_it(env_id, tmp_path):
    import gymnasium as gym

    import iceship_env  # noqa: F401
    from agents.evaluate import SB3Agent
    from agents.spaces import is_dict, sb3_policy

    out = tmp_path / "sb3"
    hp = {"n_steps": 64, "batch_size": 32, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}}
    rc = main(["train", "--env", env_id, "--algo", "ppo", "--timesteps", "128",
               "--max-episode-steps", "16", *_domain_flags(env_id), "--eval-freq", "128",
               "--eval-episodes", "1", "--checkpoint-freq", "64", "--hyperparams",
               json.dumps(hp), "--out", str(out), "--no-progress-bar"])  # fmt: skip
    assert rc == 0
    saved = json.loads((out / "config.json").read_text())
    assert saved["env_id"] == env_id and saved["final_eval"] is not None
    stats = json.loads((out / "vecnormalize.json").read_text())
    env = gym.make(env_id)
    space = env.observation_space
    env.close()
    agent = SB3Agent(out / "model.zip")
    assert type(agent.model.policy).__name__ == {"MlpPolicy": "ActorCriticPolicy",
        "MultiInputPolicy": "MultiInputActorCriticPolicy"}[sb3_policy(space)]  # fmt: skip
    if is_dict(space):  # VecNormalize kept one running mean per key
        assert sorted(stats["norm_obs_keys"]) == sorted(space.spaces)
        assert set(stats["obs_rms"]) == set(space.spaces)
    m = _evaluate(env_id, out / "model.zip", tmp_path / "ev")
    assert m["config"]["env"] == env_id and m["episodes"][0]["length_s"] == 4.0


@needs_rllib
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_rllib_trains_every_env_and_evaluates_it(env_id, tmp_path):
    from agents.evaluate import RLlibAgent, is_rllib_checkpoint

    out = tmp_path / "rllib"
    hp = {"train_batch_size": 100, "minibatch_size": 50, "num_epochs": 1, "fcnet_hiddens": [16]}
    rc = main(["train", "--env", env_id, "--backend", "rllib", "--timesteps", "200",
               "--max-episode-steps", "20", *_domain_flags(env_id), "--checkpoint-freq", "1000",
               "--hyperparams", json.dumps(hp), "--out", str(out),
               "--no-progress-bar"])  # fmt: skip
    assert rc == 0 and is_rllib_checkpoint(out)
    saved = json.loads((out / "config.json").read_text())
    assert saved["env_id"] == env_id and saved["env_steps"] >= 200
    import ray

    assert not ray.is_initialized()
    m = _evaluate(env_id, out, tmp_path / "ev")
    assert m["config"]["env"] == env_id and m["episodes"][0]["length_s"] == 4.0
    # deterministic: the same observation gives the same action
    import gymnasium as gym

    env = gym.make(env_id, **({"domain": DOMAINS[env_id]} if env_id in DOMAINS else {}))
    agent = RLlibAgent(out, observation_space=env.observation_space)
    obs = env.observation_space.sample()
    env.close()
    a = agent(obs)
    assert a.shape == env.action_space.shape and np.all(np.abs(a) <= 1.0)
    np.testing.assert_array_equal(agent(obs), a)
    assert saved["flatten_observations"] == isinstance(obs, dict)


def test_residual_bases_are_the_envs_own(tmp_path, capsys):
    from agents.residual import RESIDUAL_BASES_BY_ENV

    other = [e for e in ENV_IDS if e != "PackIceShip-v0"]
    for env_id in other:
        rc = main(["train", "--env", env_id, "--residual", "pid", "--out", str(tmp_path / env_id)])
        want = f"residual for {env_id} must be one of {RESIDUAL_BASES_BY_ENV[env_id]}"
        assert rc == 2 and want in capsys.readouterr().err


class _DictEnv:
    """A stand-in Dict-observation env for the normalisation round trip (no physics)."""

    def __new__(cls):
        import gymnasium as gym
        from gymnasium import spaces

        class Env(gym.Env):
            observation_space = spaces.Dict({
                "state": spaces.Box(-5.0, 5.0, (3,), np.float32),
                "ice_map": spaces.Box(0.0, 1.0, (2, 2, 2), np.float32),
            })  # fmt: skip
            action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

            def reset(self, seed=None, options=None):
                super().reset(seed=seed)
                return self.observation_space.sample(), {}

            def step(self, action):
                return self.observation_space.sample(), 1.0, False, False, {}

        return Env()


@needs_sb3
def test_dict_statistics_round_trip_bitwise(tmp_path):
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.normalization import ObsNormalizer, load_vecnormalize, save_stats
    from agents.spaces import batch, obs_keys

    raw = DummyVecEnv([_DictEnv])
    raw.seed(0)
    vn = VecNormalize(raw, norm_obs_keys=obs_keys(raw.observation_space))
    vn.reset()
    for _ in range(20):
        vn.step(np.zeros((1, 2), np.float32))
    p = save_stats(vn, tmp_path / "vecnormalize.json")
    obs = batch(raw.observation_space.sample())
    want = vn.normalize_obs(obs)
    got = ObsNormalizer(p).normalize_obs(obs)
    assert set(got) == set(want)
    for k in want:
        assert np.array_equal(got[k], want[k]) and got[k].dtype == want[k].dtype
    back = load_vecnormalize(p, DummyVecEnv([_DictEnv]))
    for k, v in back.normalize_obs(obs).items():
        assert np.array_equal(v, want[k])
    # a Box model's statistics do not load into a Dict env
    box = json.loads(p.read_text())
    box["obs_rms"] = box["obs_rms"]["state"]
    box.pop("norm_obs_keys")
    (tmp_path / "box.json").write_text(json.dumps(box))
    with pytest.raises(ValueError, match="Box observation"):
        load_vecnormalize(tmp_path / "box.json", DummyVecEnv([_DictEnv]))
