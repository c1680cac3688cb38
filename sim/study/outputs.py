"""Output files of the command line's runs: directories checked first, files written atomically."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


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


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a unique temporary path beside ``path``; on success, rename it onto ``path``.

    The caller writes the whole file to the yielded path. The rename is atomic on one file
    system, so a reader sees the old file or the new one, never a half-written one. On any
    error (a full disk, a file-size limit, an exception in the caller) the temporary file is
    removed and ``path`` is left as it was.

    Raises:
        OSError: re-raised with the target named, when the file cannot be written.
    """
    target = Path(path)
    fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise OSError(e.errno, f"{target} could not be written: {e.strerror or e}") from e
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically (:func:`atomic_path`)."""
    raw = data.encode() if isinstance(data, str) else data
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(raw)
        f.flush()


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> None:
    """``fig.savefig`` to ``path`` atomically (:func:`atomic_path`); the format from its suffix."""
    target = Path(path)
    fmt = target.suffix.lstrip(".") or "png"
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format=fmt, **kwargs)


@contextmanager
def file_lock(path: str | Path) -> Iterator[None]:
    """Hold an exclusive ``fcntl.flock`` on the lock file ``path`` (made if missing).

    Writers that read, merge and rewrite one table each take it around the whole
    read-merge-write, so that none loses another's rows. Where ``fcntl`` is missing
    (Windows) nothing is locked.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    with open(path, "a") as f:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f.fileno(), fcntl.LOCK_UN)
