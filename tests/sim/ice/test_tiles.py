"""The endless field's tiles (sim.ice.tiles): deterministic, order-free, disjoint at seams."""

import hashlib

import numpy as np
import pytest

import sim
from sim.ice.tiles import TileParams, tile_floes, tile_floes_xy

W = 40.0
# tile -2 of seed 3, C 0.6, 40 m tiles, W 40 m, as drawn before the plane's tiles
STRIP_COUNT, STRIP_DIGEST = 49, "cc8e48e128974e22"


def _gaps(xy: np.ndarray, rad: np.ndarray, width: float) -> np.ndarray:
    """(n, n) gaps between the disks [m], minimum image in y only (tiles abut in x)."""
    d = xy[None, :, :] - xy[:, None, :]
    d[..., 1] -= width * np.floor(d[..., 1] / width + 0.5)
    return np.hypot(d[..., 0], d[..., 1]) - (rad[:, None] + rad[None, :])


def _strip(ice, seed, tiles, idx):
    ts = [tile_floes(ice, seed, i, width=W, tiles=tiles) for i in idx]
    return ts, np.concatenate([t.xy for t in ts]), np.concatenate([t.outer_radius for t in ts])


def test_tile_is_a_function_of_seed_and_index():
    ice, tp = sim.IceParams(), TileParams(length=30.0)
    alone = tile_floes(ice, 7, 2, width=W, tiles=tp)
    for i in (3, 1, -4):  # its neighbours first
        tile_floes(ice, 7, i, width=W, tiles=tp)
    after = tile_floes(ice, 7, 2, width=W, tiles=tp)
    assert alone.xy.tobytes() == after.xy.tobytes()
    assert np.array_equal(alone.classes, after.classes)
    other = tile_floes(ice, 8, 2, width=W, tiles=tp)
    assert other.xy.shape != alone.xy.shape or not np.array_equal(other.xy, alone.xy)
    assert not np.array_equal(tile_floes(ice, 7, 3, width=W, tiles=tp).xy - (30.0, 0.0), alone.xy)


def test_scenario_gives_its_width_and_tiles():
    tp = TileParams(length=30.0)
    sc = sim.Scenario(domain=sim.DomainParams(60.0, W, ice_inflow="fresh", tiles=tp))
    a = tile_floes(sc, 1, -1)
    b = tile_floes(sc.ice, 1, -1, width=W, tiles=tp)
    assert np.array_equal(a.xy, b.xy)
    assert np.all((a.xy[:, 0] >= -30.0) & (a.xy[:, 0] < 0.0))


@pytest.mark.parametrize(
    "ice",
    [
        sim.IceParams(concentration=0.7),
        sim.IceParams(distribution=sim.FloeDistribution(d_max=15.0)),
    ],
    ids=["one size", "distribution"],
)
def test_no_overlap_across_tile_seams(ice):
    tp = TileParams(length=40.0, edge_gap=0.05)
    ts, xy, rad = _strip(ice, 3, tp, (-1, 0, 1))
    tile = np.concatenate([np.full(t.xy.shape[0], t.tile_index) for t in ts])
    gap = _gaps(xy, rad, W)
    upper = np.triu(np.ones_like(gap, dtype=bool), 1)
    assert gap[upper].min() >= 0.0  # within a tile the packings may touch
    across = upper & (tile[:, None] != tile[None, :])
    assert gap[across].min() >= 0.05 * (1 - 1e-6)  # across a seam: the edge gap
    for t in ts:  # every disk inside its tile by half the gap
        lo = t.tile_index * tp.length
        assert np.all(t.xy[:, 0] - t.outer_radius >= lo + 0.025 - 1e-9)
        assert np.all(t.xy[:, 0] + t.outer_radius <= lo + tp.length - 0.025 + 1e-9)
        assert np.all((t.xy[:, 1] >= 0.0) & (t.xy[:, 1] < W))
    cover = np.pi * np.sum(rad**2) / (3 * tp.length * W)
    assert abs(cover - ice.concentration) < 0.05 if ice.distribution is None else cover > 0.5


def test_leads_and_dense_bands():
    ice = sim.IceParams(concentration=0.5)
    plain = tile_floes(ice, 2, 0, width=W, tiles=TileParams(length=40.0))
    assert plain.lead is None and not plain.dense
    lead = tile_floes(ice, 2, 5, width=W, tiles=TileParams(length=40.0, lead_probability=1.0))
    x0, x1 = lead.lead
    assert x0 == 200.0 and 5.0 <= x1 - x0 <= 15.0
    assert np.all(lead.xy[:, 0] - lead.outer_radius >= x1)  # open water in the lead
    dense = tile_floes(ice, 2, 0, width=W, tiles=TileParams(length=40.0, band_probability=1.0))
    # 0.85 asked, capped by the densest lattice of a 40 m x 40 m tile (0.69)
    assert dense.dense and dense.xy.shape[0] > 1.3 * plain.xy.shape[0]


@pytest.mark.parametrize(
    "kw",
    [
        {"length": 0.0},
        {"edge_gap": -1.0},
        {"lead_probability": 1.5},
        {"lead_width": (10.0, 5.0)},
        {"lead_width": (5.0, 30.0), "lead_probability": 0.5},
        {"band_concentration": 0.95},
        {"seam_band": 0.0},
        {"update_interval": 0.0},
    ],
)
def test_tile_params_refused(kw):
    with pytest.raises(ValueError, match="tiles."):
        TileParams(**kw)


def test_tile_shorter_than_two_floes_refused():
    with pytest.raises(ValueError, match="tiles.length"):
        tile_floes(sim.IceParams(), 0, 0, width=W, tiles=TileParams(length=8.0))
    with pytest.raises(ValueError, match="width"):
        tile_floes(sim.IceParams(), 0, 0)


def test_domain_inflow_options_refused():
    with pytest.raises(ValueError, match="ice_inflow"):
        sim.DomainParams(ice_inflow="wrap")
    with pytest.raises(ValueError, match="window"):
        sim.DomainParams(window="follow")  # needs fresh
    with pytest.raises(ValueError, match="tiles"):
        sim.DomainParams(tiles=(50.0,))


# ---------------------------------------------------------------------------- the plane's tiles


def test_plane_tile_is_a_function_of_seed_and_indices():
    ice, tp = sim.IceParams(concentration=0.5), TileParams(length=30.0)
    alone = tile_floes_xy(ice, 7, 2, -1, tiles=tp)
    for i, j in ((3, -1), (2, 0), (1, -2), (2, -2)):  # its neighbours first
        tile_floes_xy(ice, 7, i, j, tiles=tp)
    after = tile_floes_xy(ice, 7, 2, -1, tiles=tp)
    assert alone.xy.tobytes() == after.xy.tobytes()
    assert np.array_equal(alone.classes, after.classes)
    assert alone.tile_index == (2, -1)
    shifted = tile_floes_xy(ice, 7, 2, 0, tiles=tp)
    assert shifted.xy.shape != alone.xy.shape or not np.array_equal(
        shifted.xy - (0.0, 30.0), alone.xy
    )
    other = tile_floes_xy(ice, 8, 2, -1, tiles=tp)
    assert other.xy.shape != alone.xy.shape or not np.array_equal(other.xy, alone.xy)


@pytest.mark.parametrize(
    "ice",
    [
        sim.IceParams(concentration=0.6),  # a 40 m tile of the plane holds at most 0.61
        sim.IceParams(distribution=sim.FloeDistribution(d_max=15.0)),
    ],
    ids=["one size", "distribution"],
)
def test_no_overlap_across_plane_tile_seams(ice):
    """A 3 x 3 block of tiles: no two disks overlap, across a seam in x or y the edge gap."""
    tp = TileParams(length=40.0, edge_gap=0.05)
    ts = [tile_floes_xy(ice, 3, i, j, tiles=tp) for i in (-1, 0, 1) for j in (-1, 0, 1)]
    xy = np.concatenate([t.xy for t in ts])
    rad = np.concatenate([t.outer_radius for t in ts])
    tile = np.concatenate([np.full(t.xy.shape[0], n) for n, t in enumerate(ts)])
    d = xy[None, :, :] - xy[:, None, :]
    gap = np.hypot(d[..., 0], d[..., 1]) - (rad[:, None] + rad[None, :])
    upper = np.triu(np.ones_like(gap, dtype=bool), 1)
    assert gap[upper].min() >= 0.0
    across = upper & (tile[:, None] != tile[None, :])
    assert gap[across].min() >= 0.05 * (1 - 1e-6)
    for t in ts:  # every disk inside its tile by half the gap, on all four sides
        i, j = t.tile_index
        lo = np.array([i, j]) * tp.length + 0.025 - 1e-9
        hi = np.array([i + 1, j + 1]) * tp.length - 0.025 + 1e-9
        assert np.all(t.xy - t.outer_radius[:, None] >= lo)
        assert np.all(t.xy + t.outer_radius[:, None] <= hi)
    cover = np.pi * np.sum(rad**2) / (9 * tp.length**2)
    assert abs(cover - ice.concentration) < 0.05 if ice.distribution is None else cover > 0.5


def test_plane_tile_leads_and_bands():
    ice = sim.IceParams(concentration=0.5)
    lead = tile_floes_xy(ice, 2, 5, -3, tiles=TileParams(length=40.0, lead_probability=1.0))
    x0, x1 = lead.lead
    assert x0 == 200.0 and 5.0 <= x1 - x0 <= 15.0
    assert np.all(lead.xy[:, 0] - lead.outer_radius >= x1)  # open water in the lead
    plain = tile_floes_xy(ice, 2, 0, 0, tiles=TileParams(length=40.0))
    dense = tile_floes_xy(ice, 2, 0, 0, tiles=TileParams(length=40.0, band_probability=1.0))
    assert plain.lead is None and not plain.dense
    # 0.85 asked, capped by the densest lattice of a 40 m x 40 m tile of the plane (0.61)
    assert dense.dense and dense.xy.shape[0] > 1.2 * plain.xy.shape[0]


def test_strip_tiles_unchanged():
    """The strip tiles' draw is the one before the plane's tiles shared its code."""
    t = tile_floes(sim.IceParams(concentration=0.6), 3, -2, width=W, tiles=TileParams(40.0))
    assert t.xy.shape == (STRIP_COUNT, 2)
    assert hashlib.sha256(t.xy.tobytes()).hexdigest()[:16] == STRIP_DIGEST


def test_a_tile_that_does_not_pack_is_drawn_again_with_less_ice(monkeypatch):
    """The packer's failure: redrawn from the same generator, REDRAW_FACTOR less ice a time."""
    import sim.ice.tiles as tiles

    ice = sim.IceParams(distribution=sim.FloeDistribution(d_max=15.0))
    tp = TileParams(length=40.0)
    first = tile_floes(ice, 3, 1, width=W, tiles=tp)
    areas, real_draw, real_pack = [], tiles.draw_floes, tiles.pack_floes
    fails = {"left": 2}

    def draw(rng, dist, ice_area):
        areas.append(ice_area)
        return real_draw(rng, dist, ice_area)

    def pack(*args, **kwargs):
        if fails["left"]:
            fails["left"] -= 1
            real_pack(*args, **kwargs)  # the generator advances as a real failure's would
            raise ValueError("could not be separated")
        return real_pack(*args, **kwargs)

    monkeypatch.setattr(tiles, "draw_floes", draw)
    monkeypatch.setattr(tiles, "pack_floes", pack)
    again = tile_floes(ice, 3, 1, width=W, tiles=tp)
    assert len(areas) == 3
    assert np.allclose(
        np.array(areas[1:]) / areas[0], [tiles.REDRAW_FACTOR, tiles.REDRAW_FACTOR**2]
    )
    cover = lambda t: float(np.sum(t.outer_radius**2))  # noqa: E731
    assert cover(again) < cover(first)
    gap = _gaps(again.xy, again.outer_radius, W)
    assert gap[np.triu(np.ones_like(gap, dtype=bool), 1)].min() >= 0.0
    # a pure function still: the same redraws give the same tile
    fails["left"], areas[:] = 2, []
    assert tile_floes(ice, 3, 1, width=W, tiles=tp).xy.tobytes() == again.xy.tobytes()
    # and a tile that never packs raises
    fails["left"] = tiles.REDRAWS + 1
    with pytest.raises(ValueError, match="separated"):
        tile_floes(ice, 3, 1, width=W, tiles=tp)
