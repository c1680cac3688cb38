"""Fresh ice inflow and the window that follows the hull (DomainParams.ice_inflow, window)."""

import dataclasses
import os

import numpy as np
import pytest

import sim
from sim.ship.hull import HullParams
from sim.study.paper import history_digest

DT = 0.01


def _moored(speed: float = 0.4, **dom) -> sim.Scenario:
    sc = sim.Scenario.paper_reference(dt=DT, speed=speed)
    return sc.replace(domain=dataclasses.replace(sc.domain, ice_inflow="fresh", **dom))


def _towed(window: str = "follow", length: float = 100.0, dt: float = DT) -> sim.Scenario:
    # 60 m wide: the ice the 25 m beam pushes aside passes it (a narrower periodic window
    # jams ahead of a prescribed hull until a floe is crushed)
    return sim.Scenario(
        ice=sim.IceParams(concentration=0.4),
        water=sim.WaterParams(current=(0.0, 0.0)),
        domain=sim.DomainParams(length, 60.0, ice_inflow="fresh", window=window),
        solver=sim.SolverParams(dt=dt),
        hull=HullParams(),
        hull_heading=0.0,
    )


def _min_gap(s: sim.Simulation) -> float:
    """Smallest plan-view gap between two floes' disks [m] (negative: an overlap)."""
    p, r = s.positions, 0.5 * s.floe_diameters
    d = p[None, :, :2] - p[:, None, :2]
    d[..., 0] -= s.scenario.domain.length * np.floor(d[..., 0] / s.scenario.domain.length + 0.5)
    d[..., 1] -= s.scenario.domain.width * np.floor(d[..., 1] / s.scenario.domain.width + 0.5)
    g = np.hypot(d[..., 0], d[..., 1]) - r[:, None] - r[None, :]
    return float(g[np.triu_indices(len(r), 1)].min())


def test_periodic_default_unchanged():
    sc = sim.Scenario.paper_reference(dt=DT)
    assert sc.domain.ice_inflow == "periodic" and sc.domain.window == "fixed"
    assert sim.Simulation(sc, seed=0).ice_window is None
    # a saved state's fingerprint of a periodic domain is the one before the option
    fp = sim.step.driver.scenario_fingerprint(sc)
    import hashlib

    old = hashlib.sha256(b"DomainParams(length=200.0, width=70.0)").hexdigest()[:16]
    assert fp["domain"] == old


def test_initial_window_is_the_tiles():
    sc = _moored()
    s = sim.Simulation(sc, seed=4)
    tp = sc.domain.tile_params
    xs = [sim.ice.tiles.tile_floes(sc, 4, i).xy for i in range(4)]
    n_tiles = sum(x.shape[0] for x in xs)
    # the tiles' floes, but those on the hull and at the seam band
    assert 0.85 * n_tiles < s.n_floes < n_tiles
    assert _min_gap(s) >= tp.edge_gap * 0.5 - 1e-9


def test_fresh_inflow_runs_bitwise_and_split_free():
    a, b, c = (sim.Simulation(_moored(), seed=1) for _ in range(3))
    ha = a.run(30.0)
    hb = b.run(30.0)
    for k in (137, 1, 862, 1000, 1000):  # calls that cut across the window's updates
        c.step(k)
    assert history_digest(ha) == history_digest(hb)
    assert a.positions.tobytes() == b.positions.tobytes() == c.positions.tobytes()
    assert a.ice_window == c.ice_window
    w = a.ice_window
    assert w["inserted"] > a.n_floes and w["drift_x"] == pytest.approx(12.0)


def test_fresh_inflow_save_restore():
    a = sim.Simulation(_moored(), seed=1)
    a.step(1234)
    b = sim.Simulation.from_state(a.scenario, a.get_state())
    a.step(700)
    b.step(700)
    assert a.positions.tobytes() == b.positions.tobytes()
    assert a.ice_window == b.ice_window


def test_wake_leaves_and_fresh_ice_enters():
    """Over more than a domain length of drift the floes are all new, their count bounded."""
    s = sim.Simulation(_moored(speed=1.0), seed=2)
    n0 = s.n_floes
    counts = []
    for _ in range(25):
        s.step(int(round(10.0 / DT)))
        counts.append(s.n_floes)
    w = s.ice_window
    assert w["drift_x"] == pytest.approx(250.0)  # 250 s at 1 m/s > L = 200 m
    assert w["dropped"] > n0 and w["inserted"] > 2 * n0 - 20
    # the ice held up at the bow piles up: more floes than at the start, at most the
    # window's densest packing
    packing = sim.params.HEX_PACKING_LIMIT * 200.0 * 70.0 / (np.pi * 2.5**2)
    assert 0.9 * n0 < min(counts) and max(counts) < packing
    assert s.max_floe_overlap < 0.4  # r_i + r_j = 0.6 m: the 1 m/s impacts, no insertion onto ice
    # the seam band is open water
    x = s.positions[:, 0]
    r = 0.5 * s.floe_diameters
    g = 0.5 * s.scenario.domain.tile_params.seam_band
    assert np.all((x - r >= g - 0.3) & (x + r <= 200.0 - g + 0.3))


def test_fresh_floes_never_land_on_others():
    s = sim.Simulation(_moored(), seed=3)
    for _ in range(30):
        before = s.n_floes
        s.step(s._inflow.every)
        if s.n_floes != before:
            assert _min_gap(s) > -0.05


FULL = os.environ.get("ICESHIP_FULL") == "1"


@pytest.mark.parametrize(
    "km",
    [1, pytest.param(5, marks=pytest.mark.skipif(not FULL, reason="100 s (ICESHIP_FULL=1)"))],
)
def test_towed_hull_follow_window(km):
    """A hull towed km far at 2 m/s meets undisturbed ice; the floe count stays bounded."""
    s = sim.Simulation(_towed(dt=0.02), seed=3)
    n0 = s.n_floes
    s.set_hull_motion(velocity=(2.0, 0.0))
    counts = []
    for _ in range(20 * km):
        s.step(1250)  # 25 s, 50 m
        counts.append(s.n_floes)
    x = s.hull_pose[0][0]
    assert x == pytest.approx(50.0 + 1000.0 * km)
    w = s.ice_window
    assert w["start"] == pytest.approx(x - 50.0)
    packing = sim.params.HEX_PACKING_LIMIT * 100.0 * 60.0 / (np.pi * 2.5**2)
    assert 0.8 * n0 < min(counts) and max(counts) < 0.6 * packing
    assert w["inserted"] > 6 * km * n0
    assert s.max_floe_overlap < 0.5 and s.max_hull_overlap < 1.0
    assert np.linalg.norm(s.hull_force) > 0.0  # in ice the whole way


def test_same_place_same_ice():
    """Two windows that reach the same place meet the same undisturbed floes there."""
    a = sim.Simulation(_towed(length=120.0), seed=5)
    b = sim.Simulation(_towed(length=100.0), seed=5)
    for s in (a, b):
        s.set_hull_motion(velocity=(4.0, 0.0))
        s.step(2000)
    # the floes ahead of the bow's disturbance: at world x in [x_h + 45, window end)
    tiles = sim.ice.tiles.tile_floes
    for s in (a, b):
        xh = s.hull_pose[0][0]
        end = s.ice_window["start"] + s.scenario.domain.length
        xs = s.ice_window["start"] + np.mod(
            s.positions[:, 0] - s.ice_window["start"], s.scenario.domain.length
        )
        ahead = (xs > xh + 37.5) & (xs < end - 1.0)  # 10 m beyond the bow
        assert ahead.sum() >= 5
        ref = np.concatenate(
            [tiles(s.scenario, 5, i).xy for i in range(int(xh // 50), int(end // 50) + 1)]
        )
        for p in np.column_stack([xs[ahead], s.positions[ahead, 1]]):
            assert np.min(np.hypot(*(ref - p).T)) < 0.05


def test_fresh_needs_a_seed_and_no_count():
    with pytest.raises(ValueError, match="seed"):
        sim.Simulation(_moored(), seed=None)
    with pytest.raises(ValueError, match="n_floes"):
        sim.Simulation(_moored().replace(n_floes=100), seed=0)


# the runs of the code before the window's updates were made cheap (pending floes, class
# constants and grids kept): bitwise the same
GOLDEN = {
    "moored": (
        "d9d8f043bc31436f5acd611db8a79b2bef04dd4482f1d913acb433dc1703987a",
        "d5aa38d9dc528334",
    ),
    "towed": (
        "324a0335739281693408f33d7b304387a8c573917add76f2e165836d84da158c",
        "4aae4aaad34c7d7a",
    ),
}


def _golden_case(name: str) -> sim.Simulation:
    if name == "moored":
        return sim.Simulation(_moored(speed=1.0), seed=2)
    sc = sim.Scenario(
        ice=sim.IceParams(distribution=sim.FloeDistribution(d_max=15.0), concentration=0.5),
        water=sim.WaterParams(current=(0.1, 0.02)),
        domain=sim.DomainParams(100.0, 60.0, ice_inflow="fresh", window="follow"),
        solver=sim.SolverParams(dt=DT),
        hull=HullParams(),
        hull_heading=0.0,
    )
    s = sim.Simulation(sc, seed=3)
    s.set_hull_motion(velocity=(2.0, 0.0))
    return s


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_window_updates_bitwise_as_before(name):
    """One size drifting past the moored hull; a size distribution past a towed one."""
    import hashlib

    s = _golden_case(name)
    h = s.run(20.0)
    w = s.ice_window
    assert w["inserted"] > 50 and w["dropped"] > 10
    assert name == "moored" or w["skipped"] > 0  # the overlap test at work
    assert (history_digest(h), hashlib.sha256(s.positions.tobytes()).hexdigest()[:16]) == GOLDEN[
        name
    ]


def test_a_window_update_that_changes_nothing_rebuilds_nothing():
    """Ice at rest about a hull at rest: after the start every update drops and adds none."""
    sc = _towed()
    s = sim.Simulation(sc, seed=3)
    s.step(s._inflow.every + 1)  # the first update
    buf, props, floes = s._buf, s._props, s._floes
    w0 = s.ice_window
    for _ in range(20):
        s.step(s._inflow.every)
    w = s.ice_window
    assert (w["inserted"], w["dropped"]) == (w0["inserted"], w0["dropped"])
    assert s._buf is buf and s._props is props and s._floes is floes  # not rebuilt
