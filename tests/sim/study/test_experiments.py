"""Shared set-ups (sim.study.experiments): the row of floes drifting into the bow."""

import numpy as np
import pytest

import sim
from sim.study.experiments import bow_impact


def test_bow_impact_row_and_peak():
    sc = sim.Scenario.paper_reference().replace(water=sim.WaterParams(current=(0.4, 0.0)))
    peak, s = bow_impact(sc, 3, duration=25.0)
    assert s.n_floes == 3
    np.testing.assert_allclose(np.sort(s.positions[:, 1]), [29.6, 35.0, 40.4], atol=0.5)
    assert peak.shape == (3,) and peak[0] > 1e3  # the row reached the bow within 25 s
    with pytest.raises(ValueError, match="n_floes"):
        bow_impact(sc, 0)
    with pytest.raises(ValueError, match="hull"):
        bow_impact(sc.replace(hull=None), 1)
