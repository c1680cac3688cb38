"""Contact persistence: the warm-started closest-point search against the sampled search.

A pair in contact keeps last step's closest rim point beside its friction history
(``ContactList.warm``); the next step refines from it and keeps the result only when the
separation bound certifies it the closest pair of the two disks, else it runs the sampled
search as before (``sim.contact.geometry._circle_disk``).
"""

import os

import numpy as np
import pytest
from test_geometry import _rim_reference, _rotation, _tilt, _unit

import sim
from sim.contact import geometry as g
from sim.contact.broadphase import min_image
from sim.step.world_step import normals_into

R0, r0 = 5.0, 0.2
FULL = os.environ.get("ICESHIP_FULL") == "1"


def _pairs(rng, kind, count):
    """(c1, n1, R1, c2, n2, R2) of random pairs: stacked, tilted or parallel, in contact."""
    z = np.array([0.0, 0.0, 1.0])
    out = []
    for _ in range(count):
        n1 = _tilt(z, rng.uniform(0.0, 0.1), rng)
        R1, R2 = R0 * rng.uniform(0.6, 1.4), R0 * rng.uniform(0.6, 1.4)
        phi = rng.uniform(0.0, 2.0 * np.pi)
        a = _unit(np.cross(n1, [1.0, 0.0, 0.0]))
        b = np.cross(n1, a)
        lat = np.cos(phi) * a + np.sin(phi) * b
        if kind == "stacked":  # rafted: one floe on another, overhanging or not
            n2 = _tilt(n1, 10.0 ** rng.uniform(-5, -1), rng)
            c2 = rng.uniform(0.2, 1.3) * (R1 + R2) * lat + rng.uniform(0.3, 0.42) * n1
        elif kind == "tilted":  # pushed up on edge against a neighbour
            n2 = _tilt(n1, np.radians(rng.uniform(8.0, 85.0)), rng)
            c2 = rng.uniform(0.3, 1.05) * (R1 + R2) * lat + rng.uniform(-0.5, 1.5) * n1
        else:  # parallel (the closed forms; no warm start)
            n2 = n1.copy() if rng.uniform() < 0.5 else -n1
            c2 = rng.uniform(0.3, 1.2) * (R1 + R2) * lat + rng.uniform(0.0, 0.4) * n1
        out.append((rng.normal(size=3) * 50.0, n1, R1, c2, n2, R2))
    return [(c1, n1, R1, c1 + c2, n2, R2) for c1, n1, R1, c2, n2, R2 in out]


def _geometry(pair, wh=0, wo=(0.0, 0.0, 0.0)):
    c1, n1, R1, c2, n2, R2 = pair
    return g.contact_geometry_warm(*c1, *n1, R1, r0, *c2, *n2, R2, r0, wh, *wo)


def _moved(pair, rng, step):
    """The pair a step later: floe 2 shifted by ``step`` [m] and turned by ``step`` [rad]."""
    c1, n1, R1, c2, n2, R2 = pair
    q = _rotation(rng)
    axis = q[:, 0]
    n2 = _unit(n2 + step * np.cross(axis, n2))
    return c1, n1, R1, c2 + step * q[:, 1], n2, R2


def _certified(pair, wh, wo):
    """Whether the warm start of half ``wh`` is certified (``_circle_disk``'s flag)."""
    c1, n1, R1, c2, n2, R2 = pair
    if wh == 2:
        c1, n1, R1, c2, n2, R2 = c2, n2, R2, c1, n1, R1
    return g._circle_disk(*c1, *n1, R1, *c2, *n2, R2, True, *wo)[7]


def _same_contact(warm, cold, pair):
    # the same minimum distance within 1e-9 m and the same contact (point and normal)
    assert abs(warm[0] - cold[0]) < 1e-9, (warm[0], cold[0])
    assert warm[7] == cold[7]
    assert np.linalg.norm(np.subtract(warm[4:7], cold[4:7])) < 1e-6, (warm, cold)
    assert np.linalg.norm(np.subtract(warm[1:4], cold[1:4])) < 1e-6, (warm, cold)
    ref = _rim_reference(*pair)  # brute force
    assert abs((2 * r0 - warm[0]) - ref) < 1e-9, (2 * r0 - warm[0], ref)


@pytest.mark.parametrize("kind", ["stacked", "tilted", "parallel"])
def test_warm_start_is_the_sampled_search(kind):
    rng = np.random.default_rng({"stacked": 1, "tilted": 2, "parallel": 3}[kind])
    taken = 0
    for pair in _pairs(rng, kind, 60):
        last = _geometry(pair)  # last step, searched from scratch
        now = _moved(pair, rng, 1e-3)
        cold = _geometry(now)
        warm = _geometry(now, last[9], last[10:13])
        if kind == "parallel":
            assert last[9] == 0 or last[7] != 0 or warm == cold
        if warm != cold:
            _same_contact(warm, cold, now)
        if last[9] > 0:
            taken += _certified(now, last[9], last[10:13])
    if kind == "parallel":
        assert taken == 0
    else:  # certified for most pairs that search (many tilted ones intersect)
        assert taken >= {"stacked": 20, "tilted": 10}[kind], taken


@pytest.mark.parametrize("kind", ["stacked", "tilted"])
def test_a_wrong_warm_start_falls_back_to_the_sampled_search(kind):
    # a start in the wrong basin or on the wrong circle is not certified: the result is
    # the sampled search's, bitwise; certified, it is the same contact
    rng = np.random.default_rng(7)
    fell_back = 0
    for pair in _pairs(rng, kind, 40):
        cold = _geometry(pair)
        for wh in (1, 2):
            wo = rng.normal(size=3) * R0
            warm = _geometry(pair, wh, wo)
            if _certified(pair, wh, wo):
                _same_contact(warm, cold, pair)
            else:
                fell_back += 1
                assert warm == cold
    assert fell_back > 0


def test_separation_bound_is_a_lower_bound():
    rng = np.random.default_rng(11)
    for kind in ("stacked", "tilted"):
        for c1, n1, R1, c2, n2, R2 in _pairs(rng, kind, 30):
            d = _rim_reference(c1, n1, R1, c2, n2, R2)
            for _ in range(5):
                e = _unit(rng.normal(size=3))
                lb = g._separation_bound(*c1, *n1, R1, *c2, *n2, R2, *e)
                assert lb <= d + 1e-12
            # along the closest pair's direction it is the distance (for nearly parallel
            # disks the closest pair slides along a flat valley: the bound is then looser
            # and the warm start falls back to the sampled search)
            dd, p1, p2 = g.core_closest_points(c1, n1, R1, c2, n2, R2)
            if dd < 1e-6:  # cores (nearly) intersecting: no direction
                continue
            e = (p2 - p1) / dd
            lb = g._separation_bound(*c1, *n1, R1, *c2, *n2, R2, *e)
            assert lb <= d + 1e-12
            if abs(n1 @ n2) < np.cos(1e-3):
                assert abs(lb - d) < 1e-9


def _contacts_warm_vs_cold(s):
    """Each contact of ``s``'s history: its geometry warm-started and from scratch."""
    b, f, p, prm = s._buf, s._floes, s._props, s._prm
    normals_into(f.quat, b.normals)
    out = []
    for q in range(int(b.n_prev[0])):
        i, j = b.prev_i[q], b.prev_j[q]
        c1 = f.pos[i].copy()
        c2 = np.array(
            [
                c1[0] + min_image(f.pos[j, 0] - c1[0], prm.length),
                c1[1] + min_image(f.pos[j, 1] - c1[1], prm.width),
                f.pos[j, 2],
            ]
        )
        args = (*c1, *b.normals[i], p.core_radius[i], p.dil_radius[i])
        args += (*c2, *b.normals[j], p.core_radius[j], p.dil_radius[j])
        w = b.prev_warm[q]
        pair = (c1, b.normals[i].copy(), p.core_radius[i], c2, b.normals[j].copy())
        pair += (p.core_radius[j],)
        out.append(
            (
                pair,
                p.dil_radius[i] + p.dil_radius[j],
                g.contact_geometry_warm(*args, int(w[0]), *w[1:4]),
                g.contact_geometry_warm(*args, 0, 0.0, 0.0, 0.0),
                int(w[0]),
                tuple(w[1:4]),
            )
        )
    return out


def _check_contacts(s):
    """Every contact of ``s``: warm-started, the same contact as searched from scratch."""
    rows = _contacts_warm_vs_cold(s)
    assert len(rows) > 20
    taken = 0
    for pair, rsum, warm, cold, wh, wo in rows:
        if wh > 0 and _certified(pair, wh, wo):
            taken += 1
        if warm != cold:
            assert abs(warm[0] - cold[0]) < 1e-9
            assert warm[7] == cold[7]
            assert np.linalg.norm(np.subtract(warm[4:7], cold[4:7])) < 1e-6
            if warm[7] != g.KIND_INTERSECT:
                assert abs(rsum - warm[0] - _rim_reference(*pair)) < 1e-9
    return taken


def test_reference_case_contacts_warm_vs_cold():
    # the ice piled at the hull of the reference case at 300 s: stacked and tilted floes
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    s.run(300.0)
    assert _check_contacts(s) >= 3


@pytest.mark.full
@pytest.mark.skipif(not FULL, reason="450 env steps: set ICESHIP_FULL=1 (CI does)")
def test_env_rafted_contacts_warm_vs_cold():
    # the ice rafted at the bow: the env after 450 control steps at reset(seed=0)'s draw
    import gymnasium as gym

    import iceship_env  # noqa: F401

    env = gym.make("PackIceShip-v0")
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(450):
        env.step(env.action_space.sample())
    assert _check_contacts(env.unwrapped.sim) >= 30


def test_restart_from_saved_state_keeps_the_warm_starts():
    # the warm starts are part of the state: a restart continues bitwise
    sc = sim.Scenario.paper_reference()
    a = sim.Simulation(sc, seed=0)
    a.run(30.0)
    st = a.get_state()
    k = len(st["contact_i"])
    assert st["contact_warm"].shape == (k, 4)
    assert np.any(st["contact_warm"][:, 0] > 0)
    b = sim.Simulation.from_state(sc, st)
    ha = a.run(5.0)
    hb = b.run(5.0)
    assert np.array_equal(ha.force, hb.force)
    sa, sb = a.get_state(), b.get_state()
    for key in ("pos", "quat", "vel", "omega", "contact_ft", "contact_warm"):
        assert np.array_equal(sa[key], sb[key]), key
