"""What a domain can hold: the hull's reach per axis and the field's memory bound."""

import math

import pytest

import sim
from sim.step import capacity


def test_hull_longer_or_wider_than_the_domain_is_refused():
    ref = sim.Scenario.paper_reference()
    for dom in ((50.0, 200.0), (300.0, 20.0)):  # longer than 50 m; a 25 m beam in 20 m
        with pytest.raises(ValueError, match=r"domain .* hull \(55 m long, 25 m beam"):
            sim.Simulation(ref.replace(domain=sim.DomainParams(*dom)), seed=0)


def test_reach_is_the_minimum_image_bound():
    g = sim.step.driver.hull_geometry(sim.ship.hull.HullParams())
    rx, ry = capacity.hull_reach(g, math.pi)
    assert rx == pytest.approx(0.5 * g.length, abs=1e-6)  # bow/stern symmetric about midship
    assert ry == pytest.approx(0.5 * g.beam, abs=1e-6)
    sweep, sweep_y = capacity.hull_reach(g, None)
    # the swept radius is the x reach maximised over headings (brute force, 0.1 deg apart)
    turned = max(capacity.hull_reach(g, math.radians(0.1 * k))[0] for k in range(3600))
    assert sweep == sweep_y and turned <= sweep + 1e-12 and turned == pytest.approx(sweep, 1e-4)
    outer = 2.5
    # just enough along x (a touching floe is closer than the reach); refused just below
    capacity.check_hull_fits(g, math.pi, 2 * (rx + outer), 200.0, outer)
    with pytest.raises(ValueError, match="domain.length >="):
        capacity.check_hull_fits(g, math.pi, 2 * (rx + outer) - 1e-6, 200.0, outer)
    # a free (turning) vessel needs the swept circle in both directions
    with pytest.raises(ValueError, match="turning in any heading"):
        capacity.check_hull_fits(g, None, 200.0, 2 * (ry + outer) + 1.0, outer)
    capacity.check_hull_fits(g, None, 2 * (sweep + outer), 2 * (sweep + outer), outer)


def test_field_memory_bound():
    assert capacity.max_floes(8 * 2**30) == int(0.5 * 8 * 2**30) // capacity.BYTES_PER_FLOE
    # 50 000-floe benchmarks and 10^6-floe fields stay possible on a machine of >= 8 GiB
    assert capacity.max_floes(8 * 2**30) > 10**6
    with pytest.raises(ValueError, match="domain too large"):
        sim.Simulation(sim.Scenario(domain=sim.DomainParams(1e6, 1e6)), seed=0)
    n = capacity.planned_floes(1e6, 1e6, 2.5, 0.7, None)
    assert n == pytest.approx(3.57e10, rel=1e-2)


def _spread_moored(width, seed=0):
    from sim.ship.vessel import VesselParams

    sc = sim.Scenario.paper_reference().replace(
        vessel=VesselParams(), domain=sim.DomainParams(200.0, width)
    )
    return sim.Simulation(sc, seed=seed)


def test_a_yawed_spread_moored_ship_that_no_longer_fits_fails():
    """The per-step check: the hull fits at heading 0 in a 50 m wide domain, not at 90 deg."""
    s = _spread_moored(50.0)
    s.step(2)  # heading ~0: fits (the swept circle does not: the check runs every step)
    assert s._yaw_checked is True
    s._vessel.eta[2] = 0.5 * math.pi
    with pytest.raises(sim.SimulationError, match="yawed out of what the domain holds") as e:
        s.step(1)
    assert e.value.reason == "domain"


def test_a_domain_holding_the_swept_circle_skips_the_per_step_check():
    s = _spread_moored(70.0)  # 2 (27.5 + 2.5) = 60 m <= 70 m: every heading fits
    s.step(2)
    assert s._yaw_checked is False
    s._vessel.eta[2] = 0.5 * math.pi
    s.step(1)  # no failure at any heading
