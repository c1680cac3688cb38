"""The ship's mooring: taut elastic lines, their layout, load and linearised stiffness.

Frames as in :mod:`sim.ship.vessel` (world x, y horizontal, z up; body x' to the bow,
y' to port).

Mooring: taut elastic lines from fairleads (z = 0) to anchors on the sea bed (z = -h); a
line of length l = sqrt(|A - F|_h^2 + h^2) has the tension T = max(0, T_0 + k (l - l_0))
(no compression), l_0 the length at the station; its horizontal component
T (A - F)_h / l acts on the hull at the fairlead (force and yaw moment about the
reference point). Linearised about the station, one line of horizontal direction e and
elevation phi adds K = (k cos^2 phi + T_0/l sin^2 phi) e e^T + T_0/l (I - e e^T) to the
horizontal stiffness (the elastic stretch along the line plus the geometric stiffness of
the pretension). "spread": lines from the hull's four corners at +-45 deg and +-135 deg;
"turret": all lines on a turret at x' = turret_offset (free to rotate, so the lines pass
no moment through it: the ship weathervanes); "rigid": the ship is held at its station
(the paper's fixed hull), the lines report their pretension.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ..checks import integer, real_in

KIND_SPREAD = 0
KIND_TURRET = 1
KIND_RIGID = 2
KIND_DP = 3
KIND_NONE = 4
MOORING_KINDS = {
    "spread": KIND_SPREAD,
    "turret": KIND_TURRET,
    "rigid": KIND_RIGID,
    "dp": KIND_DP,
    "none": KIND_NONE,
}
SPREAD_FAN = math.radians(5.0)  # angle between neighbouring lines of one corner's bundle


@dataclass(frozen=True)
class MooringParams:
    """Taut-line mooring.

    Attributes:
        kind: "spread" (4 corner lines; n_lines a multiple of 4, bundles fanned 5 deg
            apart), "turret" (all lines on a bow turret, evenly spaced, n_lines >= 3),
            "rigid" (ship held fixed) or "dp" (no lines: dynamic positioning by the
            thrusters alone, as the DP vessel of the DYPIC model tests in managed ice at
            HSVA; the line parameters are unused, the watch circle holds) or "none" (a free
            ship under way, no lines and no station: :mod:`sim.ship.propulsion`).
        n_lines: number of lines (unused for "dp" and "none").
        anchor_radius: horizontal distance from each fairlead to its anchor [m] (300).
        water_depth: depth h of the anchors below the fairleads [m] (60).
        pretension: line tension T_0 at the station [N] (200 kN).
        stiffness: axial stiffness k of each line, dT / dl [N/m] (30 kN/m).
        breaking_load: minimum breaking load [N] (600 kN); exceedance is reported, the
            line keeps holding.
        turret_offset: turret position along x' from midship [m]; None = 0.4 L.
        fairlead_x: spread fairleads at x' = +-fairlead_x [m]; None = 0.4 L.
        fairlead_y: spread fairleads at y' = +-fairlead_y [m]; None = B / 2.
        watch_circle: allowed horizontal offset from the station [m] (5); reported only.
    """

    kind: str = "spread"
    n_lines: int = 4
    anchor_radius: float = 300.0
    water_depth: float = 60.0
    pretension: float = 200.0e3
    stiffness: float = 30.0e3
    breaking_load: float = 600.0e3
    turret_offset: float | None = None
    fairlead_x: float | None = None
    fairlead_y: float | None = None
    watch_circle: float = 5.0

    def __post_init__(self) -> None:
        if self.kind not in MOORING_KINDS:
            raise ValueError(
                f"mooring.kind must be one of {tuple(MOORING_KINDS)}, got {self.kind!r}"
            )
        n = integer("mooring.n_lines", self.n_lines, 1)
        if self.kind == "spread" and n % 4 != 0:
            raise ValueError(f"mooring.n_lines must be a multiple of 4 for 'spread', got {n}")
        if self.kind == "turret" and n < 3:
            raise ValueError(f"mooring.n_lines must be >= 3 for 'turret', got {n}")
        real_in("mooring.anchor_radius", self.anchor_radius, 0.0, lo_open=True)
        real_in("mooring.water_depth", self.water_depth, 0.0, lo_open=True)
        real_in("mooring.pretension", self.pretension, 0.0, lo_open=True)
        real_in("mooring.stiffness", self.stiffness, 0.0)
        real_in("mooring.breaking_load", self.breaking_load, self.pretension, lo_open=True)
        real_in("mooring.watch_circle", self.watch_circle, 0.0, lo_open=True)
        for name in ("turret_offset", "fairlead_x"):
            v = getattr(self, name)
            if v is not None:
                real_in(f"mooring.{name}", v, -math.inf, lo_open=True)
        if self.fairlead_y is not None:
            real_in("mooring.fairlead_y", self.fairlead_y, 0.0)

    @property
    def free_heading(self) -> bool:
        """Whether the ship may take any heading: turret (it weathervanes), dp or none."""
        return self.kind in ("turret", "dp", "none")

    @property
    def line_count(self) -> int:
        """The number of lines laid (0 for "dp" and "none")."""
        return 0 if self.kind in ("dp", "none") else int(self.n_lines)


# ---------------------------------------------------------------------------- kernels
@njit(cache=True)
def mooring_load(
    eta: np.ndarray,
    anchors: np.ndarray,
    fairleads: np.ndarray,
    length0: np.ndarray,
    pretension: float,
    stiffness: float,
    depth: float,
    tension: np.ndarray,
) -> tuple[float, float, float]:
    """Horizontal mooring force and yaw moment on the ship at the pose ``eta``.

    Each line runs from its fairlead F (body (x', y'), z = 0) to its anchor A (world, z =
    -depth); its length l = sqrt((A_x - F_x)^2 + (A_y - F_y)^2 + depth^2) and tension
    T = max(0, T_0 + k (l - l_0)) (taut elastic line, no compression).

    Args:
        eta: (3,) pose x, y [m], psi [rad].
        anchors: (n, 2) world anchor positions [m].
        fairleads: (n, 2) body fairlead positions [m].
        length0: (n,) line lengths at the station [m].
        pretension, stiffness, depth: T_0 [N], k [N/m], h [m].
        tension: (n,) output, the line tensions [N].

    Returns:
        (F_x, F_y) world [N] and M_z about the reference point [N m].
    """
    c = np.cos(eta[2])
    s = np.sin(eta[2])
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for k in range(anchors.shape[0]):
        ax = c * fairleads[k, 0] - s * fairleads[k, 1]
        ay = s * fairleads[k, 0] + c * fairleads[k, 1]
        dx = anchors[k, 0] - (eta[0] + ax)
        dy = anchors[k, 1] - (eta[1] + ay)
        ln = np.sqrt(dx * dx + dy * dy + depth * depth)
        t = pretension + stiffness * (ln - length0[k])
        if t < 0.0:
            t = 0.0
        tension[k] = t
        hx = t * dx / ln
        hy = t * dy / ln
        fx += hx
        fy += hy
        mz += ax * hy - ay * hx
    return fx, fy, mz


# ---------------------------------------------------------------------------- builders
def mooring_layout(mo: MooringParams, geometry: Any) -> tuple[np.ndarray, np.ndarray]:
    """Body fairleads (n, 2) [m] and the lines' horizontal directions (n,) [rad, body].

    Spread: n/4 lines per hull corner (+-fairlead_x, +-fairlead_y), fanned SPREAD_FAN apart
    about the corner's diagonal (+-45 deg, +-135 deg from the bow). Turret (and rigid, whose
    lines are laid as a spread but never move): see :class:`MooringParams`.
    """
    length, beam = float(geometry.length), float(geometry.beam)
    n = mo.line_count
    if n == 0:  # dynamic positioning: no lines
        return np.zeros((0, 2)), np.zeros(0)
    if mo.kind == "turret":
        xt = 0.4 * length if mo.turret_offset is None else float(mo.turret_offset)
        fair = np.zeros((n, 2))
        fair[:, 0] = xt
        ang = 0.25 * math.pi + 2.0 * math.pi * np.arange(n) / n
        return fair, ang
    fx = 0.4 * length if mo.fairlead_x is None else float(mo.fairlead_x)
    fy = 0.5 * beam if mo.fairlead_y is None else float(mo.fairlead_y)
    per = max(n // 4, 1)
    fair = np.zeros((n, 2))
    ang = np.zeros(n)
    k = 0
    for sx, sy in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)):
        base = math.atan2(sy, sx)
        for j in range(per):
            if k >= n:
                break
            fair[k] = (sx * fx, sy * fy)
            ang[k] = base + (j - 0.5 * (per - 1)) * SPREAD_FAN
            k += 1
    return fair, ang


# ---------------------------------------------------------------------------- analysis
def mooring_stiffness(state: Any, vprm: Any, step: float = 1e-3) -> np.ndarray:
    """Linearised mooring stiffness (3, 3) at the current pose, body frame.

    K[i, j] = -d tau_i / d xi_j by central differences, with xi = (surge, sway, yaw)
    displacements in the body frame at the pose and tau = (X, Y, N) the mooring load in the
    body frame [N/m, N/rad, N m/m, N m/rad].

    Args:
        state: the vessel state (``sim.ship.vessel.VesselState``; its eta is the
            linearisation point; not modified).
        vprm: the vessel's kernel constants (``sim.ship.vessel.VesselKernelParams``).
        step: finite-difference step [m] (and [rad] / 30 m for yaw).
    """
    eta0 = state.eta.copy()
    c, s = math.cos(eta0[2]), math.sin(eta0[2])
    tens = np.empty(state.anchors.shape[0])

    def load(xi: np.ndarray) -> np.ndarray:
        e = eta0 + np.array([c * xi[0] - s * xi[1], s * xi[0] + c * xi[1], xi[2]])
        fx, fy, mz = mooring_load(
            e,
            state.anchors,
            state.fairleads,
            state.length0,
            vprm.pretension,
            vprm.stiffness,
            vprm.depth,
            tens,
        )
        cc, ss = math.cos(e[2]), math.sin(e[2])
        return np.array([cc * fx + ss * fy, -ss * fx + cc * fy, mz])

    K = np.empty((3, 3))
    hs = np.array([step, step, step / 30.0])
    for j in range(3):
        d = np.zeros(3)
        d[j] = hs[j]
        K[:, j] = -(load(d) - load(-d)) / (2.0 * hs[j])
    return K
