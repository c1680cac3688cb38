"""The moored ship: mooring stiffness, free decay, thrusters, rigid = fixed hull, current
loads, turret weathervaning (steady push and current), ice pushing the ship, determinism
and restore."""

import dataclasses
import math
import pickle

import numpy as np
import pytest

import sim
from sim.ice.hydro import level_draft
from sim.ship import vessel as V
from sim.ship.hull import HullParams, build_hull
from sim.ship.mooring import MooringParams, mooring_load, mooring_stiffness
from sim.ship.thrusters import ThrusterParams

RHO_W = 1025.0


@pytest.fixture(scope="module")
def geometry():
    return build_hull(HullParams())


def kernel(geometry, kind="spread", **kw):
    vp = V.VesselParams(mooring=MooringParams(kind=kind), **kw)
    kp = V.vessel_kernel_params(vp, geometry, RHO_W)
    st = V.make_vessel_state(vp, geometry, np.array([100.0, 35.0, math.pi]))
    return vp, kp, st


def load_at(st, kp, eta):
    t = np.empty(st.anchors.shape[0])
    f = mooring_load(
        np.asarray(eta, float), st.anchors, st.fairleads, st.length0, kp.pretension,
        kp.stiffness, kp.depth, t,
    )  # fmt: skip
    return np.array(f), t


def analytic_kxx(mo):
    # one line: K = (k cos^2 phi + T0/l sin^2 phi) e e^T + T0/l (I - e e^T), e at +-45 deg
    ln = math.hypot(mo.anchor_radius, mo.water_depth)
    c2 = (mo.anchor_radius / ln) ** 2
    g = mo.pretension / ln
    along = mo.stiffness * c2 + g * (1.0 - c2)
    return 4 * (0.5 * along + 0.5 * g)


def no_ice_scenario(vessel, current=(0.0, 0.0), dt=0.005):
    sc = sim.Scenario.paper_reference(dt=dt)
    return sc.replace(vessel=vessel, water=sim.WaterParams(current=current), n_floes=0)


def test_mooring_station_restoring_and_stiffness(geometry):
    vp, kp, st = kernel(geometry)
    f0, t0 = load_at(st, kp, st.station)
    assert np.allclose(t0, vp.mooring.pretension, rtol=1e-12)
    assert np.abs(f0[:2]).max() < 1e-6 and abs(f0[2]) < 1e-5
    for axis in (0, 1):
        eta = st.station.copy()
        eta[axis] += 0.05
        f, _ = load_at(st, kp, eta)
        assert f[axis] < 0  # opposes the offset
    K = mooring_stiffness(st, kp)
    kxx = analytic_kxx(vp.mooring)
    assert kxx == pytest.approx(59.05e3, rel=1e-3)
    assert K[0, 0] == pytest.approx(kxx, rel=1e-6)
    assert K[1, 1] == pytest.approx(kxx, rel=1e-6)  # square pattern: sway = surge
    assert abs(K[0, 1]) < 1e-6 * kxx and K[2, 2] > 0
    periods = V.natural_periods(st, kp)
    assert periods[0] == pytest.approx(2 * math.pi * math.sqrt(kp.m11 / kxx), rel=1e-6)


def test_no_compression_and_breaking_flag(geometry):
    vp, kp, st = kernel(geometry)
    eta = st.station + [30.0, 0.0, 0.0]
    _, t = load_at(st, kp, eta)
    assert t.min() == 0.0  # the slack lines push nothing
    assert t.max() > vp.mooring.breaking_load
    st.eta[:] = eta
    V.vessel_substep(st, kp, np.zeros(6), np.zeros(3), 0.005)
    assert np.array_equal(st.tension, t)
    assert st.peak_tension.max() > vp.mooring.breaking_load


def test_vessel_state_is_a_frozen_typed_record():
    s = sim.Simulation(no_ice_scenario(V.VesselParams()), positions=np.zeros((0, 3)))
    st = s.vessel_state()
    assert isinstance(st, V.VesselSnapshot)
    n = st.tension.shape[0]
    assert n == 4 and st.anchors_world.shape == st.fairleads_world.shape == (n, 2)
    assert st.eta.shape == st.nu.shape == st.station.shape == (3,) and type(st.offset) is float
    with pytest.raises(dataclasses.FrozenInstanceError):
        st.offset = 1.0
    st.eta[0] += 1.0  # a copy: the simulation's pose stays
    assert s.vessel_state().eta[0] == st.eta[0] - 1.0


def test_free_decay_surge_period(geometry):
    vp = V.VesselParams()
    s = sim.Simulation(no_ice_scenario(vp), positions=np.zeros((0, 3)))
    st = s.vessel_state().station
    s.set_hull_motion(position=st[:2] + [1.0, 0.0])
    assert s.vessel_state().offset == pytest.approx(1.0)
    h = s.run(140.0)
    x = h.eta[:, 0] - st[0]
    assert np.abs(h.eta[:, 1] - st[1]).max() < 1e-6  # symmetric: no sway, no yaw
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = h.t[up] - x[up] * s.dt / (x[up + 1] - x[up])
    kp = s._vprm
    t_ref = 2 * math.pi * math.sqrt(kp.m11 / analytic_kxx(vp.mooring))
    assert len(tc) >= 2
    assert np.diff(tc).mean() == pytest.approx(t_ref, rel=0.02)
    assert 0.5 < x[-1000:].max() < 1.0  # decays (damping), slowly


def test_thruster_ramp(geometry):
    _, kp, st = kernel(geometry, kind="rigid")
    st.command[:] = [1.0, -1.0, 0.5]
    cap = kp.capacity
    dt = 0.005
    n_full = int(round(5.0 / dt))
    for k in range(n_full + 2):
        V.vessel_substep(st, kp, np.zeros(6), np.zeros(3), dt)
        if k == n_full - 3:
            assert abs(st.thrust[0]) < cap[0] and abs(st.thrust[1]) < cap[1]
            assert st.thrust[0] == pytest.approx(cap[0] * (k + 1) * dt / 5.0)
        if k == n_full // 2 + 1:
            assert st.thrust[2] == 0.5 * cap[2]  # half command: half the ramp time
    assert np.array_equal(st.thrust, [cap[0], -cap[1], 0.5 * cap[2]])
    assert np.array_equal(st.eta, st.station)  # rigid: held
    assert np.all(st.tension == 200e3)


def test_thrust_command_api():
    s = sim.Simulation(no_ice_scenario(V.VesselParams()), positions=np.zeros((0, 3)))
    s.set_thrust_command([2.0, -0.5, -3.0])
    assert np.array_equal(s.vessel_state().command, [1.0, -0.5, -1.0])
    with pytest.raises(ValueError, match="command"):
        s.set_thrust_command([np.nan, 0, 0])
    with pytest.raises(ValueError, match="command"):
        s.set_thrust_command([0.0, 0.0])
    s.run(1.0)
    h = s.run(0.1)
    assert h.thrust[-1, 0] == pytest.approx(0.22 * 300e3)
    assert s.watch_circle == 5.0
    with pytest.raises(RuntimeError, match="no vessel"):
        sim.Simulation(no_ice_scenario(None), positions=np.zeros((0, 3))).set_thrust_command(
            np.zeros(3)
        )
    with pytest.raises(ValueError, match="vessel"):
        sim.Scenario.paper_reference(hull=False).replace(vessel=V.VesselParams())
    with pytest.raises(ValueError, match="mooring.kind"):
        MooringParams(kind="anchor")
    with pytest.raises(ValueError, match="mooring.breaking_load"):
        MooringParams(breaking_load=100e3)
    with pytest.raises(ValueError, match="thrusters.ramp_time"):
        ThrusterParams(ramp_time=-1.0)
    with pytest.raises(ValueError, match="vessel.added_mass_sway"):
        V.VesselParams(added_mass_sway=-0.1)


def test_rigid_is_bitwise_the_fixed_hull():
    base = sim.Scenario.paper_reference(speed=1.0)
    rigid = base.replace(vessel=V.VesselParams(mooring=MooringParams(kind="rigid")))
    a = sim.Simulation(base, seed=1)
    b = sim.Simulation(rigid, seed=1)
    b.set_thrust_command([1.0, 1.0, 1.0])  # held: thrust cannot move it
    ha = a.run(2.0)
    hb = b.run(2.0)
    assert ha.n_contacts.max() > 0 and np.abs(ha.force).max() > 0
    for f in ("force", "moment", "drag", "n_contacts"):
        assert np.array_equal(getattr(ha, f), getattr(hb, f))
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.velocities, b.velocities)
    assert all(np.array_equal(x, y) for x, y in zip(a.hull_pose, b.hull_pose, strict=True))
    assert np.array_equal(hb.eta[-1], b.vessel_state().station)
    assert np.all(hb.max_tension == 200e3) and hb.thrust[-1, 0] > 0


def test_turret_weathervanes_under_steady_force(geometry):
    _, kp, st = kernel(geometry, kind="turret")
    err0 = 0.5
    st.eta[2] = math.pi + err0
    load = np.zeros(6)
    load[0] = 200e3  # steady push along +x at midship (like the drifting ice's drag)
    dt = 0.02
    errs = []
    for _ in range(int(500.0 / dt)):
        V.vessel_substep(st, kp, load, np.zeros(3), dt)
        errs.append(st.eta[2] - math.pi)
    env = np.abs(np.array(errs)).reshape(10, -1).max(axis=1)  # 50 s windows
    assert np.all(env[1:] < 0.6 * err0)
    assert env[-2:].max() < 0.25 * err0  # oscillates about pi, decaying
    assert env[5:].mean() < 0.7 * env[:5].mean()
    # the spread mooring resists the yaw instead: it stays near its offset heading
    _, kp_s, st_s = kernel(geometry, kind="spread")
    st_s.eta[2] = math.pi + 0.05
    for _ in range(int(100.0 / dt)):
        V.vessel_substep(st_s, kp_s, load, np.zeros(3), dt)
    assert abs(st_s.eta[2] - math.pi) < 0.06


def test_current_load_coefficients(geometry):
    # a ship at rest at its station (no mooring load) in a current: one substep from nu = 0
    # gives the current's sway force and yaw moment, N_c = x_cp Y_c, x_cp = 0.2 L cos beta
    vp, kp, _ = kernel(geometry)
    L, T = geometry.length, geometry.draft
    U, dt = 0.5, 1e-3
    q = 0.5 * RHO_W * L * T * U**2
    for deg in (10.0, 30.0, 60.0, 90.0, 150.0):
        b = math.radians(deg)  # relative flow from beta (body): nu_r = U (cos b, sin b)
        _, kp, st = kernel(geometry)
        psi = st.eta[2]
        cb = np.array([-U * math.cos(b), -U * math.sin(b)])  # body-frame current
        cur = np.array([math.cos(psi) * cb[0] - math.sin(psi) * cb[1],
                        math.sin(psi) * cb[0] + math.cos(psi) * cb[1], 0.0])  # fmt: skip
        V.vessel_substep(st, kp, np.zeros(6), cur, dt)
        y = st.nu[1] * kp.m22 / dt + kp.d22 * U * math.sin(b)  # less the linear damping
        n = st.nu[2] * kp.m66 / dt
        cy = -vp.sway_drag_coef * math.sin(b) * abs(math.sin(b))
        assert y == pytest.approx(q * cy, rel=1e-7)
        x_cp = vp.current_moment_arm * L * math.cos(b)  # 0 at 90 deg, abaft for 150 deg
        assert n == pytest.approx(q * cy * x_cp, abs=1e-6 * q * L)
        if deg < 90:  # the moment turns the hull broadside (destabilising), far below Munk
            assert n * math.sin(2 * b) < 0
            munk = (kp.a22 - kp.a11) * U**2 * math.sin(b) * math.cos(b)
            assert abs(n) < 0.35 * munk
    # Clarke et al. 1983 lift yaw damping for the paper's hull
    nr = math.pi * (T / L) ** 2 * (0.25 + 0.039 * geometry.beam / T - 0.56 * geometry.beam / L)
    assert kp.nrv == pytest.approx(0.5 * RHO_W * L**4 * nr)
    assert 2e7 < kp.nrv < 2.5e7
    with pytest.raises(ValueError, match="vessel.current_moment_arm"):
        V.VesselParams(current_moment_arm=0.7)
    with pytest.raises(ValueError, match="vessel.yaw_lift_damping"):
        V.VesselParams(yaw_lift_damping=-1.0)


def current_release(kind, angle_deg=30.0, speed=0.4, dt=0.03):
    """A ship at its station (heading pi) in a current from angle_deg off its bow."""
    a = math.radians(angle_deg)
    sc = no_ice_scenario(
        V.VesselParams(mooring=MooringParams(kind=kind)),
        current=(speed * math.cos(a), speed * math.sin(a)),
        dt=dt,
    )
    return sim.Simulation(sc, positions=np.zeros((0, 3)))


def test_turret_weathervanes_into_the_current():
    s = current_release("turret")
    psi0 = s.vessel_state().station[2]
    h = s.run(900.0)
    err = np.degrees(h.eta[:, 2] - psi0) - 30.0  # heading error from the weathervaned pi + 30
    at = {t: abs(err[np.searchsorted(h.t, t) - 1]) for t in (100, 300, 450, 600, 900)}
    assert 20.0 < at[100] < 29.0 and at[300] < 18.0  # turns the bow into the current
    assert at[600] < 5.0 and np.abs(err[h.t >= 600.0]).max() < 5.0
    assert at[900] < 1.0
    assert np.abs(err).max() < 30.5  # no overshoot away from the current
    assert h.max_tension.max() < 1.1 * 200e3  # the turret (almost) stays: only the hull swings
    assert np.abs(h.nu[-1, 2]) < 3e-4  # still creeping in: r ~ 1e-4 rad/s at 900 s


def test_spread_holds_its_heading_in_an_oblique_current():
    s = current_release("spread")
    psi0 = s.vessel_state().station[2]
    h = s.run(600.0)
    dpsi = np.degrees(h.eta[:, 2] - psi0)
    assert np.abs(dpsi).max() < 0.5  # held by its yaw stiffness, 30 deg off the current
    off = np.hypot(*(h.eta[-1, :2] - s.vessel_state().station[:2]))
    assert off < 0.5


def ice_push(kind, n_rows=2):
    sc = sim.Scenario.paper_reference().replace(
        vessel=V.VesselParams(mooring=MooringParams(kind=kind)),
        water=sim.WaterParams(current=(0.4, 0.0)),
    )
    R, r = sc.ice.core_radius, sc.ice.dilation_radius
    z = r - level_draft(R, r, sc.ice.density, RHO_W)
    ys = 35.0 + np.arange(-3, 4) * 5.2
    rows = (69.0, 63.8)[:n_rows]  # the bow's waterline is at x = 74.3 m
    pos = np.array([[x, y, z] for x in rows for y in ys]).reshape(-1, 3)
    vel = np.tile([1.0, 0.0, 0.0], (len(pos), 1))
    return sim.Simulation(sc, positions=pos, velocities=vel)


def test_ice_pushes_the_moored_ship():
    s = ice_push("spread")
    x0 = s.vessel_state().station[0]
    h = s.run(12.0)
    assert h.force[:, 0].max() > 0  # the floes hit the bow, pushing along +x
    dx = h.eta[:, 0] - x0
    assert dx[-1] > dx[len(dx) // 2] > 0
    assert h.nu[:, 0].min() < 0  # bow to -x: pushed astern
    assert h.max_tension[-1] > 200e3
    # the current alone (no floes) drifts it far less
    h0 = ice_push("spread", n_rows=0).run(12.0)
    assert np.abs(h0.force).max() == 0.0
    assert dx[-1] > 0.05 and dx[-1] > 2 * (h0.eta[-1, 0] - x0) > 0
    hr = ice_push("rigid").run(12.0)
    assert np.abs(hr.force[:, 0]).max() > 0
    assert np.all(hr.eta[:, 0] == x0)


def test_determinism_and_restore_with_vessel():
    sc = sim.Scenario.paper_reference(concentration=0.3).replace(
        vessel=V.VesselParams(mooring=MooringParams(kind="turret"))
    )
    a = sim.Simulation(sc, seed=4)
    b = sim.Simulation(sc, seed=4)
    for x in (a, b):
        x.set_thrust_command([0.3, -0.2, 0.5])
        x.run(1.5)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.vessel_state().eta, b.vessel_state().eta)
    c = sim.Simulation.from_state(sc, a.get_state())
    d = pickle.loads(pickle.dumps(a))
    ha, hc, hd = a.run(1.5), c.run(1.5), d.run(1.5)
    assert np.abs(ha.eta[-1] - a.vessel_state().station).max() > 0  # it moved
    for x, h in ((c, hc), (d, hd)):
        assert np.array_equal(a.positions, x.positions)
        assert np.array_equal(a.velocities, x.velocities)
        for f in ha._fields:
            assert np.array_equal(getattr(ha, f), getattr(h, f)), f
        va, vx = a.vessel_state(), x.vessel_state()
        for f in dataclasses.fields(va):
            assert np.array_equal(getattr(va, f.name), getattr(vx, f.name)), f.name
