"""The iceship CLI: reproduce writes its files with the documented keys."""

import json

import numpy as np
import pytest

from agents.cli import main


def test_reproduce_writes_outputs(tmp_path):
    out = tmp_path / "rep"
    rc = main(
        [
            "reproduce",
            "--duration",
            "2",
            "--seed",
            "3",
            "--out",
            str(out),
            "--quiet",
            "--write-states",
            "1",
        ]
    )
    assert rc == 0
    summ = json.loads((out / "summary.json").read_text())
    for key in ("F_max_kN", "F_window_peak_mean_kN", "F_mean_kN", "F_std_kN"):
        assert set(summ[key]) == {"x", "y", "z"}
    for key in (
        "n_floes",
        "duration_s",
        "dt_s",
        "seed",
        "wall_s",
        "realtime_factor",
        "max_overlap_m",
    ):
        assert key in summ
    assert summ["seed"] == 3 and summ["duration_s"] == 2.0
    data = np.loadtxt(out / "ice_force.csv", delimiter=",", skiprows=1)
    assert data.shape == (400, 7)
    head = (out / "ice_force.csv").read_text().splitlines()[0]
    assert head == "t_s,Fx_N,Fy_N,Fz_N,Mx_Nm,My_Nm,Mz_Nm"
    assert (out / "force_history.png").exists()
    assert (out / "snapshot_0s.png").exists()
    vtks = sorted((out / "states").glob("*.vtk"))
    assert len(vtks) == 3  # t = 0, 1, 2 s
    assert vtks[0].read_text().startswith("# vtk DataFile")


def test_reproduce_rejects_bad_input(capsys):
    rc = main(["reproduce", "--duration", "1", "--concentration", "1.5", "--quiet"])
    assert rc == 2
    assert "concentration" in capsys.readouterr().err


def test_evaluate_writes_metrics_and_gif(tmp_path):
    out = tmp_path / "ev"
    rc = main(["evaluate", "--agent", "baseline", "--episodes", "1", "--max-steps", "3",
               "--out", str(out), "--gif-every", "1", "--quiet"])  # fmt: skip
    assert rc == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["agent"] == "baseline" and len(m["episodes"]) == 1
    from PIL import Image

    with Image.open(out / "episode0.gif") as im:
        assert im.n_frames == 4  # reset frame + one per step
    assert (out / "trajectory.png").exists() and (out / "loads.png").exists()


def test_sweep_and_hull_commands(tmp_path):
    out = tmp_path / "sw"
    rc = main(["sweep", "--param", "speed", "--values", "0.3", "0.5", "--duration", "1",
               "--jobs", "1", "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    lines = (out / "sweep.csv").read_text().splitlines()
    assert lines[0].startswith("param,value,seed") and len(lines) == 3
    assert (out / "sweep_speed.png").exists()
    # --append: a second seed of one value and a new value merge into the same table
    rc = main(["sweep", "--param", "speed", "--values", "0.3", "0.7", "--seed", "1", "--duration",
               "1", "--jobs", "1", "--out", str(out), "--quiet", "--append"])  # fmt: skip
    assert rc == 0
    rows = [ln.split(",") for ln in (out / "sweep.csv").read_text().splitlines()[1:]]
    got = [(float(r[1]), int(r[2])) for r in rows]
    assert got == [(0.3, 0), (0.3, 1), (0.5, 0), (0.7, 1)]
    assert [ln.split(",") for ln in lines[1:]][1] == rows[2]  # (0.5, 0) kept verbatim
    head = (out / "sweep.csv").read_text().splitlines()[0].split(",")
    assert float(rows[0][head.index("hull_friction")]) == 0.35  # the default, recorded
    assert rows[0][head.index("bow_form")] == "wedge"
    for other in (
        ["--bow-angle-deg", "80"],
        ["--dt", "0.0025"],
        ["--domain", "100", "70"],
        ["--hull-friction", "0.1"],
        ["--bow-form", "stem"],
    ):
        rc = main(["sweep", "--param", "speed", "--values", "0.3", "--duration", "1", "--jobs",
                   "1", "--out", str(out), "--quiet", "--append", *other])  # fmt: skip
        assert rc == 2  # another setup: refused before any case runs
    rc = main(["sweep", "--param", "thickness", "--values", "0.6", "--duration", "1", "--jobs",
               "1", "--out", str(out), "--quiet", "--append"])  # fmt: skip
    assert rc == 2  # the table holds a speed sweep: refused before any case runs
    rc = main(["hull", "--out", str(tmp_path / "hull")])
    assert rc == 0
    rep = json.loads((tmp_path / "hull" / "hull.json").read_text())
    assert rep["n_disks"] == 103


def test_hull_friction_option(tmp_path):
    out = tmp_path / "never"
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1",
                 "--hull-friction", "-1", "--out", str(out), "--quiet"]) == 2  # fmt: skip
    gold = tmp_path / "gold"
    assert main(["reproduce", "--duration", "20", "--hull-friction", "0.1", "--write-golden",
                 str(gold), "--out", str(out), "--quiet"]) == 2  # fmt: skip
    assert not out.exists() and not gold.exists()  # refused before anything is written


def test_bow_form_option(tmp_path):
    import sim.study.paper
    from agents.cli import BOW_FORMS, MOORINGS, SWEEP_PARAMS
    from iceship_env.env import MOORINGS as ENV_MOORINGS
    from sim.ship.hull import BOW_FORMS as SIM_BOW_FORMS

    assert BOW_FORMS == SIM_BOW_FORMS
    assert SWEEP_PARAMS == tuple(sim.study.paper.SWEEP_DEFAULTS)
    assert set(MOORINGS) <= set(ENV_MOORINGS)
    out = tmp_path / "r"
    assert main(["reproduce", "--duration", "1", "--bow-form", "stem", "--out", str(out),
                 "--no-plots", "--quiet"]) == 0  # fmt: skip
    summ = json.loads((out / "summary.json").read_text())
    assert summ["scenario"]["bow_form"] == "stem"
    never = tmp_path / "never"
    assert main(["reproduce", "--duration", "20", "--bow-form", "stem", "--write-golden",
                 str(tmp_path / "g"), "--out", str(never), "--quiet"]) == 2  # fmt: skip
    assert not never.exists()
    assert main(["hull", "--bow-angle-deg", "40", "--out", str(tmp_path / "h")]) == 0
    rep = json.loads((tmp_path / "h" / "hull.json").read_text())
    assert rep["bow_form"] == "wedge" and rep["height_overall"] == pytest.approx(10.0)
    assert rep["waterline_entrance_deg"]["bow"] == pytest.approx(40.0, abs=0.05)
    assert rep["waterline_entrance_deg"]["stern"] == pytest.approx(52.0, abs=0.05)
    assert main(["hull", "--bow-form", "stem", "--out", str(tmp_path / "hs")]) == 0
    rep = json.loads((tmp_path / "hs" / "hull.json").read_text())
    assert rep["bow_form"] == "stem" and rep["height_overall"] > 10.0  # the forecastle


def test_stem_sweep_and_old_tables(tmp_path):
    out = tmp_path / "sw"
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1", "--jobs",
                 "1", "--bow-form", "stem", "--out", str(out), "--quiet"]) == 0  # fmt: skip
    head, row = [ln.split(",") for ln in (out / "sweep.csv").read_text().splitlines()]
    assert row[head.index("bow_form")] == "stem"
    # a table written before the hull-friction and bow-form columns ran with the stem bow and
    # friction 0.35: such a table is read as that, never as today's default (the wedge)
    drop = [head.index("bow_form"), head.index("hull_friction")]
    lines = [",".join(c for i, c in enumerate(ln.split(",")) if i not in drop)
             for ln in (out / "sweep.csv").read_text().splitlines()]  # fmt: skip
    (out / "sweep.csv").write_text("\n".join(lines) + "\n")
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1", "--jobs", "1",
                 "--out", str(out), "--quiet", "--append"]) == 2  # fmt: skip
    assert main(["sweep", "--param", "speed", "--values", "0.5", "--duration", "1", "--jobs", "1",
                 "--bow-form", "stem", "--out", str(out), "--quiet", "--append"]) == 0  # fmt: skip
    head, *rows = [ln.split(",") for ln in (out / "sweep.csv").read_text().splitlines()]
    assert [r[head.index("bow_form")] for r in rows] == ["stem", "stem"]  # the old row filled
    assert [float(r[head.index("hull_friction")]) for r in rows] == [0.35, 0.35]


BAD_FLAGS = [
    (["reproduce", "--duration", "0"], "--duration"),
    (["reproduce", "--duration", "-5"], "--duration"),
    (["reproduce", "--duration", "inf"], "--duration"),
    (["reproduce", "--duration", "nan"], "--duration"),
    (["reproduce", "--write-states", "-1"], "--write-states"),
    (["reproduce", "--seed", "abc"], "--seed"),
    (["reproduce", "--seed", "1.5"], "--seed"),
    (["reproduce", "--seed", "-1"], "--seed"),
    (["reproduce", "--domain", "200"], "--domain"),
    (["reproduce", "--bow-angle-deg", "90"], "--bow-angle-deg"),
    (["sweep", "--param", "speed", "--seeds", "0"], "--seeds"),
    (["sweep", "--param", "speed", "--jobs", "0"], "--jobs"),
    (["sweep", "--param", "speed", "--values", "nan"], "--values"),
    (["evaluate", "--episodes", "0"], "--episodes"),
    (["evaluate", "--episodes", "-1"], "--episodes"),
    (["evaluate", "--gif-every", "-1"], "--gif-every"),
    (["evaluate", "--option", "current_speed"], "--option"),
    (["evaluate", "--option", "current_speed=abc"], "--option"),
    (["evaluate", "--terminate-radius", "nan"], "--terminate-radius"),
    (["train", "--hyperparams", "{bad json"], "--hyperparams"),
    (["train", "--hyperparams", "[1, 2]"], "--hyperparams"),
    (["train", "--timesteps", "0"], "--timesteps"),
    (["train", "--residual", "mpc"], "--residual"),
    (["train", "--residual-scale", "0"], "--residual-scale"),
    (["train", "--residual-scale", "3"], "--residual-scale"),
    (["train", "--frame-stack", "0"], "--frame-stack"),
    (["train", "--frame-stack", "65"], "--frame-stack"),
    (["train", "--eval-episodes", "1001"], "--eval-episodes"),
    (["train", "--backend", "rllib", "--time-limit-terminal"], "--time-limit-terminal"),
    (["curves", "--group", "a=x", "--reference", "b"], "--reference"),
]


@pytest.mark.parametrize("argv, flag", BAD_FLAGS)
def test_bad_flags_exit_2_naming_the_flag(argv, flag, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    assert flag in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("cmd", [["reproduce"], ["sweep", "--param", "speed"], ["hull"],
                                 ["evaluate"], ["train"]])  # fmt: skip
def test_out_checked_before_any_work(cmd, capsys, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    for bad in (f, f / "below"):
        assert main([*cmd, "--out", str(bad)]) == 2
        assert "--out" in capsys.readouterr().err
    assert f.read_text() == "x"


def test_write_golden_outside_the_checkout(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--duration", "20", "--write-golden", "--out", "o"]) == 2
    assert "give a DIR" in capsys.readouterr().err
    assert not (tmp_path / "o").exists() and not (tmp_path / "tests").exists()


def test_reproduce_outputs_and_nothing_under_tests(tmp_path, monkeypatch):
    # from another directory (an installed package): the documented files, nothing else
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--duration", "1", "--out", "runs/reference", "--quiet"]) == 0
    names = sorted(p.name for p in (tmp_path / "runs" / "reference").iterdir())
    assert names == ["force_history.png", "ice_force.csv", "snapshot_0s.png", "summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs"]


from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

CASE_FLAGS = ["--thickness", "--speed", "--concentration", "--floe-diameter", "--dt",
              "--bow-angle-deg", "--hull-friction", "--duration", "--write-states"]  # fmt: skip
NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10, 10).map(str),
    st.sampled_from(["", "abc", "1e400", "-0", "0x10", " 1", "1.5.2"]),
)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(flag=st.sampled_from(CASE_FLAGS), text=NUMBER_TEXT)
def test_property_case_flags(flag, text, capsys):
    # every value either exits 2 naming the flag or gives a scenario that builds
    from agents.cli import build_parser, case_scenario

    try:
        args = build_parser().parse_args(["reproduce", flag, text])
    except SystemExit as e:
        assert e.code == 2
        assert flag in capsys.readouterr().err
        return
    try:
        case_scenario(args)
    except ValueError as e:  # a value the scenario refuses: named there
        name = flag.lstrip("-").replace("-", "_").replace("_deg", "")
        # or the time step whose stability limit the value moves (thin ice: light floes)
        assert name.split("_")[0] in str(e) or "solver.dt" in str(e)


def test_resume_and_curves_errors_exit_2(capsys, tmp_path):
    assert main(["train", "--resume", str(tmp_path / "none")]) == 2
    assert "config.json" in capsys.readouterr().err
    assert main(["train", "--resume", str(tmp_path), "--backend", "rllib"]) == 2
    assert main(["train", "--resume", str(tmp_path), "--n-envs", "2", "--seed", "4"]) == 2
    err = capsys.readouterr().err
    assert "--n-envs" in err and "--seed" in err
    assert main(["curves", "--group", "nolabel", "--out", str(tmp_path / "c.png")]) == 2
    assert "--group" in capsys.readouterr().err
    assert main(["train", "--backend", "rllib", "--residual", "baseline-pid-ff",
                 "--out", str(tmp_path / "r")]) == 2  # fmt: skip


def test_a_parser_builder_per_command():
    import argparse

    from agents.cli import COMMAND_PARSERS, build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert [f.__name__ for f in COMMAND_PARSERS] == [f"add_{c}_parser" for c in sub.choices]
    for add in COMMAND_PARSERS:  # each builds its command alone, with its handler
        one = argparse.ArgumentParser().add_subparsers(dest="cmd")
        p = add(one)
        name = add.__name__[len("add_") : -len("_parser")]
        assert list(one.choices) == [name] and p.get_default("func").__name__ == f"cmd_{name}"
