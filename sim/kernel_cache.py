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

numba trusts its cache files: a truncated one raises ``UnpicklingError`` on every later start,
and one with changed bytes inside its machine code aborts the process in LLVM. So each process
records, at its exit, a manifest of the files (size and SHA-256; :func:`record_manifest`), and
the next one checks the directory against it before any kernel loads (:func:`heal`): a file
that differs from its entry, or that is not in the manifest and does not read back as numba's
pickles, has the whole directory removed, with one line on stderr, and the kernels compile again.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import pickle
import shutil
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
# still without a word (the env's cold start: 122-155 s on an idle 2-core machine, all of it
# on one core; docs/performance.md, "Cold start")
COMPILE_NOTICE = (
    "compiling the physics kernels for this machine, once: about 2-2.5 min on a free core, "
    "longer on busy ones (cached in {path})"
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


MANIFEST = "manifest.json"  # in a keyed directory: file -> [size, sha256] as last written


def _entry(path: Path) -> list:
    """[size, sha256 hex] of a file."""
    data = path.read_bytes()
    return [len(data), hashlib.sha256(data).hexdigest()]


def _cache_files(path: Path) -> list[Path]:
    """The index (``.nbi``) and data (``.nbc``) files in a keyed directory."""
    return sorted(p for p in path.rglob("*") if p.suffix in (".nbi", ".nbc") and p.is_file())


def read_manifest(path: Path) -> dict[str, list]:
    """The manifest of a keyed directory ({} when absent or unreadable)."""
    try:
        m = json.loads((path / MANIFEST).read_text())
    except (OSError, ValueError):
        return {}
    return m if isinstance(m, dict) else {}


def unreadable(path: Path) -> str | None:
    """Why a cache file does not read back as numba's pickles, or None.

    An index (``.nbi``) is a pickled version followed by a pickled (stamp, overloads); a
    data file (``.nbc``) one pickle. Unpickling does not hand the machine code to LLVM.
    """
    try:
        with open(path, "rb") as fh:
            pickle.load(fh)
            if path.suffix == ".nbi":
                pickle.loads(fh.read())
            elif fh.read(1):
                return "bytes after its data"
    except Exception as e:  # noqa: BLE001 - whatever unpickling garbage raises
        return f"{type(e).__name__}: {e}"
    return None


def cache_problem(path: Path) -> str | None:
    """What is wrong with a keyed cache directory, or None.

    A file listed in the manifest must have its size and SHA-256, except an index that
    still reads back (numba rewrites an index when it adds a variant); a file not listed
    must read back (:func:`unreadable`).

    Args:
        path: a keyed directory (:func:`cache_dir`).

    Returns:
        the first broken file and why, e.g. "step_1/x.nbc: size or SHA-256 differs from
        the manifest".
    """
    manifest = read_manifest(path)
    for f in _cache_files(path):
        rel = f.relative_to(path).as_posix()
        try:
            listed = manifest.get(rel)
            if listed is not None and list(listed) == _entry(f):
                continue
            why = unreadable(f)
        except OSError as e:
            why = f"{type(e).__name__}: {e}"
        if why is None and listed is not None and f.suffix == ".nbc":
            why = "size or SHA-256 differs from the manifest"
        if why is not None:
            return f"{rel}: {why}"
    return None


def heal(path: Path, stream: TextIO | None = None) -> str | None:
    """Remove a keyed cache directory that :func:`cache_problem` finds broken.

    Says so in one line on ``stream`` (default ``sys.stderr``); the kernels then compile
    again into it.

    Returns:
        the problem found, or None.
    """
    if not path.is_dir():
        return None
    problem = cache_problem(path)
    if problem is None:
        return None
    shutil.rmtree(path, ignore_errors=True)
    print(
        f"warning: the compiled-kernel cache {path} is broken ({problem}); rebuilding it",
        file=stream or sys.stderr,
        flush=True,
    )
    return problem


def record_manifest(path: Path) -> None:
    """Write the manifest of a keyed directory: its files that read back (errors ignored).

    Called at the exit of a process that imported the package (files listed and unchanged
    are taken as they are; others only when they read back).
    """
    if not path.is_dir():
        return
    old = read_manifest(path)
    new = {}
    try:
        for f in _cache_files(path):
            rel = f.relative_to(path).as_posix()
            entry = _entry(f)
            if old.get(rel) == entry or unreadable(f) is None:
                new[rel] = entry
        if new == old:
            return
        tmp = path / f".{MANIFEST}.{os.getpid()}.tmp"
        tmp.write_text(json.dumps(new, indent=0, sort_keys=True))
        os.replace(tmp, path / MANIFEST)
    except OSError:
        pass
