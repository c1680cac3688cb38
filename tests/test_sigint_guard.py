"""The autouse guard fails a test that leaves the SIGINT handler changed, and restores it."""

import signal

import pytest
from sigint_guard import sigint_kept


def test_a_test_that_leaves_sigint_ignored_fails_and_the_handler_comes_back():
    # from Python's own handler: a pytest started in the background finds SIGINT ignored
    started = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(pytest.fail.Exception, match="left the SIGINT handler"):
            with sigint_kept("the test"):
                signal.signal(signal.SIGINT, signal.SIG_IGN)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, started)


def test_a_handler_changed_and_restored_passes():
    with sigint_kept("the test"):
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGINT, old)
