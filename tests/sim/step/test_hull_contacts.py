"""The hull's contacts one by one (Simulation.hull_contacts) and the floes' run-unique ids."""

import dataclasses
import pickle

import numpy as np
import pytest

import sim
from sim.step.hull_contacts import HullContacts, floe_impulses, record_buffers
from sim.step.state_check import check_state
from sim.step.world_step import LOAD_SLICES

DT = 0.01
F = LOAD_SLICES["force"]


def _periodic() -> sim.Scenario:
    return sim.Scenario.paper_reference(dt=DT, speed=0.4)


def _fresh(speed: float = 0.4) -> sim.Scenario:
    sc = sim.Scenario.paper_reference(dt=DT, speed=speed)
    return sc.replace(domain=dataclasses.replace(sc.domain, ice_inflow="fresh"))


def _in_contact(
    sc: sim.Scenario, seed: int = 1, steps: int = 1500
) -> tuple[sim.Simulation, np.ndarray]:
    """A simulation run until the ice presses on the hull, and the rows of its last call."""
    s = sim.Simulation(sc, seed=seed)
    s.step(steps)
    return s, s.step(300)


def _step_sums(c: HullContacts, step0: int, n_steps: int) -> np.ndarray:
    """Brute force: each step's contact forces summed in row order from zero, (n_steps, 3)."""
    out = np.zeros((n_steps, 3))
    for k in range(c.step.size):
        for a in range(3):
            out[c.step[k] - step0, a] += c.force[k, a]
    return out


@pytest.fixture(scope="module")
def pressed():
    return _in_contact(_periodic())


def test_each_steps_contact_forces_sum_to_its_load_row_bitwise(pressed):
    s, rows = pressed
    c = s.hull_contacts()
    step0 = s._step_count - rows.shape[0]
    assert c.step.size > 300  # several floes on the hull at each step
    assert np.all(np.diff(c.step) >= 0) and c.step.min() >= step0
    # the same terms in the same order as the kernel's hull load: bitwise (tolerance 0)
    assert np.array_equal(_step_sums(c, step0, rows.shape[0]), rows[:, F])
    # one contact per floe and step; disks of the hull
    key = c.step * (c.floe_id.max() + 1) + c.floe_id
    assert np.unique(key).size == key.size
    m = s.hull_disks_world()[0].shape[0]
    assert c.disk.min() >= 0 and c.disk.max() < m
    assert set(c.floe_id.tolist()) <= set(s.floe_ids.tolist())


def test_the_impulse_of_each_floe_is_its_force_times_dt(pressed):
    s, rows = pressed
    c = s.hull_contacts()
    ids, imp = s.hull_impulses()
    assert np.array_equal(ids, np.unique(c.floe_id)) and imp.shape == (ids.size, 3)
    for i, j in zip(ids[:20], imp[:20], strict=False):
        mine = c.floe_id == i
        assert np.allclose(j, (c.force[mine] * DT).sum(axis=0), rtol=1e-12, atol=0.0)
    # over all floes: the load rows' force times dt, to round-off (another summation order)
    total = rows[:, F].sum(axis=0) * DT
    scale = np.abs(rows[:, F]).sum(axis=0).max() * DT
    assert np.abs(imp.sum(axis=0) - total).max() <= 1e-12 * scale
    assert np.abs(total).max() > 1e3  # the ice presses on the hull [N s]


def test_the_record_is_the_last_calls_and_empty_before_any():
    s = sim.Simulation(_periodic(), seed=1)
    c = s.hull_contacts()
    assert c.step.size == 0 and c.force.shape == (0, 3)
    ids, imp = s.hull_impulses()
    assert ids.size == 0 and imp.shape == (0, 3)
    s.step(1500)
    s.step(10)
    assert s.hull_contacts().step.min() >= 1500


def test_a_small_record_grows_and_changes_nothing(pressed):
    s0, rows0 = pressed
    s = sim.Simulation(_periodic(), seed=1)
    s.step(1500)
    s._buf = s._buf._replace(**record_buffers(1))
    rows = s.step(300)
    assert rows.tobytes() == rows0.tobytes()
    a, b = s.hull_contacts(), s0.hull_contacts()
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert s._buf.hc_force.shape[0] > 1


def test_floe_ids_of_a_periodic_domain_are_the_indices():
    s = sim.Simulation(_periodic(), seed=1)
    n = s.n_floes
    assert s.floe_ids.dtype == np.int64 and np.array_equal(s.floe_ids, np.arange(n))
    s.remove_floes(np.arange(n) % 7 == 3)
    s.add_floes(np.array([[100.0, 35.0, 0.0]]))
    kept = np.arange(n)[np.arange(n) % 7 != 3]
    assert np.array_equal(s.floe_ids, np.concatenate([kept, [n]]))


def test_floe_ids_follow_the_floes_through_a_sorted_storage():
    sc = _periodic()
    sc = sc.replace(solver=dataclasses.replace(sc.solver, sort_interval=0.5, sort_min_floes=0))
    s = sim.Simulation(sc, seed=1)
    n = s.n_floes
    s.step(300)  # several sorts
    assert s._ids is not None  # the storage was sorted
    assert np.array_equal(s.floe_ids, np.arange(n))
    # each contact's floe is the public floe of that index: near the hull
    s.step(1200)
    s.step(1)
    c = s.hull_contacts()
    assert c.step.size
    centres, _, core, dil = s.hull_disks_world()
    p = s.positions[c.floe_id]
    gap = np.linalg.norm(p[:, None, :] - centres[None], axis=2) - (core + dil)[None]
    reach = 0.5 * s.floe_diameters[c.floe_id] + 0.5  # the floe's R + r, and a step's move
    assert np.all(gap.min(axis=1) < reach)


def test_floe_ids_are_unique_and_stable_over_the_windows_updates():
    s = sim.Simulation(_fresh(speed=1.0), seed=1)
    every = s._inflow.every
    gone: set[int] = set()
    ids = s.floe_ids
    assert np.array_equal(ids, np.arange(s.n_floes))
    seen_top = int(ids.max())
    changed = 0
    s.step(every)
    for _ in range(150):  # 15 m of drift
        before = dict(zip(s.floe_ids.tolist(), s.positions.copy(), strict=True))
        s.step(1)  # the window's update, then one step
        ids = s.floe_ids
        assert np.unique(ids).size == ids.size
        now = set(ids.tolist())
        assert not (now & gone)  # a dropped floe's id is never given again
        gone |= set(before) - now
        new = now - set(before)
        assert all(i > seen_top for i in new)  # the new floes take the next ids
        seen_top = max(seen_top, *now)
        changed += len(new) + len(set(before) - now)
        # a kept floe keeps its id: it moved at most one step's distance
        for i, p in zip(ids.tolist(), s.positions, strict=True):
            if i in before:
                assert np.abs(p[:2] - before[i][:2]).max() < 0.05
        s.step(every - 1)
    assert changed > 20 and len(gone) > 10  # floes went and came
    assert s.get_state()["next_floe_uid"] == seen_top + 1


def test_the_id_counter_survives_save_restore_and_pickle():
    a = sim.Simulation(_fresh(speed=1.0), seed=1)
    a.step(300 * a._inflow.every + 5)
    saved = a.get_state()
    assert saved["next_floe_uid"] > a.n_floes  # floes came in
    b = sim.Simulation.from_state(a.scenario, saved)
    c = pickle.loads(pickle.dumps(a))
    for s in (b, c):
        assert np.array_equal(s.floe_ids, a.floe_ids)
        assert s.get_state()["next_floe_uid"] == a.get_state()["next_floe_uid"]
    k = 300 * a._inflow.every
    for s in (a, b, c):
        s.step(k)  # past more updates: the new floes get the same ids
    assert np.array_equal(a.floe_ids, b.floe_ids) and np.array_equal(a.floe_ids, c.floe_ids)
    assert a.floe_ids.max() >= saved["next_floe_uid"]
    assert np.array_equal(a.hull_contacts().floe_id, b.hull_contacts().floe_id)


def test_a_state_without_ids_restores_with_the_indices():
    a = sim.Simulation(_periodic(), seed=1)
    a.step(5)
    st = a.get_state()
    del st["floe_uid"], st["next_floe_uid"]
    b = sim.Simulation.from_state(a.scenario, st)
    assert np.array_equal(b.floe_ids, np.arange(b.n_floes))
    assert b.get_state()["next_floe_uid"] == b.n_floes


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda st: st["floe_uid"].__setitem__(1, st["floe_uid"][0]), "distinct"),
        (lambda st: st.__setitem__("floe_uid", st["floe_uid"][:-1]), "floe_uid"),
        (lambda st: st.__setitem__("next_floe_uid", 3), "next_floe_uid"),
        (lambda st: st.__setitem__("next_floe_uid", 2.5), "next_floe_uid"),
    ],
)
def test_bad_ids_in_a_state_are_refused(change, match):
    st = sim.Simulation(_periodic(), seed=1).get_state()
    change(st)
    with pytest.raises(ValueError, match=match):
        check_state(st)


def test_floe_impulses_sum_per_floe():
    c = HullContacts(
        step=np.array([0, 0, 1, 2]),
        floe_id=np.array([7, 3, 7, 3]),
        disk=np.zeros(4, np.int64),
        force=np.array([[1.0, 0, 0], [0, 2.0, 0], [3.0, 0, 1.0], [0, 0, 4.0]]),
    )
    ids, imp = floe_impulses(c, 0.5)
    assert ids.tolist() == [3, 7]
    assert np.array_equal(imp, [[0.0, 1.0, 2.0], [2.0, 0.0, 0.5]])


def test_the_steps_of_contacts_through_the_windows_quiet_updates():
    """The fresh-ice window's quiet updates run several kernel stretches in one call
    (sim.step.window_run): each contact keeps the step it was made in, so each step's
    forces still sum to its own load row."""
    from sim.step import window_run

    s = sim.Simulation(_fresh(speed=1.0), seed=2)
    s.step(1500)
    assert window_run.fused(s)  # the window's updates pass in the kernel
    rows = s.step(300)
    c = s.hull_contacts()
    step0 = s._step_count - rows.shape[0]
    assert c.step.size > 300
    assert np.all(np.diff(c.step) >= 0) and c.step.min() >= step0
    assert c.step.max() < s._step_count
    assert np.array_equal(_step_sums(c, step0, rows.shape[0]), rows[:, F])
