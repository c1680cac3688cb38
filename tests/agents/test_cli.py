"""The iceship CLI: reproduce writes its files with the documented keys."""

import json
import math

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
    assert rows[0][head.index("bow_form")] == "stem"
    for other in (
        ["--bow-angle-deg", "80"],
        ["--dt", "0.0025"],
        ["--domain", "100", "70"],
        ["--hull-friction", "0.1"],
        ["--bow-form", "wedge"],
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
    import sim
    from agents.cli import _with_case_options

    ref = sim.Scenario.paper_reference()
    sc = _with_case_options(ref, None, None, 0.1)
    assert sc.contact.hull_mu == 0.1 and sc.contact.friction == ref.contact.friction
    assert _with_case_options(ref, None, None) == ref
    out = tmp_path / "never"
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1",
                 "--hull-friction", "-1", "--out", str(out), "--quiet"]) == 2  # fmt: skip
    assert main(["reproduce", "--duration", "1", "--hull-friction", "0.1", "--write-golden",
                 "--out", str(out), "--quiet"]) == 2  # fmt: skip
    assert not out.exists()  # refused before anything is written


def test_bow_form_option(tmp_path):
    import sim
    from agents.cli import BOW_FORMS, _with_case_options
    from sim.hull import BOW_FORMS as SIM_BOW_FORMS

    assert BOW_FORMS == SIM_BOW_FORMS
    ref = sim.Scenario.paper_reference()
    # 17 deg is too shallow for the stem: the form must be applied before the angle
    sc = _with_case_options(ref, 17.0, None, None, "wedge")
    assert sc.hull.bow_form == "wedge" and sc.hull.bow_angle == pytest.approx(math.radians(17))
    assert sc.hull.stern_angle == ref.hull.stern_angle
    with pytest.raises(ValueError, match="--bow-form"):
        _with_case_options(ref, None, None, None, "round")
    out = tmp_path / "r"
    assert main(["reproduce", "--duration", "1", "--bow-form", "wedge", "--out", str(out),
                 "--no-plots", "--quiet"]) == 0  # fmt: skip
    summ = json.loads((out / "summary.json").read_text())
    assert summ["scenario"]["bow_form"] == "wedge"
    never = tmp_path / "never"
    assert main(["reproduce", "--duration", "1", "--bow-form", "wedge", "--write-golden",
                 "--out", str(never), "--quiet"]) == 2  # fmt: skip
    assert not never.exists()
    assert main(["hull", "--bow-form", "wedge", "--bow-angle-deg", "40", "--out",
                 str(tmp_path / "h")]) == 0  # fmt: skip
    rep = json.loads((tmp_path / "h" / "hull.json").read_text())
    assert rep["bow_form"] == "wedge" and rep["height_overall"] == pytest.approx(10.0)
    assert rep["waterline_entrance_deg"]["bow"] == pytest.approx(40.0, abs=0.05)
    assert rep["waterline_entrance_deg"]["stern"] == pytest.approx(52.0, abs=0.05)
    assert main(["hull", "--bow-angle-deg", "10", "--out", str(tmp_path / "x")]) == 2


def test_wedge_sweep_and_old_tables(tmp_path):
    out = tmp_path / "sw"
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1", "--jobs",
                 "1", "--bow-form", "wedge", "--out", str(out), "--quiet"]) == 0  # fmt: skip
    head, row = [ln.split(",") for ln in (out / "sweep.csv").read_text().splitlines()]
    assert row[head.index("bow_form")] == "wedge"
    # a table written before the hull-friction and bow-form columns ran with the defaults
    old = tmp_path / "old"
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1", "--jobs",
                 "1", "--out", str(old), "--quiet"]) == 0  # fmt: skip
    drop = [head.index("bow_form"), head.index("hull_friction")]
    lines = [",".join(c for i, c in enumerate(ln.split(",")) if i not in drop)
             for ln in (old / "sweep.csv").read_text().splitlines()]  # fmt: skip
    (old / "sweep.csv").write_text("\n".join(lines) + "\n")
    assert main(["sweep", "--param", "speed", "--values", "0.4", "--duration", "1", "--jobs", "1",
                 "--bow-form", "wedge", "--out", str(old), "--quiet", "--append"]) == 2  # fmt: skip
    assert main(["sweep", "--param", "speed", "--values", "0.5", "--duration", "1", "--jobs",
                 "1", "--out", str(old), "--quiet", "--append"]) == 0  # fmt: skip
    head, *rows = [ln.split(",") for ln in (old / "sweep.csv").read_text().splitlines()]
    assert [r[head.index("bow_form")] for r in rows] == ["stem", "stem"]  # the old row filled
    assert [float(r[head.index("hull_friction")]) for r in rows] == [0.35, 0.35]
