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
