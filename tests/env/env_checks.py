"""Checks every env of the package passes: the checkers, same seed same steps, pickling, vectors.

The transit's and the navigation's tests (a ``{"ice_map", "state"}`` Dict observation and a
``(propeller, rudder)`` action) call these with their own env id and small settings.
"""

import pickle
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

from iceship_env.ice_map import IceMapParams

#: What SB3's checker says of any 3-D Box, the ice map (a map, not a camera image: SB3's
#: MultiInputPolicy flattens it; a CNN over it needs its own feature extractor)
SB3_IMAGE_WARNINGS = (
    "It seems that your observation ice_map is an image",
    "It seems that your observation space ice_map is an image",
    "The minimal resolution for an image is 36x36",
)


def small_window(domain, concentration, **kw):
    """A small window's settings: open pack of 0.4 m thick 10 m floes, a 4 x 4 map ahead."""
    return dict(
        domain=domain,
        concentration_range=concentration,
        thickness_choices=0.4,
        floe_diameter_choices=10.0,
        ice_map=IceMapParams(x_min=0.0, x_max=100.0, half_width=40.0, rows=4, cols=4),
        **kw,
    )


def assert_same(a, b, path="info"):
    """``a`` and ``b`` (nested dicts of arrays and scalars) are equal to the bit, type and all."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), path
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype, path
        np.testing.assert_array_equal(a, b, err_msg=path)
    else:
        assert type(a) is type(b) and a == b, (path, a, b)


def check_gymnasium(env_id, kw):
    """Gymnasium's checker with the render check passes without a warning."""
    env = gym.make(env_id, render_mode="rgb_array", render_size=(160, 96), **kw).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env, skip_render_check=False)


def sb3_warnings(env):
    """SB3's checker's warnings of ``env``: (all, those but the ice map's image warnings)."""
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_checker.check_env(env, warn=True)
    said = [str(w.message) for w in caught]
    return said, [m for m in said if not m.startswith(SB3_IMAGE_WARNINGS)]


def random_steps(env, n, seed=0, lo=0.3):
    """Up to ``n`` steps of seeded random (propeller in [lo, 1], rudder) actions; to the end."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        a = np.array([rng.uniform(lo, 1.0), rng.uniform(-1.0, 1.0)], np.float32)
        out.append(env.step(a))
        if out[-1][2]:
            break
    return out


def assert_same_steps(r0, r1):
    """Two runs of steps are the same to the bit: observations, rewards, flags, infos."""
    assert len(r0) == len(r1)
    for a, b in zip(r0, r1, strict=True):
        assert_same(a[0], b[0], "obs")
        assert type(a[1]) is float and a[1:4] == b[1:4]
        assert_same(a[4], b[4])


def pickled_clone_steps_the_same(env_id, kw):
    """A pickled env after 2 steps and its original step on identically; returns both."""
    env = gym.make(env_id, **kw)
    env.reset(seed=11)
    random_steps(env, 2)
    clone = pickle.loads(pickle.dumps(env))
    assert_same_steps(random_steps(env, 3, seed=5), random_steps(clone, 3, seed=5))
    return env, clone


def check_make_vec(env_id, kw, mode, n_state, map_shape):
    """``gym.make_vec`` of 2 envs: the observation's shapes, finite states, a reward each."""
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode, **kw)
    obs, _ = envs.reset(seed=[0, 1])
    assert obs["state"].shape == (2, n_state) and obs["ice_map"].shape == (2, *map_shape)
    for _ in range(2):
        obs, rew, *_ = envs.step(envs.action_space.sample())
        assert np.all(np.isfinite(obs["state"])) and rew.shape == (2,)
    envs.close()


def check_sb3_vec_env(env_id, kw, n_state, kind="dummy"):
    """SB3's ``make_vec_env`` of 2 envs (``"dummy"`` or ``"subproc"``, spawned) steps."""
    vec_env = pytest.importorskip("stable_baselines3.common.vec_env")
    from stable_baselines3.common.env_util import make_vec_env

    cls = vec_env.DummyVecEnv if kind == "dummy" else vec_env.SubprocVecEnv
    vec_kw = {"start_method": "spawn"} if kind == "subproc" else {}
    envs = make_vec_env(f"iceship_env:{env_id}", n_envs=2, seed=3, env_kwargs=kw,
                        vec_env_cls=cls, vec_env_kwargs=vec_kw)  # fmt: skip
    obs = envs.reset()
    assert obs["state"].shape == (2, n_state)
    obs, rew, *_ = envs.step(np.zeros((2, 2), np.float32))
    assert np.all(np.isfinite(obs["state"])) and np.all(np.isfinite(rew))
    envs.close()


def documented_layout(doc):
    """The observation table of ``docs/<doc>`` (to compare with ``observation_table``)."""
    md = (Path(__file__).resolve().parents[2] / "docs" / doc).read_text()
    return re.search(r"^\| index \| name .*?(?=\n(?!\|))", md, re.S | re.M).group(0)
