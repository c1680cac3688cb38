"""Load-record helpers: submerged-floe count (analytic top of a tilted dilated disk)."""

import numpy as np

from sim.study.loads import submerged_floes


def test_submerged_floes_by_highest_point():
    R, r = 2.2, 0.3
    a = np.radians(30.0)
    pos = np.array(
        [
            [0.0, 0.0, r - 0.5637662],  # floating level: top above water
            [0.0, 0.0, -r - 0.01],  # level, top 1 cm under
            [0.0, 0.0, -r - 0.01],  # the same centre tilted 30 deg: rim 1.09 m out
            [0.0, 0.0, -r - R * np.sin(a) - 0.01],  # tilted 30 deg, top 1 cm under
        ]
    )
    tilted = [np.sin(a), 0.0, np.cos(a)]
    nrm = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], tilted, tilted])
    assert submerged_floes(pos, nrm, R, r).tolist() == [False, True, False, True]
