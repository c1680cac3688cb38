"""Checks of parameters at the Python boundary: one error format, naming the parameter and range.

Parameter dataclasses take Python numbers only (``int``, ``float``; ``numpy.float64`` is a
``float``): their fields reach the compiled kernels as they are, and a ``numpy.float32`` there
would compile a single-precision variant. Function arguments that are converted on the way in
also take numpy integer and floating scalars (``numpy_scalars=True``). Booleans are never
numbers here.
"""

from __future__ import annotations

import math

import numpy as np


def is_real(value: object, numpy_scalars: bool = False) -> bool:
    """Whether ``value`` is a real number (not a bool; numpy scalars only if allowed)."""
    if isinstance(value, (bool, np.bool_)):
        return False
    kinds = (int, float, np.integer, np.floating) if numpy_scalars else (int, float)
    return isinstance(value, kinds)


def _range_text(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    if math.isinf(hi):
        return f"{'>' if lo_open else '>='} {lo:g}" if math.isfinite(lo) else ""
    return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def real_in(
    name: str,
    value: object,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    numpy_scalars: bool = False,
) -> float:
    """Check a finite real number in a range and return it as a float.

    Args:
        name: the parameter's name in the message (e.g. ``"ice.thickness"``).
        value: the value.
        lo: lower bound (``-inf``: none).
        hi: upper bound (``inf``: none).
        lo_open: exclude ``lo``.
        hi_open: exclude ``hi``.
        numpy_scalars: also take numpy integer and floating scalars.

    Raises:
        ValueError: "<name> must be a finite number <range>, got <value>".
    """
    ok = is_real(value, numpy_scalars) and math.isfinite(value)  # type: ignore[arg-type]
    if ok:
        v = float(value)  # type: ignore[arg-type]
        ok = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        rng = _range_text(lo, hi, lo_open, hi_open)
        raise ValueError(f"{name} must be a finite number{' ' + rng if rng else ''}, got {value!r}")
    return float(value)  # type: ignore[arg-type]


def positive(name: str, value: object, numpy_scalars: bool = False) -> float:
    """Check a finite number > 0 (see :func:`real_in`)."""
    return real_in(name, value, 0.0, lo_open=True, numpy_scalars=numpy_scalars)


def nonneg(name: str, value: object, numpy_scalars: bool = False) -> float:
    """Check a finite number >= 0 (see :func:`real_in`)."""
    return real_in(name, value, 0.0, numpy_scalars=numpy_scalars)


def integer(name: str, value: object, minimum: int) -> int:
    """Check an integer (Python or numpy, not a bool) >= ``minimum`` and return it as an int.

    Raises:
        ValueError: "<name> must be an integer >= <minimum>, got <value>".
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)
