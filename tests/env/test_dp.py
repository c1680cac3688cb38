"""PackIceShip-v0 with mooring="dp": thrusters alone hold the ship; no line tension."""

import numpy as np
import pytest

from agents.station_keeping import BaselineController, PassivePolicy
from iceship_env import PackIceShipEnv

DP = dict(domain=(120.0, 80.0), concentration_range=0.5, thickness_choices=0.6,
          floe_diameter_choices=5.0, current_speed_range=0.4, mooring="dp")  # fmt: skip


@pytest.fixture(scope="module")
def episodes():
    out = {}
    for name, make in (("passive", lambda e: PassivePolicy()),
                       ("baseline", BaselineController.from_env)):  # fmt: skip
        env = PackIceShipEnv(**DP)
        obs, info = env.reset(seed=3)
        pol = make(env)
        if hasattr(pol, "reset"):
            pol.reset()
        tens, moor, offs = [], [], []
        names = [f.name for f in env.obs_fields]
        for _ in range(60):
            obs, r, term, trunc, info = env.step(pol(obs))
            tens.append(obs[names.index("tension_max")])
            moor.append(info["reward_terms"]["mooring"])
            offs.append(info["offset"])
            if term:
                break
        out[name] = (np.array(tens), np.array(moor), np.array(offs))
        env.close()
    return out


def test_dp_has_no_line_tension_and_no_mooring_term(episodes):
    for tens, moor, _ in episodes.values():
        assert np.all(tens == 0.0) and np.all(moor == 0.0)


def test_dp_passive_drifts_off_and_the_baseline_holds(episodes):
    passive, baseline = episodes["passive"][2], episodes["baseline"][2]
    assert passive[-1] > 2.0  # no lines: carried off with the ice
    assert baseline.max() < 0.2  # the thrusters hold it
