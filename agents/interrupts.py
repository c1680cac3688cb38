"""Ctrl-C and SIGTERM end a command cleanly; failed cases are reported with their errors.

:func:`interruptible` turns SIGTERM into the ``KeyboardInterrupt`` that Ctrl-C raises, so
that both unwind the command the same way: a process pool's workers are killed
(:func:`sim.study.backends.stop_pool`), the finished rows and episodes stay on disk, and the
command exits with the shell's status for the signal (130 for SIGINT, 143 for SIGTERM).
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

#: The exit status of a command some of whose cases failed (the others were kept).
CASES_FAILED_EXIT = 3


@dataclass
class Stop:
    """The signal that stopped a command (None while it runs)."""

    signum: int | None = None

    @property
    def name(self) -> str:
        """``"SIGINT"``, ``"SIGTERM"`` (or ``"an interrupt"`` before any signal)."""
        return signal.Signals(self.signum).name if self.signum else "an interrupt"

    @property
    def exit_code(self) -> int:
        """128 + the signal's number (130: SIGINT)."""
        return 128 + (self.signum or signal.SIGINT)

    def ignore_further(self) -> None:
        """Ignore SIGINT and SIGTERM from now on (the stopped command is exiting).

        Only a real signal stopped the command here; a ``KeyboardInterrupt`` raised
        otherwise changes nothing.
        """
        import threading

        if self.signum is not None and threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                signal.signal(s, signal.SIG_IGN)


@contextmanager
def interruptible() -> Iterator[Stop]:
    """Within: SIGINT and SIGTERM raise ``KeyboardInterrupt``; the signal is recorded.

    The handlers are restored on leaving. Only the main thread can set handlers; elsewhere
    this does nothing.
    """
    import threading

    stop = Stop()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum: int, frame: Any) -> None:
        if stop.signum is None:
            stop.signum = signum
        raise KeyboardInterrupt

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def failed_cases(error: BaseException) -> str | None:
    """The report of a sweep's or benchmark's failed cases, or None for another error.

    The cases (:class:`sim.study.backends.CasesFailed`, :class:`~sim.study.backends.CaseError`)
    with their parameters and messages, and the last lines of the first one's traceback.
    """
    backends = sys.modules.get("sim.study.backends")
    if backends is None:
        return None
    if isinstance(error, backends.CasesFailed):
        failures = error.failures
    elif isinstance(error, backends.CaseError):
        failures = [error.failure]
    else:
        return None
    tb = failures[0].traceback.rstrip().splitlines()[-6:] if failures else []
    return "\n".join([str(error), "the first failure's traceback (last lines):", *tb])
