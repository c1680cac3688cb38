"""Per-hull-disk forces: they sum to the hull's load and leave the run bitwise unchanged."""

import numpy as np

import sim
from sim.study.lateral import hull_sides


def test_disk_forces_sum_to_the_hull_load_and_sides_match():
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    s.run(8.0)  # the ice is along the bow and the sides
    s.record_disk_forces(True, steps=400)
    seen = 0
    port_y = []
    for _ in range(400):
        s.step(1)
        df = s.hull_disk_forces
        f = s.hull_force
        scale = np.abs(df).sum() + 1.0
        assert np.allclose(df.sum(axis=0), f, rtol=0.0, atol=1e-12 * scale)
        seen += bool(np.abs(df).sum() > 0.0)
        port, _ = hull_sides(s.hull_geometry.centres)
        port_y.append(df[port, 1].sum())
    assert seen > 300 and np.abs(port_y).max() > 0.0
    side, dsum, dabs, rec = s.disk_record()
    assert rec.shape == (400, 2)
    assert np.array_equal(rec[:, 0], np.array(port_y))
    assert np.array_equal(side == 1, hull_sides(s.hull_geometry.centres)[0])
    assert (dabs >= np.abs(dsum) - 1e-6).all()


def test_recording_disk_forces_leaves_the_periodic_run_bitwise_unchanged():
    a = sim.Simulation(sim.Scenario.paper_reference(), seed=3)
    b = sim.Simulation(sim.Scenario.paper_reference(), seed=3)
    b.record_disk_forces(True, steps=10)  # fewer rows than steps: the record stops there
    ha, hb = a.run(4.0), b.run(4.0)
    assert np.array_equal(ha.force, hb.force) and np.array_equal(ha.moment, hb.moment)
    assert np.array_equal(a.positions, b.positions)
    assert b.disk_record()[3].shape == (10, 2)
    assert not a.disk_record()[1].any() and b.disk_record()[1].any()
