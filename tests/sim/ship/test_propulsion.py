"""The ship under its own power: propeller and rudder forces against hand-computed MMG
values, sign convention, rate limits, stall, flow straightening, the free ship ("none"
mooring) in the driver, its snapshot, restore and determinism."""

import dataclasses
import math

import numpy as np
import pytest

import sim
from sim.ship import vessel as V
from sim.ship.hull import HullParams, build_hull
from sim.ship.mooring import MOORING_KINDS, MooringParams
from sim.ship.propulsion import (
    PropulsionParams,
    propeller_thrust,
    propulsion_forces,
    propulsion_kernel_params,
    propulsion_ramp,
    rudder_normal_coef,
)
from sim.step.world_step import LOAD_SLICES

RHO_W = 1025.0


@pytest.fixture(scope="module")
def geometry():
    return build_hull(HullParams())


def kernels(geometry, **kw):
    pp = PropulsionParams(**kw)
    return pp, propulsion_kernel_params(pp, geometry, RHO_W)


def test_params_validate():
    with pytest.raises(ValueError, match="propulsion.bollard_pull"):
        PropulsionParams(bollard_pull=0.0)
    with pytest.raises(ValueError, match="propulsion.thrust_deduction"):
        PropulsionParams(thrust_deduction=1.0)
    with pytest.raises(ValueError, match="propulsion.kt_coefficients"):
        PropulsionParams(kt_coefficients=(0.3, -0.2))
    with pytest.raises(ValueError, match="propulsion.max_rudder"):
        PropulsionParams(max_rudder=2.0)
    with pytest.raises(ValueError, match="vessel.propulsion"):
        V.VesselParams(propulsion="yes")
    with pytest.raises(ValueError, match="vessel.hull_derivatives"):
        V.VesselParams(hull_derivatives="mmg")
    assert "none" in MOORING_KINDS
    mo = MooringParams(kind="none")
    assert mo.line_count == 0 and mo.free_heading


def test_moored_default_unchanged(geometry):
    kp = V.vessel_kernel_params(V.VesselParams(), geometry, RHO_W)
    assert not kp.linear_hull and not kp.propulsion.active
    assert V.VesselParams().derivatives == "none"
    assert V.VesselParams(propulsion=PropulsionParams()).derivatives == "clarke"


def test_bollard_pull_and_thrust_by_hand(geometry):
    pp, pk = kernels(geometry)
    d, (k0, k1, k2) = pp.propeller_diameter, pp.kt_coefficients
    assert (1 - pp.thrust_deduction) * propeller_thrust(pk.n_max, 0.0, pk) == pytest.approx(
        pp.bollard_pull, rel=1e-12
    )
    n, u = 0.8 * pk.n_max, 5.0
    j = u * (1 - pp.wake_fraction) / (n * d)
    t = RHO_W * n**2 * d**4 * (k0 + k1 * j + k2 * j * j)
    assert propeller_thrust(n, u, pk) == pytest.approx(t, rel=1e-12)
    # stopped: the propeller drags against the motion; astern: c_astern of the bollard thrust
    assert propeller_thrust(0.0, 4.0, pk) < 0.0 < propeller_thrust(0.0, -4.0, pk)
    t_astern = propeller_thrust(-pk.n_max, 0.0, pk)
    assert t_astern == pytest.approx(-pp.astern_ratio * RHO_W * pk.n_max**2 * d**4 * k0)


def test_rudder_forces_by_hand_mmg(geometry):
    pp, pk = kernels(geometry)
    L, T, B = geometry.length, geometry.draft, geometry.beam
    prop = np.array([0.8, math.radians(20.0)])
    u, v, r = 5.0, 0.3, 0.01
    out = np.zeros(4)
    propulsion_forces(prop, u, v, r, pk, out)
    # MMG (Yasukawa & Yoshimura 2015) eqs. 11-14 in their K_T(J) form
    d, (k0, k1, k2) = pp.propeller_diameter, pp.kt_coefficients
    n = 0.8 * pk.n_max
    up = u * (1 - pp.wake_fraction)
    j = up / (n * d)
    kt = k0 + k1 * j + k2 * j * j
    area = L * T / 100 * (1 + 25 * (B / L) ** 2)
    eta = pp.propeller_diameter / math.sqrt(pp.rudder_aspect_ratio * area)
    kap, eps = pp.slipstream_kappa, pp.slipstream_ratio
    u_r = (
        eps
        * up
        * math.sqrt(
            eta * (1 + kap * (math.sqrt(1 + 8 * kt / (math.pi * j * j)) - 1)) ** 2 + (1 - eta)
        )
    )
    v_r = -pp.flow_straightening * (v + pp.rudder_lever * L * r)
    alpha = prop[1] - math.atan2(v_r, u_r)
    f_alpha = 6.13 * pp.rudder_aspect_ratio / (pp.rudder_aspect_ratio + 2.25)
    fn = 0.5 * RHO_W * area * (u_r**2 + v_r**2) * f_alpha * math.sin(alpha)
    delta = prop[1]
    x_r, x_h, a_h = pp.rudder_x * L, pp.rudder_hull_x * L, pp.rudder_hull_interaction
    expect = [
        RHO_W * n**2 * d**4 * kt,
        -(1 - pp.rudder_thrust_deduction) * fn * math.sin(delta),
        -(1 + a_h) * fn * math.cos(delta),
        -(x_r + a_h * x_h) * fn * math.cos(delta),
    ]
    assert np.allclose(out, expect, rtol=1e-10, atol=0.0)
    # sign convention: rudder to port pushes the stern to starboard, turns the bow to port
    assert out[2] < 0.0 < out[3] and out[1] < 0.0


def test_flow_straightening_and_stall(geometry):
    _, pk = kernels(geometry)
    out = np.zeros(4)
    # drifting to port with the rudder amidships: the rudder opposes the stern's sway and
    # turns the bow towards the motion (a fin's weathercock stability)
    propulsion_forces(np.array([0.8, 0.0]), 5.0, 0.5, 0.0, pk, out)
    assert out[2] < 0.0 < out[3]
    a = pk.stall
    below, above = rudder_normal_coef(a - 1e-6, pk), rudder_normal_coef(a + 1e-6, pk)
    assert below == pytest.approx(pk.f_alpha * math.sin(a), rel=1e-5)
    assert above == pytest.approx(pk.c_stall * math.sin(a), rel=1e-5)
    assert above < 0.5 * below
    assert rudder_normal_coef(-a - 1e-6, pk) == pytest.approx(-above)
    # the stalled rudder gives less force than at the stall angle
    lo, hi = np.zeros(4), np.zeros(4)
    propulsion_forces(np.array([0.8, a - 0.01]), 5.0, 0.0, 0.0, pk, lo)
    propulsion_forces(np.array([0.8, a + 0.01]), 5.0, 0.0, 0.0, pk, hi)
    assert abs(hi[3]) < 0.6 * abs(lo[3])


def test_rate_limits(geometry):
    pp, pk = kernels(geometry)
    prop = np.zeros(2)
    cmd = np.array([1.0, 1.0])
    dt, steps = 0.01, 500  # 5 s
    for _ in range(steps):
        propulsion_ramp(prop, cmd, pk, dt)
    assert prop[1] == pytest.approx(5.0 * math.radians(65 / 28), rel=1e-9)  # SOLAS 2.32 deg/s
    assert prop[0] == pytest.approx(5.0 / pp.propeller_ramp_time, rel=1e-9)
    for _ in range(3000):
        propulsion_ramp(prop, cmd, pk, dt)
    assert prop[0] == 1.0 and prop[1] == pp.max_rudder  # held at the limits
    cmd[:] = (-1.0, -1.0)
    propulsion_ramp(prop, cmd, pk, dt)
    assert prop[1] == pytest.approx(pp.max_rudder - dt * pp.rudder_rate)


# ------------------------------------------------------------------------------- driver
def free_scenario(n_floes=0, **kw):
    vp = V.VesselParams(mooring=MooringParams(kind="none"), propulsion=PropulsionParams(**kw))
    sc = sim.Scenario.paper_reference(dt=0.005)
    return sc.replace(vessel=vp, n_floes=n_floes)


def test_driver_free_ship_runs_ahead_and_turns():
    s = sim.Simulation(free_scenario(), seed=0)
    with pytest.raises(ValueError, match="shape"):
        s.set_propulsion_command([1.0])
    s.set_propulsion_command([2.0, 0.0])  # clipped
    s.step(4000)  # 20 s
    st = s.vessel_state()
    assert st.propulsion_command.tolist() == [1.0, 0.0]
    assert st.propeller == pytest.approx(1.0) and st.rudder == 0.0
    assert st.nu[0] > 0.4 and st.propeller_thrust > 0.0  # 5 700 t at 0.78 MN, ramped
    assert st.tension.size == 0 and st.anchors_world.shape == (0, 2)
    assert np.allclose(s._hull.ref[:2], st.eta[:2])  # the hull disks follow the ship
    s.set_propulsion_command([1.0, 1.0])
    s.step(4000)
    st2 = s.vessel_state()
    assert st2.rudder > 0.5 and st2.nu[2] > 0.0 and st2.eta[2] > 0.0  # turning to port
    assert st2.rudder_force[1] < 0.0 < st2.rudder_force[2]


def test_driver_without_propulsion_refuses_the_command():
    sc = sim.Scenario.paper_reference(dt=0.005)
    sc = sc.replace(vessel=V.VesselParams(mooring=MooringParams(kind="dp")), n_floes=0)
    s = sim.Simulation(sc, seed=0)
    with pytest.raises(RuntimeError, match="propulsion"):
        s.set_propulsion_command([1.0, 0.0])
    st = s.vessel_state()
    assert st.propeller == 0.0 and st.rudder_force.shape == (3,)


def test_driver_free_ship_is_deterministic_and_restores():
    sc = free_scenario(n_floes=30)
    runs = []
    for _ in range(2):
        s = sim.Simulation(sc, seed=3)
        s.set_propulsion_command([0.7, -0.5])
        loads = s.step(600)
        runs.append((loads, s.get_state()))
    assert np.array_equal(runs[0][0], runs[1][0])
    r = sim.Simulation.from_state(sc, runs[0][1])
    a = sim.Simulation.from_state(sc, runs[0][1])
    assert np.array_equal(a.step(300), r.step(300))
    assert np.array_equal(a._vessel.prop, r._vessel.prop)
    assert a._vessel.prop_command.tolist() == [0.7, -0.5]
    # a state without the propulsion fields (saved before them) restores with zeros
    st = runs[0][1]
    st["vessel"] = {k: v for k, v in st["vessel"].items() if not k.startswith("prop")}
    b = sim.Simulation.from_state(sc, st)
    assert b._vessel.prop.tolist() == [0.0, 0.0]


def test_snapshot_defaults_keep_old_constructors():
    z = np.zeros(3)
    snap = V.VesselSnapshot(
        eta=z, nu=z, thrust=z, command=z, tension=np.zeros(0), peak_tension=np.zeros(0),
        broken=np.zeros(0, bool), station=z, offset_vector=np.zeros(2), offset=0.0,
        mooring_centre_world=np.zeros(2), anchors_world=np.zeros((0, 2)),
        fairleads_world=np.zeros((0, 2)),
    )  # fmt: skip
    assert snap.propeller == 0.0 and snap.rudder_force.shape == (3,)
    assert dataclasses.fields(snap)[-1].name == "rudder_force"


def test_far_hull_meets_the_same_ice():
    # the free ship's pose is not wrapped: a hull one domain length and width away (at its
    # periodic image) meets the same floes, to round-off
    sc = sim.Scenario.paper_reference(dt=0.005)
    vp = V.VesselParams(mooring=MooringParams(kind="none"), propulsion=PropulsionParams())
    sc = sc.replace(vessel=vp)
    a = sim.Simulation(sc, seed=2)
    pos = a.get_state()["pos"]
    x0, y0 = a.vessel_state().eta[:2]
    far = sc.replace(hull_position=(x0 + 3 * sc.domain.length, y0 - 2 * sc.domain.width))
    b = sim.Simulation(far, positions=pos, velocities=a.get_state()["vel"])
    for s in (a, b):
        s.set_propulsion_command([1.0, 0.5])
    la, lb = a.step(1000), b.step(1000)
    eta = LOAD_SLICES["eta"]
    lb[:, eta.start] -= 3 * sc.domain.length
    lb[:, eta.start + 1] += 2 * sc.domain.width
    force = la[:, LOAD_SLICES["force"]]
    assert np.abs(force).max() > 1e4 and la[:, LOAD_SLICES["n_contacts"]].max() > 0
    assert np.allclose(la, lb, rtol=1e-6, atol=1e-6 * np.abs(force).max())
    ea, eb = a.vessel_state().eta, b.vessel_state().eta
    assert eb[0] - ea[0] == pytest.approx(3 * sc.domain.length, abs=1e-8)
    assert eb[1] - ea[1] == pytest.approx(-2 * sc.domain.width, abs=1e-8)
