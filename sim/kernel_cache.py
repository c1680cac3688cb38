"""Where numba caches the compiled kernels: a directory keyed by the package's source.

numba's on-disk cache (``cache=True``) checks only the source file of the cached function
itself. A kernel that calls (and inlines) kernels of other files can therefore load a stale
compiled variant after one of those files changed, and such a variant can crash the process
(a segmentation fault in ``sim.step.world_step.world_step`` was seen after edits to two modules).

Keying the cache directory by a digest of every source file of the package rules this out:
any change to any module gives a fresh directory, so a cached kernel is only ever loaded by
the exact source that compiled it. numba reads ``numba.config.CACHE_DIR`` when a
``cache=True`` function is decorated, so :func:`keyed_cache_dir` sets it only while the
package's modules are imported and restores it afterwards (other numba users in the process
keep their own setting).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TextIO

import numba

_PACKAGE_DIR = Path(__file__).resolve().parent


def source_digest(package_dir: Path = _PACKAGE_DIR) -> str:
    """SHA-256 (hex, first 16 digits) of the package's ``*.py`` files (subpackages too).

    Each file enters with its path relative to the package and its contents.

    Args:
        package_dir: the package directory (default: this one).
    """
    h = hashlib.sha256()
    for path in sorted(package_dir.rglob("*.py")):
        h.update(path.relative_to(package_dir).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


def cache_base() -> Path:
    """The parent of the keyed directories.

    ``$NUMBA_CACHE_DIR`` when set; else the package's ``__pycache__`` (where numba itself
    would cache) when it is writable; else ``~/.cache/packiceship``.
    """
    env = os.environ.get("NUMBA_CACHE_DIR", "")
    if env:
        return Path(env)
    local = _PACKAGE_DIR / "__pycache__"
    try:
        local.mkdir(exist_ok=True)
        if os.access(local, os.W_OK):
            return local
    except OSError:
        pass
    return Path.home() / ".cache" / "packiceship"


def cache_dir() -> Path:
    """The keyed cache directory of the current source: ``<base>/numba-<digest>``."""
    return cache_base() / f"numba-{source_digest()}"


@contextlib.contextmanager
def keyed_cache_dir() -> Iterator[Path]:
    """Point numba's cache at :func:`cache_dir` while the body decorates kernels.

    Yields:
        the directory in use.
    """
    path = cache_dir()
    old = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = str(path)
    try:
        yield path
    finally:
        numba.config.CACHE_DIR = old


# said once, before the first compilation of a source, so that no progress display stands
# still without a word (a cold compile took 68-122 s on 2 cores)
COMPILE_NOTICE = (
    "compiling the physics kernels for this machine, once: about 1-2 min (cached in {path})"
)


def kernels_compiled(path: Path) -> bool:
    """Whether a keyed cache directory holds the compiled kernel step.

    Args:
        path: a keyed directory (:func:`cache_dir`).

    Returns:
        True when numba's index of ``sim.step.world_step.world_step`` is there (the kernel
        step inlines the others, so its compilation is the long one).
    """
    return any(path.glob("step_*/world_step.world_step-*.nbi"))


def announce_compile(path: Path, stream: TextIO | None = None) -> bool:
    """Print :data:`COMPILE_NOTICE` when the kernels of this source are not compiled yet.

    Args:
        path: the keyed cache directory in use.
        stream: where to print (default: ``sys.stderr``).

    Returns:
        whether the notice was printed.
    """
    if kernels_compiled(path):
        return False
    print(COMPILE_NOTICE.format(path=path), file=stream or sys.stderr, flush=True)
    return True
