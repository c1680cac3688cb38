"""Floe-hull contacts: seams, time-step convergence, momentum balance with the hull."""

import dataclasses

import numpy as np
import pytest

import sim
from sim.ice.hydro import level_draft
from sim.study.experiments import bow_impact

R, r = 2.2, 0.3
Z = r - level_draft(R, r, 970.0, 1025.0)


def hull_scenario(dt=0.005, current=(0.0, 0.0), **kw):
    sc = sim.Scenario.paper_reference(dt=dt)
    return sc.replace(water=sim.WaterParams(current=current), **kw)


@pytest.fixture(scope="module")
def seam_sim():
    sc = hull_scenario()
    s = sim.Simulation(sc, positions=[[90.0, 35.0 + 12.5 + 2.5 - 0.2, Z]])
    return s


def _side_force(s, xs, y):
    out = []
    for x in xs:
        s._floes.pos[0] = (x, y, Z)
        s._floes.vel[0] = 0.0
        s._floes.omega[0] = 0.0
        s._floes.quat[0] = (1.0, 0.0, 0.0, 0.0)
        s._buf.hull_ft[:] = 0.0
        s.step(1)
        out.append(s.hull_force.copy())
    return np.array(out)


def test_no_force_jump_across_hull_seams(seam_sim):
    # a floe slid along the port side (world +y side, the hull heads -x) across many seams
    # of the overlapping side disks at a fixed small overlap with the design surface
    y = 35.0 + 12.5 + 2.5 - 0.2
    coarse = _side_force(seam_sim, np.arange(85.0, 105.0, 0.02), y)
    fine = _side_force(seam_sim, np.arange(85.0, 105.0, 0.01), y)
    fy_c, fy_f = coarse[:, 1], fine[:, 1]
    assert np.all(fy_c < 0)  # the hull pushes the floe to +y: reaction on the hull is -y
    jump_c = np.abs(np.diff(fy_c)).max()
    jump_f = np.abs(np.diff(fy_f)).max()
    # continuous force: the largest increment halves with the sampling step; a jump would not
    assert jump_c < 0.03 * np.abs(fy_c).mean()
    assert 1.5 < jump_c / jump_f < 2.6


def _impact_peak(dt, n_floes):
    return bow_impact(hull_scenario(dt=dt, current=(0.4, 0.0)), n_floes)


@pytest.mark.parametrize("n_floes", [1, 10])
def test_hull_impact_converges_in_dt(n_floes):
    p1, s1 = _impact_peak(0.005, n_floes)
    p2, _ = _impact_peak(0.0025, n_floes)
    assert p1[0] > 1e3  # the floes did hit the bow
    assert p2[0] == pytest.approx(p1[0], rel=0.01)
    assert s1.max_overlap < 0.3 * r


def test_momentum_balance_with_hull():
    sc = sim.Scenario.paper_reference()
    s = sim.Simulation(sc, seed=1)
    s.run(10.0)  # let the bow load build up
    p0 = s.momentum()
    h = s.run(20.0)
    p1 = s.momentum()
    lhs, rhs = sim.study.loads.momentum_balance(h.t, h.force, h.drag, p0, p1)
    assert lhs[0] > 0
    # F_hull = sum F_drag - dP/T (floe-floe forces cancel, buoyancy and gravity are vertical)
    assert lhs[0] == pytest.approx(rhs[0], rel=0.02, abs=0.02 * np.abs(h.drag[:, 0]).mean())


def test_hull_history_dropped_when_contact_ends():
    # a floe sliding along the side builds a tangential history; moved off the hull, it
    # loses it (only last step's touching floes are reset: no O(n) pass), also after restore
    sc = hull_scenario()
    y = 35.0 + 12.5 + 2.5 - 0.2
    s = sim.Simulation(sc, positions=[[90.0, y, Z], [20.0, 10.0, Z]])
    s._floes.vel[0] = (0.3, 0.0, 0.0)
    s.step(5)
    assert np.any(s._buf.hull_ft[0] != 0.0)
    assert np.all(s._buf.hull_ft[1] == 0.0)
    t = sim.Simulation.from_state(sc, s.get_state())
    for q in (s, t):
        q._floes.pos[0] = (30.0, 10.0, Z)
        q.step(1)
        assert np.all(q._buf.hull_ft == 0.0)


def test_overlap_properties():
    sc = hull_scenario()
    s = sim.Simulation(sc, positions=[[90.0, 35.0 + 12.5 + 2.5 - 0.2, Z]])
    s.step(3)
    assert s.max_hull_overlap > 0.0
    assert s.max_floe_overlap == 0.0
    assert s.max_overlap == s.max_hull_overlap


def _flank_impact(form):
    # one floe drifting at 0.4 m/s into the bow 7 m off the centreline (world y = 28 m, the
    # hull's starboard side with its bow at -x): on the wedge's flank, in the stem's corner
    sc = sim.Scenario.paper_reference()
    sc = sc.replace(hull=dataclasses.replace(sc.hull, bow_form=form))
    s = sim.Simulation(sc, positions=[[62.0, 28.0, Z]], velocities=[[0.4, 0.0, 0.0]])
    h = s.run(60.0)
    return h, s


def test_wedge_bow_turns_floes_aside_stem_pushes_them_down():
    hw, sw = _flank_impact("wedge")
    hs, ss = _flank_impact("stem")
    for h in (hw, hs):
        assert h.force[:, 0].max() > 1e3  # the floe hit the bow, pushing it along the drift
    # the wedge's flank normal has no vertical part: the floe is pushed outwards (-y), the
    # hull towards the centreline (+y), hardly any vertical force; it slides past the bow
    fw = np.abs(hw.force).max(axis=0)
    assert hw.force[:, 1].max() > 0.3 * fw[0] and -hw.force[:, 1].min() < 0.05 * fw[1]
    assert fw[2] < 0.1 * fw[0]
    assert sw.velocities[0, 1] < -0.1 and np.linalg.norm(sw.velocities[0]) > 0.1
    # the stem's 52 deg plane presses the floe down (the hull up); alone, the drag cannot
    # push it under (the floes behind do that in the field): it stops against the bow
    fs = np.abs(hs.force).max(axis=0)
    assert hs.force[:, 2].max() > 0.3 * fs[0]
    assert np.linalg.norm(ss.velocities[0]) < 0.02


def test_sort_indices_against_numpy():
    """``sort_indices`` sorts a[:n] as np.sort does (both branches) and leaves the rest."""
    from sim.contact.forces import sort_indices

    rng = np.random.default_rng(5)
    for n in (0, 1, 2, 3, 17, 64, 65, 130):
        a = rng.permutation(400)[: n + 7].astype(np.int64)
        want = np.concatenate([np.sort(a[:n]), a[n:]])
        sort_indices(a, n)
        np.testing.assert_array_equal(a, want)
    a = np.array([3, 3, 1, 2, 1], np.int64)  # ties
    sort_indices(a, 5)
    np.testing.assert_array_equal(a, [1, 1, 2, 3, 3])
