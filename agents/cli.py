"""The ``iceship`` command line: reproduce, sweep, hull, evaluate agents, train RL agents."""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

SNAPSHOT_TIMES = (0.0, 60.0, 180.0, 600.0)
GOLDEN_DIR = Path(__file__).resolve().parent.parent / "tests" / "golden"
SWEEP_DEFAULTS = {
    "thickness": [0.4, 0.6, 0.8, 1.0],
    "speed": [0.2, 0.4, 0.6, 0.8],
    "concentration": [0.5, 0.6, 0.7, 0.8],
    "floe_diameter": [5.0, 6.0, 7.0, 8.0],
    "normal_stiffness": [293.5e3, 587e3, 1174e3],
}
# the paper's reference case (section 3), the one point where it gives numbers: the study
# parameter's value there [SI: m, m/s, -, m, N/m] and F_max, F'_max (x) [kN]
PAPER_X_LOADS_KN = (155.1, 87.2)
BOW_FORMS = ("stem", "wedge")  # sim.hull.BOW_FORMS, without importing sim for --help
PAPER_REFERENCE_CASE = {
    "thickness": 0.6,
    "speed": 0.4,
    "concentration": 0.7,
    "floe_diameter": 5.0,
    "normal_stiffness": 587e3,
}


def _with_case_options(
    sc: Any,
    bow_angle_deg: float | None,
    domain: Any,
    hull_friction: float | None = None,
    bow_form: str | None = None,
) -> Any:
    """The scenario with the CLI's hull and domain options applied.

    Args:
        sc: a ``sim.Scenario``.
        bow_angle_deg: the bow's angle [deg], in (0, 90): from the horizontal for the stem
            form, the waterline's half-angle of entrance for the wedge; None: unchanged.
        domain: (length, width) [m] of the periodic domain; None: unchanged.
        hull_friction: floe-hull friction coefficient (>= 0); None: unchanged (the paper
            gives none; the default is the floe-floe 0.35).
        bow_form: ``"stem"`` or ``"wedge"`` (``sim.hull.HullParams.bow_form``); None: unchanged.
    """
    import dataclasses

    import sim
    from sim.checks import nonneg, real_in

    if hull_friction is not None:
        mu = nonneg("--hull-friction", hull_friction, numpy_scalars=True)
        sc = sc.replace(contact=dataclasses.replace(sc.contact, hull_friction=mu))
    if bow_form is not None:
        if bow_form not in BOW_FORMS:
            raise ValueError(f"--bow-form must be one of {BOW_FORMS}, got {bow_form!r}")
        sc = sc.replace(hull=dataclasses.replace(sc.hull, bow_form=bow_form))
    if bow_angle_deg is not None:
        deg = real_in(
            "--bow-angle-deg",
            bow_angle_deg,
            0.0,
            90.0,
            lo_open=True,
            hi_open=True,
            numpy_scalars=True,
        )
        hull = dataclasses.replace(sc.hull, bow_angle=math.radians(deg))
        sc = sc.replace(hull=hull)
    if domain is not None:
        sc = sc.replace(domain=sim.DomainParams(float(domain[0]), float(domain[1])))
    return sc


def _scenario(args: argparse.Namespace) -> Any:
    import sim

    sc = sim.Scenario.paper_reference(
        thickness=args.thickness,
        speed=args.speed,
        concentration=args.concentration,
        floe_diameter=args.floe_diameter,
        dt=args.dt,
        variant=getattr(args, "variant", "text"),
    )
    return _with_case_options(
        sc, args.bow_angle_deg, args.domain, args.hull_friction, args.bow_form
    )


def history_digest(hist) -> str:
    """SHA-256 of the full-rate load record (t, force, moment as little-endian float64)."""
    h = hashlib.sha256()
    for a in (hist.t, hist.force, hist.moment):
        h.update(np.ascontiguousarray(a, dtype="<f8").tobytes())
    return h.hexdigest()


def golden_record(hist, dt: float, every: float = 0.1) -> dict:
    """The golden file's content: the history decimated to ``every`` seconds plus a digest."""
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


def golden_path(duration: float, seed: int) -> Path:
    """Where the golden record of a reference run lives."""
    return GOLDEN_DIR / f"reference_{int(round(duration))}s_seed{seed}.json"


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Run the moored-ship reference case and write its outputs."""
    import sim
    from sim import report

    sc = _scenario(args)
    if args.write_golden and sc != sim.Scenario.paper_reference():
        raise ValueError("--write-golden records the reference case only: drop the overrides")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t_wall = time.perf_counter()
    s = sim.Simulation(sc, seed=args.seed)
    build_s = time.perf_counter() - t_wall
    snaps = sorted({t for t in SNAPSHOT_TIMES if t <= args.duration + 1e-9})
    states_every = args.write_states
    rows = []
    t0 = time.perf_counter()
    plots = not args.no_plots
    if plots and 0.0 in snaps:
        report.plot_snapshot(out / "snapshot_0s.png", s)
    if states_every:
        report.write_states(out / "states", s)
    # chunk the run at snapshot and state-writing times
    marks = set(snaps[1:] if snaps and snaps[0] == 0.0 else snaps)
    if states_every:
        k = 1
        while k * states_every <= args.duration + 1e-9:
            marks.add(round(k * states_every, 9))
            k += 1
    marks.add(args.duration)
    from tqdm.auto import tqdm

    bar = tqdm(total=args.duration, unit="s", desc="reproduce", disable=args.quiet)
    for m in sorted(marks):
        if m <= s.t + 1e-9:
            continue
        seg = s.run(m - s.t)
        rows.append(seg)
        bar.update(seg.t[-1] - bar.n if len(seg.t) else 0)
        if plots and any(abs(m - t) < 1e-6 for t in snaps):
            report.plot_snapshot(out / f"snapshot_{int(round(m))}s.png", s)
        if states_every and abs(m / states_every - round(m / states_every)) < 1e-6:
            report.write_states(out / "states", s)
    bar.close()
    wall = time.perf_counter() - t0
    hist = sim.LoadHistory(
        *[np.concatenate([getattr(r, f) for r in rows]) for f in rows[0]._fields]
    )
    report.write_ice_force_csv(out / "ice_force.csv", hist)
    summ = report.summary(hist, s, wall, args.seed)
    summ["build_s"] = build_s
    summ["scenario"] = {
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
    summ["sha256_full_rate"] = history_digest(hist)
    report.write_summary_json(out / "summary.json", summ)
    if plots:
        report.plot_force_history(out / "force_history.png", hist, title="Ice force on the hull")
    if args.write_golden:
        path = golden_path(args.duration, args.seed)
        path.parent.mkdir(parents=True, exist_ok=True)
        rec = golden_record(hist, sc.solver.dt)
        rec.update({"duration_s": args.duration, "seed": args.seed})
        path.write_text(json.dumps(rec) + "\n")
        print(f"golden record written: {path}")
    if not args.quiet:
        _print_summary(summ)
    return 0


def _print_summary(summ: dict) -> None:
    print(
        f"{summ['n_floes']} floes, {summ['duration_s']:.1f} s simulated in "
        f"{summ['wall_s']:.1f} s (real-time factor {summ['realtime_factor']:.1f})"
    )
    print(f"{'':>4} {'F_max [kN]':>11} {'Fp_max [kN]':>12} {'mean [kN]':>10} {'std [kN]':>9}")
    for a in "xyz":
        print(
            f"{a:>4} {summ['F_max_kN'][a]:11.1f} {summ['F_window_peak_mean_kN'][a]:12.1f} "
            f"{summ['F_mean_kN'][a]:10.1f} {summ['F_std_kN'][a]:9.1f}"
        )
    print(f"max overlap {summ['max_overlap_m']:.4f} m")


def _sweep_case(job: tuple) -> dict:
    """One sweep case in a worker process."""
    param, value, seed, duration, dt, bow_angle_deg, domain, hull_friction, bow_form = job
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    import dataclasses

    import sim
    from sim.loads import peak_statistics, submerged_floes

    kw = {}
    if param in ("thickness", "speed", "concentration", "floe_diameter"):
        kw[param] = value
    sc = _with_case_options(
        sim.Scenario.paper_reference(dt=dt, **kw), bow_angle_deg, domain, hull_friction, bow_form
    )
    if param == "normal_stiffness":
        sc = sc.replace(contact=dataclasses.replace(sc.contact, normal_stiffness=value))
    t0 = time.perf_counter()
    s = sim.Simulation(sc, seed=seed)
    h = s.run(duration)
    st = peak_statistics(h.t, h.force)
    sub = submerged_floes(s.positions, s.normals, sc.ice.core_radius, sc.ice.dilation_radius)
    return {
        "param": param,
        "value": value,
        "seed": seed,
        "n_floes": s.n_floes,
        **_sweep_setup(duration, dt, sc),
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


def _sweep_setup(duration: float, dt: float, sc: Any) -> dict:
    """The columns that must agree between the rows of one sweep table (see ``--append``)."""
    return {
        "duration_s": float(duration),
        "dt_s": float(dt),
        "bow_angle_deg": round(math.degrees(sc.hull.bow_angle), 9),
        "bow_form": sc.hull.bow_form,
        "domain_length_m": float(sc.domain.length),
        "domain_width_m": float(sc.domain.width),
        "hull_friction": float(sc.contact.hull_mu),
    }


def cmd_sweep(args: argparse.Namespace) -> int:
    """The paper's parameter study (Fig. 8): cases in parallel processes."""
    from concurrent.futures import ProcessPoolExecutor

    import sim

    # the case options, checked before anything is written or run
    ref = _with_case_options(
        sim.Scenario.paper_reference(),
        args.bow_angle_deg,
        args.domain,
        args.hull_friction,
        args.bow_form,
    )
    values = args.values or SWEEP_DEFAULTS[args.param]
    jobs = [
        (
            args.param,
            float(v),
            s,
            args.duration,
            args.dt,
            args.bow_angle_deg,
            args.domain,
            args.hull_friction,
            args.bow_form,
        )  # fmt: skip
        for v in values
        for s in range(args.seed, args.seed + args.seeds)
    ]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from tqdm.auto import tqdm

    csv_path = out / "sweep.csv"
    # read (and check) the earlier table before spending time on the new cases
    earlier = _read_sweep(csv_path, args.param) if args.append and csv_path.exists() else []
    if earlier:
        want = _sweep_setup(args.duration, args.dt, ref)
        # tables written before the hull-friction and bow-form options ran with the defaults
        old_default = {
            "hull_friction": sim.Scenario.paper_reference().contact.hull_mu,
            "bow_form": sim.Scenario.paper_reference().hull.bow_form,
        }
        for r in earlier:
            for k, v in old_default.items():  # written as what it ran with
                r.setdefault(k, v)
            bad = {k: r.get(k) for k in want if r.get(k) != want[k]}
            if bad:
                raise ValueError(
                    f"--append: {csv_path} was run with {bad}, this sweep with "
                    f"{ {k: want[k] for k in bad} }: use another --out"
                )
    results = []
    with ProcessPoolExecutor(max_workers=args.jobs) as ex:
        for r in tqdm(ex.map(_sweep_case, jobs), total=len(jobs), desc="sweep", disable=args.quiet):
            results.append(r)
    if earlier:
        results = _merge_sweep(earlier, results)
    keys = list(dict.fromkeys(k for r in results for k in r))  # columns of old and new rows
    lines = [",".join(keys)] + [",".join(str(r.get(k, "")) for k in keys) for r in results]
    csv_path.write_text("\n".join(lines) + "\n")
    _plot_sweep(out / f"sweep_{args.param}.png", args.param, results)
    if not args.quiet:
        print(f"{args.param:>16} {'F_max_x mean±sd':>18} {'Fp_max_x mean±sd':>18}")
        for v in sorted({r["value"] for r in results}):
            rs = [r for r in results if r["value"] == v]
            a = np.array([r["F_max_x_kN"] for r in rs])
            b = np.array([r["F_window_peak_mean_x_kN"] for r in rs])
            sa, sb = _sample_sd(list(a)), _sample_sd(list(b))
            print(f"{v:16.4g} {a.mean():9.1f} ± {sa:5.1f} {b.mean():10.1f} ± {sb:5.1f}")
    return 0


def _read_sweep(path: Path, param: str) -> list[dict]:
    """Rows of an earlier ``sweep.csv`` of the same parameter (cells by :func:`_sweep_cell`)."""
    import csv

    rows = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["param"] != param:
                raise ValueError(f"--append: {path} holds a {row['param']!r} sweep, not {param!r}")
            # a column added later is blank in older rows: leave it out of those
            rows.append({k: _sweep_cell(k, v) for k, v in row.items() if v != ""})
    return rows


def _sweep_cell(key: str, text: str) -> Any:
    """A ``sweep.csv`` cell: str for ``param``, ``bow_form``; int for counts, seeds; else float."""
    if key in ("param", "bow_form"):
        return text
    if key in ("seed", "n_floes", "n_submerged_end"):
        return int(float(text))
    return float(text)


def _merge_sweep(old: list[dict], new: list[dict]) -> list[dict]:
    """Earlier rows plus new ones; a new (value, seed) replaces the old; sorted."""
    merged = {(r["value"], r["seed"]): r for r in old}
    merged.update({(r["value"], r["seed"]): r for r in new})
    return [merged[k] for k in sorted(merged)]


def _sample_sd(x: list[float]) -> float:
    """Sample standard deviation (ddof = 1); 0 for a single value."""
    return float(np.std(x, ddof=1)) if len(x) > 1 else 0.0


def _plot_sweep(path: Path, param: str, results: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vals = sorted({r["value"] for r in results})
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label in (("F_max_x_kN", "F_max"), ("F_window_peak_mean_x_kN", "F'_max")):
        m = [np.mean([r[key] for r in results if r["value"] == v]) for v in vals]
        sd = [_sample_sd([r[key] for r in results if r["value"] == v]) for v in vals]
        ax.errorbar(vals, m, yerr=sd, marker="o", capsize=3, label=label)
    ref = PAPER_REFERENCE_CASE.get(param)
    if ref is not None and abs(results[0].get("bow_angle_deg", 52.0) - 52.0) < 1e-6:
        # the paper's point (its hull friction is not given; either reading of its 52 deg bow)
        ax.plot([ref, ref], PAPER_X_LOADS_KN, "k*", ms=10, label="paper, reference case")
    ax.set_xlabel(param)
    ax.set_ylabel("x ice force [kN]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def cmd_hull(args: argparse.Namespace) -> int:
    """Write the hull report (JSON) and its top/side view picture."""
    from sim.hull import HullParams, main_hull_report

    kw = {} if args.bow_angle_deg is None else {"bow_angle": math.radians(args.bow_angle_deg)}
    main_hull_report(args.out, HullParams(bow_form=args.bow_form, **kw))
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    """Evaluate agents on seeded episodes (the same ice and drift for each agent)."""
    from .evaluate import EvalConfig, evaluate, format_table

    opts: dict[str, float] = {}
    for kv in args.option or []:
        k, _, v = kv.partition("=")
        opts[k] = float(v)
    env_kwargs: dict = {}
    if args.terminate_radius is not None:
        env_kwargs["terminate_radius"] = args.terminate_radius
    if args.domain is not None:
        env_kwargs["domain"] = tuple(args.domain)
    cfg = EvalConfig(
        episodes=args.episodes,
        seed=args.seed,
        max_steps=args.max_steps,
        mooring=args.mooring,
        turning_drift=args.turning_drift,
        options=opts,
        env_kwargs=env_kwargs,
        gif_every=args.gif_every,
    )
    results = []
    for agent in args.agent:
        out = None
        if args.out:
            out = Path(args.out) if len(args.agent) == 1 else Path(args.out) / _agent_dir(agent)
        results.append(evaluate(agent, cfg, out=out, plots=not args.no_plots, quiet=args.quiet))
    table = format_table(results)
    print(table)
    if args.out and len(args.agent) > 1:
        (Path(args.out) / "comparison.md").write_text(table + "\n")
    return 0


def _agent_dir(agent: str) -> str:
    return agent if "/" not in agent and not agent.endswith(".zip") else Path(agent).stem


def cmd_train(args: argparse.Namespace) -> int:
    """Train an agent on PackIceShip-v0: SB3 (agents.train) or RLlib PPO (agents.rllib_train)."""
    from .train import TrainConfig, train

    if args.address is not None and args.backend != "rllib":
        raise ValueError("--address needs --backend rllib")
    hp = json.loads(args.hyperparams) if args.hyperparams else {}
    cfg = TrainConfig(
        algo=args.algo or ("ppo" if args.backend == "rllib" else "sac"),
        timesteps=args.timesteps,
        n_envs=args.n_envs,
        seed=args.seed,
        out=args.out,
        max_episode_steps=args.max_episode_steps,
        mooring=args.mooring,
        hyperparams=hp,
        env_kwargs={"domain": tuple(args.domain)} if args.domain is not None else {},
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        checkpoint_freq=args.checkpoint_freq,
        progress_bar=not args.no_progress_bar,
        verbose=args.verbose,
    )
    if args.backend == "rllib":
        from .rllib_train import train_rllib

        res = train_rllib(cfg, address=args.address)
        print(
            f"trained rllib {cfg.algo} for {res['env_steps']} steps in {res['wall_s']:.0f} s; "
            f"checkpoint {res['checkpoint']}, last episode return mean {res['final_return_mean']}"
        )
        return 0
    res = train(cfg)
    print(
        f"trained {cfg.algo} for {cfg.timesteps} steps in {res['wall_s']:.0f} s; "
        f"model {res['model_path']}, last eval return {res['final_eval']}"
    )
    return 0


def _add_case_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--duration", type=float, default=600.0, help="simulated time [s]")
    p.add_argument("--thickness", type=float, default=0.6, help="ice thickness H [m]")
    p.add_argument("--speed", type=float, default=0.4, help="drift speed along +x [m/s]")
    p.add_argument("--concentration", type=float, default=0.7, help="ice concentration")
    p.add_argument("--floe-diameter", type=float, default=5.0, help="floe diameter D [m]")
    p.add_argument("--dt", type=float, default=0.005, help="DEM time step [s]")
    _add_hull_domain_args(p)


def _add_hull_domain_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--bow-angle-deg",
        type=float,
        default=None,
        help="the bow's angle [deg] (default: the paper's 52): from the horizontal (stem) or "
        "the waterline's half-angle of entrance (wedge)",
    )
    p.add_argument(
        "--bow-form",
        choices=list(BOW_FORMS),
        default=None,
        help="stem (default): the bow a plane inclined at the bow angle, pushing floes under; "
        "wedge: vertical stem, waterline converging at the bow angle in plan (docs/hull.md)",
    )
    p.add_argument(
        "--domain",
        type=float,
        nargs=2,
        metavar=("L", "W"),
        default=None,
        help="periodic domain length and width [m] (default: the paper's 200 x 70)",
    )
    p.add_argument(
        "--hull-friction",
        type=float,
        default=None,
        metavar="MU",
        help="floe-hull friction coefficient (default: the floe-floe 0.35; the paper gives none)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``iceship``."""
    p = argparse.ArgumentParser(prog="iceship", description=__doc__)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("reproduce", help="the paper's moored-ship reference case")
    _add_case_args(r)
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--out", default="runs/reproduce")
    r.add_argument("--variant", choices=["text", "table"], default="text")
    r.add_argument(
        "--write-states",
        type=float,
        default=0.0,
        metavar="EVERY_S",
        help="write floe states (VTK + CSV) every EVERY_S seconds",
    )
    r.add_argument(
        "--write-golden", action="store_true", help="write the golden load record used by the tests"
    )
    r.add_argument("--no-plots", action="store_true")
    r.add_argument("--quiet", action="store_true")
    r.set_defaults(func=cmd_reproduce)
    s = sub.add_parser("sweep", help="the paper's parameter study (Fig. 8)")
    s.add_argument("--param", required=True, choices=list(SWEEP_DEFAULTS))
    s.add_argument("--values", type=float, nargs="+")
    s.add_argument("--duration", type=float, default=600.0)
    s.add_argument("--seeds", type=int, default=1)
    s.add_argument("--seed", type=int, default=0, help="first seed")
    s.add_argument("--jobs", type=int, default=max(1, (os.cpu_count() or 1)))
    s.add_argument("--dt", type=float, default=0.005)
    _add_hull_domain_args(s)
    s.add_argument("--out", default="runs/sweep")
    s.add_argument(
        "--append",
        action="store_true",
        help="merge into OUT/sweep.csv of an earlier run (more seeds or values) and replot all",
    )
    s.add_argument("--quiet", action="store_true")
    s.set_defaults(func=cmd_sweep)
    h = sub.add_parser("hull", help="hull design report and picture")
    h.add_argument("--out", default="runs/hull")
    h.add_argument("--bow-form", choices=list(BOW_FORMS), default="stem", help="see reproduce")
    h.add_argument("--bow-angle-deg", type=float, default=None, help="see reproduce")
    h.set_defaults(func=cmd_hull)
    e = sub.add_parser("evaluate", help="evaluate station-keeping agents on seeded episodes")
    e.add_argument(
        "--agent",
        nargs="+",
        default=["baseline"],
        help="baseline, pid, passive, an SB3 model .zip or an RLlib checkpoint DIR "
        "(several: one after the other)",
    )
    e.add_argument("--episodes", type=int, default=10)
    e.add_argument("--seed", type=int, default=0, help="reset seed of the first episode")
    e.add_argument("--max-steps", type=int, default=180, help="control steps per episode")
    e.add_argument("--mooring", choices=["spread", "turret", "rigid"], default="spread")
    e.add_argument(
        "--turning-drift",
        type=float,
        default=None,
        metavar="RATE",
        help="drift turn rate [rad/s], sign alternating per episode (default: drawn)",
    )
    e.add_argument(
        "--terminate-radius", type=float, default=None, help="[m] (default: the watch circle)"
    )
    e.add_argument(
        "--option", action="append", metavar="KEY=VALUE", help="a reset option (conditions)"
    )
    e.add_argument("--domain", type=float, nargs=2, metavar=("L", "W"), help="domain [m]")
    e.add_argument("--out", default=None, help="directory for metrics.json/.csv and plots")
    e.add_argument("--no-plots", action="store_true")
    e.add_argument(
        "--gif-every", type=int, default=0, metavar="N",
        help="write DIR/episode0.gif of the first episode, a frame every N control steps",
    )  # fmt: skip
    e.add_argument("--quiet", action="store_true")
    e.set_defaults(func=cmd_evaluate)
    t = sub.add_parser("train", help="train an RL agent (SB3 SAC, PPO, TD3; RLlib PPO)")
    t.add_argument(
        "--backend",
        choices=["sb3", "rllib"],
        default="sb3",
        help="sb3 (default): Stable-Baselines3 on this machine; rllib: RLlib PPO on Ray "
        "(pip install -e .[rllib]; docs/scale-out.md)",
    )
    t.add_argument(
        "--address",
        default=None,
        help="--backend rllib: a running Ray cluster HOST:PORT (default: local Ray on 127.0.0.1)",
    )
    t.add_argument(
        "--algo",
        choices=["sac", "ppo", "td3"],
        default=None,
        help="default: sac (sb3), ppo (rllib)",
    )
    t.add_argument("--timesteps", type=int, default=20000)
    t.add_argument("--n-envs", type=int, default=1, help="parallel envs (sb3), env runners (rllib)")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--out", default="runs/train")
    t.add_argument("--max-episode-steps", type=int, default=200)
    t.add_argument("--mooring", choices=["spread", "turret", "rigid"], default="spread")
    t.add_argument("--domain", type=float, nargs=2, metavar=("L", "W"), help="domain [m]")
    t.add_argument("--hyperparams", default=None, help="JSON dict of algo overrides")
    t.add_argument("--eval-freq", type=int, default=2000, help="env steps between evaluations")
    t.add_argument("--eval-episodes", type=int, default=2)
    t.add_argument("--checkpoint-freq", type=int, default=5000)
    t.add_argument("--no-progress-bar", action="store_true")
    t.add_argument("--verbose", type=int, default=0)
    t.set_defaults(func=cmd_train)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``iceship`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ValueError as e:
        print(f"iceship: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
