"""Lateral walls: the floe-wall contact law, confinement, and the periodic runs unchanged."""

import dataclasses
import math

import numpy as np
import pytest

import sim
from sim.contact.walls import floe_wall_contacts, wall_overlap, wall_period
from sim.rotation import normals_into
from sim.step.driver import scenario_fingerprint

W = 70.0


def walled(width=W, current=(0.0, 0.0), hull=None, **kw):
    sc = sim.Scenario.paper_reference()
    return sc.replace(
        domain=sim.DomainParams(200.0, width, lateral_walls=True),
        water=sim.WaterParams(current=current),
        hull=hull,
        **kw,
    )


def one_floe(y, vel=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0)):
    sc = walled()
    s = sim.Simulation(sc, positions=[[100.0, y, sc.level_floe_height]], velocities=[vel])
    s._floes.quat[0] = quat
    return s


def wall_force(s):
    """The wall's force on floe 0 from the kernel alone [N]; its history kept."""
    buf = s._buf
    normals_into(s._floes.quat, buf.normals)
    buf.force[:] = 0.0
    buf.torque[:] = 0.0
    n, status, _ = floe_wall_contacts(s._floes, s._props, buf, s._prm)
    assert status == 0
    return n, buf.force[0].copy()


def test_level_floe_pressed_on_each_wall_normal_force_is_kn_times_overlap():
    R, r = 2.2, 0.3
    kn = sim.ContactParams().normal_stiffness
    for delta in (1e-3, 0.05, 0.2):
        n, f = wall_force(one_floe(R + r - delta))
        assert n == 1
        assert f[1] == pytest.approx(kn * delta, rel=1e-12, abs=kn * 1e-13)
        assert f[0] == 0.0 and f[2] == 0.0
        n, f = wall_force(one_floe(W - (R + r - delta)))
        assert f[1] == pytest.approx(-kn * delta, rel=1e-12, abs=kn * 1e-13)  # y round-off
    n, f = wall_force(one_floe(R + r + 1e-6))  # just apart
    assert n == 0 and not f.any()


def test_sliding_floe_tangential_force_is_capped_by_friction():
    s = one_floe(2.5 - 0.01, vel=(1.0, 0.0, 0.0))
    c = sim.ContactParams()
    fn = c.normal_stiffness * 0.01
    assert c.tangential_stiffness * s.dt * 1.0 < c.hull_mu * fn  # first step below the cap
    _, f1 = wall_force(s)
    assert f1[0] == pytest.approx(-c.tangential_stiffness * s.dt, rel=1e-12)
    for _ in range(5):
        _, f = wall_force(s)
    assert f[0] == pytest.approx(-c.hull_mu * fn, rel=1e-12)  # capped at mu F_n, opposing
    assert f[1] == pytest.approx(fn, rel=1e-12)


def test_tilted_floe_overlap_matches_the_rim_brute_force(rng):
    R, r = 2.2, 0.3
    theta = np.linspace(0.0, 2.0 * math.pi, 200001)
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        u = np.cross(n, [0.0, 0.0, 1.0] if abs(n[2]) < 0.9 else [1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        cy = rng.uniform(2.0, 2.6)
        rim_y = cy + R * (np.cos(theta) * u[1] + np.sin(theta) * v[1])
        delta, side = wall_overlap(cy, n[1], R, r, W)
        assert side == 1.0
        assert delta == pytest.approx(r - rim_y.min(), abs=1e-9)
        delta, side = wall_overlap(W - cy, n[1], R, r, W)  # mirrored at the upper wall
        assert side == -1.0
        assert delta == pytest.approx(r - (W - (W - cy + R * np.sqrt(1 - n[1] ** 2))), abs=1e-12)
        rim_hi = (W - cy) + R * (np.cos(theta) * u[1] + np.sin(theta) * v[1])
        assert delta == pytest.approx(rim_hi.max() + r - W, abs=1e-9)


def test_tilted_floe_force_acts_at_the_rim_point_nearest_the_wall():
    # a floe tilted about x: its rim's lowest-y point is at z != centre; the torque about
    # the centre is arm x F with the arm to that point (middle of the overlap)
    a = 0.3
    q = (math.cos(a / 2), math.sin(a / 2), 0.0, 0.0)
    R, r = 2.2, 0.3
    e = R * math.cos(a)  # the core's half extent along y
    s = one_floe(e + r - 0.02, quat=q)
    _, f = wall_force(s)
    assert f[1] == pytest.approx(sim.ContactParams().normal_stiffness * 0.02, rel=1e-9)
    nrm = s._buf.normals[0]
    arm_core = -R * (np.array([0.0, 1.0, 0.0]) - nrm[1] * nrm) / math.sqrt(1 - nrm[1] ** 2)
    arm = arm_core - np.array([0.0, r - 0.01, 0.0])
    assert np.allclose(s._buf.torque[0], np.cross(arm, f), rtol=1e-12, atol=1e-9)


def test_no_floe_crosses_a_wall_under_an_oblique_drift():
    # the drift 20 deg off the axis presses the ice onto the wall at y = W
    v = 0.4
    cur = (v * math.cos(math.radians(20)), v * math.sin(math.radians(20)))
    sc = walled(current=cur, hull=sim.hull.HullParams())
    s = sim.Simulation(sc, seed=1)
    touching = 0
    for _ in range(30):
        s.run(1.0)
        y = s.positions[:, 1]
        ny = s.normals[:, 1]
        e = 2.2 * np.sqrt(np.clip(1 - ny**2, 0, 1))
        assert (y - e > 0.0).all() and (y + e < W).all()  # no core reaches a wall
        touching = max(touching, int(((y + e + 0.3) > W).sum()))
    assert touching > 5  # the drift did press floes onto the wall
    assert (s.positions[:, 1] < W).all()


def test_walled_field_has_the_channel_concentration_and_starts_clear():
    s = sim.Simulation(walled(hull=sim.hull.HullParams()), seed=0)
    p = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    assert abs(s.n_floes - p.n_floes) <= 1  # the same concentration of the same area
    y = s.positions[:, 1]
    assert (y >= 2.5 - 1e-9).all() and (y <= W - 2.5 + 1e-9).all()
    assert s._prm.width == wall_period(W, 2.5) and s._prm.wall_width == W


def test_periodic_domain_repr_and_fingerprint_unchanged():
    d = sim.DomainParams()
    assert d.fingerprint_repr() == "DomainParams(length=200.0, width=70.0)"
    sc = sim.Scenario.paper_reference()
    fp = scenario_fingerprint(sc)
    assert "domain.lateral_walls" not in fp
    fw = scenario_fingerprint(sc.replace(domain=dataclasses.replace(d, lateral_walls=True)))
    assert fw != fp
    with pytest.raises(ValueError, match="lateral_walls"):
        sim.DomainParams(lateral_walls="yes")
    with pytest.raises(ValueError, match="lateral_walls"):
        sim.DomainParams(lateral_walls=True, ice_inflow="fresh")
    with pytest.raises(ValueError, match="distribution"):
        sim.Simulation(
            walled().replace(ice=dataclasses.replace(sc.ice, distribution=sim.FloeDistribution()))
        )
