"""The towed ship: a hull held at constant speed and course, its ice load the DEM's."""

import math

import numpy as np
import pytest

import sim
from sim.ship.hull import HullParams
from sim.ship.mooring import MooringParams
from sim.ship.propulsion import PropulsionParams
from sim.ship.towing import KIND_TOWED, TowingParams, ship_frame_resistance
from sim.ship.vessel import VesselParams, towed_vessel, vessel_kernel_params
from sim.step.world_step import LOAD_SLICES


def _scenario(speed=1.5, heading=0.3, concentration=0.5, **kw):
    return sim.Scenario(
        ice=sim.IceParams(thickness=0.5, floe_diameter=10.0, concentration=concentration),
        water=sim.WaterParams(current=(0.0, 0.0)),
        domain=sim.DomainParams(200.0, 100.0),
        solver=sim.SolverParams(dt=0.02),
        hull=HullParams(),
        hull_heading=heading,
        variant="custom",
        vessel=towed_vessel(speed),
        **kw,
    )


def test_towing_params_validated():
    assert TowingParams(2).speed == 2.0
    for bad in (-0.1, math.nan, math.inf, 21.0, True, "1"):
        with pytest.raises(ValueError, match="towing.speed"):
            TowingParams(bad)
    with pytest.raises(ValueError, match="towing needs mooring"):
        VesselParams(towing=TowingParams(1.0))  # a spread mooring: lines
    with pytest.raises(ValueError, match="towing needs mooring"):
        VesselParams(
            mooring=MooringParams(kind="none"),
            propulsion=PropulsionParams(),
            towing=TowingParams(1.0),
        )
    with pytest.raises(ValueError, match="vessel.towing must be"):
        VesselParams(mooring=MooringParams(kind="none"), towing=1.0)
    vp = towed_vessel(1.25)
    assert vp.mooring.kind == "none" and vp.propulsion is None and vp.towing.speed == 1.25


def test_kernel_kind_and_speed():
    g = sim.Simulation(_scenario(), seed=0).hull_geometry
    kp = vessel_kernel_params(towed_vessel(1.5), g, 1025.0)
    assert kp.kind == KIND_TOWED and kp.tow_speed == 1.5
    assert vessel_kernel_params(VesselParams(), g, 1025.0).tow_speed == 0.0


def test_towed_pose_after_t_is_exact_and_loads_are_the_dem():
    sc = _scenario(speed=1.5, heading=0.3)
    s = sim.Simulation(sc, seed=0)
    eta0 = s.vessel_state().eta.copy()
    n = 500  # 10 s
    rows = s.step(n)
    st = s.vessel_state()
    t = n * sc.solver.dt
    expect = eta0 + np.array([1.5 * t * math.cos(0.3), 1.5 * t * math.sin(0.3), 0.0])
    np.testing.assert_allclose(st.eta, expect, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(st.nu, [1.5, 0.0, 0.0])
    # the hull disks follow the towed pose, with its velocity
    ref, quat = s.hull_pose
    np.testing.assert_allclose(ref[:2], st.eta[:2], atol=1e-12)
    assert math.isclose(2.0 * math.atan2(quat[3], quat[0]), 0.3, abs_tol=1e-12)
    # the ice load: the DEM's contact forces on the hull, under way at 1.5 m/s into C 0.5
    f = rows[:, LOAD_SLICES["force"]]
    assert np.all(np.isfinite(f)) and np.abs(f).max() > 1e3
    np.testing.assert_array_equal(f[-1], s.hull_force)
    r = ship_frame_resistance(f[:, 0], f[:, 1], 0.3)
    assert r.mean() > 0.0  # the ice resists the motion


def test_towed_ship_saved_and_restored_bitwise():
    sc = _scenario(speed=1.0, heading=0.0)
    a = sim.Simulation(sc, seed=1)
    a.step(100)
    state = a.get_state()
    b = sim.Simulation.from_state(sc, state)
    ra, rb = a.step(100), b.step(100)
    np.testing.assert_array_equal(ra, rb)
    np.testing.assert_array_equal(a.vessel_state().eta, b.vessel_state().eta)
    # another towing speed is another scenario
    with pytest.raises(ValueError):
        sim.Simulation.from_state(_scenario(speed=2.0, heading=0.0), state)


def test_ship_frame_resistance_sign():
    assert ship_frame_resistance(-100.0, 0.0, 0.0) == 100.0
    assert math.isclose(ship_frame_resistance(0.0, -50.0, math.pi / 2), 50.0)
