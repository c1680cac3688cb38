"""Dynamic positioning without mooring (``MooringParams(kind="dp")``): no lines, no restoring
force, the ship drifts with the current unless the thrusters hold it."""

import math

import numpy as np
import pytest

import sim
from sim.ship import vessel as V
from sim.ship.hull import HullParams, build_hull
from sim.ship.mooring import MooringParams, mooring_stiffness


def _dp_sim(current=(0.0, 0.0), dt=0.02):
    sc = sim.Scenario.paper_reference(dt=dt).replace(
        vessel=V.VesselParams(mooring=MooringParams(kind="dp")),
        water=sim.WaterParams(current=current),
        n_floes=0,
    )
    return sim.Simulation(sc, positions=np.zeros((0, 3)))


def test_dp_has_no_lines_and_no_stiffness():
    mo = MooringParams(kind="dp")
    assert mo.free_heading and mo.line_count == 0
    assert MooringParams(kind="turret", n_lines=3).free_heading
    assert not MooringParams().free_heading
    geo = build_hull(HullParams())
    vp = V.VesselParams(mooring=mo)
    kp = V.vessel_kernel_params(vp, geo, 1025.0)
    st = V.make_vessel_state(vp, geo, np.array([100.0, 35.0, math.pi]))
    assert st.anchors.shape == (0, 2) and st.tension.shape == (0,)
    assert np.array_equal(mooring_stiffness(st, kp), np.zeros((3, 3)))
    assert np.all(np.isinf(V.natural_periods(st, kp)))
    with pytest.raises(ValueError, match="mooring.kind"):
        MooringParams(kind="anchor")


def test_dp_ship_stays_where_it_is_put_and_drifts_with_the_current():
    s = _dp_sim()
    st = s.vessel_state().station
    s.set_hull_motion(position=st[:2] + [1.0, 0.0])
    h = s.run(60.0)
    # no lines: no restoring force, the 1 m offset stays (a moored ship swings back)
    assert np.allclose(h.eta[:, 0] - st[0], 1.0, atol=1e-9)
    assert np.all(h.max_tension == 0.0)
    s = _dp_sim(current=(0.3, 0.0))
    h = s.run(300.0)
    dx = h.eta[:, 0] - st[0]
    assert dx[-1] > 10.0  # carried downstream by the current drag
    assert np.all(np.diff(dx) >= -1e-12)  # monotonic: nothing pulls it back
    assert np.abs(h.eta[:, 1] - st[1]).max() < 1e-6  # head-on current: no sway


def test_dp_thrust_holds_the_ship_against_the_current():
    s = _dp_sim(current=(0.3, 0.0))
    st = s.vessel_state().station
    # heading pi: the bow (+x') faces -x, into the current; full ahead pushes along -x
    s.set_thrust_command(np.array([1.0, 0.0, 0.0]))
    h = s.run(120.0)
    assert h.eta[-1, 0] - st[0] < 0.0  # 300 kN ahead beats the current drag at 0.3 m/s
