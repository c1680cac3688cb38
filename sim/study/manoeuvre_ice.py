"""The standard manoeuvres in ice: the free ship's turning circle and 10/10 zig-zag on the DEM.

The ship-shaped hull (``HullParams.ship_shaped()``) under its own power (the default
``PropulsionParams()``, mooring kind "none", :mod:`sim.ship.propulsion`), as the transit
env sails it, in a DEM window that follows it through an endless field of undisturbed still
ice (no current: the manoeuvres of IMO MSC.137(76) are defined in still water). The rudder
orders and the measures are those of :mod:`sim.ship.manoeuvre` (advance, transfer and
tactical diameter of the 35 deg turning circle; the first and second overshoot angles of
the 10/10 zig-zag, the first order to port), plus the speed loss: 1 - V_end / V_0 (the
speed at 180 deg of turn, or at the end of the zig-zag, against the approach speed at the
rudder order) and the approach speed against open water at the same propeller command.

Procedure: the ship starts at the open-water steady speed of the propeller command
(``propeller``, default 0.6 of the maximum rate: at full rate the ship makes 6.4 m/s in
open water, beyond what the DEM's unbreakable floes hold in close pack, docs/transit.md),
its propeller spinning up to that command, and runs ``approach`` (150 s, the speed then near
its steady value) straight through the ice; then the rudder is ordered and the manoeuvre
runs ``duration`` seconds. The open-water case (``preset="none"``) steps the same vessel
kernel alone at the DEM's time step (:class:`sim.ship.manoeuvre.OpenWater`).

The ice of each preset (:data:`PRESET_ICE`) is one representative condition inside the
ranges of the transit env's presets (``iceship_env.transit_presets``; sim does not import
it): the middle of each range, no drift; "severe" keeps the preset's floe size
distribution.

A turning circle needs the window to follow the ship in y as well as in x: with a window
that follows in x only and is periodic in y the ship meets its own track (and, heading
back along -x, open water: the ice behind the window is dropped). :func:`window_kind`
takes ``"follow_xy"`` (a square window, :data:`WINDOW_XY`) when the domain offers it, else
``"follow"`` (the transit env's 400 m x 140 m); ``manoeuvre.json`` says which.

Run::

    python -m sim.study.manoeuvre_ice --kind turning|zigzag --preset none|calm|moderate|severe \
        --out DIR [--seed 0] [--propeller 0.6] [--duration 400]

Writes ``DIR/manoeuvre.json`` (the measures), ``DIR/track.png``, ``DIR/ice_load.png`` and
``DIR/track.csv`` (the sampled track and ice loads).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import integer, positive, real_in
from ..errors import SimulationError
from ..params import (
    WINDOWS,
    DomainParams,
    FloeDistribution,
    IceParams,
    Scenario,
    SolverParams,
    TileParams,
    WaterParams,
    time_step_limit,
)
from ..ship.hull import HullParams
from ..ship.manoeuvre import (
    OpenWater,
    free_vessel,
    imo_limits,
    turning_measures,
    zigzag_overshoots,
)
from .outputs import save_figure, writable_dir, write_atomic

KINDS = ("turning", "zigzag")
PRESETS = ("none", "calm", "moderate", "severe")
#: one representative condition per transit preset (the middle of its ranges, no drift)
PRESET_ICE: dict[str, dict[str, Any]] = {
    "calm": {"concentration": 0.4, "thickness": 0.5, "floe_diameter": 10.0},
    "moderate": {"concentration": 0.6, "thickness": 0.7, "floe_diameter": 10.0},
    "severe": {
        "concentration": 0.7,
        "thickness": 1.0,
        "floe_diameter": 15.0,
        "distribution": FloeDistribution(
            d_min=5.0, d_max=25.0, alpha=2.0, size_classes=4, thicknesses=(0.8, 1.0, 1.2)
        ),
    },
}
WINDOW = (400.0, 140.0)  # [m] the transit env's window
#: the window following in x and y: square, 80 m of ice ahead of the bow in any heading
WINDOW_XY = (260.0, 260.0)
TILES = TileParams(length=100.0)
DT_MAX = 0.02  # [s]
TRACK_COLUMNS = (
    "t",
    "x",
    "y",
    "psi",
    "u",
    "v",
    "r",
    "propeller",
    "rudder",
    "resistance",
    "lateral",
    "yaw_moment",
)
ZIGZAG_ANGLE = math.radians(10.0)


def window_kind() -> str:
    """The window that follows the ship: ``"follow_xy"`` where the domain has it."""
    return "follow_xy" if "follow_xy" in WINDOWS else "follow"


def preset_scenario(preset: str, window: str | None = None) -> Scenario:
    """The scenario of an ice preset: the ship-shaped free ship in a following window."""
    if preset not in PRESET_ICE:
        raise ValueError(f"preset must be one of {tuple(PRESET_ICE)}, got {preset!r}")
    ice = IceParams(**PRESET_ICE[preset])
    window = window or window_kind()
    size = WINDOW_XY if window == "follow_xy" else WINDOW
    sc = Scenario(
        ice=ice,
        water=WaterParams(current=(0.0, 0.0)),
        domain=DomainParams(*size, ice_inflow="fresh", window=window, tiles=TILES),
        hull=HullParams.ship_shaped(),
        hull_heading=0.0,
        variant="custom",
        vessel=free_vessel(),
    )
    lim = min(DT_MAX, time_step_limit(sc))
    dt = 0.1 / math.ceil(0.1 / lim * (1.0 - 1e-12))
    return sc.replace(solver=SolverParams(dt=dt))


def _rudder_of(kind: str, delta_max: float) -> float:
    return 1.0 if kind == "turning" else ZIGZAG_ANGLE / delta_max


def run_manoeuvre(
    kind: str,
    preset: str,
    *,
    seed: int = 0,
    propeller: float = 0.6,
    approach: float = 150.0,
    duration: float = 400.0,
    sample: float = 0.5,
) -> dict[str, Any]:
    """Run one manoeuvre; the result dict (JSON-ready but for ``"track"``, (m, 12)).

    Args:
        kind: ``"turning"`` (35 deg to port) or ``"zigzag"`` (10/10, port first).
        preset: ``"none"`` (open water) or an ice preset of :data:`PRESET_ICE`.
        seed: the ice's seed.
        propeller: the propeller command, in (0, 1].
        approach: straight run in the ice before the rudder order [s].
        duration: the manoeuvre after the order [s].
        sample: the control and record interval [s] (the zig-zag's checks).
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if preset not in PRESETS:
        raise ValueError(f"preset must be one of {PRESETS}, got {preset!r}")
    seed = integer("seed", seed, 0)
    propeller = real_in("propeller", propeller, 0.0, 1.0, lo_open=True)
    positive("duration", duration)
    real_in("approach", approach, 0.0)
    positive("sample", sample)
    ice = preset != "none"
    sc = preset_scenario("calm" if not ice else preset)
    dt = sc.solver.dt
    ow = OpenWater(sc.vessel, build_geometry(sc), sc.water.density, dt=dt)
    v_open = ow.approach(propeller)  # the open-water steady speed at the command
    t0 = time.perf_counter()
    if ice:
        s = _IceRun(sc, seed, v_open, propeller)
    else:
        ow.start_at_origin()
        s = _OpenRun(ow, propeller)
    delta_max = float(sc.vessel.propulsion.max_rudder)
    per = max(1, int(round(sample / dt)))
    n_app = int(round(approach / dt)) // per
    n_man = int(round(duration / dt)) // per
    rows: list[np.ndarray] = [s.record()]
    error = None
    i_order = n_app
    try:
        for _ in range(n_app):
            rows.append(s.advance(per))
        s.rudder(_rudder_of(kind, delta_max))
        psi0 = float(rows[-1][3])
        for _ in range(n_man):
            if kind == "zigzag":  # reverse at +-10 deg of heading change against the rudder
                d = float(rows[-1][3]) - psi0
                c = s.rudder_command
                if (c > 0.0 and d >= ZIGZAG_ANGLE) or (c < 0.0 and d <= -ZIGZAG_ANGLE):
                    s.rudder(-c)
            rows.append(s.advance(per))
            if kind == "turning" and abs(float(rows[-1][3]) - psi0) > 2.0 * math.pi:
                break
    except SimulationError as e:
        error = f"{type(e).__name__} at t = {s.t:.1f} s: {e}"
    track = np.array(rows)
    man = track[i_order:]
    v0 = float(math.hypot(man[0, 4], man[0, 5])) if len(man) else math.nan
    res: dict[str, Any] = {
        "kind": kind,
        "preset": preset,
        "ice": _ice_json(preset),
        "window": sc.domain.window if ice else None,
        "seed": seed,
        "dt": dt,
        "propeller": propeller,
        "approach_s": approach,
        "duration_s": duration,
        "open_water_speed": v_open,
        "approach_speed": v0,
        "approach_speed_loss": 1.0 - v0 / v_open,
        "length": float(ow.length),
        "error": error,
        "wall_s": time.perf_counter() - t0,
    }
    res.update(_measures(kind, man, v0))
    lim = imo_limits(ow.length, v0 if v0 > 0 else v_open)
    res["imo_limits"] = {
        k: (math.degrees(v) if k.startswith("zigzag") else v) for k, v in lim.items()
    }
    if ice and len(man) > 1:
        res["mean_resistance"] = float(man[1:, 9].mean())
        res["peak_resistance"] = float(man[1:, 9].max())
    res["track"] = track
    return res


def build_geometry(sc: Scenario) -> Any:
    """The scenario's built hull."""
    from ..step.driver import hull_geometry

    return hull_geometry(sc.hull)


def _ice_json(preset: str) -> dict[str, Any] | None:
    if preset == "none":
        return None
    d = dict(PRESET_ICE[preset])
    if "distribution" in d:
        fd = d.pop("distribution")
        d["distribution"] = {
            "d_min": fd.d_min,
            "d_max": fd.d_max,
            "alpha": fd.alpha,
            "size_classes": fd.size_classes,
            "thicknesses": list(fd.thicknesses),
        }
    return d


def _measures(kind: str, man: np.ndarray, v0: float) -> dict[str, Any]:
    """The manoeuvre's measures from its track (the rows from the rudder order on)."""
    nan = math.nan
    if len(man) < 3:
        return {}
    x, y, psi = man[:, 1], man[:, 2], man[:, 3]
    speed = np.hypot(man[:, 4], man[:, 5])
    if kind == "turning":
        m = turning_measures(x, y, psi)
        turned = np.abs(psi - psi[0])
        i180 = np.flatnonzero(turned >= math.pi)
        v_end = float(speed[i180[0]]) if i180.size else nan
        return {
            "advance": m["advance"],
            "transfer": m["transfer"],
            "tactical_diameter": m["tactical_diameter"],
            "heading_change_deg": float(math.degrees(turned.max())),
            "speed_at_180": v_end,
            "speed_loss": 1.0 - v_end / v0,
        }
    first, second = zigzag_overshoots(psi, ZIGZAG_ANGLE)
    return {
        "first_overshoot_deg": math.degrees(first) if not math.isnan(first) else nan,
        "second_overshoot_deg": math.degrees(second) if not math.isnan(second) else nan,
        "speed_end": float(speed[-1]),
        "speed_loss": 1.0 - float(speed[-1]) / v0,
    }


class _IceRun:
    """The free ship on the DEM, started at speed ``v0`` on +x with its propeller set."""

    def __init__(self, sc: Scenario, seed: int, v0: float, propeller: float) -> None:
        from ..step.driver import Simulation
        from ..step.world_step import LOAD_SLICES

        self.sim = Simulation(sc, seed=seed)
        self.sim.set_hull_motion(velocity=np.array([v0, 0.0]))  # the propeller spins up
        self.prop = propeller
        self.rudder_command = 0.0
        self.sim.set_propulsion_command(np.array([propeller, 0.0]))
        self.force = LOAD_SLICES["force"]
        self.moment = LOAD_SLICES["moment"]
        self.last = np.zeros(3)

    @property
    def t(self) -> float:
        return float(self.sim.t)

    def rudder(self, c: float) -> None:
        self.rudder_command = float(c)
        self.sim.set_propulsion_command(np.array([self.prop, c]))

    def advance(self, n: int) -> np.ndarray:
        rows = self.sim.step(n)
        f = rows[:, self.force]
        st = self.sim.vessel_state()
        c, s = math.cos(st.eta[2]), math.sin(st.eta[2])
        fx, fy = f[:, 0].mean(), f[:, 1].mean()
        self.last = np.array(
            [-(c * fx + s * fy), -s * fx + c * fy, rows[:, self.moment][:, 2].mean()]
        )
        return self.record()

    def record(self) -> np.ndarray:
        st = self.sim.vessel_state()
        return np.array([self.t, *st.eta, *st.nu, st.propeller, st.rudder, *self.last])


class _OpenRun:
    """The same ship in open water: the vessel kernel alone (no ice loads)."""

    def __init__(self, ow: OpenWater, propeller: float) -> None:
        self.ow = ow
        self.prop = propeller
        self.rudder_command = 0.0
        self.ow.command(propeller, 0.0)

    @property
    def t(self) -> float:
        return float(self.ow.t)

    def rudder(self, c: float) -> None:
        self.rudder_command = float(c)
        self.ow.command(self.prop, c)

    def advance(self, n: int) -> np.ndarray:
        self.ow.run(n * self.ow.dt, every=n)
        return self.record()

    def record(self) -> np.ndarray:
        st = self.ow.state
        return np.array([self.t, *st.eta, *st.nu, st.prop[0], st.prop[1], 0.0, 0.0, 0.0])


# ---------------------------------------------------------------------------- outputs
def write_outputs(res: dict[str, Any], out: str | Path) -> Path:
    """``manoeuvre.json``, ``track.csv``, ``track.png`` and ``ice_load.png`` in ``out``."""
    out = writable_dir(out)
    track = res["track"]
    data = {k: v for k, v in res.items() if k != "track"}
    write_atomic(out / "manoeuvre.json", json.dumps(data, indent=2, default=_json_default))
    head = ",".join(TRACK_COLUMNS)
    lines = [head] + [",".join(f"{v:.9g}" for v in row) for row in track]
    write_atomic(out / "track.csv", "\n".join(lines) + "\n")
    plot_track(out / "track.png", res)
    plot_ice_load(out / "ice_load.png", res)
    return out / "manoeuvre.json"


def _json_default(v: Any) -> Any:
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    raise TypeError(f"not JSON: {v!r}")


def plot_track(path: str | Path, res: dict[str, Any]) -> None:
    """The midship track (x, y) [m], the rudder order marked."""
    from matplotlib.figure import Figure

    tr = res["track"]
    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    ax.plot(tr[:, 1], tr[:, 2], lw=1.2)
    i = min(
        int(round(res["approach_s"] / (tr[1, 0] - tr[0, 0]))) if len(tr) > 1 else 0, len(tr) - 1
    )
    ax.plot(tr[i, 1], tr[i, 2], "o", color="C3", label="rudder order")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{res['kind']}, {res['preset']} (propeller {res['propeller']:g})")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


def plot_ice_load(path: str | Path, res: dict[str, Any]) -> None:
    """The ice load history: resistance, lateral force [kN] (ship frame), yaw moment [MN m]."""
    from matplotlib.figure import Figure

    tr = res["track"]
    fig = Figure(figsize=(7, 6))
    axes = fig.subplots(3, 1, sharex=True)
    for ax, col, scale, lab in (
        (axes[0], 9, 1e3, "resistance -F_x' [kN]"),
        (axes[1], 10, 1e3, "lateral F_y' [kN]"),
        (axes[2], 11, 1e6, "yaw moment [MN m]"),
    ):
        ax.plot(tr[:, 0], tr[:, col] / scale, lw=0.8)
        ax.axvline(res["approach_s"], color="C3", lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(
        f"ice loads, {res['kind']}, {res['preset']} (means over {res['dt']:g} s steps per sample)"
    )
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's flags (``python -m sim.study.manoeuvre_ice`` and ``iceship manoeuvre``)."""
    p.add_argument("--kind", choices=KINDS, required=True)
    p.add_argument("--preset", choices=PRESETS, required=True)
    p.add_argument("--out", required=True, help="output directory (manoeuvre.json, plots)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--propeller", type=float, default=0.6, help="propeller command (0, 1]")
    p.add_argument(
        "--approach", type=float, default=150.0, help="straight run before the order [s]"
    )
    p.add_argument("--duration", type=float, default=400.0, help="the manoeuvre [s]")


def main(args: argparse.Namespace) -> int:
    """Run the manoeuvre and write its outputs; print the measures."""
    res = run_manoeuvre(
        args.kind,
        args.preset,
        seed=args.seed,
        propeller=args.propeller,
        approach=args.approach,
        duration=args.duration,
    )
    path = write_outputs(res, args.out)
    print(
        json.dumps(
            {k: v for k, v in res.items() if k not in ("track", "ice")}, default=_json_default
        )
    )
    print(f"written: {path}")
    return 0


if __name__ == "__main__":
    from .module_cli import run_module

    run_module("python -m sim.study.manoeuvre_ice", __doc__, add_arguments, main, "manoeuvre")
