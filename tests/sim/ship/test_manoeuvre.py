"""Open-water manoeuvres: the measures on known synthetic tracks, steady speed against the
analytic thrust = resistance balance, straight-line stability, the turning circle and the
10/10 zig-zag of both hulls against the IMO criteria (MSC.137(76)) as docs/transit.md
reports them, and determinism."""

import math

import numpy as np
import pytest

from sim.ship import manoeuvre as M
from sim.ship.hull import HullParams, build_hull
from sim.ship.vessel import VesselParams
from sim.study.hull_report import hull_report

HULLS = {"paper": HullParams(), "ship": HullParams.ship_shaped()}


@pytest.fixture(scope="module")
def hulls():
    return {k: build_hull(p, grid_spacing=0.2) for k, p in HULLS.items()}


@pytest.fixture(scope="module")
def reports(hulls):
    return {k: M.manoeuvring_report(VesselParams(), g) for k, g in hulls.items()}


def test_turning_measures_of_a_circle():
    # a circle of radius R to port from the origin along +x: advance = transfer = R, TD = 2R
    R = 150.0
    th = np.linspace(0.0, 1.2 * math.pi, 20001)
    m = M.turning_measures(R * np.sin(th), R * (1 - np.cos(th)), th)
    assert m["advance"] == pytest.approx(R, rel=1e-6)
    assert m["transfer"] == pytest.approx(R, rel=1e-6)
    assert m["tactical_diameter"] == pytest.approx(2 * R, rel=1e-6)
    # to starboard, on another original course and from another point: the same
    c, s = math.cos(0.7), math.sin(0.7)
    x, y = R * np.sin(th), -R * (1 - np.cos(th))
    m2 = M.turning_measures(10 + c * x - s * y, -5 + s * x + c * y, 0.7 - th)
    assert m2["tactical_diameter"] == pytest.approx(2 * R, rel=1e-6)
    assert math.isnan(M.turning_measures(x[:100], y[:100], -th[:100])["advance"])


def test_zigzag_overshoots_of_a_sine():
    a = math.radians(10.0)
    t = np.linspace(0.0, 100.0, 100001)
    # the heading swings to +16 deg, then to -23 deg and on: overshoots 6 and 13 deg
    amp = np.where(t < 25.0, math.radians(16.0), math.radians(23.0))
    psi = 1.3 + amp * np.sin(2 * math.pi * t / 50.0)
    first, second = M.zigzag_overshoots(psi, a)
    assert math.degrees(first) == pytest.approx(6.0, abs=1e-6)
    assert math.degrees(second) == pytest.approx(13.0, abs=1e-6)
    # started to starboard: mirrored
    f2, s2 = M.zigzag_overshoots(2.6 - psi, a)
    assert (f2, s2) == pytest.approx((first, second))


def test_imo_limits():
    lim = M.imo_limits(100.0, 20.0)  # L/V = 5 s
    assert lim["advance"] == 450.0 and lim["tactical_diameter"] == 500.0
    assert math.degrees(lim["zigzag10_first"]) == pytest.approx(10.0)
    assert math.degrees(lim["zigzag10_second"]) == pytest.approx(25.0)
    lim = M.imo_limits(100.0, 5.0)  # L/V = 20 s
    assert math.degrees(lim["zigzag10_first"]) == pytest.approx(15.0)
    assert math.degrees(lim["zigzag10_second"]) == pytest.approx(32.5)
    lim = M.imo_limits(100.0, 2.0)  # L/V = 50 s
    assert math.degrees(lim["zigzag10_first"]) == pytest.approx(20.0)
    assert math.degrees(lim["zigzag10_second"]) == pytest.approx(40.0)


@pytest.mark.parametrize("name", ["paper", "ship"])
def test_steady_speed_is_thrust_equals_resistance(hulls, name):
    g = hulls[name]
    vp = VesselParams()
    for cmd in (0.5, 1.0):
        u = M.steady_speed(vp, g, cmd, duration=3000.0)
        assert u == pytest.approx(M.balance_speed(M.free_vessel(vp), g, cmd), rel=1e-6)
    assert 5.0 < M.steady_speed(vp, g) < 8.0  # 10-15 kn at full rate
    # thrust = resistance by hand at the balance speed
    from sim.ship.propulsion import propeller_thrust
    from sim.ship.vessel import vessel_kernel_params

    kp = vessel_kernel_params(M.free_vessel(vp), g, 1025.0)
    pk = kp.propulsion
    u = M.balance_speed(M.free_vessel(vp), g)
    t = (1 - pk.t_p) * propeller_thrust(pk.n_max, u, pk)
    assert t == pytest.approx((kp.xuu * u + kp.d11) * u, rel=1e-9)


def yaw_kick(g, vp, duration=1500.0):
    """Yaw rates (every 100 s) after a 0.01 rad/s kick from the steady approach."""
    ow = M.OpenWater(M.free_vessel(vp), g)
    ow.approach()
    ow.state.nu[2] = 0.01
    return ow.run(duration, every=2000)[:, 6]


def test_straight_course_stability(hulls):
    # the ship-shaped hull with its rudder amidships returns to a straight course (slowly:
    # the slow mode's time constant is 300-400 s)
    r = yaw_kick(hulls["ship"], VesselParams())
    assert np.all(np.diff(r) < 0.0) and 0.0 < r[-1] < 1e-4
    # without the rudder's fin effect it does not (a check that the test can fail)
    from sim.ship.propulsion import PropulsionParams

    r = yaw_kick(hulls["ship"], VesselParams(propulsion=PropulsionParams(rudder_area=1e-6)))
    assert r[-1] > 1e-3
    # the paper's beamy hull (L/B 2.2) is course-unstable: a kick ends in a steady turn
    r = yaw_kick(hulls["paper"], VesselParams())
    assert r[-1] > 0.01 and abs(r[-1] - r[-2]) < 1e-5


def test_turning_and_zigzag_against_imo(reports):
    for name, rep in reports.items():
        lim = rep["limits"]
        tc = rep["turning"]
        assert tc["advance"] < lim["advance"], name
        assert tc["tactical_diameter"] < lim["tactical_diameter"], name
        assert tc["transfer"] < tc["tactical_diameter"] < 2 * tc["advance"], name
        assert rep["initial_turning"] < lim["initial_turning"], name
    ship, paper = reports["ship"], reports["paper"]
    assert ship["passes"] == {k: True for k in ship["passes"]}
    # the paper's beamy hull (L/B 2.2) is not course-stable enough for the 10/10 zig-zag
    assert not paper["passes"]["zigzag10_first"]
    # the figures docs/transit.md reports
    for rep, adv, td, zz1, zz2 in ((paper, 2.84, 1.55, 17.4, 26.5), (ship, 3.19, 2.66, 7.2, 10.7)):
        assert rep["turning"]["advance_L"] == pytest.approx(adv, abs=0.01)
        assert rep["turning"]["tactical_diameter_L"] == pytest.approx(td, abs=0.01)
        assert rep["zigzag10"]["first_overshoot_deg"] == pytest.approx(zz1, abs=0.1)
        assert rep["zigzag10"]["second_overshoot_deg"] == pytest.approx(zz2, abs=0.1)


def test_manoeuvres_are_deterministic(hulls):
    g = hulls["ship"]
    a = M.turning_circle(VesselParams(), g, duration=200.0)
    b = M.turning_circle(VesselParams(), g, duration=200.0)
    assert a == b


def test_ship_shaped_hull_report(hulls):
    rep = hull_report(hulls["ship"])
    assert rep["length"] == pytest.approx(100.0) and rep["beam"] == pytest.approx(20.0)
    assert rep["draft"] == pytest.approx(6.0)
    assert rep["n_disks"] == 181
    assert rep["band_max_gap"] < 0.21  # the paper hull's scallops: 0.20 m
    assert rep["waterline_entrance_deg"]["bow"] == pytest.approx(22.0, abs=1e-3)
