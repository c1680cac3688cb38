"""A heterogeneous field in the DEM: floes of several sizes and thicknesses in one Simulation."""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

import sim
from sim.ice.floe import floe_mass
from sim.ice.icefield import polygon_distance
from sim.polygon import polygon_area
from sim.ship.hull import HullParams

DIST = sim.FloeDistribution(d_min=5.0, d_max=12.0, size_classes=2, thicknesses=(0.6, 1.2))


def _scenario(**kw):
    ice = sim.IceParams(concentration=0.7, distribution=DIST)
    base = dict(ice=ice, domain=sim.DomainParams(160.0, 120.0), solver=sim.SolverParams(dt=0.01))
    base.update(kw)
    return sim.Scenario(**base)


@pytest.fixture(scope="module")
def field():
    sc = _scenario(hull=HullParams(), water=sim.WaterParams(current=(0.0, 0.0)))
    return sc, sim.Simulation(sc, seed=4)


def _analytic_draft(R, r, rho_i, rho_w):
    """Draft d of a level dilated disk: the immersed volume up to -r + d equals m / rho_w."""
    area = lambda z: math.pi * (R + math.sqrt(max(r * r - z * z, 0.0))) ** 2  # noqa: E731
    target = floe_mass(R, r, rho_i) / rho_w
    return optimize.brentq(
        lambda d: integrate.quad(area, -r, -r + d, epsabs=1e-13)[0] - target, 1e-9, 2 * r
    )


def test_classes_geometry_and_properties(field):
    sc, s = field
    core, dil = sc.ice.class_radii()
    assert core.shape == (4,)  # 2 sizes x 2 thicknesses, class = size * 2 + thickness
    cls = s.floe_classes
    assert set(np.unique(cls)) <= set(range(4)) and len(np.unique(cls)) == 4
    D, H = s.floe_diameters, s.floe_thicknesses
    assert np.allclose(D, 2 * (core[cls] + dil[cls])) and np.allclose(H, 2 * dil[cls])
    assert np.allclose(s.masses, [floe_mass(core[k], dil[k], sc.ice.density) for k in cls])
    # the concentration of the open water, met by the drawn area
    open_area = 160.0 * 120.0 - abs(polygon_area(s.hull_waterline_world()))
    realised = np.sum(math.pi / 4 * D**2) / open_area
    assert abs(realised - 0.7) < math.pi / 4 * D.max() ** 2 / open_area
    with pytest.raises(ValueError, match="class_radii"):
        sc.ice.core_radius  # noqa: B018  (one floe's radius does not exist here)


def test_no_initial_overlap_and_clear_of_the_hull(field):
    _, s = field
    xy, rad = s.positions[:, :2], s.floe_diameters / 2
    d = xy[:, None, :] - xy[None, :, :]
    d[..., 0] -= 160.0 * np.round(d[..., 0] / 160.0)
    d[..., 1] -= 120.0 * np.round(d[..., 1] / 120.0)
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    assert (dist - rad[:, None] - rad[None, :]).min() > 0.0
    assert np.all(polygon_distance(xy, s.hull_waterline_world()) >= rad + 0.5)
    assert s.max_overlap == 0.0


def test_each_class_floats_at_its_analytic_draft(field):
    sc, s = field
    core, dil = sc.ice.class_radii()
    z0 = s.positions[:, 2].copy()
    for k in range(4):
        d = _analytic_draft(core[k], dil[k], sc.ice.density, sc.water.density)
        assert sc.class_floe_heights()[k] == pytest.approx(dil[k] - d, abs=2e-4)
        assert np.all(z0[s.floe_classes == k] == sc.class_floe_heights()[k])
    s2 = sim.Simulation.from_state(sc, s.get_state())
    s2.run(5.0)  # still water, no current: each floe stays at its own draft
    assert np.abs(s2.positions[:, 2] - z0).max() < 1e-3
    assert np.abs(s2.velocities).max() < 1e-3


def test_determinism_and_restore():
    sc = _scenario()
    a, b = sim.Simulation(sc, seed=2), sim.Simulation(sc, seed=2)
    a.run(2.0)
    b.run(2.0)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(
        a.floe_classes, b.floe_classes
    )
    c = sim.Simulation.from_state(sc, a.get_state())
    a.run(1.0)
    c.run(1.0)
    assert np.array_equal(a.positions, c.positions) and np.array_equal(a.masses, c.masses)
    other = sim.Simulation(sc, seed=3)  # another seed, another field
    assert other.n_floes != a.n_floes or not np.array_equal(other.floe_classes, a.floe_classes)


def test_time_step_limit_takes_the_lightest_class():
    sc = _scenario()
    core, dil = sc.ice.class_radii()
    m = min(floe_mass(R, r, sc.ice.density) for R, r in zip(core, dil, strict=True))
    t_c = math.pi * math.sqrt(0.5 * m / sc.contact.normal_stiffness)
    assert sim.time_step_limit(sc) == pytest.approx(t_c / 10)


def test_refusals():
    sc = _scenario()
    with pytest.raises(ValueError, match="n_floes"):
        sim.Simulation(sc.replace(n_floes=10))
    pos = np.array([[20.0, 20.0, 0.0], [60.0, 60.0, 0.0]])
    with pytest.raises(ValueError, match="floe_classes"):
        sim.Simulation(sc, positions=pos)
    with pytest.raises(ValueError, match="floe_classes"):
        sim.Simulation(sc, positions=pos, floe_classes=np.array([0, 4]))
    s = sim.Simulation(sc, positions=pos, floe_classes=np.array([0, 3]))
    assert np.array_equal(s.floe_classes, [0, 3])
    with pytest.raises(ValueError, match="distribution"):
        sim.IceParams(distribution="powerlaw")
