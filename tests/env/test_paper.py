"""scenario="paper", mooring="rigid" is exactly the paper's reference case of ``sim``."""

import numpy as np

import sim
from iceship_env import PackIceShipEnv
from sim.step.world_step import LOAD_SLICES as COLS


def test_paper_rigid_reproduces_sim_loads_bitwise():
    seed, n = 3, 3
    env = PackIceShipEnv(scenario="paper", mooring="rigid", return_load_history=True)
    _, info = env.reset(seed=seed)
    assert info["sim_seed"] == seed and env.sim.scenario == sim.Scenario.paper_reference()
    rows = []
    for _ in range(n):
        _, _, term, _, info = env.step(np.zeros(3, np.float32))
        assert not term
        rows.append(info["load_history"])
    env_rows = np.concatenate(rows)
    ref = sim.Simulation(sim.Scenario.paper_reference(), seed=seed)
    np.testing.assert_array_equal(env_rows, ref.step(200 * n))
    # the same as `iceship reproduce --seed 3` (which runs Simulation.run)
    ref2 = sim.Simulation(sim.Scenario.paper_reference(), seed=seed)
    hist = ref2.run(float(n))
    np.testing.assert_array_equal(env_rows[:, COLS["force"]], hist.force)
    np.testing.assert_array_equal(env_rows[:, COLS["moment"]], hist.moment)
    np.testing.assert_array_equal(env.sim.positions, ref2.positions)
    # ship-frame mean force of the last step: the paper's hull heads pi, x flips
    last = rows[-1]
    np.testing.assert_allclose(
        info["ice_force"][:2], -last[:, COLS["force"]][:, :2].mean(axis=0), atol=1e-6
    )
