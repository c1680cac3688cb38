"""The on-disk copies of the hydrodynamic tables: read back only when whole and consistent.

A table file (``.npz``) that cannot be read (truncated, random bytes) or whose arrays
disagree with the floe size and the node counts it was built for (another ``n_h``, arrays
cut short, non-finite values) is not used: :func:`read_table` says so in one line on
stderr and returns None, and the caller rebuilds the table and writes it again.
"""

from __future__ import annotations

import math
import os
import sys
import zipfile
from pathlib import Path
from typing import TextIO

import numpy as np

from . import hydro

N_ALPHA = 181  # the alpha node count of every cached table (build_hydro_table's default)


def table_problem(
    table: hydro.HydroTable, core_radius: float, dil_radius: float, n_h: int | None
) -> str | None:
    """What is wrong with a table read back for a floe size, or None.

    Args:
        table: the table (one kind).
        core_radius: the floe's core radius R [m] it should be for.
        dil_radius: its dilation radius r [m].
        n_h: the h node count it was built with (None: the default for the size).

    Returns:
        a short description (e.g. "vma has shape (1, 100, 181, 3), expected (1, 1213, 181,
        3)") or None when its header and arrays agree with the size.
    """
    ext = float(core_radius) + float(dil_radius)
    nodes = hydro.default_n_h(ext) if n_h is None else int(n_h)
    n_tot = nodes + 2 * hydro._N_PAD
    if int(table.n_h) != n_tot or int(table.n_alpha) != N_ALPHA:
        return f"header n_h = {table.n_h}, n_alpha = {table.n_alpha}, expected {n_tot}, {N_ALPHA}"
    shapes = {
        "h0": (1,), "dh": (1,), "R": (1,), "r": (1,), "vol_total": (1,), "area_total": (1,),
        "rot_len": (1,), "vma": (1, n_tot, N_ALPHA, 3), "offset": (1, n_tot, N_ALPHA),
    }  # fmt: skip
    for name, shape in shapes.items():
        a = getattr(table, name)
        if not isinstance(a, np.ndarray) or a.shape != shape or a.dtype != np.float64:
            got = (a.shape, a.dtype) if isinstance(a, np.ndarray) else type(a).__name__
            return f"{name} is {got}, expected float64 of shape {shape}"
        if not np.all(np.isfinite(a)):
            return f"{name} is not finite"
    dh = 2.0 * ext / (nodes - 1)
    expected = {
        "R": float(core_radius),
        "r": float(dil_radius),
        "dh": dh,
        "h0": -ext - hydro._N_PAD * dh,
        "rot_len": ext,
    }
    for name, v in expected.items():
        if float(getattr(table, name)[0]) != v:
            return f"{name} = {float(getattr(table, name)[0])!r}, expected {v!r}"
    if float(table.dalpha) != 0.5 * math.pi / (N_ALPHA - 1):
        return f"dalpha = {table.dalpha!r}, expected {0.5 * math.pi / (N_ALPHA - 1)!r}"
    return None


def read_table(
    path: Path,
    core_radius: float,
    dil_radius: float,
    n_h: int | None,
    stream: TextIO | None = None,
) -> hydro.HydroTable | None:
    """The table stored at ``path``, or None (absent, unreadable or inconsistent).

    An unreadable or inconsistent file is reported in one line on ``stream`` (default
    ``sys.stderr``): the caller rebuilds it.

    Args:
        path: the ``.npz`` file.
        core_radius: the floe's core radius R [m].
        dil_radius: its dilation radius r [m].
        n_h: the h node count (None: the default for the size).
        stream: where to report a broken file.
    """
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            fields = {}
            for f in hydro.HydroTable._fields:
                v = z[f]
                fields[f] = v.item() if v.ndim == 0 else v
        table = hydro.HydroTable(**fields)
        problem = table_problem(table, core_radius, dil_radius, n_h)
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as e:
        problem = f"unreadable: {type(e).__name__}: {e}"
    if problem is None:
        return table._replace(n_h=int(table.n_h), n_alpha=int(table.n_alpha))
    print(
        f"warning: the cached hydrodynamic table {path} is broken ({problem}); rebuilding it",
        file=stream or sys.stderr,
        flush=True,
    )
    return None


def write_table(path: Path, table: hydro.HydroTable) -> None:
    """Store a table at ``path`` (a unique temporary file renamed onto it; errors ignored)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.{id(table):x}.tmp.npz")
        try:
            np.savez(tmp, **table._asdict())
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    except OSError:
        pass
