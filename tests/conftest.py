"""Shared fixtures (numba kernels compile once per session; the cache makes later runs fast).

Every test leaves the SIGINT handler as it found it (`_sigint_kept`): a test process that
ignores SIGINT passes that to the children it starts, and a later test of Ctrl-C would fail.
"""

import os
import signal

import numpy as np
import pytest
from sigint_guard import sigint_kept

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from sim.study.backends import LOCAL_RAY_ENV  # noqa: E402

# the tests start local Ray only: bound to loopback whatever imports Ray first
for _k, _v in LOCAL_RAY_ENV.items():
    os.environ.setdefault(_k, _v)


def pytest_report_header(config):
    """Say so when pytest itself started with SIGINT ignored (its children inherit that)."""
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        return (
            "SIGINT: ignored since the start (a background job of a non-interactive shell); "
            "a child that must take Ctrl-C sets its own handler"
        )
    return None


@pytest.fixture(autouse=True)
def _sigint_kept(request):
    """Every test leaves SIGINT's handler as it found it (children inherit an ignored one)."""
    with sigint_kept(request.node.nodeid):
        yield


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
