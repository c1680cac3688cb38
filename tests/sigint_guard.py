"""The SIGINT handler a test found is the one it leaves (tests/conftest.py's autouse guard).

A test process whose SIGINT is left ignored passes that down to every child it starts, so a
later test of Ctrl-C (a pool script sent SIGINT) would see its signal vanish.
"""

import signal
from collections.abc import Iterator
from contextlib import contextmanager

import pytest


@contextmanager
def sigint_kept(what: str) -> Iterator[None]:
    """Within: anything; on leaving, a changed SIGINT handler is restored and ``what`` failed."""
    before = signal.getsignal(signal.SIGINT)
    yield
    after = signal.getsignal(signal.SIGINT)
    if after != before and before is not None:
        signal.signal(signal.SIGINT, before)
        pytest.fail(
            f"{what} left the SIGINT handler {after!r} (it found {before!r}): restore it "
            "where it is changed",
            pytrace=False,
        )
