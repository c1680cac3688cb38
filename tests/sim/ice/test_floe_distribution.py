"""Heterogeneous ice: the floe size distribution, its drawing and the packing of the field."""

import math

import numpy as np
import pytest
from scipy import integrate, stats

from sim.ice.floe_distribution import FloeDistribution, draw_floes, pack_floes
from sim.ice.icefield import polygon_distance


def _min_gap(xy, rad, length, width):
    """Brute force: the smallest r_i + r_j clearance over all pairs (minimum image) [m]."""
    d = xy[:, None, :] - xy[None, :, :]
    d[..., 0] -= length * np.round(d[..., 0] / length)
    d[..., 1] -= width * np.round(d[..., 1] / width)
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    return float((dist - rad[:, None] - rad[None, :]).min())


@pytest.mark.parametrize("alpha", [1.5, 2.0, 2.5])
def test_classes_against_the_continuous_law(alpha):
    d = FloeDistribution(d_min=5.0, d_max=30.0, alpha=alpha, size_classes=6)
    pdf = lambda x: alpha * x ** (-alpha - 1) / (5.0**-alpha - 30.0**-alpha)  # noqa: E731
    edges = d.class_edges
    assert edges[0] == 5.0 and edges[-1] == pytest.approx(30.0)
    assert np.allclose(np.diff(np.log(edges)), math.log(6.0) / 6)
    for k in range(6):
        p = integrate.quad(pdf, edges[k], edges[k + 1])[0]
        m2 = integrate.quad(lambda x: x * x * pdf(x), edges[k], edges[k + 1])[0] / p
        assert d.class_probabilities[k] == pytest.approx(p, rel=1e-10)
        assert d.class_diameters[k] == pytest.approx(math.sqrt(m2), rel=1e-10)
    # N(>D) ∝ D^-alpha: the survival function at the edges
    surv = 1.0 - d.cdf(edges[:-1])
    expect = (edges[:-1] ** -alpha - 30.0**-alpha) / (5.0**-alpha - 30.0**-alpha)
    assert np.allclose(surv, expect)
    mean_area = integrate.quad(lambda x: math.pi / 4 * x * x * pdf(x), 5.0, 30.0)[0]
    assert d.mean_floe_area() == pytest.approx(mean_area, rel=1e-10)


def test_drawn_sizes_and_thicknesses_match_within_sampling_error():
    d = FloeDistribution(thicknesses=(0.8, 1.0, 1.2), thickness_weights=(0.5, 0.3, 0.2))
    rng = np.random.default_rng(1)
    target = 4.0e5  # about 6000 floes
    D, H, k = draw_floes(rng, d, target)
    n = D.size
    area = math.pi / 4 * np.sum(D**2)
    assert abs(area - target) <= math.pi / 4 * d.class_diameters.max() ** 2
    assert np.all(np.diff(D) <= 0)  # largest first
    counts = np.array([np.sum(D == dk) for dk in d.class_diameters])
    assert counts.sum() == n
    chi2 = stats.chisquare(counts, n * d.class_probabilities)
    assert chi2.pvalue > 1e-3
    for h, w in zip(d.thicknesses, d.weights, strict=True):
        m = np.sum(H == h)
        assert abs(m - n * w) < 4.0 * math.sqrt(n * w * (1 - w))
    nt = len(d.thicknesses)
    assert np.array_equal(d.class_diameters[k // nt], D)
    assert np.array_equal(np.array(d.thicknesses)[k % nt], H)
    again = draw_floes(np.random.default_rng(1), d, target)
    assert all(np.array_equal(a, b) for a, b in zip((D, H, k), again, strict=True))


@pytest.mark.parametrize("concentration", [0.5, 0.8])
def test_packed_field_has_no_overlap_and_meets_the_concentration(concentration):
    d = FloeDistribution()
    L, W = 250.0, 200.0
    rng = np.random.default_rng(3)
    D, _, _ = draw_floes(rng, d, concentration * L * W)
    xy = pack_floes(rng, L, W, D / 2, d)
    assert xy.shape == (D.size, 2)
    assert np.all((xy >= 0) & (xy < (L, W)))
    assert _min_gap(xy, D / 2, L, W) > 0.0
    realised = math.pi / 4 * np.sum(D**2) / (L * W)
    assert abs(realised - concentration) < math.pi / 4 * d.class_diameters.max() ** 2 / (L * W)
    # the same generator state gives the same field, bitwise
    rng1, rng2 = np.random.default_rng(9), np.random.default_rng(9)
    assert np.array_equal(pack_floes(rng1, L, W, D / 2, d), pack_floes(rng2, L, W, D / 2, d))


def test_packing_around_an_exclusion_and_bands():
    d = FloeDistribution(band_spacing=125.0, band_contrast=0.3)
    L, W = 250.0, 250.0
    hull = np.array([[100.0, 112.5], [150.0, 112.5], [155.0, 125.0], [150.0, 137.5],
                     [100.0, 137.5], [95.0, 125.0]])  # fmt: skip
    open_area = L * W - 50.0 * 25.0 - 2 * 0.5 * 5.0 * 25.0
    fractions = []
    for seed in range(3):
        rng = np.random.default_rng(seed)
        D, _, _ = draw_floes(rng, d, 0.7 * open_area)
        xy = pack_floes(rng, L, W, D / 2, d, exclude=hull, exclude_margin=0.5)
        assert _min_gap(xy, D / 2, L, W) > 0.0
        assert np.all(polygon_distance(xy, hull) >= D / 2 + 0.5)
        along = xy[:, 0]
        dense = np.sin(2 * math.pi * along / 125.0) > 0
        fractions.append(np.sum(D[dense] ** 2) / np.sum(D**2))
    # the start follows 1 + b sin(2 pi x / spacing): 0.5 (1 + 2 b / pi) = 0.595 of the ice
    # in the dense halves; the relaxation smears it a little, never to uniform (0.5)
    assert 0.53 < np.mean(fractions) < 0.6


def test_refusals():
    with pytest.raises(ValueError, match="could not be separated"):
        pack_floes(np.random.default_rng(0), 50.0, 50.0, np.full(110, 2.5), max_rounds=20)
    for kw, name in (
        ({"d_min": 0.0}, "d_min"),
        ({"d_max": 4.0}, "d_max"),
        ({"alpha": -1.0}, "alpha"),
        ({"size_classes": 0}, "size_classes"),
        ({"thicknesses": (6.0,)}, "thicknesses"),
        ({"thicknesses": ()}, "thicknesses"),
        ({"thickness_weights": (1.0,)}, "thickness_weights"),
        ({"thickness_weights": (0.0, 0.0, 0.0)}, "thickness_weights"),
        ({"band_contrast": 1.0}, "band_contrast"),
        ({"band_spacing": -1.0}, "band_spacing"),
    ):
        with pytest.raises(ValueError, match=name):
            FloeDistribution(**kw)
    with pytest.raises(ValueError, match="ice_area"):
        draw_floes(np.random.default_rng(0), FloeDistribution(), -1.0)
