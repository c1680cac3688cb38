"""Open-water manoeuvres of the ship under its own power: a pure loop of the vessel kernel.

No ice, no current, no DEM: :func:`sim.ship.vessel.vessel_substep` stepped alone with a
free ship (mooring kind "none") and its propulsion (:mod:`sim.ship.propulsion`). The
measures follow the IMO Standards for Ship Manoeuvrability (resolution MSC.137(76), 2002,
and its explanatory notes MSC/Circ.1053):

* turning circle (full rudder from a steady approach at the propeller command):
  advance, the distance the midship point has moved along the original course when the
  heading has changed by 90 deg; transfer, its distance across the original course then;
  tactical diameter, the distance across the original course at 180 deg. Criteria:
  advance <= 4.5 L, tactical diameter <= 5 L.
* 10/10 zig-zag: the rudder to 10 deg (port first here; the hull model is symmetric),
  reversed to 10 deg the other side each time the heading has changed by 10 deg from the
  original course; the first and second overshoot angles are how far the heading swings
  beyond 10 deg after the first and the second reversal. Criteria on the first: 10 deg if
  L/V < 10 s, 20 deg if L/V >= 30 s, 5 + (L/V) / 2 deg between; on the second: 25 deg if
  L/V < 10 s, 40 deg if L/V >= 30 s, 17.5 + 0.75 L/V deg between (V the approach speed
  [m/s]).
* initial turning: with 10 deg rudder the ship has travelled at most 2.5 L when the heading
  has changed by 10 deg.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from .mooring import MooringParams
from .propulsion import PropulsionParams
from .vessel import (
    VesselKernelParams,
    VesselParams,
    VesselState,
    make_vessel_state,
    vessel_kernel_params,
    vessel_substep,
)

TRACK_COLUMNS = ("t", "x", "y", "psi", "u", "v", "r", "propeller", "rudder", "thrust")
MODE_FIXED = 0
MODE_ZIGZAG = 1


def free_vessel(
    vp: VesselParams | None = None, propulsion: PropulsionParams | None = None
) -> VesselParams:
    """``vp`` (default ``VesselParams()``) as a free ship: mooring "none", a propulsion.

    Args:
        vp: the vessel; its mooring is replaced by ``MooringParams(kind="none")``.
        propulsion: the propulsion; None = ``vp.propulsion``, or ``PropulsionParams()``.
    """
    from dataclasses import replace

    vp = VesselParams() if vp is None else vp
    pp = propulsion or vp.propulsion or PropulsionParams()
    return replace(vp, mooring=MooringParams(kind="none"), propulsion=pp)


@njit(cache=True)
def _run(
    state: VesselState,
    vprm: VesselKernelParams,
    dt: float,
    n_steps: int,
    every: int,
    mode: int,
    angle: float,
    out: np.ndarray,
    t0: float,
) -> None:
    """Step the free ship ``n_steps`` times; record every ``every``-th step into ``out``.

    Mode MODE_ZIGZAG reverses the rudder command each time the heading change from the
    start passes +-``angle`` [rad] against the rudder's side.
    """
    load = np.zeros(6)
    current = np.zeros(3)
    psi0 = state.eta[2]
    k = 0
    for i in range(n_steps):
        if mode == MODE_ZIGZAG:
            d = state.eta[2] - psi0
            c = state.prop_command[1]
            if c > 0.0 and d >= angle:
                state.prop_command[1] = -c
            elif c < 0.0 and d <= -angle:
                state.prop_command[1] = -c
        vessel_substep(state, vprm, load, current, dt)
        if (i + 1) % every == 0:
            out[k, 0] = t0 + (i + 1) * dt
            out[k, 1] = state.eta[0]
            out[k, 2] = state.eta[1]
            out[k, 3] = state.eta[2]
            out[k, 4] = state.nu[0]
            out[k, 5] = state.nu[1]
            out[k, 6] = state.nu[2]
            out[k, 7] = state.prop[0]
            out[k, 8] = state.prop[1]
            out[k, 9] = state.prop_load[0]
            k += 1


class OpenWater:
    """A free ship in calm open water, stepped by the vessel kernel alone.

    Args:
        vp: the vessel (mooring kind "none", with a propulsion: see :func:`free_vessel`).
        geometry: the built hull (``sim.ship.hull.build_hull``).
        rho_w: water density [kg/m^3].
        dt: time step [s] (0.05).
    """

    def __init__(self, vp: VesselParams, geometry: Any, rho_w: float = 1025.0, dt: float = 0.05):
        if vp.mooring.kind != "none" or vp.propulsion is None:
            raise ValueError("vp must be a free ship (mooring kind 'none') with a propulsion")
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a finite number > 0 [s], got {dt!r}")
        self.vp, self.geometry, self.dt = vp, geometry, float(dt)
        self.vprm = vessel_kernel_params(vp, geometry, rho_w)
        self.state = make_vessel_state(vp, geometry, np.zeros(3))
        self.t = 0.0

    @property
    def length(self) -> float:
        """The hull's length L [m]."""
        return float(self.geometry.length)

    def command(self, propeller: float, rudder: float) -> None:
        """Set the propulsion command (propeller, rudder), each in [-1, 1] (clipped)."""
        self.state.prop_command[0] = min(max(float(propeller), -1.0), 1.0)
        self.state.prop_command[1] = min(max(float(rudder), -1.0), 1.0)

    def run(
        self, duration: float, every: int = 20, mode: int = MODE_FIXED, angle: float = 0.0
    ) -> np.ndarray:
        """Advance by ``duration`` [s]; the track (m, 10) sampled every ``every`` steps.

        Columns ``TRACK_COLUMNS``: t [s], x, y [m], psi [rad], u, v [m/s], r [rad/s],
        propeller (n / n_max), rudder [rad], thrust [N].
        """
        n = int(round(duration / self.dt))
        every = max(int(every), 1)
        out = np.zeros((n // every, len(TRACK_COLUMNS)))
        _run(self.state, self.vprm, self.dt, n, every, mode, float(angle), out, self.t)
        self.t += n * self.dt
        return out

    def approach(self, propeller: float = 1.0, duration: float = 1500.0) -> float:
        """Run straight ahead at ``propeller`` until steady; the final speed u [m/s]."""
        self.command(propeller, 0.0)
        self.run(duration, every=max(int(duration / self.dt), 1))
        return float(self.state.nu[0])

    def start_at_origin(self) -> None:
        """Put the ship at the origin heading along +x, keeping its velocities."""
        self.state.eta[:] = 0.0


# ---------------------------------------------------------------------------- measures
def _crossing(s: np.ndarray, level: float, start: int = 0) -> float:
    """Fractional index of the first sample i >= start with s crossing upwards to ``level``."""
    idx = np.flatnonzero(s[start:] >= level)
    if idx.size == 0:
        return math.nan
    i = int(idx[0]) + start
    if i == 0:
        return 0.0
    return i - 1 + (level - s[i - 1]) / (s[i] - s[i - 1])


def _at(a: np.ndarray, f: float) -> float:
    """``a`` linearly interpolated at fractional index ``f`` (nan for nan)."""
    if math.isnan(f):
        return math.nan
    i = min(int(f), a.size - 2)
    w = f - i
    return float((1.0 - w) * a[i] + w * a[i + 1])


def turning_measures(x: np.ndarray, y: np.ndarray, psi: np.ndarray) -> dict[str, float]:
    """Advance, transfer and tactical diameter [m] of a turn from a track.

    The track starts where the rudder is ordered: x, y (m,) midship positions [m], psi (m,)
    headings [rad] (either turning direction), the original course psi[0] from x[0], y[0].

    Returns:
        {"advance", "transfer", "tactical_diameter"} [m] (nan when the heading never
        changed by 90 or 180 deg).
    """
    c, s = math.cos(psi[0]), math.sin(psi[0])
    dx, dy = x - x[0], y - y[0]
    along = c * dx + s * dy
    across = np.abs(-s * dx + c * dy)
    turned = np.abs(psi - psi[0])
    f90 = _crossing(turned, 0.5 * math.pi)
    f180 = _crossing(turned, math.pi)
    return {
        "advance": _at(along, f90),
        "transfer": _at(across, f90),
        "tactical_diameter": _at(across, f180),
    }


def zigzag_overshoots(psi: np.ndarray, angle: float) -> tuple[float, float]:
    """First and second overshoot angles [rad] of a zig-zag from its headings psi (m,).

    The first rudder order is to port (psi increasing): the first overshoot is how far the
    heading change passes ``angle`` [rad] before it turns back to -``angle``, the second how
    far it then passes -``angle`` before turning back to +``angle`` (nan if not reached).
    """
    d = psi - psi[0]
    if d[np.argmax(np.abs(d) >= angle)] < 0.0:  # started to starboard: mirror
        d = -d
    i1 = np.flatnonzero(d >= angle)
    if i1.size == 0:
        return math.nan, math.nan
    i1 = int(i1[0])
    i2 = np.flatnonzero(d[i1:] <= -angle)
    if i2.size == 0:
        return float(d[i1:].max() - angle), math.nan
    i2 = int(i2[0]) + i1
    i3 = np.flatnonzero(d[i2:] >= angle)
    end = int(i3[0]) + i2 if i3.size else d.size
    return float(d[i1:i2].max() - angle), float(-d[i2:end].min() - angle)


def imo_limits(length: float, speed: float) -> dict[str, float]:
    """The MSC.137(76) limits for a ship of length L [m] at approach speed V [m/s].

    Returns:
        {"advance", "tactical_diameter", "initial_turning" [m], "zigzag10_first",
        "zigzag10_second" [rad]}.
    """
    lv = length / speed
    if lv < 10.0:
        first, second = 10.0, 25.0
    elif lv >= 30.0:
        first, second = 20.0, 40.0
    else:
        first, second = 5.0 + 0.5 * lv, 17.5 + 0.75 * lv
    return {
        "advance": 4.5 * length,
        "tactical_diameter": 5.0 * length,
        "initial_turning": 2.5 * length,
        "zigzag10_first": math.radians(first),
        "zigzag10_second": math.radians(second),
    }


# ---------------------------------------------------------------------------- manoeuvres
def balance_speed(
    vp: VesselParams, geometry: Any, propeller: float = 1.0, rho_w: float = 1025.0
) -> float:
    """The speed [m/s] where (1 - t_P) T(u) = (X_|u|u |u| + d_11) u, straight ahead.

    The analytic steady speed of the surge balance (rudder amidships: X_R = 0), by bisection
    on the kernels' thrust :func:`sim.ship.propulsion.propeller_thrust`.
    """
    from .propulsion import propeller_thrust

    kp = vessel_kernel_params(vp, geometry, rho_w)
    pk = kp.propulsion
    n = float(propeller) * pk.n_max

    def excess(u: float) -> float:
        return (1.0 - pk.t_p) * propeller_thrust(n, u, pk) - (kp.xuu * abs(u) + kp.d11) * u

    lo, hi = 0.0, 1.0
    while excess(hi) > 0.0:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def steady_speed(
    vp: VesselParams, geometry: Any, propeller: float = 1.0, duration: float = 2000.0
) -> float:
    """The simulated speed u [m/s] after ``duration`` [s] straight ahead at ``propeller``."""
    return OpenWater(free_vessel(vp), geometry).approach(propeller, duration)


def turning_circle(
    vp: VesselParams,
    geometry: Any,
    rudder: float = 1.0,
    propeller: float = 1.0,
    duration: float = 900.0,
) -> dict[str, float]:
    """The turning circle from a steady approach (see the module notes).

    Args:
        vp, geometry: the vessel (made free, :func:`free_vessel`) and its built hull.
        rudder: rudder command (1: delta_max to port; -1 to starboard).
        propeller: propeller command of the approach and the turn.
        duration: simulated time after the rudder order [s].

    Returns:
        {"advance", "transfer", "tactical_diameter" [m], their ratios to L ("advance_L",
        "tactical_diameter_L"), "approach_speed" [m/s], "turn_speed" [m/s] and
        "turn_rate" [rad/s] at the end, "drift" [rad] (atan2(-v, u) at the end)}.
    """
    ow = OpenWater(free_vessel(vp), geometry)
    speed = ow.approach(propeller)
    ow.start_at_origin()
    ow.command(propeller, rudder)
    tr = ow.run(duration, every=2)
    tr = np.vstack([np.array([[0.0, 0.0, 0.0, 0.0, speed, 0, 0, 0, 0, 0]]), tr])
    m = turning_measures(tr[:, 1], tr[:, 2], tr[:, 3])
    length = ow.length
    m["advance_L"] = m["advance"] / length
    m["tactical_diameter_L"] = m["tactical_diameter"] / length
    m["approach_speed"] = speed
    m["turn_speed"] = float(math.hypot(tr[-1, 4], tr[-1, 5]))
    m["turn_rate"] = float(tr[-1, 6])
    m["drift"] = float(math.atan2(-tr[-1, 5], tr[-1, 4]))
    return m


def zigzag(
    vp: VesselParams,
    geometry: Any,
    angle: float = math.radians(10.0),
    propeller: float = 1.0,
    duration: float = 900.0,
) -> dict[str, float]:
    """The ``angle``/``angle`` zig-zag from a steady approach (see the module notes).

    Returns:
        {"first_overshoot", "second_overshoot" [rad], "approach_speed" [m/s], "L_over_V"
        [s]}; the rudder angle is ``angle`` (its command angle / delta_max).
    """
    ow = OpenWater(free_vessel(vp), geometry)
    speed = ow.approach(propeller)
    ow.start_at_origin()
    rudder = angle / ow.vprm.propulsion.delta_max
    ow.command(propeller, rudder)
    tr = ow.run(duration, every=2, mode=MODE_ZIGZAG, angle=angle)
    psi = np.concatenate([[0.0], tr[:, 3]])
    first, second = zigzag_overshoots(psi, angle)
    return {
        "first_overshoot": first,
        "second_overshoot": second,
        "approach_speed": speed,
        "L_over_V": ow.length / speed,
    }


def initial_turning(
    vp: VesselParams, geometry: Any, propeller: float = 1.0, duration: float = 600.0
) -> float:
    """Distance [m] run along the track until 10 deg rudder has turned the ship 10 deg."""
    ow = OpenWater(free_vessel(vp), geometry)
    ow.approach(propeller)
    ow.start_at_origin()
    ow.command(propeller, math.radians(10.0) / ow.vprm.propulsion.delta_max)
    tr = ow.run(duration, every=2)
    x = np.concatenate([[0.0], tr[:, 1]])
    y = np.concatenate([[0.0], tr[:, 2]])
    run = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    f = _crossing(np.abs(np.concatenate([[0.0], tr[:, 3]])), math.radians(10.0))
    return _at(run, f)


def manoeuvring_report(vp: VesselParams, geometry: Any, propeller: float = 1.0) -> dict:
    """Steady speed, turning circle, 10/10 zig-zag and initial turning against MSC.137(76).

    Returns:
        A JSON-ready dict: "length", "steady_speed", "balance_speed" [m/s], "turning",
        "zigzag10" (overshoots in degrees), "initial_turning" [m], "limits" and "passes"
        (criterion -> bool).
    """
    length = float(geometry.length)
    speed = steady_speed(vp, geometry, propeller)
    tc = turning_circle(vp, geometry, propeller=propeller)
    zz = zigzag(vp, geometry, propeller=propeller)
    it = initial_turning(vp, geometry, propeller)
    lim = imo_limits(length, zz["approach_speed"])
    passes = {
        "advance": tc["advance"] <= lim["advance"],
        "tactical_diameter": tc["tactical_diameter"] <= lim["tactical_diameter"],
        "initial_turning": it <= lim["initial_turning"],
        "zigzag10_first": zz["first_overshoot"] <= lim["zigzag10_first"],
        "zigzag10_second": zz["second_overshoot"] <= lim["zigzag10_second"],
    }
    deg = math.degrees
    return {
        "length": length,
        "steady_speed": speed,
        "balance_speed": balance_speed(free_vessel(vp), geometry, propeller),
        "turning": tc,
        "zigzag10": {
            "first_overshoot_deg": deg(zz["first_overshoot"]),
            "second_overshoot_deg": deg(zz["second_overshoot"]),
            "approach_speed": zz["approach_speed"],
            "L_over_V": zz["L_over_V"],
        },
        "initial_turning": it,
        "limits": {k: (deg(v) if k.startswith("zigzag") else v) for k, v in lim.items()},
        "passes": {k: bool(v) for k, v in passes.items()},
    }
