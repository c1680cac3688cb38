"""Why the lateral load is a third of the paper's: the physical hypotheses, one at a time.

Each hypothesis is the reference case of :mod:`sim.study.paper` (200 m x 70 m, C = 0.7,
H = 0.6 m, D = 5 m, drift 0.4 m/s along +x, dt = 5 ms, the default wedge hull held fixed)
with one change (:data:`HYPOTHESES`). Every run records the hull's per-disk contact forces
(:meth:`sim.step.driver.Simulation.record_disk_forces`), from which the lateral (world y)
resultant of each side of the hull: port (hull frame y' > 0: world y < y_ref with the bow
facing -x), starboard (y' < 0) and the net (the hull's F_y, which includes the centreline
disks). Statistics exactly as ``iceship reproduce`` and the sweeps compute them
(:func:`sim.study.loads.peak_statistics`: F_max the peak of |F| over the full-rate record,
F'_max the mean over the twenty 30 s windows of each window's peak).

Run (one row per hypothesis and seed in ``DIR/lateral.csv``, rewritten as each run ends;
per-disk means in ``DIR/disks/<name>_seed<k>.npz``)::

    python -m sim.study.lateral --out DIR [--seeds 5] [--seed 0] [--duration 600] [--only NAME]
    python -m sim.study.lateral --table DIR/lateral.csv          # the markdown table
    python -m sim.study.lateral --mechanism NAME --seed K --out FIGDIR   # the figures

World frame (z up, water surface z = 0); loads in the CSV in kN.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..params import DomainParams, Scenario
from .loads import AXES, peak_statistics, sample_sd
from .outputs import writable_dir, write_atomic
from .paper import case_scenario

#: the paper's reference loads (Fig. 7, section 3): F_max, F'_max per component [kN]
PAPER_LOADS_KN = {"x": (155.1, 87.2), "y": (138.2, 91.6), "z": (31.7, 19.5)}
#: the lateral series recorded per run: the net (the hull's F_y), port and starboard
SIDES = ("y", "port_y", "stbd_y")
PENDING = "pending"


@dataclasses.dataclass(frozen=True)
class Hypothesis:
    """One physical reading of the paper's text: the reference case with one change.

    Attributes:
        name: the CSV's ``hypothesis`` key.
        text: what changes, for the table.
        build: the scenario from the reference one (None: not runnable here, ``status``).
        status: ``"run"``, or why not (``PENDING``).
    """

    name: str
    text: str
    build: Callable[[Scenario], Scenario] | None
    status: str = "run"


def _drift(deg: float) -> Callable[[Scenario], Scenario]:
    def f(sc: Scenario) -> Scenario:
        v = math.hypot(*sc.water.current)
        a = math.radians(deg)
        cur = (v * math.cos(a), v * math.sin(a))
        return sc.replace(water=dataclasses.replace(sc.water, current=cur))

    return f


def _domain(width: float, walls: bool) -> Callable[[Scenario], Scenario]:
    def f(sc: Scenario) -> Scenario:
        return sc.replace(domain=DomainParams(sc.domain.length, width, lateral_walls=walls))

    return f


def _moored(kind: str) -> Callable[[Scenario], Scenario]:
    def f(sc: Scenario) -> Scenario:
        from ..ship.mooring import MooringParams
        from ..ship.vessel import VesselParams

        return sc.replace(vessel=VesselParams(mooring=MooringParams(kind=kind)))

    return f


def _friction(hull: float | None, floe: float | None) -> Callable[[Scenario], Scenario]:
    def f(sc: Scenario) -> Scenario:
        c = sc.contact
        # the hull's friction defaults to the floes': pin it when only the floes' changes
        c = dataclasses.replace(
            c,
            hull_friction=c.hull_mu if hull is None else hull,
            friction=c.friction if floe is None else floe,
        )
        return sc.replace(contact=c)

    return f


def _fine_hull(n_disks: int) -> Callable[[Scenario], Scenario]:
    def f(sc: Scenario) -> Scenario:
        return sc.replace(hull=dataclasses.replace(sc.hull, n_disks=n_disks))

    return f


HYPOTHESES: dict[str, Hypothesis] = {
    h.name: h
    for h in (
        Hypothesis("reference", "reference case (periodic 200 m x 70 m, hull fixed)", lambda s: s),
        Hypothesis("drift_5deg", "drift 5 deg off the ship's axis", _drift(5.0)),
        Hypothesis("drift_10deg", "drift 10 deg off the ship's axis", _drift(10.0)),
        Hypothesis("walls_70m", "lateral walls, channel 70 m", _domain(70.0, True)),
        Hypothesis("walls_100m", "lateral walls, channel 100 m", _domain(100.0, True)),
        Hypothesis("walls_150m", "lateral walls, channel 150 m", _domain(150.0, True)),
        Hypothesis("periodic_100m", "periodic, 100 m wide", _domain(100.0, False)),
        Hypothesis("periodic_150m", "periodic, 150 m wide", _domain(150.0, False)),
        Hypothesis("moored_spread", "ship moored, spread (4 lines)", _moored("spread")),
        Hypothesis("moored_turret", "ship moored, turret (free yaw)", _moored("turret")),
        Hypothesis("hull_mu_0.1", "floe-hull friction 0.1", _friction(0.1, None)),
        Hypothesis("hull_mu_0.5", "floe-hull friction 0.5", _friction(0.5, None)),
        Hypothesis("floe_mu_0.2", "floe-floe friction 0.2 (hull 0.35)", _friction(None, 0.2)),
        Hypothesis("floe_mu_0.5", "floe-floe friction 0.5 (hull 0.35)", _friction(None, 0.5)),
        Hypothesis("fine_hull", "finer hull: 203 disks, same R, r and outline", _fine_hull(203)),
        Hypothesis("fresh_inflow", 'fresh inflow (ice_inflow="fresh")', None, status=PENDING),
    )
}


def hypothesis_scenario(name: str, dt: float = 0.005) -> Scenario:
    """The reference scenario with hypothesis ``name``'s change.

    Raises:
        ValueError: an unknown name, or one that cannot run here (pending).
    """
    if name not in HYPOTHESES:
        raise ValueError(f"hypothesis must be one of {sorted(HYPOTHESES)}, got {name!r}")
    h = HYPOTHESES[name]
    if h.build is None:
        raise ValueError(f"hypothesis {name!r} cannot run here ({h.status})")
    return h.build(case_scenario(dt=dt))


def hull_sides(body_centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Masks of the port (y' > 0) and starboard (y' < 0) hull disks.

    Args:
        body_centres: (m, 3) disk centres in the hull frame [m] (x' forward, y' to port).

    Returns:
        (port (m,) bool, starboard (m,) bool); centreline disks are in neither.
    """
    y = np.asarray(body_centres, dtype=float)[:, 1]
    return y > 1e-9, y < -1e-9


@dataclasses.dataclass
class LateralRecord:
    """A run's load record with the per-side lateral series and the per-disk means.

    Attributes:
        t: (k,) times [s]. force: (k, 3) hull ice force [N], world frame.
        sides: (k, 3) world-y force of the net, port and starboard disks [N] (:data:`SIDES`).
        disk_mean: (m, 3) per-disk mean ice force [N]; disk_abs_mean: (m, 3) of |F|.
        body_centres: (m, 3) the disks in the hull frame [m].
    """

    t: np.ndarray
    force: np.ndarray
    sides: np.ndarray
    disk_mean: np.ndarray
    disk_abs_mean: np.ndarray
    body_centres: np.ndarray


def run_lateral(sim: Any, duration: float) -> LateralRecord:
    """Run ``sim`` for ``duration`` [s] recording the per-disk forces and the sides.

    Args:
        sim: a :class:`sim.step.driver.Simulation` with a hull.
        duration: simulated time [s] (rounded to whole steps).
    """
    n = int(round(duration / sim.dt))
    sim.record_disk_forces(True, steps=n)
    hist = sim.run(duration)
    side, dsum, dabs, rec = sim.disk_record()
    sides = np.column_stack((hist.force[:, 1], rec))
    body = np.asarray(sim.hull_geometry.centres, dtype=float)
    k = max(len(hist.t), 1)
    return LateralRecord(hist.t, hist.force, sides, dsum / k, dabs / k, body)


def run_case(name: str, seed: int, duration: float, dt: float = 0.005) -> tuple[dict, Any]:
    """Run hypothesis ``name`` with ``seed``; its CSV row (kN) and its record.

    Returns:
        (row, :class:`LateralRecord`).
    """
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from ..step.driver import Simulation

    sc = hypothesis_scenario(name, dt)
    t0 = time.perf_counter()
    s = Simulation(sc, seed=seed)
    rec = run_lateral(s, duration)
    wall = time.perf_counter() - t0
    row: dict[str, Any] = {
        "hypothesis": name,
        "seed": seed,
        "n_floes": s.n_floes,
        "duration_s": duration,
        "dt_s": dt,
        "wall_s": round(wall, 2),
    }
    st = peak_statistics(rec.t, rec.force)
    for k, a in enumerate(AXES):
        row[f"F_max_{a}_kN"] = st.F_max[k] / 1e3
        row[f"F_window_peak_mean_{a}_kN"] = st.F_window_peak_mean[k] / 1e3
        row[f"F_mean_{a}_kN"] = st.F_mean[k] / 1e3
    ss = peak_statistics(rec.t, rec.sides)
    for k, a in enumerate(SIDES[1:], start=1):
        row[f"F_max_{a}_kN"] = ss.F_max[k] / 1e3
        row[f"F_window_peak_mean_{a}_kN"] = ss.F_window_peak_mean[k] / 1e3
        row[f"F_mean_{a}_kN"] = ss.F_mean[k] / 1e3
    row["max_floe_overlap_m"] = s.max_floe_overlap
    row["max_hull_overlap_m"] = s.max_hull_overlap
    return row, rec


def read_rows(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a ``lateral.csv`` (numbers as float, ``hypothesis`` as text)."""

    def cell(k: str, v: str) -> Any:
        if k == "hypothesis":
            return v
        return int(float(v)) if k in ("seed", "n_floes") else float(v)

    with open(path, newline="") as f:
        return [{k: cell(k, v) for k, v in r.items() if v != ""} for r in csv.DictReader(f)]


def write_rows(path: str | Path, rows: list[dict[str, Any]]) -> None:
    """Write ``lateral.csv`` atomically, sorted by (hypothesis order, seed)."""
    order = {n: i for i, n in enumerate(HYPOTHESES)}
    rows = sorted(rows, key=lambda r: (order.get(r["hypothesis"], 99), r["seed"]))
    keys = list(dict.fromkeys(k for r in rows for k in r))
    lines = [",".join(keys)] + [",".join(str(r.get(k, "")) for k in keys) for r in rows]
    write_atomic(path, "\n".join(lines) + "\n")


def study(
    out: str | Path,
    names: list[str] | None = None,
    seeds: int = 5,
    seed: int = 0,
    duration: float = 600.0,
    dt: float = 0.005,
    quiet: bool = False,
) -> list[dict[str, Any]]:
    """Run the hypotheses (one process, one run at a time) into ``out/lateral.csv``.

    Rows of an earlier ``lateral.csv`` in ``out`` with the same duration and dt are kept
    and a (hypothesis, seed) already there is not run again, so an interrupted study
    resumes.
    """
    out = writable_dir(out)
    path = out / "lateral.csv"
    rows = read_rows(path) if path.exists() else []
    rows = [r for r in rows if r.get("duration_s") == duration and r.get("dt_s") == dt]
    done = {(r["hypothesis"], int(r["seed"])) for r in rows}
    names = list(HYPOTHESES) if not names else names
    for name in names:
        if HYPOTHESES[name].build is None:
            continue
        hypothesis_scenario(name, dt)  # checks before any run
    (out / "disks").mkdir(exist_ok=True)
    for name in names:
        if HYPOTHESES[name].build is None:
            continue
        for k in range(seed, seed + seeds):
            if (name, k) in done:
                continue
            row, rec = run_case(name, k, duration, dt)
            np.savez(
                out / "disks" / f"{name}_seed{k}.npz",
                body_centres=rec.body_centres,
                disk_mean=rec.disk_mean,
                disk_abs_mean=rec.disk_abs_mean,
            )
            rows.append(row)
            write_rows(path, rows)
            if not quiet:
                print(
                    f"{name} seed {k}: F_max x/y/z {row['F_max_x_kN']:.1f} / "
                    f"{row['F_max_y_kN']:.1f} / {row['F_max_z_kN']:.1f} kN, "
                    f"{row['wall_s']:.0f} s",
                    flush=True,
                )
    return rows


# --- the table ------------------------------------------------------------------------------


def _mean_se(v: list[float]) -> str:
    if not v:
        return "–"
    se = sample_sd(v) / math.sqrt(len(v)) if len(v) > 1 else 0.0
    return f"{np.mean(v):.1f} ± {se:.1f}"


def table(rows: list[dict[str, Any]]) -> str:
    """The markdown table of every hypothesis: mean ± standard error over seeds [kN].

    Columns F_max, F'_max and the mean of x, y, z, the per-side y peaks, the seeds; the
    paper's values in the first row; a hypothesis without rows is marked with its status.
    """
    head = [
        "hypothesis", "seeds",
        "F_max,x", "F'_max,x", "mean x",
        "F_max,y", "F'_max,y", "mean y",
        "F_max,z", "F'_max,z", "mean z",
        "F_max,y port", "F'_max,y port", "F_max,y stbd", "F'_max,y stbd",
    ]  # fmt: skip
    p = PAPER_LOADS_KN
    lines = [
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
        f"| paper (Fig. 7) | – | {p['x'][0]} | {p['x'][1]} | > 0 | {p['y'][0]} | {p['y'][1]} "
        f"| ~0 | {p['z'][0]} | {p['z'][1]} | ~0 | – | – | – | – |",
    ]
    for name, h in HYPOTHESES.items():
        rs = [r for r in rows if r["hypothesis"] == name]
        if not rs:
            status = h.status if h.status != "run" else "not run"
            lines.append(f"| {h.text} | {status} |" + " |" * (len(head) - 2))
            continue
        cells = [h.text, str(len(rs))]
        for a in AXES:
            for key in ("F_max", "F_window_peak_mean", "F_mean"):
                cells.append(_mean_se([r[f"{key}_{a}_kN"] for r in rs]))
        for a in ("port_y", "stbd_y"):
            for key in ("F_max", "F_window_peak_mean"):
                cells.append(_mean_se([r[f"{key}_{a}_kN"] for r in rs if f"{key}_{a}_kN" in r]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# --- the mechanism --------------------------------------------------------------------------


def largest_peaks(t: np.ndarray, f: np.ndarray, n: int = 3, apart: float = 5.0) -> list[int]:
    """Indices of the ``n`` largest peaks of |f|, at least ``apart`` [s] from each other."""
    a = np.abs(np.asarray(f, dtype=float))
    picked: list[int] = []
    for k in np.argsort(a)[::-1]:
        if all(abs(t[k] - t[j]) >= apart for j in picked):
            picked.append(int(k))
            if len(picked) == n:
                break
    return picked


def plot_disk_loads(path: str | Path, rec: LateralRecord, title: str = "") -> None:
    """Per-disk lateral load along the hull: mean F_y and mean |F_y| per disk against x'."""
    from matplotlib.figure import Figure

    port, stbd = hull_sides(rec.body_centres)
    x = rec.body_centres[:, 0]
    fig = Figure(figsize=(9, 6))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for mask, lab, c in ((port, "port (y' > 0)", "tab:red"), (stbd, "starboard", "tab:green")):
        ax1.scatter(x[mask], rec.disk_mean[mask, 1] / 1e3, s=12, color=c, label=lab)
        ax2.scatter(x[mask], rec.disk_abs_mean[mask, 1] / 1e3, s=12, color=c, label=lab)
    rest = ~(port | stbd)
    if rest.any():
        ax1.scatter(x[rest], rec.disk_mean[rest, 1] / 1e3, s=12, color="k", label="centreline")
        ax2.scatter(x[rest], rec.disk_abs_mean[rest, 1] / 1e3, s=12, color="k")
    ax1.set_ylabel("mean F_y per disk [kN]")
    ax2.set_ylabel("mean |F_y| per disk [kN]")
    ax2.set_xlabel("x' along the hull (bow at +x') [m]")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
    ax1.legend(fontsize=8)
    if title:
        ax1.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_peak_snapshots(
    path: str | Path, panels: list[tuple[float, float, np.ndarray, np.ndarray, np.ndarray]]
) -> None:
    """Floes near the hull at the lateral peaks: one plan panel per peak.

    Args:
        panels: per peak (t [s], F_y [N], floe centres (n, 3) [m], hull waterline (k, 2) [m],
            floe outer radii (n,) [m]).
    """
    from matplotlib.collections import PatchCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    fig = Figure(figsize=(9, 3.2 * len(panels)))
    axs = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    for ax, (t, fy, pos, wl, rad) in zip(axs, panels, strict=True):
        cx, cy = wl[:, 0].mean(), wl[:, 1].mean()
        near = (np.abs(pos[:, 0] - cx) < 50.0) & (np.abs(pos[:, 1] - cy) < 30.0)
        coll = PatchCollection(
            [Circle((p[0], p[1]), r) for p, r in zip(pos[near], rad[near], strict=True)],
            cmap="coolwarm", edgecolor="k", linewidth=0.3,
        )  # fmt: skip
        coll.set_array(pos[near, 2])
        coll.set_clim(-1.0, 1.0)
        ax.add_collection(coll)
        ax.fill(wl[:, 0], wl[:, 1], color="0.4", zorder=3)
        ax.set_xlim(cx - 50.0, cx + 50.0)
        ax.set_ylim(cy - 30.0, cy + 30.0)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:.2f} s, F_y = {fy / 1e3:.1f} kN", fontsize=9)
        ax.set_ylabel("y [m]")
    axs[-1].set_xlabel("x [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def mechanism(name: str, seed: int, duration: float, out: str | Path, dt: float = 0.005) -> dict:
    """The per-disk figure and the snapshots at the three largest lateral peaks of a run.

    Runs the case once for its record and again (deterministically, the same steps) to
    each peak's step for the floe positions there. Writes ``lateral_disks_<name>.png`` and
    ``lateral_peaks_<name>.png`` into ``out``.

    Returns:
        {"peaks": [(t [s], F_y [kN], port [kN], starboard [kN], x' of the peak's lateral
        load centre [m], sum_h x'_h |F_y,h| / sum_h |F_y,h|), ...], "figures": [...],
        "row": the run's CSV row}.
    """
    from ..step.driver import Simulation

    out = writable_dir(out)
    row, rec = run_case(name, seed, duration, dt)
    f1 = out / f"lateral_disks_{name}.png"
    plot_disk_loads(f1, rec, title=f"{HYPOTHESES[name].text}, seed {seed}, {duration:g} s")
    peaks = sorted(largest_peaks(rec.t, rec.sides[:, 0]))
    s = Simulation(hypothesis_scenario(name, dt), seed=seed)
    s.record_disk_forces(True)
    panels = []
    centres = []
    for k in peaks:
        s.run(rec.t[k] - s.t)
        assert s.hull_force[1] == rec.force[k, 1]  # the same run, bitwise
        fy = np.abs(s.hull_disk_forces[:, 1])
        centres.append(float((rec.body_centres[:, 0] * fy).sum() / max(fy.sum(), 1e-300)))
        panels.append(
            (rec.t[k], rec.force[k, 1], s.positions, s.hull_waterline_world(),
             0.5 * s.floe_diameters)
        )  # fmt: skip
    f2 = out / f"lateral_peaks_{name}.png"
    plot_peak_snapshots(f2, panels)
    info = [
        (float(rec.t[k]), rec.sides[k, 0] / 1e3, rec.sides[k, 1] / 1e3, rec.sides[k, 2] / 1e3, c)
        for k, c in zip(peaks, centres, strict=True)
    ]
    ay = rec.disk_abs_mean[:, 1]
    return {
        "peaks": info,
        "figures": [str(f1), str(f2)],
        "row": row,
        "disk_abs_mean_y": ay / 1e3,
        "mean_centre_x": float((rec.body_centres[:, 0] * ay).sum() / max(ay.sum(), 1e-300)),
    }


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(prog="python -m sim.study.lateral", description=__doc__)
    ap.add_argument("--out", help="output directory")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0, help="the first seed (or the mechanism's)")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--dt", type=float, default=0.005)
    ap.add_argument("--only", action="append", choices=sorted(HYPOTHESES), help="repeatable")
    ap.add_argument("--table", metavar="CSV", help="print the markdown table of a lateral.csv")
    ap.add_argument("--mechanism", metavar="NAME", choices=sorted(HYPOTHESES))
    a = ap.parse_args(argv)
    if a.table:
        print(table(read_rows(a.table)))
        return 0
    if not a.out:
        ap.error("--out is required")
    if a.mechanism:
        info = mechanism(a.mechanism, a.seed, a.duration, a.out, a.dt)
        for p in info["peaks"]:
            print(
                "peak t = {:.2f} s: F_y {:.1f}, port {:.1f}, starboard {:.1f} kN, "
                "lateral load centre x' = {:.1f} m".format(*p)
            )
        print(f"mean |F_y| lateral load centre x' = {info['mean_centre_x']:.1f} m")
        return 0
    study(a.out, a.only, a.seeds, a.seed, a.duration, a.dt)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
