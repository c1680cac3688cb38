"""The ``iceship`` command line: reproduce, sweep, hull, evaluate agents, train RL agents.

This module only parses and dispatches: the paper's reproduction is :mod:`sim.study.paper`, the
agents' evaluation and training are :mod:`agents.evaluate` and :mod:`agents.train`. Every
flag's value is checked here, before any work: a bad value exits with status 2 and a message
that names the flag and its valid range.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

# sim.ship.hull.BOW_FORMS and sim.study.paper.SWEEP_DEFAULTS' keys, written out so that
# --help does not
# import (and compile) the DEM; tests/agents/test_cli.py checks that they agree
BOW_FORMS = ("wedge", "stem")
SWEEP_PARAMS = ("thickness", "speed", "concentration", "floe_diameter", "normal_stiffness")
MOORINGS = ("spread", "turret", "rigid", "dp")
PRESETS = ("calm", "moderate", "severe")  # iceship_env.presets.PRESETS, checked by a test
RESIDUAL_BASES = ("baseline-pid-ff", "pid")  # agents.residual.RESIDUAL_BASES, checked by a test
# agents.residual.RESIDUAL_BASES_BY_ENV, checked by a test; --residual takes their union
RESIDUAL_BASES_BY_ENV = {
    "PackIceShip-v0": RESIDUAL_BASES,
    "PackIceTransit-v0": ("course-keeper",),
    "PackIceNavigation-v0": ("straight", "planner", "straight-setpoint", "straight-speed"),
}
ENV_IDS = (
    "PackIceShip-v0",
    "PackIceTransit-v0",
    "PackIceNavigation-v0",
)  # agents.tasks.ENV_IDS, checked by a test
EPISODE_BACKENDS = ("process", "ray")  # agents.episode_backends.EPISODE_BACKENDS, likewise
RESISTANCE_HULLS = ("paper", "ship")  # sim.study.resistance.HULLS, checked by a test
RESISTANCE_MODES = ("towed", "fixed")  # sim.study.resistance.MODES, checked by a test
MANOEUVRE_KINDS = ("turning", "zigzag")  # sim.study.manoeuvre_ice.KINDS, checked by a test


def real(
    lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False, hi_open: bool = False
) -> Callable[[str], float]:
    """An argparse type: a finite number in a range (the message gives the range)."""
    if math.isinf(hi):
        rng = f" {'>' if lo_open else '>='} {lo:g}" if math.isfinite(lo) else ""
    else:
        rng = f" in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        ok = math.isfinite(v) and (v > lo if lo_open else v >= lo)
        if not (ok and (v < hi if hi_open else v <= hi)):
            raise argparse.ArgumentTypeError(f"must be a finite number{rng}, got {text!r}")
        return v

    return parse


def count(minimum: int, maximum: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer >= ``minimum`` (and <= ``maximum``, if given)."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            v = minimum - 1
        if v < minimum or (maximum is not None and v > maximum):
            rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
            raise argparse.ArgumentTypeError(f"must be an integer {rng}, got {text!r}")
        return v

    return parse


def reset_option(text: str) -> tuple[str, float]:
    """An argparse type: ``KEY=VALUE`` with a finite number VALUE (a reset option)."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"must be KEY=VALUE, got {text!r}")
    try:
        v = float(value)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(
            f"{key}: the value must be a finite number, got {value!r} (KEY=VALUE)"
        )
    return key, v


def reference_line(text: str) -> tuple[str, float]:
    """An argparse type: ``LABEL=VALUE`` with a finite number VALUE (a reference line)."""
    return reset_option(text)


def json_dict(text: str) -> dict[str, Any]:
    """An argparse type: a JSON object."""
    try:
        d = json.loads(text)
    except json.JSONDecodeError as e:
        raise argparse.ArgumentTypeError(f"must be a JSON object: {e}") from None
    if not isinstance(d, dict):
        raise argparse.ArgumentTypeError(f"must be a JSON object, got {text!r}")
    return d


POSITIVE = real(0.0, lo_open=True)
NONNEG = real(0.0)
SEED = count(0)


def case_options(args: argparse.Namespace) -> Any:
    """The hull and domain options of the case flags (a :class:`sim.study.paper.CaseOptions`)."""
    from sim.study.paper import CaseOptions

    return CaseOptions(
        bow_angle_deg=args.bow_angle_deg,
        bow_form=args.bow_form,
        domain=None if args.domain is None else tuple(args.domain),
        hull_friction=args.hull_friction,
    )


def case_scenario(args: argparse.Namespace) -> Any:
    """The scenario of the reproduce flags (:func:`sim.study.paper.case_scenario`)."""
    from sim.study import paper

    return paper.case_scenario(
        case_options(args),
        thickness=args.thickness,
        speed=args.speed,
        concentration=args.concentration,
        floe_diameter=args.floe_diameter,
        dt=args.dt,
        variant=args.variant,
    )


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Run the moored-ship reference case and write its outputs (``sim.study.paper.reproduce``)."""
    from sim.study import paper

    sc = case_scenario(args)
    golden = None
    if args.write_golden is not None:
        golden = Path(args.write_golden) if args.write_golden else paper.project_golden_dir()
    summ = paper.reproduce(
        sc,
        args.out,
        seed=args.seed,
        duration=args.duration,
        write_states=args.write_states,
        golden_dir=golden,
        plots=not args.no_plots,
        progress=not args.quiet,
    )
    for p in summ.get("golden_records", []):
        print(f"golden record written: {p}")
    if not args.quiet:
        print(paper.format_summary(summ))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """The paper's parameter study, Fig. 8 (:func:`sim.study.paper.sweep`)."""
    from sim.study import paper

    results = paper.sweep(
        args.param,
        args.out,
        values=args.values,
        seeds=args.seeds,
        seed=args.seed,
        duration=args.duration,
        dt=args.dt,
        options=case_options(args),
        append=args.append,
        jobs=args.jobs,
        quiet=args.quiet,
        backend=args.backend,
        address=args.address,
    )
    if not args.quiet:
        print(paper.format_sweep(args.param, results))
    return 0


def cmd_hull(args: argparse.Namespace) -> int:
    """Write the hull report (JSON) and its top/side view picture (:func:`sim.study.paper.hull`)."""
    from sim.study import paper

    opts = paper.CaseOptions(bow_angle_deg=args.bow_angle_deg, bow_form=args.bow_form)
    paper.hull(args.out, opts)
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    """Evaluate agents on seeded episodes (the same ice and drift for each agent)."""
    from sim.study.outputs import writable_dir

    from .episode_log import EpisodeLog, agent_dirs, resume_args, start_run
    from .evaluate import EvalConfig, evaluate, format_table
    from .tasks import task

    check_address(args)
    if args.resume is not None:
        resume_args(args, parser_defaults("evaluate"), "evaluate")
    refuse_idle_flags(args, {"gif_every": "--out", "no_plots": "--out"}, needs="out")
    tk = task(args.env)
    agents = args.agent or [tk.default_agent]
    if args.out:  # before any episode is run
        writable_dir(args.out)
        start_run(
            args.out, "evaluate", run_flags(args, EVALUATE_RUN_FLAGS), args.resume is not None
        )
    env_kwargs: dict = {}
    if args.terminate_radius is not None:
        if not tk.takes_mooring:
            raise ValueError(f"--terminate-radius applies to PackIceShip-v0, not {args.env}")
        env_kwargs["terminate_radius"] = args.terminate_radius
    if args.domain is not None:
        env_kwargs["domain"] = tuple(args.domain)
    if args.preset is not None:
        env_kwargs["preset"] = args.preset
    cfg = EvalConfig(
        episodes=args.episodes,
        seed=args.seed,
        max_steps=args.max_steps,
        mooring=args.mooring,
        turning_drift=args.turning_drift,
        options=dict(args.option or []),
        env_kwargs=env_kwargs,
        gif_every=args.gif_every,
        env_id=args.env,
    )
    results = []
    for agent, name in zip(agents, agent_dirs(agents), strict=True):
        out = log = None
        if args.out:
            out = Path(args.out) if len(agents) == 1 else Path(args.out) / name
            log = EpisodeLog(out / "episodes.jsonl")
        results.append(
            evaluate(
                agent,
                cfg,
                out=out,
                plots=not args.no_plots,
                quiet=args.quiet,
                log=log,
                backend=args.backend,
                jobs=args.jobs,
                address=args.address,
            )
        )
    table = format_table(results, tk.table_keys) if tk.table_keys else format_table(results)
    print(table)
    if args.out and len(agents) > 1:
        from sim.study.outputs import write_atomic

        write_atomic(Path(args.out) / "comparison.md", table + "\n")
    return 0


def check_address(args: argparse.Namespace) -> None:
    """``--address`` goes with ``--backend ray`` only (a ValueError before any work)."""
    if args.address is not None and args.backend != "ray":
        raise ValueError("--address needs --backend ray")


def cmd_benchmark(args: argparse.Namespace) -> int:
    """The fixed evaluation protocol (:func:`agents.benchmark.benchmark`)."""
    from sim.study.outputs import writable_dir

    from .benchmark import benchmark, format_markdown
    from .episode_log import resume_args, start_run
    from .tasks import task

    check_address(args)
    if args.resume is not None:
        resume_args(args, parser_defaults("benchmark"), "benchmark")
    writable_dir(args.out)
    start_run(args.out, "benchmark", run_flags(args, BENCHMARK_RUN_FLAGS), args.resume is not None)
    tk = task(args.env)
    presets = list(PRESETS) if args.preset == "all" else [args.preset]
    moorings = [m for m in MOORINGS if m != "rigid"] if args.mooring == "all" else [args.mooring]
    if not tk.takes_mooring:
        moorings = ["none"]  # a free ship: the table's one "mooring"
    table = benchmark(
        args.agent or [tk.default_agent],
        presets,
        moorings,
        args.out,
        episodes=args.episodes,
        duration=args.duration,
        jobs=args.jobs,
        quiet=args.quiet,
        resume=args.resume is not None,
        env_id=args.env,
        backend=args.backend,
        address=args.address,
    )
    if not args.quiet:
        print(format_markdown(table, args.episodes, args.duration, args.env))
    return 0


#: The flags of ``evaluate`` and ``benchmark`` recorded in a run directory's ``run.json``
#: (``--resume DIR`` takes them from there).
EVALUATE_RUN_FLAGS = (
    "env", "agent", "episodes", "seed", "max_steps", "mooring", "turning_drift", "terminate_radius",
    "option", "domain", "preset", "gif_every", "no_plots",
)  # fmt: skip
BENCHMARK_RUN_FLAGS = ("env", "agent", "preset", "mooring", "episodes", "duration")


def run_flags(args: argparse.Namespace, names: tuple[str, ...]) -> dict[str, Any]:
    """The values of the flags ``names`` (for ``run.json``)."""
    return {k: getattr(args, k) for k in names}


def parser_defaults(cmd: str) -> dict[str, Any]:
    """The default value of every flag of the subcommand ``cmd``."""
    return vars(build_parser().parse_args([cmd, *REQUIRED_ARGS.get(cmd, [])]))


#: Arguments a subcommand cannot be parsed without (for :func:`parser_defaults`).
REQUIRED_ARGS: dict[str, list[str]] = {"sweep": ["--param", "speed"], "curves": ["--group", "a=b"]}


def refuse_idle_flags(args: argparse.Namespace, flags: dict[str, str], needs: str) -> None:
    """Refuse flags given (away from their defaults) that do nothing without ``needs``.

    Args:
        args: the parsed flags.
        flags: the idle flags' names and the flag they need.
        needs: the needed flag's name in ``args``; a value of None, False or 0 is absent.

    Raises:
        ValueError: naming the flag and the one it needs.
    """
    if getattr(args, needs):
        return
    defaults = parser_defaults(args.cmd)
    for k, other in flags.items():
        if getattr(args, k) != defaults[k]:
            raise ValueError(f"--{k.replace('_', '-')} does nothing without {other}")


def cmd_train(args: argparse.Namespace) -> int:
    """Train an agent on an env (--env): SB3 (agents.train) or RLlib PPO (agents.rllib_train)."""
    from sim.study.outputs import writable_dir

    from .train import TrainConfig, train

    if args.address is not None and args.backend != "rllib":
        raise ValueError("--address needs --backend rllib")
    if args.resume is not None:
        return _resume(args)
    refuse_idle_flags(
        args, {"residual_scale": "--residual", "residual_hold": "--residual"}, needs="residual"
    )
    if args.backend == "rllib" and (
        args.residual is not None
        or args.frame_stack != 1
        or args.presets
        or args.time_limit_terminal
        or args.progress_potential
        or args.goal_potential
    ):
        raise ValueError(
            "--residual, --frame-stack, --presets, --time-limit-terminal, "
            "--progress-potential and --goal-potential need --backend sb3"
        )
    refuse_idle_flags(args, {"goal_potential": "--progress-potential"}, needs="progress_potential")
    if args.progress_potential and args.env != "PackIceNavigation-v0":
        raise ValueError(f"--progress-potential applies to PackIceNavigation-v0, not {args.env}")
    out = writable_dir(args.out)
    if any(out.iterdir()):
        raise ValueError(
            f"--out {args.out!r} is not empty (another run's files would mix with this one's): "
            f"continue the run there with --resume {args.out!r}, or use an empty directory"
        )
    cfg = TrainConfig(
        algo=args.algo or ("ppo" if args.backend == "rllib" else "sac"),
        timesteps=args.timesteps if args.timesteps is not None else 20000,
        n_envs=args.n_envs,
        seed=args.seed,
        out=args.out,
        max_episode_steps=args.max_episode_steps,
        mooring=args.mooring,
        hyperparams=args.hyperparams or {},
        env_kwargs={
            **({"domain": tuple(args.domain)} if args.domain is not None else {}),
            **({"preset": args.preset} if args.preset is not None else {}),
        },
        residual=args.residual,
        residual_scale=args.residual_scale,
        residual_hold=args.residual_hold,
        frame_stack=args.frame_stack,
        time_limit_terminal=args.time_limit_terminal,
        progress_potential=args.progress_potential,
        goal_potential=args.goal_potential,
        eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes,
        checkpoint_freq=args.checkpoint_freq,
        progress_bar=not args.no_progress_bar,
        verbose=args.verbose,
        env_id=args.env,
        presets=tuple(args.presets or ()),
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


def _resume(args: argparse.Namespace) -> int:
    """``iceship train --resume DIR [--timesteps N]``: continue a run from its checkpoint."""
    from .train import resume

    if args.backend != "sb3":
        raise ValueError("--resume needs --backend sb3")
    defaults = parser_defaults("train")
    kept = ("resume", "timesteps", "no_progress_bar", "verbose", "backend", "func")
    changed = sorted(k for k, v in vars(args).items() if k not in kept and v != defaults.get(k))
    if changed:
        flags = ", ".join("--" + k.replace("_", "-") for k in changed)
        raise ValueError(
            f"--resume continues a run with its own configuration; drop {flags} "
            "(only --timesteps, --no-progress-bar and --verbose go with it)"
        )
    res = resume(
        args.resume,
        timesteps=args.timesteps,
        progress_bar=not args.no_progress_bar,
        verbose=args.verbose,
    )
    print(
        f"resumed {res['algo']} to {res['steps_done']} steps ({res['wall_s']:.0f} s now, "
        f"{res['wall_s_total']:.0f} s in all); model {res['model_path']}, "
        f"last validation return {res['final_eval']}"
    )
    return 0


def cmd_curves(args: argparse.Namespace) -> int:
    """Learning curves (validation return, mean ± sd over training seeds) of run groups."""
    from sim.study.outputs import writable_dir

    from .train import learning_curves, plot_learning_curves

    writable_dir(Path(args.out).parent or ".")  # before the runs are read
    groups: dict[str, list[str]] = {}
    for spec in args.group:
        label, _, dirs = spec.partition("=")
        if not label or not dirs:
            raise ValueError(f"--group must be LABEL=DIR[,DIR...], got {spec!r}")
        groups[label] = dirs.split(",")
    ref = dict(args.reference or [])
    path = plot_learning_curves(groups, args.out, reference=ref)
    for label, dirs in groups.items():
        c = learning_curves(dirs)
        print(
            f"{label}: {len(dirs)} run(s), last validation at {int(c['timesteps'][-1])} steps: "
            f"{c['mean'][-1]:.1f} ± {c['sd'][-1]:.1f} (survival {c['survival'][-1]:.2f})"
        )
    print(f"wrote {path}")
    return 0


def _add_case_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--duration", type=POSITIVE, default=600.0, help="simulated time [s]")
    p.add_argument("--thickness", type=POSITIVE, default=0.6, help="ice thickness H [m]")
    p.add_argument("--speed", type=NONNEG, default=0.4, help="drift speed along +x [m/s]")
    p.add_argument(
        "--concentration",
        type=real(0.0, 1.0, lo_open=True, hi_open=True),
        default=0.7,
        help="ice concentration",
    )
    p.add_argument("--floe-diameter", type=POSITIVE, default=5.0, help="floe diameter D [m]")
    p.add_argument("--dt", type=POSITIVE, default=0.005, help="DEM time step [s]")
    _add_hull_domain_args(p)


def _add_bow_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--bow-angle-deg",
        type=real(0.0, 90.0, lo_open=True, hi_open=True),
        default=None,
        help="the bow's angle [deg] (default: the paper's 52): the waterline's half-angle of "
        "entrance (wedge) or the bow plane's inclination from the horizontal (stem)",
    )
    p.add_argument(
        "--bow-form",
        choices=list(BOW_FORMS),
        default=None,
        help="wedge (default): vertical stem, waterline converging at the bow angle in plan; "
        "stem: the bow a plane inclined at the bow angle, pushing floes under (docs/hull.md)",
    )


def _add_hull_domain_args(p: argparse.ArgumentParser) -> None:
    _add_bow_args(p)
    p.add_argument(
        "--domain",
        type=POSITIVE,
        nargs=2,
        metavar=("L", "W"),
        default=None,
        help="periodic domain length and width [m] (default: the paper's 200 x 70)",
    )
    p.add_argument(
        "--hull-friction",
        type=NONNEG,
        default=None,
        metavar="MU",
        help="floe-hull friction coefficient (default: the floe-floe 0.35; the paper gives none)",
    )


def add_reproduce_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship reproduce`` (the moored-ship reference case) to the subparsers ``sub``."""
    r = sub.add_parser("reproduce", help="the paper's moored-ship reference case")
    _add_case_args(r)
    r.add_argument("--seed", type=SEED, default=0)
    r.add_argument("--out", default="runs/reproduce")
    r.add_argument("--variant", choices=["text", "table"], default="text")
    r.add_argument(
        "--write-states",
        type=NONNEG,
        default=0.0,
        metavar="EVERY_S",
        help="write floe states (VTK + CSV) every EVERY_S seconds (0: none)",
    )
    r.add_argument(
        "--write-golden",
        nargs="?",
        const="",
        default=None,
        metavar="DIR",
        help="write the golden load records (20 s and the run's duration) to DIR (default: "
        "./tests/golden of this project's checkout, when run from its top directory)",
    )
    r.add_argument("--no-plots", action="store_true")
    r.add_argument("--quiet", action="store_true")
    r.set_defaults(func=cmd_reproduce)
    return r


def add_sweep_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship sweep`` (the parameter study) to the subparsers ``sub``."""
    s = sub.add_parser("sweep", help="the paper's parameter study (Fig. 8)")
    s.add_argument("--param", required=True, choices=list(SWEEP_PARAMS))
    s.add_argument("--values", type=real(), nargs="+")
    s.add_argument("--duration", type=POSITIVE, default=600.0)
    s.add_argument("--seeds", type=count(1), default=1)
    s.add_argument("--seed", type=SEED, default=0, help="first seed")
    s.add_argument("--jobs", type=count(1), default=max(1, (os.cpu_count() or 1)))
    s.add_argument("--dt", type=POSITIVE, default=0.005)
    _add_hull_domain_args(s)
    s.add_argument("--out", default="runs/sweep")
    s.add_argument(
        "--append",
        action="store_true",
        help="merge into OUT/sweep.csv of an earlier run (more seeds or values) and replot all",
    )
    s.add_argument(
        "--backend",
        choices=["process", "ray"],
        default="process",
        help="process (default): a process pool here; ray: one Ray task a case "
        "(pip install -e .[ray]; docs/scale-out.md)",
    )
    s.add_argument(
        "--address",
        default=None,
        help="--backend ray: a running Ray cluster HOST:PORT (default: local Ray on 127.0.0.1)",
    )
    s.add_argument("--quiet", action="store_true")
    s.set_defaults(func=cmd_sweep)
    return s


def cmd_resistance(args: argparse.Namespace) -> int:
    """The towed ship's ice resistance study (:mod:`sim.study.resistance`)."""
    from sim.study import resistance

    return resistance.main(args)


def cmd_manoeuvre(args: argparse.Namespace) -> int:
    """A standard manoeuvre in ice (:mod:`sim.study.manoeuvre_ice`)."""
    from sim.study import manoeuvre_ice

    return manoeuvre_ice.main(args)


def add_resistance_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship resistance`` (the towed ship's ice resistance) to the subparsers ``sub``."""
    r = sub.add_parser("resistance", help="ice resistance of a towed ship (resistance.csv)")
    for flag, default, what in (
        ("--speed", [1.0], "towing speeds V [m/s]"),
        ("--concentration", [0.6], "ice concentrations C"),
        ("--thickness", [0.6], "ice thicknesses h [m]"),
        ("--floe-diameter", [10.0], "floe diameters D [m]"),
    ):
        r.add_argument(flag, type=real(0.0, lo_open=True), nargs="+", default=default, help=what)
    r.add_argument("--seeds", type=count(1), default=3, help="seeds per point")
    r.add_argument("--seed", type=count(0), default=0, help="the first seed")
    r.add_argument("--duration", type=real(0.0, lo_open=True), default=150.0, help="[s]")
    r.add_argument("--transient", type=real(0.0), default=30.0,
                   help="the start skipped before the statistics [s]")  # fmt: skip
    r.add_argument("--hull", nargs="+", choices=RESISTANCE_HULLS, default=list(RESISTANCE_HULLS))
    r.add_argument("--mode", nargs="+", choices=RESISTANCE_MODES, default=["towed"],
                   help="towed (still ice); fixed (drifting ice: the Galilean check)")  # fmt: skip
    r.add_argument("--out", help="output directory (resistance.csv, resistance.png)")
    r.add_argument("--backend", choices=("process", "ray"), default="process")
    r.add_argument("--address", default=None, help="a running Ray cluster (--backend ray)")
    r.add_argument("--jobs", type=count(1), default=1, help="parallel runs")
    r.add_argument("--quiet", action="store_true")
    r.add_argument("--table", metavar="CSV", help="print the tables of a resistance.csv")
    r.add_argument("--plot", metavar="CSV", help="draw a resistance.csv's figure to --out")
    r.set_defaults(func=cmd_resistance)
    return r


def add_manoeuvre_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship manoeuvre`` (turning circle, zig-zag in ice) to the subparsers ``sub``."""
    m = sub.add_parser("manoeuvre", help="turning circle or 10/10 zig-zag in ice")
    m.add_argument("--kind", choices=MANOEUVRE_KINDS, required=True)
    m.add_argument("--preset", choices=("none", *PRESETS), required=True)
    m.add_argument("--out", required=True, help="output directory (manoeuvre.json, plots)")
    m.add_argument("--seed", type=count(0), default=0)
    m.add_argument("--propeller", type=real(0.0, 1.0, lo_open=True), default=0.6,
                   help="propeller command (fraction of the maximum rate)")  # fmt: skip
    m.add_argument("--approach", type=real(0.0), default=150.0, help="run before the order [s]")
    m.add_argument("--duration", type=real(0.0, lo_open=True), default=400.0, help="[s]")
    m.set_defaults(func=cmd_manoeuvre)
    return m


def add_hull_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship hull`` (the hull report) to the subparsers ``sub``."""
    h = sub.add_parser("hull", help="hull design report and picture")
    h.add_argument("--out", default="runs/hull")
    _add_bow_args(h)
    h.set_defaults(func=cmd_hull)
    return h


def _add_episode_backend_args(p: argparse.ArgumentParser) -> None:
    """``--backend process|ray`` and ``--address`` of evaluate and benchmark."""
    p.add_argument(
        "--backend",
        choices=list(EPISODE_BACKENDS),
        default="process",
        help="process (default): worker processes here; ray: one Ray task an episode "
        "(pip install -e .[ray]; docs/scale-out.md)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="--backend ray: a running Ray cluster HOST:PORT (default: local Ray on 127.0.0.1)",
    )


def add_evaluate_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship evaluate`` (the agents' evaluation) to the subparsers ``sub``."""
    e = sub.add_parser("evaluate", help="evaluate station-keeping agents on seeded episodes")
    e.add_argument("--env", choices=ENV_IDS, default=ENV_IDS[0], help="the env (the task)")
    e.add_argument(
        "--agent",
        nargs="+",
        default=None,
        help="baseline, baseline-pid-ff, pid, passive, an SB3 model .zip or an RLlib "
        "checkpoint DIR; course-keeper for PackIceTransit-v0 (several: one after the other; "
        "default: baseline, or the env's own)",
    )
    e.add_argument("--episodes", type=count(1), default=10)
    e.add_argument("--seed", type=SEED, default=0, help="reset seed of the first episode")
    e.add_argument("--max-steps", type=count(1), default=180, help="control steps per episode")
    e.add_argument("--mooring", choices=list(MOORINGS), default="spread",
                   help="(PackIceShip-v0)")  # fmt: skip
    e.add_argument(
        "--turning-drift",
        type=real(),
        default=None,
        metavar="RATE",
        help="drift turn rate [rad/s], sign alternating per episode (default: drawn)",
    )
    e.add_argument(
        "--terminate-radius",
        type=POSITIVE,
        default=None,
        help="[m] (default: the watch circle)",
    )
    e.add_argument(
        "--option",
        action="append",
        type=reset_option,
        metavar="KEY=VALUE",
        help="a reset option (conditions)",
    )
    e.add_argument("--domain", type=POSITIVE, nargs=2, metavar=("L", "W"), help="domain [m]")
    e.add_argument("--preset", choices=list(PRESETS), default=None, help="condition preset")
    e.add_argument("--out", default=None, help="directory for metrics.json/.csv and plots")
    e.add_argument("--no-plots", action="store_true")
    e.add_argument(
        "--gif-every", type=count(0), default=0, metavar="N",
        help="write DIR/episode0.gif of the first episode, a frame every N control steps",
    )  # fmt: skip
    e.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="continue the evaluation in DIR (its own flags), skipping its finished episodes",
    )
    e.add_argument(
        "--jobs", type=count(1), default=1,
        help="parallel episodes (default 1: one after the other in this process)",
    )  # fmt: skip
    _add_episode_backend_args(e)
    e.add_argument("--quiet", action="store_true")
    e.set_defaults(func=cmd_evaluate)
    return e


def add_train_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship train`` (SB3 or RLlib training, or a resumed run) to the subparsers ``sub``."""
    t = sub.add_parser("train", help="train an RL agent (SB3 SAC, PPO, TD3; RLlib PPO)")
    t.add_argument("--env", choices=ENV_IDS, default=ENV_IDS[0], help="the env (the task)")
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
    t.add_argument(
        "--timesteps",
        type=count(1),
        default=None,
        help="total env steps (default 20000; with --resume: the run's own)",
    )
    t.add_argument(
        "--n-envs", type=count(1), default=1, help="parallel envs (sb3), env runners (rllib)"
    )
    t.add_argument("--seed", type=SEED, default=0)
    t.add_argument("--out", default="runs/train")
    t.add_argument(
        "--max-episode-steps",
        type=count(1),
        default=None,
        help="control steps per training and validation episode (default: 200 for "
        "PackIceShip-v0; the env's registered time limit for PackIceTransit-v0 (600) and "
        "PackIceNavigation-v0 (1500), whose episodes must be whole to reach the goal)",
    )
    t.add_argument("--mooring", choices=list(MOORINGS), default="spread",
                   help="(an env with a mooring: PackIceShip-v0)")  # fmt: skip
    t.add_argument("--domain", type=POSITIVE, nargs=2, metavar=("L", "W"), help="domain [m]")
    t.add_argument("--preset", choices=list(PRESETS), default=None, help="condition preset")
    t.add_argument(
        "--presets",
        choices=list(PRESETS),
        nargs="+",
        default=None,
        help="several presets at once: env k of --n-envs takes the k-th (mod their number; "
        "--n-envs a multiple of it); validation runs --eval-episodes of each",
    )
    t.add_argument(
        "--hyperparams", type=json_dict, default=None, help="JSON dict of algo overrides"
    )
    t.add_argument("--eval-freq", type=count(1), default=2000, help="env steps between evaluations")
    t.add_argument(
        "--eval-episodes",
        type=count(1, 1000),
        default=5,
        help="fixed validation episodes per evaluation (iceship_env.seeds.validation_seeds)",
    )
    t.add_argument(
        "--residual",
        choices=list(dict.fromkeys(b for v in RESIDUAL_BASES_BY_ENV.values() for b in v)),
        default=None,
        help="learn a residual on this controller: clip(base(obs) + beta pi(obs), -1, 1), "
        "or on its setpoints (straight-setpoint: speed U0 (1 + beta pi_0), course "
        "beta 30 deg pi_1; straight-speed: the speed alone); "
        + "; ".join(f"{e}: {', '.join(v)}" for e, v in RESIDUAL_BASES_BY_ENV.items()),
    )
    t.add_argument(
        "--residual-scale",
        type=real(0.0, 2.0, lo_open=True),
        default=0.5,
        metavar="BETA",
        help="the residual's scale beta (0, 2]",
    )
    t.add_argument(
        "--residual-hold",
        type=count(1, 600),
        default=1,
        metavar="K",
        help="env steps per policy decision: the residual's action held K steps (default 1)",
    )
    t.add_argument(
        "--frame-stack",
        type=count(1, 64),
        default=1,
        metavar="K",
        help="stack the last K observations into the policy's input (PackIceShip-v0 only)",
    )
    t.add_argument(
        "--time-limit-terminal",
        action="store_true",
        help="end a training episode at the time limit as a termination, not bootstrapped "
        "(a task whose limit is part of it: the navigation's passage; agents.time_limit)",
    )
    t.add_argument(
        "--progress-potential",
        action="store_true",
        help="train on the navigation's progress term as a potential (Ng et al. 1999: the "
        "same returns less a constant; agents.progress_potential); validation scores the "
        "env's reward",
    )
    t.add_argument(
        "--goal-potential",
        action="store_true",
        help="with --progress-potential: the goal term in the potential too (a termination "
        "charged the goal's weight: the rewards are the penalties alone at the goal line)",
    )
    t.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="continue the run in DIR from its newest checkpoint (its own config)",
    )
    t.add_argument("--checkpoint-freq", type=count(1), default=5000)
    t.add_argument("--no-progress-bar", action="store_true")
    t.add_argument("--verbose", type=count(0), default=0)
    t.set_defaults(func=cmd_train)
    return t


def add_curves_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship curves`` (learning curves of run groups) to the subparsers ``sub``."""
    c = sub.add_parser("curves", help="learning curves over training seeds (PNG)")
    c.add_argument(
        "--group",
        action="append",
        required=True,
        metavar="LABEL=DIR[,DIR...]",
        help="a configuration and the run directories of its training seeds",
    )
    c.add_argument(
        "--reference",
        action="append",
        type=reference_line,
        metavar="LABEL=VALUE",
        help="a horizontal reference line (e.g. the baseline's validation return)",
    )
    c.add_argument("--out", default="learning_curves.png", help="the PNG to write")
    c.set_defaults(func=cmd_curves)
    return c


def add_benchmark_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``iceship benchmark`` (the fixed evaluation protocol) to the subparsers ``sub``."""
    b = sub.add_parser("benchmark", help="the fixed evaluation protocol (benchmark.json)")
    b.add_argument("--env", choices=ENV_IDS, default=ENV_IDS[0], help="the env (the task)")
    b.add_argument(
        "--agent", nargs="+", default=None,
        help="agents, as for evaluate (default: baseline, or the env's own)",
    )  # fmt: skip
    b.add_argument("--preset", choices=[*PRESETS, "all"], default="all")
    b.add_argument("--mooring", choices=[m for m in MOORINGS if m != "rigid"] + ["all"],
                   default="spread")  # fmt: skip
    b.add_argument("--episodes", type=count(1), default=20, help="the first N of 20 seeds")
    b.add_argument("--duration", type=POSITIVE, default=600.0, help="episode length [s]")
    b.add_argument("--jobs", type=count(1), default=max(1, (os.cpu_count() or 1)))
    b.add_argument("--out", default="runs/benchmark")
    b.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="continue the benchmark in DIR (its own flags), skipping its finished episodes",
    )
    _add_episode_backend_args(b)
    b.add_argument("--quiet", action="store_true")
    b.set_defaults(func=cmd_benchmark)
    return b


#: The subcommands' parser builders, in the order of ``iceship --help``.
COMMAND_PARSERS = (
    add_reproduce_parser,
    add_sweep_parser,
    add_hull_parser,
    add_evaluate_parser,
    add_train_parser,
    add_curves_parser,
    add_benchmark_parser,
    add_resistance_parser,
    add_manoeuvre_parser,
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``iceship``: a subparser per command (:data:`COMMAND_PARSERS`)."""
    p = argparse.ArgumentParser(prog="iceship", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    for add in COMMAND_PARSERS:
        add(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``iceship`` console script (exit 2: a bad flag or value)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # argparse has printed the usage and the flag's error
        return int(e.code or 0)
    from .interrupts import CASES_FAILED_EXIT, failed_cases, interruptible

    try:
        with interruptible() as stop:
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        stop.ignore_further()  # the command ends now: a second Ctrl-C must not cut its exit
        where = f"; what finished is kept in {args.out}" if getattr(args, "out", None) else ""
        print(f"iceship {args.cmd}: stopped by {stop.name}{where}", file=sys.stderr)
        return stop.exit_code
    except ValueError as e:
        print(f"iceship {args.cmd}: error: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:  # some cases failed, the others were kept
        report = failed_cases(e)
        if report is None:
            raise
        print(f"iceship {args.cmd}: error: {report}", file=sys.stderr)
        return CASES_FAILED_EXIT
    except ImportError as e:  # an optional extra is missing
        print(f"iceship {args.cmd}: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # a full disk, a file-size limit, a file that cannot be read
        print(f"iceship {args.cmd}: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
