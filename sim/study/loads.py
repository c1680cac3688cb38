"""Statistics of hull ice-load records, as in Ji et al. (2013), section 3, and the paper's.

The 600 s record is split into 30 s windows (N = 20): F_max is the peak of |F| per
component over the whole record, F'_max the mean over the windows of each window's peak.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..params import PAPER_CONDITIONS, ContactParams

AXES = ("x", "y", "z")  # the components of a load
# the paper's reference case (section 3), the one point where it gives numbers: the study
# parameter's value there [SI: m, m/s, -, m, N/m] and F_max, F'_max (x) [kN]
PAPER_X_LOADS_KN = (155.1, 87.2)
PAPER_REFERENCE_CASE = {**PAPER_CONDITIONS, "normal_stiffness": ContactParams().normal_stiffness}


class PeakStatistics(NamedTuple):
    """Peak statistics per component x, y, z [N].

    Attributes:
        F_max: (3,) peak of |F| over the record.
        F_window_peak_mean: (3,) mean over the windows of each window's peak of |F| (F'_max).
        F_mean: (3,) mean of F (signed).
        F_std: (3,) standard deviation of F.
        n_windows: number of complete windows used for F'_max.
    """

    F_max: np.ndarray
    F_window_peak_mean: np.ndarray
    F_mean: np.ndarray
    F_std: np.ndarray
    n_windows: int


def peak_statistics(t: np.ndarray, force: np.ndarray, window: float = 30.0) -> PeakStatistics:
    """F_max and F'_max of a load record.

    Args:
        t: (m,) sample times [s], increasing, uniformly spaced.
        force: (m, 3) force [N] (or (m, k) any k components).
        window: window length [s]; only complete windows count (a record shorter than one
            window uses the whole record as one window).

    Returns:
        :class:`PeakStatistics`.
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(force, dtype=float)
    if f.ndim != 2 or f.shape[0] != t.shape[0]:
        raise ValueError(f"force must have shape (len(t), k), got {f.shape} for {t.shape}")
    if not window > 0:
        raise ValueError(f"window must be > 0 [s], got {window!r}")
    if t.size == 0:
        raise ValueError("t must not be empty")
    a = np.abs(f)
    dt = (t[-1] - t[0]) / max(t.size - 1, 1) if t.size > 1 else window
    per = max(1, int(round(window / dt))) if t.size > 1 else 1
    n_win = t.size // per
    if n_win == 0:
        peaks = a.max(axis=0, keepdims=True)
        n_win = 1
    else:
        peaks = a[: n_win * per].reshape(n_win, per, -1).max(axis=1)
    return PeakStatistics(
        F_max=a.max(axis=0),
        F_window_peak_mean=peaks.mean(axis=0),
        F_mean=f.mean(axis=0),
        F_std=f.std(axis=0),
        n_windows=int(n_win),
    )


def momentum_balance(
    t: np.ndarray,
    hull_force: np.ndarray,
    drag: np.ndarray,
    p_start: np.ndarray,
    p_end: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Both sides of the floes' momentum balance in a periodic box over a record.

    With no gravity/buoyancy imbalance in the horizontal, d P/dt = sum F_drag - F_hull, so
    <F_hull> = <sum F_drag> - (P_end - P_start) / T.

    Args:
        t: (m,) times [s]; hull_force, drag: (m, 3) [N]; p_start, p_end: (3,) [kg m/s].

    Returns:
        (mean hull force (3,), mean drag minus dP/T (3,)) [N].
    """
    duration = float(t[-1] - t[0]) + float(t[1] - t[0]) if len(t) > 1 else float(t[0])
    lhs = np.asarray(hull_force).mean(axis=0)
    rhs = np.asarray(drag).mean(axis=0) - (np.asarray(p_end) - np.asarray(p_start)) / duration
    return lhs, rhs


def submerged_floes(
    positions: np.ndarray, normals: np.ndarray, core_radius: float, dilation_radius: float
) -> np.ndarray:
    """Which floes lie wholly under the water (pushed under the bow or under other floes).

    A dilated disk's highest point is z_c + r + R sin(alpha), alpha the tilt of its core
    normal from the vertical (sin(alpha) = sqrt(1 - n_z^2)); the floe is submerged when that
    point is below the surface z = 0.

    Args:
        positions: (n, 3) floe centres [m], world (z up, water surface z = 0).
        normals: (n, 3) unit core normals, world.
        core_radius: R [m].
        dilation_radius: r [m].

    Returns:
        (n,) bool.
    """
    pos = np.asarray(positions, dtype=np.float64)
    nz = np.clip(np.asarray(normals, dtype=np.float64)[:, 2], -1.0, 1.0)
    top = pos[:, 2] + dilation_radius + core_radius * np.sqrt(1.0 - nz * nz)
    return top < 0.0


def sample_sd(x: list[float]) -> float:
    """Sample standard deviation (ddof = 1); 0 for a single value."""
    return float(np.std(x, ddof=1)) if len(x) > 1 else 0.0
