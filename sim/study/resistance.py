"""The ice resistance of a ship under way: towed through fresh pack ice, as in a model test.

Each run holds a hull at a constant speed V along +x (:mod:`sim.ship.towing`) through
undisturbed still ice (no current) of concentration C, thickness h and floe diameter D, in
a DEM window that follows it (``DomainParams(ice_inflow="fresh", window="follow")``:
fresh ice ahead, the wake dropped astern). The ice resistance is the -x load on the hull in
the ship frame, R = -(F_x cos psi + F_y sin psi), sampled at every DEM step; its mean, sd
and peak are taken after a transient (``transient`` [s], default 30 s: the bow's first
contacts with the field as drawn and the build-up of the broken channel) is skipped.

Hulls (``--hull``): ``"paper"`` (the paper's 55 m x 25 m hull, ``HullParams()``) and
``"ship"`` (the 100 m x 20 m ship-shaped hull, ``HullParams.ship_shaped()``).

The Galilean check (``mode="fixed"``): the same hull held fixed (``vessel=None``, bow facing
-x) in ice drifting past it at V along +x, with fresh inflow through a fixed window
(``window="fixed"``). The relative motion of hull and ice is the same; the water is not:
in the towed case the water is still and a floe the hull pushes is dragged back by it, in
the fixed case the water moves with the ice and drags a floe the hull has stopped onto the
hull. :func:`galilean_table` compares the two means within 2 combined standard errors.

The published pack-ice fit (:func:`published_resistance`, PolarRoute's vessel performance
model, ``polar_route.vessel_performance``): R = 1/2 k Fr^b rho_i B h V^2 C^n,
Fr = V / sqrt(g C h), slender hull k = 4.4, b = -0.8267, n = 2; blunt k = 16.1,
b = -1.7937, n = 3. Its exponents in V, h, C are 2 + b, 1 - b/2 and n - b/2
(:func:`published_exponents`); ours come from a log-linear least-squares fit
(:func:`fit_exponents`), compared, never tuned to.

Run (one row per run in ``DIR/resistance.csv``, rewritten as each run ends; a rerun skips
the runs already in it and those in ``DIR/failures.csv``)::

    python -m sim.study.resistance --speed 0.5 1 1.5 --concentration 0.4 0.7 \
        --thickness 0.6 --floe-diameter 10 --seeds 3 --duration 150 --out DIR \
        [--hull paper ship] [--mode towed fixed] [--backend ray] [--jobs N]
    python -m sim.study.resistance --table DIR/resistance.csv   # summary, fit, Galilean
    python -m sim.study.resistance --plot DIR/resistance.csv --out FIG.png

Loads in the CSV in kN; SI elsewhere.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import itertools
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import integer, positive, real_in
from ..params import (
    DomainParams,
    IceParams,
    Scenario,
    SolverParams,
    TileParams,
    WaterParams,
    time_step_limit,
)
from .outputs import save_figure, writable_dir, write_atomic

HULLS = ("paper", "ship")
MODES = ("towed", "fixed")
#: the DEM window (length along x, width) [m] per hull: the hull at its centre, ahead of
#: the bow 97.5 m (paper) and 100 m (ship) of undisturbed ice; the width 4-7 beams
WINDOWS = {"paper": (250.0, 100.0), "ship": (300.0, 140.0)}
#: the tiles of the endless field (as the transit env's)
TILES = TileParams(length=100.0)
DT_MAX = 0.02  # [s] the DEM step at most (the transit env's default), else T_c,min / 10
GRAVITY = 9.81
#: PolarRoute's pack-ice resistance fit: (k, b, n) per hull form
PUBLISHED = {"slender": (4.4, -0.8267, 2.0), "blunt": (16.1, -1.7937, 3.0)}
KEY = (
    "hull",
    "mode",
    "speed_m_s",
    "concentration",
    "thickness_m",
    "floe_diameter_m",
    "seed",
    "duration_s",
    "transient_s",
)
COLUMNS = (
    *KEY,
    "dt_s",
    "window_length_m",
    "window_width_m",
    "resistance_mean_kN",
    "resistance_sd_kN",
    "resistance_peak_kN",
    "lateral_mean_kN",
    "n_samples",
    "n_floes_end",
    "distance_m",
    "wall_s",
)
FAILURE_COLUMNS = (*KEY, "error")
SUMMARY_COLUMNS = ("hull", "mode", "speed_m_s", "concentration", "thickness_m",
                   "floe_diameter_m", "seeds", "mean_kN", "se_kN", "sd_kN", "peak_kN")  # fmt: skip


@dataclasses.dataclass(frozen=True)
class ResistanceCase:
    """One run: a hull towed (or held in drifting ice) at one point and seed.

    Attributes:
        hull: ``"paper"`` or ``"ship"``.
        mode: ``"towed"`` (the hull at ``speed`` through still ice) or ``"fixed"`` (the
            hull held, the ice drifting past at ``speed``).
        speed: V [m/s], > 0.
        concentration: C [-], in (0, 0.9).
        thickness: h [m], > 0.
        floe_diameter: D [m], > 0.
        seed: the tiles' seed, >= 0.
        duration: simulated time [s].
        transient: the start skipped before the statistics [s], < duration.
    """

    hull: str
    mode: str
    speed: float
    concentration: float
    thickness: float
    floe_diameter: float
    seed: int
    duration: float
    transient: float

    def __post_init__(self) -> None:
        if self.hull not in HULLS:
            raise ValueError(f"hull must be one of {HULLS}, got {self.hull!r}")
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        positive("speed", self.speed)
        real_in("concentration", self.concentration, 0.0, 0.9, lo_open=True)
        positive("thickness", self.thickness)
        positive("floe_diameter", self.floe_diameter)
        integer("seed", self.seed, 0)
        positive("duration", self.duration)
        real_in("transient", self.transient, 0.0, self.duration, hi_open=True)

    def key(self) -> tuple:
        """The CSV key of the run (``KEY``'s values as the CSV writes them)."""
        return _key_of(self.row_head())

    def row_head(self) -> dict[str, Any]:
        """The key columns of the run's row."""
        return {
            "hull": self.hull,
            "mode": self.mode,
            "speed_m_s": self.speed,
            "concentration": self.concentration,
            "thickness_m": self.thickness,
            "floe_diameter_m": self.floe_diameter,
            "seed": self.seed,
            "duration_s": self.duration,
            "transient_s": self.transient,
        }

    def scenario(self) -> Scenario:
        """The run's scenario (see the module notes)."""
        from ..ship.hull import HullParams
        from ..ship.vessel import towed_vessel

        hp = HullParams() if self.hull == "paper" else HullParams.ship_shaped()
        length, width = WINDOWS[self.hull]
        towed = self.mode == "towed"
        ice = IceParams(
            thickness=self.thickness,
            floe_diameter=self.floe_diameter,
            concentration=self.concentration,
        )
        sc = Scenario(
            ice=ice,
            water=WaterParams(current=(0.0, 0.0) if towed else (self.speed, 0.0)),
            domain=DomainParams(
                length,
                width,
                ice_inflow="fresh",
                window="follow" if towed else "fixed",
                tiles=TILES,
            ),
            hull=hp,
            hull_heading=0.0 if towed else math.pi,
            variant="custom",
            vessel=towed_vessel(self.speed) if towed else None,
        )
        lim = min(DT_MAX, time_step_limit(sc))
        # a whole number of steps per 0.1 s (the window's update interval)
        dt = 0.1 / math.ceil(0.1 / lim * (1.0 - 1e-12))
        return sc.replace(solver=SolverParams(dt=dt))


def _fmt(v: Any) -> str:
    return f"{v:.10g}" if isinstance(v, float) else str(v)


def _key_of(row: dict[str, Any]) -> tuple:
    return tuple(_fmt(_typed(k, row[k])) for k in KEY)


def _typed(k: str, v: Any) -> Any:
    if k in ("hull", "mode", "error"):
        return str(v)
    if k in ("seed", "n_samples", "n_floes_end"):
        return int(float(v))
    return float(v)


def run_case(case: ResistanceCase) -> dict[str, Any]:
    """Run one case; its CSV row (loads in kN).

    Raises:
        SimulationError: the DEM failed (e.g. interpenetrating cores at high speed).
    """
    from ..step.driver import Simulation
    from ..step.world_step import LOAD_SLICES

    sc = case.scenario()
    t0 = time.perf_counter()
    s = Simulation(sc, seed=case.seed)
    dt = sc.solver.dt
    n = int(round(case.duration / dt))
    skip = int(round(case.transient / dt))
    psi = float(sc.hull_heading)
    force = LOAD_SLICES["force"]
    r_parts, y_parts = [], []
    done = 0
    x0 = float(s.hull_pose[0][0])
    while done < n:  # chunks: a long run's per-step rows need not all be held at once
        k = min(5000, n - done)
        rows = s.step(k)
        lo = max(skip - done, 0)
        f = rows[lo:, force]
        c, si = math.cos(psi), math.sin(psi)
        r_parts.append(-(c * f[:, 0] + si * f[:, 1]))
        y_parts.append(-si * f[:, 0] + c * f[:, 1])
        done += k
    r = np.concatenate(r_parts)
    lat = np.concatenate(y_parts)
    dist = float(s.hull_pose[0][0]) - x0 if case.mode == "towed" else case.speed * case.duration
    return {
        **case.row_head(),
        "dt_s": dt,
        "window_length_m": sc.domain.length,
        "window_width_m": sc.domain.width,
        "resistance_mean_kN": float(r.mean()) / 1e3,
        "resistance_sd_kN": float(r.std(ddof=1)) / 1e3 if r.size > 1 else 0.0,
        "resistance_peak_kN": float(r.max()) / 1e3,
        "lateral_mean_kN": float(lat.mean()) / 1e3,
        "n_samples": int(r.size),
        "n_floes_end": int(s.n_floes),
        "distance_m": dist,
        "wall_s": time.perf_counter() - t0,
    }


# ---------------------------------------------------------------------------- tables
def read_rows(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a ``resistance.csv`` (or ``failures.csv``), typed; [] if it is absent."""
    p = Path(path)
    if not p.exists():
        return []
    with p.open(newline="") as f:
        return [{k: _typed(k, v) for k, v in r.items() if v != ""} for r in csv.DictReader(f)]


def write_rows(path: str | Path, rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> None:
    """Write ``rows`` (sorted by their key) to ``path`` atomically, ``columns`` in order."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    w.writeheader()
    for r in sorted(rows, key=_sort_key):
        w.writerow({k: _fmt(r[k]) for k in columns})
    write_atomic(path, buf.getvalue())


def write_summary(path: str | Path, rows: Sequence[dict[str, Any]]) -> None:
    """Write the per-point :func:`summary` of ``rows`` to ``path`` (CSV, kN)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(SUMMARY_COLUMNS), lineterminator="\n")
    w.writeheader()
    for p in summary(rows):
        w.writerow({k: _fmt(p[k]) for k in SUMMARY_COLUMNS})
    write_atomic(path, buf.getvalue())


def _sort_key(r: dict[str, Any]) -> tuple:
    return tuple(r[k] for k in KEY)


def point_of(r: dict[str, Any]) -> tuple:
    """(hull, mode, V, C, h, D): the point a row belongs to."""
    return (
        r["hull"],
        r["mode"],
        r["speed_m_s"],
        r["concentration"],
        r["thickness_m"],
        r["floe_diameter_m"],
    )


def summary(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per point (hull, mode, V, C, h, D): the seeds' mean resistance and its SE [kN].

    The mean over seeds of the runs' means, its standard error (sd / sqrt(n), 0 for one
    seed), the mean of the runs' sd and the largest peak.
    """
    out = []
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(point_of(r), []).append(r)
    for p in sorted(groups):
        g = groups[p]
        m = np.array([r["resistance_mean_kN"] for r in g])
        se = float(m.std(ddof=1) / math.sqrt(m.size)) if m.size > 1 else 0.0
        out.append(
            {
                "hull": p[0],
                "mode": p[1],
                "speed_m_s": p[2],
                "concentration": p[3],
                "thickness_m": p[4],
                "floe_diameter_m": p[5],
                "seeds": int(m.size),
                "mean_kN": float(m.mean()),
                "se_kN": se,
                "sd_kN": float(np.mean([r["resistance_sd_kN"] for r in g])),
                "peak_kN": float(max(r["resistance_peak_kN"] for r in g)),
            }
        )
    return out


# ---------------------------------------------------------------------------- published fit
def published_resistance(
    speed: Any,
    thickness: Any,
    concentration: Any,
    beam: float,
    form: str = "slender",
    ice_density: float = IceParams().density,
    gravity: float = GRAVITY,
) -> Any:
    """The pack-ice resistance R [N] of PolarRoute's fit (see the module notes).

    Args:
        speed: V [m/s]. thickness: h [m]. concentration: C [-] (arrays broadcast).
        beam: B [m].
        form: ``"slender"`` (k 4.4, b -0.8267, n 2) or ``"blunt"`` (k 16.1, b -1.7937, n 3).
        ice_density: rho_i [kg/m^3] (ours by default).
        gravity: g [m/s^2].
    """
    if form not in PUBLISHED:
        raise ValueError(f"form must be one of {tuple(PUBLISHED)}, got {form!r}")
    k, b, n = PUBLISHED[form]
    v, h, c = (np.asarray(a, dtype=float) for a in (speed, thickness, concentration))
    fr = v / np.sqrt(gravity * c * h)
    return 0.5 * k * fr**b * ice_density * beam * h * v**2 * c**n


def published_exponents(form: str) -> dict[str, float]:
    """The published fit's exponents of V, h and C: 2 + b, 1 - b / 2, n - b / 2."""
    k, b, n = PUBLISHED[form]
    return {"speed": 2.0 + b, "thickness": 1.0 - 0.5 * b, "concentration": n - 0.5 * b}


FACTORS = (("speed", "speed_m_s"), ("thickness", "thickness_m"), ("concentration", "concentration"))


def fit_exponents(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Log-linear least squares log R = a + p_V log V + p_h log h + p_C log C over runs.

    Each run's mean resistance is one observation; a factor that takes one value only is
    left out of the fit (its exponent nan). Runs with a mean <= 0 cannot be logged and are
    dropped (counted).

    Args:
        rows: rows with ``resistance_mean_kN``, ``speed_m_s``, ``thickness_m``,
            ``concentration``.

    Returns:
        {"exponents": {factor: p}, "se": {factor: SE}, "coefficient": exp(a) [kN],
        "n": runs used, "dropped": runs with a mean <= 0, "rms_log": residual RMS}.
    """
    use = [r for r in rows if r["resistance_mean_kN"] > 0.0]
    y = np.log([r["resistance_mean_kN"] for r in use])
    cols, names = [np.ones(len(use))], []
    for name, col in FACTORS:
        x = np.log([r[col] for r in use])
        if x.size and np.ptp(x) > 0.0:
            cols.append(x)
            names.append(name)
    a = np.column_stack(cols)
    nan = {name: math.nan for name, _ in FACTORS}
    res: dict[str, Any] = {
        "exponents": dict(nan),
        "se": dict(nan),
        "coefficient": math.nan,
        "n": len(use),
        "dropped": len(rows) - len(use),
        "rms_log": math.nan,
    }
    if len(use) <= a.shape[1]:
        return res
    beta, *_ = np.linalg.lstsq(a, y, rcond=None)
    resid = y - a @ beta
    dof = len(use) - a.shape[1]
    s2 = float(resid @ resid) / dof
    cov = s2 * np.linalg.inv(a.T @ a)
    for i, name in enumerate(names, start=1):
        res["exponents"][name] = float(beta[i])
        res["se"][name] = float(math.sqrt(cov[i, i]))
    res["coefficient"] = float(math.exp(beta[0]))
    res["rms_log"] = float(math.sqrt(float(resid @ resid) / len(use)))
    return res


# ---------------------------------------------------------------------------- Galilean
def galilean_table(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Towed against fixed at each point both modes ran [kN].

    The means, their difference and whether it lies within 2 combined standard errors
    sqrt(SE_towed^2 + SE_fixed^2).
    """
    pts = {(s["hull"], s["mode"], *point_of(s)[2:]): s for s in summary(rows)}
    out = []
    for (hull, mode, *rest), t in sorted(pts.items()):
        f = pts.get((hull, "fixed", *rest))
        if mode != "towed" or f is None:
            continue
        comb = math.hypot(t["se_kN"], f["se_kN"])
        diff = t["mean_kN"] - f["mean_kN"]
        out.append(
            {
                "hull": hull,
                "speed_m_s": rest[0],
                "concentration": rest[1],
                "thickness_m": rest[2],
                "floe_diameter_m": rest[3],
                "towed_kN": t["mean_kN"],
                "towed_se_kN": t["se_kN"],
                "towed_seeds": t["seeds"],
                "fixed_kN": f["mean_kN"],
                "fixed_se_kN": f["se_kN"],
                "fixed_seeds": f["seeds"],
                "diff_kN": diff,
                "combined_se_kN": comb,
                "within_2se": bool(abs(diff) <= 2.0 * comb),
            }
        )
    return out


# ---------------------------------------------------------------------------- study
def cases_of(
    speeds: Sequence[float],
    concentrations: Sequence[float],
    thicknesses: Sequence[float],
    diameters: Sequence[float],
    hulls: Sequence[str] = HULLS,
    modes: Sequence[str] = ("towed",),
    seeds: int = 3,
    seed: int = 0,
    duration: float = 150.0,
    transient: float = 30.0,
) -> list[ResistanceCase]:
    """The grid of every combination of the factors, per hull, mode and seed."""
    seeds = integer("seeds", seeds, 1)
    seed = integer("seed", seed, 0)
    grid = itertools.product(
        hulls, modes, speeds, concentrations, thicknesses, diameters, range(seed, seed + seeds)
    )
    return [
        ResistanceCase(
            h, m, float(v), float(c), float(t), float(d), s, float(duration), float(transient)
        )
        for h, m, v, c, t, d, s in grid
    ]


def resistance_study(
    cases: Sequence[ResistanceCase],
    out: str | Path,
    *,
    backend: str = "process",
    jobs: int = 1,
    address: str | None = None,
    quiet: bool = False,
) -> dict[str, Any]:
    """Run the cases not yet in ``out/resistance.csv`` (nor ``out/failures.csv``).

    Each finished run is merged into ``resistance.csv`` at once (so an interrupted study
    keeps what ran); a failed run's error goes to ``failures.csv`` as text and the others
    go on; ``summary.csv`` (:func:`summary`: per point the mean over seeds and its SE)
    and ``resistance.png`` (:func:`plot_resistance`) are written at the end.

    Returns:
        {"rows": the table, "failures": the failure rows, "ran": runs done now,
        "skipped": runs found done}.
    """
    from .backends import CaseFailure, map_cases

    for c in {
        (c.hull, c.mode, c.speed, c.concentration, c.thickness, c.floe_diameter): c for c in cases
    }.values():
        c.scenario()  # every point's scenario checks before any run
    out = writable_dir(out)
    csv_path, fail_path = out / "resistance.csv", out / "failures.csv"
    rows = read_rows(csv_path)
    fails = read_rows(fail_path)
    done = {_key_of(r) for r in rows} | {_key_of(r) for r in fails}
    todo = [c for c in cases if c.key() not in done]
    ran = 0
    if todo:
        for i, r in map_cases(
            run_case,
            todo,
            backend=backend,
            workers=jobs,
            address=address,
            desc="resistance",
            quiet=quiet,
            keep_going=True,
        ):
            if isinstance(r, CaseFailure):
                fails.append({**todo[i].row_head(), "error": f"{r.type_name}: {r.message}"})
                write_rows(fail_path, fails, FAILURE_COLUMNS)
                continue
            rows.append(r)
            ran += 1
            write_rows(csv_path, rows, COLUMNS)
    if rows:
        write_summary(out / "summary.csv", rows)
        plot_resistance(out / "resistance.png", rows)
    return {"rows": rows, "failures": fails, "ran": ran, "skipped": len(cases) - len(todo)}


# ---------------------------------------------------------------------------- outputs
def _beam(hull: str) -> float:
    return 25.0 if hull == "paper" else 20.0


def plot_resistance(path: str | Path, rows: Sequence[dict[str, Any]]) -> None:
    """Resistance against speed, one panel per hull, a colour per concentration.

    The towed runs at the most common thickness and floe diameter of each hull: our points
    (mean over seeds, error bars one SE) and the published fit's curves (slender solid,
    blunt dashed) at the same C and h with the hull's beam.
    """
    import matplotlib
    from matplotlib.figure import Figure

    pts = [s for s in summary(rows) if s["mode"] == "towed"]
    hulls = [h for h in HULLS if any(s["hull"] == h for s in pts)]
    fig = Figure(figsize=(5.5 * max(len(hulls), 1), 4.2))
    axes = fig.subplots(1, max(len(hulls), 1), squeeze=False)
    for ax, hull in zip(axes[0], hulls, strict=False):
        mine = [s for s in pts if s["hull"] == hull]
        h = _mode([s["thickness_m"] for s in mine])
        d = _mode([s["floe_diameter_m"] for s in mine])
        mine = [s for s in mine if s["thickness_m"] == h and s["floe_diameter_m"] == d]
        concs = sorted({s["concentration"] for s in mine})
        vmax = max(s["speed_m_s"] for s in mine)
        vv = np.linspace(0.05, 1.05 * vmax, 100)
        colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
        for j, c in enumerate(concs):
            col = colours[j % len(colours)]
            sel = sorted((s for s in mine if s["concentration"] == c), key=lambda s: s["speed_m_s"])
            ax.errorbar(
                [s["speed_m_s"] for s in sel],
                [s["mean_kN"] for s in sel],
                yerr=[s["se_kN"] for s in sel],
                fmt="o",
                color=col,
                capsize=3,
                label=f"DEM, C = {c:g}",
            )
            for form, ls in (("slender", "-"), ("blunt", "--")):
                r = published_resistance(vv, h, c, _beam(hull), form) / 1e3
                ax.plot(vv, r, ls, color=col, lw=1, label=f"PolarRoute {form}" if j == 0 else None)
        name = "paper hull (55 x 25 m)" if hull == "paper" else "ship-shaped hull (100 x 20 m)"
        ax.set_title(f"{name}, h = {h:g} m, D = {d:g} m")
        ax.set_xlabel("towing speed V [m/s]")
        ax.set_ylabel("ice resistance R [kN]")
        ax.set_xlim(0.0, 1.05 * vmax)
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def _mode(values: Sequence[float]) -> float:
    vals, counts = np.unique(np.asarray(values), return_counts=True)
    return float(vals[int(np.argmax(counts))])


def format_tables(rows: Sequence[dict[str, Any]]) -> str:
    """The markdown tables: per point, the fit per hull against the published, Galilean."""
    lines = [
        "| hull | mode | V [m/s] | C | h [m] | D [m] | seeds | R mean [kN] | SE [kN] | "
        "sd [kN] | peak [kN] | slender fit [kN] | blunt fit [kN] |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for s in summary(rows):
        sl, bl = (
            float(
                published_resistance(
                    s["speed_m_s"], s["thickness_m"], s["concentration"], _beam(s["hull"]), f
                )
            )
            / 1e3
            for f in PUBLISHED
        )
        lines.append(
            f"| {s['hull']} | {s['mode']} | {s['speed_m_s']:g} | {s['concentration']:g} | "
            f"{s['thickness_m']:g} | {s['floe_diameter_m']:g} | {s['seeds']} | "
            f"{s['mean_kN']:.1f} | {s['se_kN']:.1f} | {s['sd_kN']:.1f} | {s['peak_kN']:.0f} | "
            f"{sl:.1f} | {bl:.1f} |"
        )
    lines += [
        "",
        "| hull | runs | p_V | p_h | p_C | rms log residual |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for hull in HULLS:
        mine = [r for r in rows if r["hull"] == hull and r["mode"] == "towed"]
        if not mine:
            continue
        d = _mode([r["floe_diameter_m"] for r in mine])
        fit = fit_exponents([r for r in mine if r["floe_diameter_m"] == d])
        e, se = fit["exponents"], fit["se"]
        cells = [f"{e[n]:.2f} ± {se[n]:.2f}" if not math.isnan(e[n]) else "-" for n, _ in FACTORS]
        lines.append(
            f"| {hull} (D = {d:g} m) | {fit['n']} | "
            + " | ".join(cells)
            + f" | {fit['rms_log']:.3f} |"
        )
    for form in PUBLISHED:
        e = published_exponents(form)
        lines.append(
            f"| PolarRoute {form} | - | {e['speed']:.2f} | {e['thickness']:.2f} | "
            f"{e['concentration']:.2f} | - |"
        )
    gal = galilean_table(rows)
    if gal:
        lines += [
            "",
            "| hull | V [m/s] | C | h [m] | D [m] | towed [kN] | fixed [kN] | "
            "difference [kN] | 2 combined SE [kN] | within |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
        ]
        for g in gal:
            lines.append(
                f"| {g['hull']} | {g['speed_m_s']:g} | {g['concentration']:g} | "
                f"{g['thickness_m']:g} | {g['floe_diameter_m']:g} | "
                f"{g['towed_kN']:.1f} ± {g['towed_se_kN']:.1f} ({g['towed_seeds']}) | "
                f"{g['fixed_kN']:.1f} ± {g['fixed_se_kN']:.1f} ({g['fixed_seeds']}) | "
                f"{g['diff_kN']:+.1f} | {2 * g['combined_se_kN']:.1f} | "
                f"{'yes' if g['within_2se'] else 'no'} |"
            )
    return "\n".join(lines)


# ---------------------------------------------------------------------------- CLI
def add_arguments(p: argparse.ArgumentParser) -> None:
    """The study's flags (``python -m sim.study.resistance`` and ``iceship resistance``)."""
    p.add_argument("--speed", type=float, nargs="+", default=[1.0], help="towing speeds V [m/s]")
    p.add_argument("--concentration", type=float, nargs="+", default=[0.6], help="C [-]")
    p.add_argument("--thickness", type=float, nargs="+", default=[0.6], help="h [m]")
    p.add_argument("--floe-diameter", type=float, nargs="+", default=[10.0], help="D [m]")
    p.add_argument("--seeds", type=int, default=3, help="seeds per point (from --seed)")
    p.add_argument("--seed", type=int, default=0, help="the first seed")
    p.add_argument("--duration", type=float, default=150.0, help="simulated time per run [s]")
    p.add_argument(
        "--transient", type=float, default=30.0, help="the start skipped before the statistics [s]"
    )
    p.add_argument("--hull", nargs="+", choices=HULLS, default=list(HULLS))
    p.add_argument(
        "--mode",
        nargs="+",
        choices=MODES,
        default=["towed"],
        help="towed (still ice) and/or fixed (drifting ice: the Galilean check)",
    )
    p.add_argument("--out", help="output directory (resistance.csv, resistance.png)")
    p.add_argument("--backend", choices=("process", "ray"), default="process")
    p.add_argument("--address", default=None, help="a running Ray cluster (--backend ray)")
    p.add_argument("--jobs", type=int, default=1, help="parallel runs")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--table", metavar="CSV", help="print the markdown tables of a resistance.csv")
    p.add_argument("--plot", metavar="CSV", help="draw the figure of a resistance.csv to --out")


def main(args: argparse.Namespace) -> int:
    """Run the study, or print (``--table``) or draw (``--plot``) an earlier one."""
    if args.table:
        print(format_tables(read_rows(args.table)))
        return 0
    if args.plot:
        if not args.out:
            raise ValueError("--plot needs --out FIG.png")
        plot_resistance(args.out, read_rows(args.plot))
        return 0
    if not args.out:
        raise ValueError("--out DIR is required to run the study")
    cases = cases_of(
        args.speed,
        args.concentration,
        args.thickness,
        args.floe_diameter,
        args.hull,
        args.mode,
        args.seeds,
        args.seed,
        args.duration,
        args.transient,
    )
    res = resistance_study(
        cases,
        args.out,
        backend=args.backend,
        jobs=args.jobs,
        address=args.address,
        quiet=args.quiet,
    )
    if not args.quiet:
        print(f"ran {res['ran']}, already done {res['skipped']}, failed {len(res['failures'])}")
        print(format_tables(res["rows"]))
    return 0


if __name__ == "__main__":
    from .module_cli import run_module

    run_module("python -m sim.study.resistance", __doc__, add_arguments, main, "resistance")
