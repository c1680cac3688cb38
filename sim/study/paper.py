"""The reproduction of Ji et al. (2013): the moored-ship reference case and the parameter study.

The physics behind ``iceship reproduce``, ``iceship sweep`` and ``iceship hull``: the case's
scenario from the command-line options, the reference run with its outputs (load record
``ice_force.csv``, ``summary.json``, the Fig. 6 and Fig. 7 pictures, floe states), the golden
load records that the tests compare with, and the Fig. 8 parameter study (``sweep.csv``, one
row a run, merged across runs, and its plot), the hull report (``hull.json``, ``hull.png``).
Core dependencies only (numpy, numba, matplotlib, tqdm); the pictures are drawn by
:mod:`sim.study.plots`; an optional backend for the study's cases (Ray) is imported where used.

Loads are in the world frame (z up, water surface z = 0) [N, N m] as in :mod:`sim.study.loads`.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import math
import os
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import integer, nonneg, positive, real_in
from ..params import DomainParams, Scenario
from ..ship.hull import BOW_FORMS, HullParams, build_hull
from ..step.driver import LoadHistory, Simulation
from .hull_report import hull_report
from .loads import sample_sd
from .outputs import writable_dir
from .plots import plot_force_history, plot_hull, plot_snapshot, plot_sweep

SNAPSHOT_TIMES = (0.0, 60.0, 180.0, 600.0)  # the pictures of Fig. 6 [s]
GOLDEN_DURATIONS = (20.0, 600.0)  # the golden records: a short one for every run, the full one
SWEEP_DEFAULTS = {
    "thickness": [0.4, 0.6, 0.8, 1.0],
    "speed": [0.2, 0.4, 0.6, 0.8],
    "concentration": [0.5, 0.6, 0.7, 0.8],
    "floe_diameter": [5.0, 6.0, 7.0, 8.0],
    "normal_stiffness": [293.5e3, 587e3, 1174e3],
}
# what a sweep table without a column ran with: the columns came after these options, and
# before them every run used the stem bow and the floe-floe friction
LEGACY_SWEEP_SETUP = {"bow_form": "stem", "hull_friction": 0.35}
SWEEP_TEXT_COLUMNS = ("param", "bow_form")
SWEEP_INT_COLUMNS = ("seed", "n_floes", "n_submerged_end")


@dataclasses.dataclass(frozen=True)
class CaseOptions:
    """The hull and domain options of a reproduction case (None: the paper's value).

    Attributes:
        bow_angle_deg: the bow's angle [deg], in (0, 90): the waterline's half-angle of
            entrance for the wedge, the bow plane's inclination from the horizontal for the
            stem (``HullParams.bow_angle``).
        bow_form: ``"wedge"`` or ``"stem"`` (``HullParams.bow_form``).
        domain: (length, width) of the periodic domain [m].
        hull_friction: floe-hull friction coefficient, >= 0 (the paper gives none; the
            default is the floe-floe 0.35).
        ice_inflow: ``DomainParams.ice_inflow`` ("periodic", the paper's, or "fresh").
    """

    bow_angle_deg: float | None = None
    bow_form: str | None = None
    domain: tuple[float, float] | None = None
    hull_friction: float | None = None
    ice_inflow: str | None = None

    def __post_init__(self) -> None:
        if self.bow_form is not None and self.bow_form not in BOW_FORMS:
            raise ValueError(f"bow_form must be one of {BOW_FORMS}, got {self.bow_form!r}")
        if self.bow_angle_deg is not None:
            real_in("bow_angle_deg", self.bow_angle_deg, 0.0, 90.0, lo_open=True, hi_open=True)
        if self.hull_friction is not None:
            nonneg("hull_friction", self.hull_friction)
        if self.domain is not None:
            if len(self.domain) != 2:
                raise ValueError(f"domain must be (length, width) [m], got {self.domain!r}")
            for d in self.domain:
                positive("domain", d)

    def apply(self, sc: Scenario) -> Scenario:
        """The scenario ``sc`` with these options applied (the form before the angle)."""
        if self.hull_friction is not None:
            mu = float(self.hull_friction)
            sc = sc.replace(contact=dataclasses.replace(sc.contact, hull_friction=mu))
        hull = sc.hull
        if self.bow_form is not None:
            hull = dataclasses.replace(hull, bow_form=self.bow_form)
        if self.bow_angle_deg is not None:
            hull = dataclasses.replace(hull, bow_angle=math.radians(self.bow_angle_deg))
        if hull != sc.hull:
            sc = sc.replace(hull=hull)
        if self.domain is not None:
            sc = sc.replace(domain=DomainParams(float(self.domain[0]), float(self.domain[1])))
        if self.ice_inflow is not None:
            sc = sc.replace(domain=dataclasses.replace(sc.domain, ice_inflow=self.ice_inflow))
        return sc


def case_scenario(
    options: CaseOptions | None = None,
    *,
    thickness: float = 0.6,
    speed: float = 0.4,
    concentration: float = 0.7,
    floe_diameter: float = 5.0,
    dt: float = 0.005,
    variant: str = "text",
    normal_stiffness: float | None = None,
) -> Scenario:
    """The paper's reference scenario with one case's values and options.

    Args:
        options: hull and domain options (None: the paper's).
        thickness: ice thickness H [m].
        speed: drift speed along +x [m/s].
        concentration: ice concentration C in (0, 1).
        floe_diameter: floe diameter D [m].
        dt: DEM time step [s].
        variant: ``"text"`` or ``"table"`` (``Scenario.paper_reference``).
        normal_stiffness: floe contact stiffness k_n [N/m] (None: the paper's 587 kN/m).
    """
    sc = Scenario.paper_reference(
        thickness=thickness,
        speed=speed,
        concentration=concentration,
        floe_diameter=floe_diameter,
        dt=dt,
        variant=variant,
    )
    if normal_stiffness is not None:
        k = positive("normal_stiffness", normal_stiffness, numpy_scalars=True)
        sc = sc.replace(contact=dataclasses.replace(sc.contact, normal_stiffness=k))
    return (options or CaseOptions()).apply(sc)


def scenario_record(sc: Scenario) -> dict[str, Any]:
    """The case's scenario as ``summary.json`` records it (SI units, the bow angle in deg)."""
    return {
        "thickness_m": sc.ice.thickness,
        "speed_mps": sc.water.current[0],
        "concentration": sc.ice.concentration,
        "floe_diameter_m": sc.ice.floe_diameter,
        "domain_m": [sc.domain.length, sc.domain.width],
        "variant": sc.variant,
        "bow_angle_deg": math.degrees(sc.hull.bow_angle),
        "bow_form": sc.hull.bow_form,
        "hull_friction": sc.contact.hull_mu,
    }


# --- golden load records ----------------------------------------------------------------


def history_digest(hist: LoadHistory) -> str:
    """SHA-256 of the full-rate load record (t, force, moment as little-endian float64)."""
    h = hashlib.sha256()
    for a in (hist.t, hist.force, hist.moment):
        h.update(np.ascontiguousarray(a, dtype="<f8").tobytes())
    return h.hexdigest()


def golden_record(hist: LoadHistory, dt: float, every: float = 0.1) -> dict[str, Any]:
    """The golden file's content: the history decimated to ``every`` seconds plus a digest.

    Args:
        hist: the load record at the DEM rate.
        dt: its time step [s].
        every: the decimation interval [s].
    """
    k = max(1, int(round(every / dt)))
    sel = slice(k - 1, None, k)
    return {
        "dt_s": dt,
        "decimation_s": every,
        "t_s": hist.t[sel].tolist(),
        "force_N": hist.force[sel].tolist(),
        "moment_N_m": hist.moment[sel].tolist(),
        "sha256_full_rate": history_digest(hist),
        "n_steps": len(hist.t),
    }


def golden_path(duration: float, seed: int, directory: str | Path) -> Path:
    """Where the golden record of a reference run of ``duration`` [s] and ``seed`` lives."""
    return Path(directory) / f"reference_{int(round(duration))}s_seed{seed}.json"


def project_golden_dir(cwd: str | Path | None = None) -> Path:
    """``./tests/golden`` when the current directory is this project's checkout.

    Raises:
        ValueError: the directory holds no ``pyproject.toml`` of the ``iceship`` project
            (an installed package never writes into a ``tests/`` of its own).
    """
    root = Path.cwd() if cwd is None else Path(cwd)
    pp = root / "pyproject.toml"
    text = pp.read_text() if pp.is_file() else ""
    if 'name = "iceship"' not in text:
        raise ValueError(
            f"--write-golden without DIR writes ./tests/golden of this project's checkout, "
            f"but {root} holds no pyproject.toml of the iceship project: give a DIR"
        )
    return root / "tests" / "golden"


def history_until(hist: LoadHistory, t_end: float) -> LoadHistory:
    """The part of a load record up to and including time ``t_end`` [s]."""
    n = int(np.searchsorted(hist.t, t_end + 1e-9, side="right"))
    return LoadHistory(*[getattr(hist, f)[:n] for f in hist._fields])


def write_golden(
    hist: LoadHistory, dt: float, seed: int, directory: str | Path, durations: Iterable[float]
) -> list[Path]:
    """Write the golden records of a reference run, one per duration it covers.

    Args:
        hist: the run's load record at the DEM rate, from t = dt.
        dt: its time step [s].
        seed: the run's seed.
        directory: where to write ``reference_<T>s_seed<seed>.json``.
        durations: the records' durations [s] (each <= the run's).
    """
    paths = []
    for d in durations:
        part = history_until(hist, d)
        rec = golden_record(part, dt)
        rec.update({"duration_s": float(d), "seed": seed})
        path = golden_path(d, seed, directory)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(rec) + "\n")
        paths.append(path)
    return paths


# --- the reference run --------------------------------------------------------------------


def reproduce(
    sc: Scenario,
    out: str | Path,
    *,
    seed: int = 0,
    duration: float = 600.0,
    write_states: float = 0.0,
    golden_dir: str | Path | None = None,
    plots: bool = True,
    progress: bool = True,
) -> dict[str, Any]:
    """Run the moored-ship case and write its outputs into ``out``.

    Writes ``ice_force.csv`` (the load record), ``summary.json`` (statistics, scenario,
    digest), ``force_history.png`` and ``snapshot_<t>s.png`` (``plots``), and floe states
    every ``write_states`` seconds under ``states/``.

    Args:
        sc: the scenario.
        out: output directory.
        seed: the ice field's seed (an integer >= 0).
        duration: simulated time [s], finite and > 0.
        write_states: the interval of the floe-state files [s] (0: none), >= 0.
        golden_dir: write the golden records (20 s and ``duration``) here; the scenario must
            be the paper's reference case (None: no golden records).
        plots: draw the pictures.
        progress: show a progress bar.

    Returns:
        The summary (as written to ``summary.json``).
    """
    from tqdm.auto import tqdm

    from . import report

    seed = integer("seed", seed, 0)
    duration = positive("duration", duration, numpy_scalars=True)
    states_every = nonneg("write_states", write_states, numpy_scalars=True)
    if states_every and duration / states_every > 1e5:
        raise ValueError(
            f"write_states must leave at most 1e5 state files over duration = {duration} s, "
            f"got an interval of {states_every} s"
        )
    golden = None
    if golden_dir is not None:
        if sc != Scenario.paper_reference():
            raise ValueError("--write-golden records the reference case only: drop the overrides")
        golden = [d for d in GOLDEN_DURATIONS if d < duration - 1e-9] + [duration]
        if duration < GOLDEN_DURATIONS[0] - 1e-9:
            raise ValueError(
                f"--write-golden needs a duration >= {GOLDEN_DURATIONS[0]:g} s (it writes the "
                f"{GOLDEN_DURATIONS[0]:g} s record and the run's), got {duration}"
            )
    out = writable_dir(out)
    if golden_dir is not None:
        writable_dir(golden_dir, "--write-golden")
    t_wall = time.perf_counter()
    s = Simulation(sc, seed=seed)
    build_s = time.perf_counter() - t_wall
    snaps = sorted({t for t in SNAPSHOT_TIMES if t <= duration + 1e-9})
    rows = []
    t0 = time.perf_counter()
    if plots and 0.0 in snaps:
        plot_snapshot(out / "snapshot_0s.png", s)
    if states_every:
        report.write_states(out / "states", s)
    # chunk the run at snapshot and state-writing times (the record does not depend on it)
    marks = {t for t in snaps if t > 0.0} | {duration}
    if states_every:
        n = int(math.floor(duration / states_every + 1e-9))
        marks |= {round(k * states_every, 9) for k in range(1, n + 1)}
    bar = tqdm(total=duration, unit="s", desc="reproduce", disable=not progress)
    for m in sorted(marks):
        if m <= s.t + 1e-9:
            continue
        seg = s.run(m - s.t)
        rows.append(seg)
        bar.update(seg.t[-1] - bar.n if len(seg.t) else 0)
        if plots and any(abs(m - t) < 1e-6 for t in snaps):
            plot_snapshot(out / f"snapshot_{int(round(m))}s.png", s)
        if states_every and abs(m / states_every - round(m / states_every)) < 1e-6:
            report.write_states(out / "states", s)
    bar.close()
    wall = time.perf_counter() - t0
    hist = LoadHistory(*[np.concatenate([getattr(r, f) for r in rows]) for f in rows[0]._fields])
    report.write_ice_force_csv(out / "ice_force.csv", hist)
    summ = report.summary(hist, s, wall, seed)
    summ["build_s"] = build_s
    summ["scenario"] = scenario_record(sc)
    summ["sha256_full_rate"] = history_digest(hist)
    report.write_summary_json(out / "summary.json", summ)
    if plots:
        plot_force_history(out / "force_history.png", hist, title="Ice force on the hull")
    if golden is not None:
        summ["golden_records"] = [
            str(p) for p in write_golden(hist, sc.solver.dt, seed, golden_dir, golden)
        ]
    return summ


def format_summary(summ: dict[str, Any]) -> str:
    """The reference run's summary as a short text table [kN]."""
    lines = [
        f"{summ['n_floes']} floes, {summ['duration_s']:.1f} s simulated in "
        f"{summ['wall_s']:.1f} s (real-time factor {summ['realtime_factor']:.1f})",
        f"{'':>4} {'F_max [kN]':>11} {'Fp_max [kN]':>12} {'mean [kN]':>10} {'std [kN]':>9}",
    ]
    for a in "xyz":
        lines.append(
            f"{a:>4} {summ['F_max_kN'][a]:11.1f} {summ['F_window_peak_mean_kN'][a]:12.1f} "
            f"{summ['F_mean_kN'][a]:10.1f} {summ['F_std_kN'][a]:9.1f}"
        )
    lines.append(f"max overlap {summ['max_overlap_m']:.4f} m")
    return "\n".join(lines)


# --- the parameter study (Fig. 8) ---------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class SweepCase:
    """One run of the parameter study: ``param`` at ``value``, one seed.

    Attributes:
        param: the study's parameter, a key of ``SWEEP_DEFAULTS``.
        value: its value [SI: m, m/s, -, m, N/m].
        seed: the ice field's seed.
        duration: simulated time [s].
        dt: DEM time step [s].
        options: hull and domain options.
    """

    param: str
    value: float
    seed: int
    duration: float
    dt: float
    options: CaseOptions = CaseOptions()

    def scenario(self) -> Scenario:
        """The case's scenario."""
        if self.param == "normal_stiffness":
            return case_scenario(self.options, dt=self.dt, normal_stiffness=self.value)
        return case_scenario(self.options, dt=self.dt, **{self.param: self.value})


def sweep_setup(duration: float, dt: float, sc: Scenario) -> dict[str, Any]:
    """The columns that must agree between the rows of one sweep table (see ``append``)."""
    return {
        "duration_s": float(duration),
        "dt_s": float(dt),
        "bow_angle_deg": round(math.degrees(sc.hull.bow_angle), 9),
        "bow_form": sc.hull.bow_form,
        "domain_length_m": float(sc.domain.length),
        "domain_width_m": float(sc.domain.width),
        "hull_friction": float(sc.contact.hull_mu),
    }


def run_sweep_case(case: SweepCase) -> dict[str, Any]:
    """Run one case of the study and return its ``sweep.csv`` row (loads in kN, world frame)."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from .loads import peak_statistics, submerged_floes

    sc = case.scenario()
    t0 = time.perf_counter()
    s = Simulation(sc, seed=case.seed)
    h = s.run(case.duration)
    st = peak_statistics(h.t, h.force)
    sub = submerged_floes(s.positions, s.normals, sc.ice.core_radius, sc.ice.dilation_radius)
    return {
        "param": case.param,
        "value": case.value,
        "seed": case.seed,
        "n_floes": s.n_floes,
        **sweep_setup(case.duration, case.dt, sc),
        "wall_s": time.perf_counter() - t0,
        "F_max_x_kN": st.F_max[0] / 1e3,
        "F_window_peak_mean_x_kN": st.F_window_peak_mean[0] / 1e3,
        "F_mean_x_kN": st.F_mean[0] / 1e3,
        "F_mean_y_kN": st.F_mean[1] / 1e3,
        "F_mean_z_kN": st.F_mean[2] / 1e3,
        "F_max_y_kN": st.F_max[1] / 1e3,
        "F_window_peak_mean_y_kN": st.F_window_peak_mean[1] / 1e3,
        "F_max_z_kN": st.F_max[2] / 1e3,
        "F_window_peak_mean_z_kN": st.F_window_peak_mean[2] / 1e3,
        "max_overlap_m": s.max_overlap,
        "max_floe_overlap_m": s.max_floe_overlap,
        "max_hull_overlap_m": s.max_hull_overlap,
        "n_submerged_end": int(sub.sum()),
    }


def read_sweep(path: str | Path, param: str) -> list[dict[str, Any]]:
    """Rows of an earlier ``sweep.csv`` of the same parameter, typed (see :func:`sweep_cell`).

    A row without a setup column that came later is filled with what it ran with
    (``LEGACY_SWEEP_SETUP``: the stem bow, friction 0.35), never with today's default.

    Raises:
        ValueError: the file is not a sweep table, or holds another parameter's study.
    """
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        need = {"param", "value", "seed"}
        if reader.fieldnames is None or not need <= set(reader.fieldnames):
            raise ValueError(
                f"--append: {path} is not a sweep table (its header lacks "
                f"{sorted(need - set(reader.fieldnames or []))})"
            )
        for row in reader:
            if row["param"] != param:
                raise ValueError(f"--append: {path} holds a {row['param']!r} sweep, not {param!r}")
            # a column added later is blank in older rows: leave it out of those
            try:
                r = {k: sweep_cell(k, v) for k, v in row.items() if v not in ("", None)}
            except ValueError as e:
                raise ValueError(f"--append: {path} line {reader.line_num}: {e}") from None
            for k, v in LEGACY_SWEEP_SETUP.items():
                r.setdefault(k, v)
            rows.append(r)
    return rows


def sweep_cell(key: str, text: str) -> Any:
    """A ``sweep.csv`` cell: str for the text columns, int for counts and seeds, else float."""
    if key in SWEEP_TEXT_COLUMNS:
        return text
    if key in SWEEP_INT_COLUMNS:
        return int(float(text))
    return float(text)


def merge_sweep(old: list[dict], new: list[dict]) -> list[dict]:
    """Earlier rows plus new ones; a new (value, seed) replaces the old; sorted."""
    merged = {(r["value"], r["seed"]): r for r in old}
    merged.update({(r["value"], r["seed"]): r for r in new})
    return [merged[k] for k in sorted(merged)]


def write_sweep_csv(path: str | Path, rows: list[dict]) -> None:
    """Write the sweep table: the columns of all rows in first-seen order, blanks for missing."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    lines = [",".join(keys)] + [",".join(str(r.get(k, "")) for k in keys) for r in rows]
    tmp = Path(path).with_suffix(".csv.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)  # a reader never sees half a table


def sweep(
    param: str,
    out: str | Path,
    *,
    values: list[float] | None = None,
    seeds: int = 1,
    seed: int = 0,
    duration: float = 600.0,
    dt: float = 0.005,
    options: CaseOptions | None = None,
    append: bool = False,
    jobs: int = 1,
    quiet: bool = False,
    backend: str = "process",
    address: str | None = None,
) -> list[dict[str, Any]]:
    """The paper's parameter study (Fig. 8): cases in parallel, merged into ``out/sweep.csv``.

    The table is rewritten as each case finishes (sorted by value and seed), so an
    interrupted study keeps what it ran; the plot ``sweep_<param>.png`` is drawn at the end.

    Args:
        param: the parameter, a key of ``SWEEP_DEFAULTS``.
        out: output directory.
        values: the parameter's values [SI] (None: ``SWEEP_DEFAULTS[param]``).
        seeds: seeds per value, >= 1.
        seed: the first seed, >= 0.
        duration: simulated time per case [s].
        dt: DEM time step [s].
        options: hull and domain options.
        append: merge into an earlier ``sweep.csv`` of the same setup (more seeds or values).
        jobs: worker processes (or local Ray CPUs), >= 1.
        quiet: no progress bar.
        backend: ``"process"`` (a process pool here) or ``"ray"`` (one Ray task of one CPU
            a case: :func:`sim.study.backends.map_cases`); the same table either way.
        address: a running Ray cluster (``backend="ray"``); None: local Ray on 127.0.0.1.

    Returns:
        The table's rows.
    """
    if param not in SWEEP_DEFAULTS:
        raise ValueError(f"param must be one of {sorted(SWEEP_DEFAULTS)}, got {param!r}")
    seeds = integer("seeds", seeds, 1)
    seed = integer("seed", seed, 0)
    jobs = integer("jobs", jobs, 1)
    duration = positive("duration", duration, numpy_scalars=True)
    options = options or CaseOptions()
    vals = [float(v) for v in (values or SWEEP_DEFAULTS[param])]
    cases = [
        SweepCase(param, v, s, duration, dt, options)
        for v in vals
        for s in range(seed, seed + seeds)
    ]
    for c in {c.value: c for c in cases}.values():  # every value's scenario checks
        c.scenario()
    ref = case_scenario(options, dt=dt)
    out = writable_dir(out)
    csv_path = out / "sweep.csv"
    # read (and check) the earlier table before spending time on the new cases
    earlier = read_sweep(csv_path, param) if append and csv_path.exists() else []
    if earlier:
        want = sweep_setup(duration, dt, ref)
        for r in earlier:
            bad = {k: r.get(k) for k in want if r.get(k) != want[k]}
            if bad:
                raise ValueError(
                    f"--append: {csv_path} was run with {bad}, this sweep with "
                    f"{ {k: want[k] for k in bad} }: use another --out"
                )
    new: list[dict] = []
    from .backends import BACKENDS, map_cases

    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if address is not None and backend != "ray":
        raise ValueError("--address needs --backend ray")
    runs = map_cases(
        run_sweep_case,
        cases,
        backend=backend,
        workers=jobs,
        address=address,
        desc="sweep",
        quiet=quiet,
    )
    for _, row in runs:
        new.append(row)
        write_sweep_csv(csv_path, merge_sweep(earlier, new))
    results = merge_sweep(earlier, new)
    plot_sweep(out / f"sweep_{param}.png", param, results)
    return results


def format_sweep(param: str, results: list[dict]) -> str:
    """The study's x loads per value as a text table (mean ± sd over the seeds) [kN]."""
    lines = [f"{param:>16} {'F_max_x mean±sd':>18} {'Fp_max_x mean±sd':>18}"]
    for v in sorted({r["value"] for r in results}):
        rs = [r for r in results if r["value"] == v]
        a = [r["F_max_x_kN"] for r in rs]
        b = [r["F_window_peak_mean_x_kN"] for r in rs]
        lines.append(
            f"{v:16.4g} {np.mean(a):9.1f} ± {sample_sd(a):5.1f} "
            f"{np.mean(b):10.1f} ± {sample_sd(b):5.1f}"
        )
    return "\n".join(lines)


def hull(out: str | Path, options: CaseOptions | None = None) -> dict[str, Any]:
    """Write the hull report (``hull.json``) and its top/side picture for these options."""
    o = options or CaseOptions()
    kw: dict[str, Any] = {}
    if o.bow_form is not None:
        kw["bow_form"] = o.bow_form
    if o.bow_angle_deg is not None:
        kw["bow_angle"] = math.radians(o.bow_angle_deg)
    return main_hull_report(writable_dir(out), HullParams(**kw))


def main_hull_report(out_dir: str | os.PathLike, params: HullParams | None = None) -> dict:
    """Build the hull, write ``hull.png`` and ``hull.json`` to ``out_dir``; return the report.

    Args:
        out_dir: output directory (created).
        params: the design (default: the paper's hull).
    """
    os.makedirs(out_dir, exist_ok=True)
    geo = build_hull(params)
    rep = hull_report(geo)
    png = os.path.join(os.fspath(out_dir), "hull.png")
    plot_hull(geo, png)
    rep["picture"] = png
    with open(os.path.join(os.fspath(out_dir), "hull.json"), "w", encoding="utf-8") as f:
        json.dump(rep, f, indent=2)
    return rep
