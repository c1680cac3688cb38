"""Output directories of the command line's runs: checked, and made, before any work."""

from __future__ import annotations

import os
from pathlib import Path


def writable_dir(path: str | Path, flag: str = "--out") -> Path:
    """Check that ``path`` is, or can be made, a writable directory; make it.

    Raises:
        ValueError: naming ``flag``, when ``path`` is a file, lies under a file, or cannot
            be written.
    """
    p = Path(path)
    for q in (p, *p.parents):
        if q.exists() and not q.is_dir():
            raise ValueError(f"{flag} {str(p)!r}: {str(q)!r} is a file, not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"{flag} {str(p)!r} cannot be made: {e.strerror}") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {str(p)!r} is not writable")
    return p
