"""Shared fixtures: numba kernels compile once per session (the cache makes later runs fast)."""

import os

import numpy as np
import pytest

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from sim.study.backends import LOCAL_RAY_ENV  # noqa: E402

# the tests start local Ray only: bound to loopback whatever imports Ray first
for _k, _v in LOCAL_RAY_ENV.items():
    os.environ.setdefault(_k, _v)


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def other_backend():
    """A matplotlib backend other than the default Agg for the test (the old one restored)."""
    import matplotlib

    old = matplotlib.get_backend()
    matplotlib.use("svg")
    yield "svg"
    matplotlib.use(old)
