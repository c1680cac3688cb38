"""The window that follows the hull in x and y over the plane's tiles (window="follow_xy")."""

import math
import os

import numpy as np
import pytest

import sim
from sim.ship.hull import HullParams
from sim.study.paper import history_digest

DT = 0.02
FULL = os.environ.get("ICESHIP_FULL") == "1"


def _scenario(size: float = 120.0, hull: bool = True, current=(0.0, 0.0)) -> sim.Scenario:
    return sim.Scenario(
        ice=sim.IceParams(concentration=0.4),
        water=sim.WaterParams(current=current),
        domain=sim.DomainParams(size, size, ice_inflow="fresh", window="follow_xy"),
        solver=sim.SolverParams(dt=DT),
        hull=HullParams() if hull else None,
        hull_heading=0.0,
    )


def _recording(s: sim.Simulation) -> list[np.ndarray]:
    """Record the ice-frame centres of every tile floe the window lets in (or skips).

    The first entry: the window's first floes (those placed at the start, at rest).
    """
    got: list[np.ndarray] = [_world(s)]
    fresh = s._inflow._fresh

    def rec(rect):
        out = fresh(rect)
        got.append(out[0].copy())
        return out

    s._inflow._fresh = rec
    return got


def _world(s: sim.Simulation) -> np.ndarray:
    """(n, 2) world x, y of the floes (their images in the window) [m]."""
    w = s.ice_window
    a, b = w["start"], w["start_y"]
    dom = s.scenario.domain
    p = s.positions
    return np.column_stack(
        [a + np.mod(p[:, 0] - a, dom.length), b + np.mod(p[:, 1] - b, dom.width)]
    )


def _tile_refs(s: sim.Simulation, xy: np.ndarray) -> np.ndarray:
    """(k,) distance of each ice-frame point to the nearest tile floe's centre [m]."""
    lt = s.scenario.domain.tile_params.length
    keys = {(math.floor(x / lt), math.floor(y / lt)) for x, y in xy}
    ref = np.concatenate([s._inflow.tile_xy(i, j).xy for i, j in sorted(keys)])
    return np.array([np.min(np.hypot(*(ref - p).T)) for p in xy])


def _circle(
    s: sim.Simulation,
    centre: np.ndarray,
    radius: float,
    speed: float,
    t0: float,
    t1: float,
    by_hand: bool,
) -> list[int]:
    """Drive the hull (or the window) on a circle to port about ``centre``, times t0 -> t1.

    At t = 0 the hull is at ``centre - (0, radius)`` heading +x. Returns the floe counts.
    """
    every = s._inflow.every
    w = speed / radius
    t = t0
    counts = []
    while t < t1 - 1e-9:
        t += every * DT
        th = w * t
        pos = centre + radius * np.array([math.sin(th), -math.cos(th)])
        if by_hand:
            s.set_hull_motion(position=pos)
        else:
            vel = speed * np.array([math.cos(th), math.sin(th)])
            s.set_hull_motion(position=pos, heading=th, velocity=vel, yaw_rate=w)
        s.step(every)
        counts.append(s.n_floes)
    return counts


def test_follow_xy_is_an_option_of_fresh_inflow():
    with pytest.raises(ValueError, match="follow_xy"):
        sim.DomainParams(window="follow_xy")  # needs fresh
    with pytest.raises(ValueError, match="window"):
        sim.DomainParams(ice_inflow="fresh", window="follow_x")


def test_initial_window_is_the_plane_tiles():
    s = sim.Simulation(_scenario(), seed=4)
    lt = s.scenario.domain.tile_params.length
    xy = _world(s)
    assert np.max(_tile_refs(s, xy)) < 1e-9  # at rest, at their tiles' places
    w = s.ice_window
    g = 0.5 * s.scenario.domain.tile_params.seam_band
    r = 0.5 * s.floe_diameters
    for k, lo in ((0, w["start"]), (1, w["start_y"])):
        assert np.all(xy[:, k] - r >= lo + g) and np.all(xy[:, k] + r <= lo + 120.0 - g)
    # all the tiles' floes inside the window but those on the hull
    x0, y0 = w["start"] + g, w["start_y"] + g
    n_in = 0
    for i in range(-1, 4):
        for j in range(-1, 4):
            t = s._inflow.tile_xy(i, j)
            x, y, rr = t.xy[:, 0], t.xy[:, 1], t.outer_radius
            inside = (x - rr >= x0) & (x + rr <= x0 + 120 - 2 * g) & (y - rr >= y0)
            n_in += int(np.sum(inside & (y + rr <= y0 + 120 - 2 * g)))
    assert 0.85 * n_in < s.n_floes < n_in
    assert lt == 50.0


def test_follow_xy_bitwise_split_free_and_restored():
    def make():
        s = sim.Simulation(_scenario(current=(0.1, -0.05)), seed=1)
        s.set_hull_motion(velocity=(1.5, 1.0))
        return s

    a, b, c = make(), make(), make()
    ha = a.run(20.0)
    hb = b.run(20.0)
    for k in (137, 1, 312, 50):  # calls that cut across the window's updates
        c.step(k)
    d = sim.Simulation.from_state(c.scenario, c.get_state())
    c.step(500)
    d.step(500)
    assert history_digest(ha) == history_digest(hb)
    assert a.positions.tobytes() == b.positions.tobytes() == c.positions.tobytes()
    assert c.positions.tobytes() == d.positions.tobytes()
    assert a.ice_window == c.ice_window == d.ice_window
    w = a.ice_window
    # the hull starts at the box's centre (60, 60) and makes 20 m in y
    assert w["start_y"] == pytest.approx(20.0) and w["drift_y"] == pytest.approx(-1.0)
    assert w["inserted"] > a.n_floes and w["dropped"] > 0


@pytest.mark.parametrize("by_hand", [True, False], ids=["window by hand", "towed hull"])
def test_full_circle(by_hand):
    """A 150 m circle: no floe let in twice, the count bounded, the ice ahead undisturbed."""
    s = sim.Simulation(_scenario(hull=not by_hand), seed=2)
    n0 = s.n_floes
    got = _recording(s)
    counts, ahead_err = [], []
    radius, speed = 150.0, 2.0
    centre = np.array(s.hull_pose[0][:2]) + (0.0, radius)
    arc = 2.0 * math.pi * radius / speed / 8.0
    for k in range(8):  # 8 arcs of 45 deg
        counts += _circle(s, centre, radius, speed, k * arc, (k + 1) * arc, by_hand)
        if not by_hand and k < 6:  # (from 270 deg on, ahead lies the start's wake)
            x, y = s.hull_pose[0][:2]
            psi = speed / radius * (k + 1) * arc  # the heading (hull_pose: position, quat)
            xy = _world(s)
            rel = xy - (x, y)
            along = rel @ (math.cos(psi), math.sin(psi))
            across = rel @ (-math.sin(psi), math.cos(psi))
            ahead = (along > 27.5 + 20.0) & (np.abs(across) < 30.0)  # 20 m past the bow
            assert ahead.sum() >= 3
            d = s.ice_window
            ahead_err.append(_tile_refs(s, xy[ahead] - (d["drift_x"], d["drift_y"])).max())
    seen = np.concatenate(got)
    assert np.unique(seen, axis=0).shape[0] == seen.shape[0]  # none twice
    w = s.ice_window
    assert w["inserted"] + w["skipped"] == seen.shape[0]  # the start's on the hull aside
    assert w["inserted"] > 3 * n0
    packing = sim.params.HEX_PACKING_LIMIT * 120.0**2 / (np.pi * 2.5**2)
    # over the first 7/8 the window meets fresh ice ahead (a 120 m window overlaps its own
    # earlier ones within 47 deg of arc); back over the start, the ice there is gone with
    # the start's wake, never let in again
    n = len(counts)
    assert 0.6 * n0 < min(counts[: 7 * n // 8]) and max(counts) < 0.6 * packing
    assert counts[-1] < 0.6 * n0
    if not by_hand:
        assert max(ahead_err) < 0.05
        assert s.max_floe_overlap < 0.5 and s.max_hull_overlap < 1.0


@pytest.mark.parametrize(
    "km",
    [1, pytest.param(5, marks=pytest.mark.skipif(not FULL, reason="long (ICESHIP_FULL=1)"))],
)
def test_straight_run_at_30_deg(km):
    """A window moved by hand km far at 30 deg: bounded count, never a floe let in twice."""
    s = sim.Simulation(_scenario(size=100.0, hull=False, current=(0.05, 0.02)), seed=5)
    n0 = s.n_floes
    got = _recording(s)
    every = s._inflow.every
    step = 1.0  # [m] per window update (10 m/s)
    u = np.array([math.cos(math.radians(30.0)), math.sin(math.radians(30.0))])
    counts = []
    for k in range(int(1000.0 * km / step)):
        s.set_hull_motion(position=(k + 1) * step * u)
        s.step(every)
        counts.append(s.n_floes)
    seen = np.concatenate(got)
    assert np.unique(seen, axis=0).shape[0] == seen.shape[0]
    assert 0.8 * n0 < min(counts) and max(counts) < 1.2 * n0
    w = s.ice_window
    assert w["inserted"] > 8 * km * n0
    # the tiles the window left behind are not kept drawn
    assert len(s._inflow._tiles_xy) <= 25
    # the floes in the window are all at their tiles' places (no hull: undisturbed)
    xy = _world(s) - (w["drift_x"], w["drift_y"])
    assert np.max(_tile_refs(s, xy)) < 1e-6
