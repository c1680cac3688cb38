"""Whole-world checks: conservation laws, restitution, drag relaxation, determinism, errors."""

import dataclasses
import pickle

import numpy as np
import pytest

import sim
from sim.ice.floe import floe_mass
from sim.ice.hydro import level_draft

R, r = 2.2, 0.3
RHO_I, RHO_W = 970.0, 1025.0


def scenario(length=60.0, width=40.0, cd=0.6, cm=0.15, zeta=0.01, mu=0.35, dt=0.005, **kw):
    return sim.Scenario(
        domain=sim.DomainParams(length, width),
        hydro=sim.HydroParams(drag_coefficient=cd, added_mass_coefficient=cm),
        contact=sim.ContactParams(damping_ratio=zeta, friction=mu),
        water=sim.WaterParams(current=kw.pop("current", (0.0, 0.0))),
        solver=sim.SolverParams(dt=dt, **kw),
    )


def z_float():
    return r - level_draft(R, r, RHO_I, RHO_W)


def two_floes_head_on(gap=0.05, speed=0.5, **kw):
    sc = scenario(cd=0.0, cm=0.0, **kw)
    z = z_float()
    d = 2 * (R + r) + gap
    pos = np.array([[20.0, 20.0, z], [20.0 + d, 20.0, z]])
    vel = np.array([[speed / 2, 0, 0], [-speed / 2, 0, 0]])
    return sim.Simulation(sc, positions=pos, velocities=vel)


def test_level_floe_floats_still():
    s = sim.Simulation(scenario(), positions=[[10.0, 10.0, z_float()]])
    s.run(5.0)
    assert abs(s.positions[0, 2] - z_float()) < 1e-5
    assert np.abs(s.velocities).max() < 1e-5


@pytest.mark.parametrize("zeta", [0.0, 0.01, 0.2])
def test_head_on_restitution(zeta):
    s = two_floes_head_on(zeta=zeta, dt=0.001)
    s.run(2.0)
    v = s.velocities
    e = (v[1, 0] - v[0, 0]) / 0.5
    # linear spring-dashpot without tension (Schwager & Poeschel 2007): the contact ends
    # when the force reaches zero, before the overlap does
    w0 = 1.0
    beta = zeta * w0
    w = np.sqrt(1 - zeta**2) * w0
    if zeta == 0:
        e_ref = 1.0
    else:
        e_ref = np.exp(-beta / w * (np.pi - np.arctan(2 * beta * w / (w * w - beta * beta))))
    assert e == pytest.approx(e_ref, abs=2e-3)
    # momentum conserved exactly by pairwise forces
    assert abs(v[:, 0].sum()) < 1e-12


def test_energy_conserved_without_dissipation(rng):
    sc = scenario(length=50.0, width=50.0, cd=0.0, cm=0.0, zeta=0.0, mu=0.0, dt=0.002)
    z = z_float()
    xs, ys = np.meshgrid(np.arange(4) * 11.0 + 5.0, np.arange(4) * 11.0 + 5.0)
    pos = np.column_stack([xs.ravel(), ys.ravel(), np.full(16, z)])
    vel = np.zeros((16, 3))
    vel[:, :2] = rng.normal(0, 0.5, (16, 2))
    s = sim.Simulation(sc, positions=pos, velocities=vel)
    e0 = s.kinetic_energy()
    p0 = s.momentum()
    hist = s.run(20.0)
    assert hist.n_contacts.max() > 0  # collisions happened
    assert s.kinetic_energy() == pytest.approx(e0, rel=2e-3)
    assert np.allclose(s.momentum()[:2], p0[:2], atol=1e-9 * np.abs(p0).max())


def test_drag_relaxation_matches_analytic():
    sc = scenario(cm=0.15, current=(0.0, 0.0), dt=0.005)
    u0 = 1.0
    s = sim.Simulation(sc, positions=[[10.0, 10.0, z_float()]], velocities=[[u0, 0, 0]])
    s.step(1)
    from sim.ice.hydro import hydro_point

    v_sub, _, area = hydro_point(R, r, z_float(), 0.0)
    m = floe_mass(R, r, RHO_I)
    k = 0.5 * 0.6 * RHO_W * area / (m + 0.15 * RHO_W * v_sub)
    s = sim.Simulation(sc, positions=[[10.0, 10.0, z_float()]], velocities=[[u0, 0, 0]])
    s.run(60.0)
    ref = u0 / (1 + k * u0 * 60.0)
    assert s.velocities[0, 0] == pytest.approx(ref, rel=2e-3)


def test_momentum_balance_with_drag(rng):
    sc = scenario(length=60.0, width=60.0, current=(0.3, 0.1))
    s = sim.Simulation(sc, seed=3)
    s = sim.Simulation(sc, positions=s.positions)  # at rest: the current drags the field
    p0 = s.momentum()
    hist = s.run(10.0)
    p1 = s.momentum()
    impulse = hist.drag.sum(axis=0) * s.dt
    assert np.allclose(p1[:2] - p0[:2], impulse[:2], rtol=2e-3, atol=1e-3 * np.abs(impulse).max())


def test_determinism_and_restore_and_pickle():
    sc = scenario(length=60.0, width=50.0, current=(0.4, 0.0))
    a = sim.Simulation(sc, seed=7)
    b = sim.Simulation(sc, seed=7)
    a.run(3.0)
    b.run(3.0)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.orientations, b.orientations)
    state = a.get_state()
    c = sim.Simulation.from_state(sc, state)
    d = pickle.loads(pickle.dumps(a))
    ha = a.run(2.0)
    hc = c.run(2.0)
    hd = d.run(2.0)
    for x in (c, d):
        assert np.array_equal(a.positions, x.positions)
        assert np.array_equal(a.velocities, x.velocities)
        assert np.array_equal(a.angular_velocities, x.angular_velocities)
    assert np.array_equal(ha.drag, hc.drag) and np.array_equal(ha.drag, hd.drag)
    e = sim.Simulation(sc, seed=8)
    assert not np.array_equal(e.positions, sim.Simulation(sc, seed=7).positions)


def test_regrown_buffer_is_bitwise_equal():
    sc = scenario(length=60.0, width=50.0, current=(0.4, 0.0))
    small = dataclasses.replace(sc, solver=dataclasses.replace(sc.solver, contact_capacity=1))
    base = sim.Simulation(sc, seed=2)
    vel = np.random.default_rng(0).normal(0, 0.5, (base.n_floes, 3)) * [1, 1, 0]
    a = sim.Simulation(sc, positions=base.positions, velocities=vel)
    b = sim.Simulation(small, positions=base.positions, velocities=vel)
    a.run(3.0)
    b.run(3.0)
    assert b._buf.pair_i.shape[0] > 1
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.velocities, b.velocities)


def test_bad_parameters_raise():
    with pytest.raises(ValueError, match="ice.thickness"):
        sim.IceParams(thickness=-1.0)
    with pytest.raises(ValueError, match="ice.concentration"):
        sim.IceParams(concentration=0.95)
    with pytest.raises(ValueError, match="solver.dt"):
        sim.Scenario(solver=sim.SolverParams(dt=0.05))
    with pytest.raises(ValueError, match="positions"):
        sim.Simulation(scenario(), positions=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="velocities"):
        sim.Simulation(scenario(), positions=np.zeros((3, 3)), velocities=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="orientations"):
        sim.Simulation(scenario(), positions=np.zeros((1, 3)), orientations=[[2.0, 0, 0, 0]])
    assert sim.time_step_limit(sim.Scenario()) == pytest.approx(0.0302, abs=5e-4)


def test_interpenetration_raises():
    z = z_float()
    s = sim.Simulation(scenario(), positions=[[10.0, 10.0, z], [10.5, 10.0, z]])
    with pytest.raises(sim.SimulationError, match="interpenetrating") as ei:
        s.step(1)
    assert ei.value.reason == "interpenetration"


def test_nonfinite_and_energy_raise():
    s = sim.Simulation(scenario(), positions=[[10.0, 10.0, z_float()]])
    s._floes.vel[0, 0] = np.nan
    with pytest.raises(sim.SimulationError, match="non-finite"):
        s.run(1.0)
    sc = scenario(cd=0.0)
    s = sim.Simulation(sc, positions=[[10.0, 10.0, z_float()]], velocities=[[40, 0, 0]])
    with pytest.raises(sim.SimulationError, match="energy") as ei:
        s.run(1.0)
    assert ei.value.floe == 0


# ---------------------------------------------------------------------------- hardening
def _still_floe(cm=0.15):
    return sim.Simulation(scenario(cd=0.0, cm=cm), positions=[[10.0, 10.0, z_float()]])


@pytest.mark.parametrize("changes", [[(0.3, 0.0)], [(0.5, 0.0), (0.3, -0.2)]])
def test_set_current_changes_add_up_in_the_added_mass_impulse(changes):
    # (m + m_a) dv/dt = m_a dV_w/dt with no drag: one step after a current change dV the
    # floe at rest moves at dV C_m / (1 + C_m) (m_a = C_m rho_w V_sub, V_sub = m / rho_w at
    # rest); several changes before the step act as their sum, the last value minus the old
    cm = 0.15
    s = _still_floe(cm)
    for c in changes:
        s.set_current(c)
    s.step(1)
    du = np.array(changes[-1])
    assert np.allclose(s.velocities[0, :2], du * cm / (1.0 + cm), rtol=1e-3, atol=1e-12)
    assert np.array_equal(s.current, du)
    v = s.velocities[0, :2].copy()
    s.step(1)  # the impulse acts once: no further change without drag
    assert np.allclose(s.velocities[0, :2], v, rtol=1e-9, atol=1e-12)


def test_a_failed_simulation_does_not_advance_until_rebuilt():
    s = sim.Simulation(scenario(), positions=[[10.0, 10.0, z_float()], [30.0, 20.0, z_float()]])
    s.step(10)
    saved = s.get_state()
    s._floes.vel[0, 0] = np.nan
    with pytest.raises(sim.SimulationError, match="non-finite"):
        s.run(1.0)
    t_fail = s.t
    for _ in range(2):
        with pytest.raises(sim.SimulationError, match="failed earlier"):
            s.step(1)
        assert s.t == t_fail
    copy = pickle.loads(pickle.dumps(s))  # a failed simulation stays failed, state kept
    assert np.isnan(copy.velocities[0, 0]) and copy.t == t_fail
    with pytest.raises(sim.SimulationError, match="failed earlier"):
        copy.step(1)
    again = sim.Simulation.from_state(s.scenario, saved)
    again.step(10)
    assert again.t == pytest.approx(20 * s.dt)


def test_from_state_refuses_another_scenario_and_missing_keys():
    sc = scenario()
    s = sim.Simulation(sc, positions=[[10.0, 10.0, z_float()]])
    st = s.get_state()
    thick = dataclasses.replace(sc, ice=sim.IceParams(thickness=0.8))
    with pytest.raises(ValueError, match="differs in ice"):
        sim.Simulation.from_state(thick, st)
    with pytest.raises(ValueError, match="differs in domain"):
        sim.Simulation.from_state(sc.replace(domain=sim.DomainParams(61.0, 40.0)), st)
    with pytest.raises(ValueError, match="hull"):
        sim.Simulation.from_state(sc.replace(hull=sim.Scenario.paper_reference().hull), st)
    # the solver's bookkeeping and the run length may change
    ok = sc.replace(duration=5.0, solver=dataclasses.replace(sc.solver, check_every=5))
    sim.Simulation.from_state(ok, st).step(2)
    del st["hull_ft"]
    with pytest.raises(ValueError, match="hull_ft"):
        sim.Simulation.from_state(sc, st)


def test_paper_state_into_a_hull_less_scenario_is_refused():
    ref = sim.Scenario.paper_reference()
    st = sim.Simulation(ref, seed=0).get_state()
    with pytest.raises(ValueError, match="with a hull"):
        sim.Simulation.from_state(ref.replace(hull=None), st)


def test_bad_arguments_name_the_parameter():
    s = sim.Simulation(scenario(), positions=[[10.0, 10.0, z_float()]])
    for bad in (1.7, "3", -1, None):
        with pytest.raises(ValueError, match="n_steps"):
            s.step(bad)
    assert s.t == 0.0
    with pytest.raises(ValueError, match="current"):
        s.set_current(np.array([0.1 + 1j, 0.0]))
    with pytest.raises(ValueError, match="positions"):
        sim.Simulation(scenario(), positions=np.array([[10.0 + 1j, 10.0, 0.0]]))
    for seed in ("abc", 1.5, -1):
        with pytest.raises(ValueError, match="seed"):
            sim.Simulation(scenario(), seed=seed)
    ref = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    for kw, name in (
        ({"heading": np.nan}, "heading"),
        ({"yaw_rate": np.nan}, "yaw_rate"),
        ({"yaw_rate": np.inf}, "yaw_rate"),
        ({"position": (np.nan, 1.0)}, "position"),
        ({"velocity": (1.0, 2.0, 3.0)}, "velocity"),
    ):
        with pytest.raises(ValueError, match=name):
            ref.set_hull_motion(**kw)
    narrow = sim.Scenario.paper_reference().replace(domain=sim.DomainParams(200.0, 50.0))
    turned = sim.Simulation(narrow, seed=0)
    with pytest.raises(ValueError, match="domain"):  # the 55 m hull across a 50 m width
        turned.set_hull_motion(heading=0.5 * np.pi)
    with pytest.raises(ValueError, match="turning in any heading"):  # it would turn across
        turned.set_hull_motion(yaw_rate=0.01)
    turned.set_hull_motion(heading=np.pi, yaw_rate=0.0)  # held: fits


def test_scenario_checks_name_the_parameter():
    for kw, name in (
        ({"hull_heading": np.nan}, "hull_heading"),
        ({"hull_heading": "pi"}, "hull_heading"),
        ({"hull_position": (np.nan, np.nan)}, "hull_position"),
        ({"hull_position": (1.0, 2.0, 3.0)}, "hull_position"),
        ({"hull": "foo"}, "hull"),
        ({"ice": 0.6}, "ice"),
        ({"n_floes": 2.5}, "n_floes"),
    ):
        with pytest.raises(ValueError, match=name):
            sim.Scenario(**kw)
    with pytest.raises(ValueError, match="check_every"):
        sim.SolverParams(check_every=10**9)


def test_table_cache_key_covers_the_floe_volume(monkeypatch, tmp_path):
    from sim.step import driver as simulation

    key = simulation._table_source_key()
    assert len(key) == 16
    simulation._table_source_key.cache_clear()
    real = simulation.Path.read_bytes

    def edited(self):
        data = real(self)
        return data + b"# edited" if self.name == "floe.py" else data

    monkeypatch.setattr(simulation.Path, "read_bytes", edited)
    try:
        assert simulation._table_source_key() != key
    finally:
        simulation._table_source_key.cache_clear()


def _angular_momentum_z(s):
    """L_z about the origin: sum m (x v_y - y v_x) + (I_1 w + (I_3 - I_1)(w.n) n)_z."""
    from sim.ice.floe import floe_inertia

    i1, i3 = floe_inertia(R, r, RHO_I)
    p, v, w, n, m = s.positions, s.velocities, s.angular_velocities, s.normals, s.masses
    orbital = m * (p[:, 0] * v[:, 1] - p[:, 1] * v[:, 0])
    spin = i1 * w[:, 2] + (i3 - i1) * np.sum(w * n, axis=1) * n[:, 2]
    return float(np.sum(orbital + spin))


def test_angular_momentum_conserved_with_friction(rng):
    # a free field (no drag, no added mass, no current) of floes thrown together off-centre:
    # friction and damping dissipate energy and spin the floes, but the contact forces act
    # equal and opposite at one point, so L_z about any fixed point is kept (vertical
    # buoyancy and gravity have no z moment); the cluster stays clear of the periodic seams
    sc = scenario(length=80.0, width=80.0, cd=0.0, cm=0.0, zeta=0.1, mu=0.35, dt=0.002)
    z = z_float()
    xs, ys = np.meshgrid(np.arange(3) * 5.3 + 34.0, np.arange(3) * 5.3 + 34.0)
    pos = np.column_stack([xs.ravel(), ys.ravel(), np.full(9, z)])
    c = pos[:, :2].mean(axis=0)
    vel = np.zeros((9, 3))
    # towards the centre, plus a swirl, so contacts slide
    vel[:, :2] = (
        -0.25 * (pos[:, :2] - c)
        + 0.15 * np.column_stack([-(pos[:, 1] - c[1]), pos[:, 0] - c[0]]) / 5.3
        + rng.normal(0, 0.05, (9, 2))
    )
    s = sim.Simulation(sc, positions=pos, velocities=vel)
    l0, e0 = _angular_momentum_z(s), s.kinetic_energy()
    hist = s.run(6.0)
    assert hist.n_contacts.max() >= 4
    assert np.abs(s.angular_velocities[:, 2]).max() > 1e-3  # friction spun the floes
    assert s.kinetic_energy() < 0.9 * e0  # and dissipated
    assert np.all((s.positions[:, :2] > 10.0) & (s.positions[:, :2] < 70.0))  # no wrap
    assert _angular_momentum_z(s) == pytest.approx(l0, rel=1e-9, abs=1e-9 * abs(l0))


def test_hull_moment_is_the_sum_of_r_cross_f_over_the_contacts(rng):
    # floes pressed onto the hull all round its waterline, tilted and moving (normal,
    # damping and friction forces): the kernel's hull moment about the reference point
    # against -sum over the contacts of (x_i - ref) x F_i + tau_i, from the floe side's
    # accumulators (the floe's force F_i and its torque tau_i about its centre)
    from sim.contact.broadphase import build_cells, hull_pairs, min_image_xy
    from sim.contact.forces import STATUS_OK, floe_hull_contacts

    ref_sc = sim.Scenario.paper_reference()
    sc = ref_sc.replace(water=sim.WaterParams(current=(0.0, 0.0)))
    probe = sim.Simulation(sc, positions=[[10.0, 10.0, z_float()]])
    wl = probe.hull_waterline_world()
    ref = probe.hull_pose[0]
    picks = wl[np.linspace(0, len(wl) - 1, 12, endpoint=False).astype(int)]
    out = picks - ref[:2]
    out /= np.linalg.norm(out, axis=1)[:, None]
    n = len(picks)
    pos = np.zeros((n, 3))
    pos[:, :2] = picks + out * (R + r - 0.15)
    pos[:, 2] = z_float() + rng.uniform(-0.2, 0.2, n)
    tilt = rng.uniform(-0.2, 0.2, (n, 2))
    quat = np.column_stack([np.ones(n), tilt, np.zeros(n)])
    quat /= np.linalg.norm(quat, axis=1)[:, None]
    vel = rng.normal(0.0, 0.3, (n, 3))
    omega = rng.normal(0.0, 0.1, (n, 3))
    s = sim.Simulation(
        sc, positions=pos, velocities=vel, orientations=quat, angular_velocities=omega
    )
    s._ensure_cells()
    f, b, p, h, pr = s._floes, s._buf, s._props, s._hull, s._prm
    build_cells(f.pos, pr.length, pr.width, pr.ncx, pr.ncy, b.cell_of, b.cell_start, b.cell_floes)
    hp_start, hp_floes = np.zeros(h.core.size + 1, np.int64), np.zeros(64 * h.core.size, np.int64)
    assert hull_pairs(
        f.pos, p.outer_radius, pr.max_outer_radius, 0.0, pr.length, pr.width, pr.ncx, pr.ncy,
        b.cell_start, b.cell_floes, h.world_c, h.core, h.dil, h.ref, hp_start, hp_floes,
    ) > 0  # fmt: skip
    force, torque = np.zeros((n, 3)), np.zeros((n, 3))
    load, stats = np.zeros(6), np.zeros(4)
    buf = b._replace(
        hp_start=hp_start, hp_floes=hp_floes, normals=s._internal_normals(),
        hull_ft=np.zeros((n, 3)), work_w=np.zeros(n), work_n=np.zeros((n, 3)),
        work_p=np.zeros((n, 3)), work_d=np.zeros(n), touched=np.zeros(n, np.int64),
        hull_prev=np.zeros(n, np.int64), n_hull_prev=np.zeros(1, np.int64), force=force,
        torque=torque,
    )  # fmt: skip
    n_touch, status, _ = floe_hull_contacts(f, p, buf, h, pr, load, stats)
    assert status == STATUS_OK and n_touch == n  # every floe touches the hull
    assert np.abs(force[:, 2]).max() > 0 and np.abs(torque).max() > 0
    d = min_image_xy(f.pos - h.ref, pr.length, pr.width)
    moment = -(np.cross(d, force) + torque).sum(axis=0)
    scale = np.abs(moment).max()
    assert np.allclose(load[:3], -force.sum(axis=0), rtol=1e-12, atol=1e-9 * np.abs(force).max())
    assert np.allclose(load[3:], moment, rtol=1e-10, atol=1e-10 * scale)
