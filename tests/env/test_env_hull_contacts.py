"""``info["hull_contacts"]``: the floes that touched the hull in a control step, their impulse."""

import numpy as np

from iceship_env.env import PackIceShipEnv
from sim.step.world_step import LOAD_SLICES


def test_hull_contacts_of_each_step_sum_to_the_load_rows(small_kwargs):
    env = PackIceShipEnv(return_load_history=True, **dict(small_kwargs, concentration_range=0.6))
    _, info = env.reset(seed=3)
    hc = info["hull_contacts"]
    assert hc["floe_ids"].dtype == np.int64 and hc["floe_ids"].size == 0
    assert hc["impulse"].shape == (0, 3)
    touched = set()
    for _ in range(40):
        *_, info = env.step(np.zeros(3, np.float32))
        hc = info["hull_contacts"]
        ids, imp = hc["floe_ids"], hc["impulse"]
        assert ids.dtype == np.int64 and imp.shape == (ids.size, 3)
        assert np.all(np.diff(ids) > 0)  # distinct, increasing
        assert set(ids.tolist()) <= set(env.sim.floe_ids.tolist())
        rows = info["load_history"][:, LOAD_SLICES["force"]]
        total = rows.sum(axis=0) * env.dem_dt
        scale = np.abs(rows).sum(axis=0).max() * env.dem_dt
        assert np.abs(imp.sum(axis=0) - total).max() <= 1e-12 * max(scale, 1.0)
        touched |= set(ids.tolist())
    assert len(touched) > 3  # the drifting ice met the hull


def test_hull_contacts_pickle_and_stack_in_a_vector_env(small_kwargs):
    import pickle

    import gymnasium as gym

    env = PackIceShipEnv(**dict(small_kwargs, concentration_range=0.6))
    env.reset(seed=3)
    for _ in range(20):
        *_, info = env.step(np.zeros(3, np.float32))
    hc = info["hull_contacts"]
    back = pickle.loads(pickle.dumps(hc))
    assert back == hc and dict(back).keys() == {"floe_ids", "impulse"}
    envs = gym.make_vec("PackIceShip-v0", num_envs=2, vectorization_mode="sync", **small_kwargs)
    envs.reset(seed=[0, 1])
    *_, info = envs.step(envs.action_space.sample())
    assert info["hull_contacts"].shape == (2,)  # one per env, whole
    assert info["hull_contacts"][1]["impulse"].shape[1] == 3
    envs.close()
