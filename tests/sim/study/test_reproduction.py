"""sim.study.paper: the reproduction's case options, golden writer and sweep-table handling."""

import dataclasses
import math
from pathlib import Path

import pytest

import sim
from sim.study import outputs, paper

GOLDEN_DIR = Path(__file__).resolve().parents[2] / "golden"


def test_case_options_apply():
    ref = sim.Scenario.paper_reference()
    assert paper.case_scenario() == ref
    assert ref.hull.bow_form == "wedge"  # the default reading of the 52 deg bow
    sc = paper.case_scenario(paper.CaseOptions(hull_friction=0.1))
    assert sc.contact.hull_mu == 0.1 and sc.contact.friction == ref.contact.friction
    # 17 deg is too shallow for the stem but fine for the wedge: the form goes first
    sc = paper.case_scenario(paper.CaseOptions(bow_angle_deg=17.0, bow_form="wedge"))
    assert sc.hull.bow_angle == pytest.approx(math.radians(17)) and sc.hull.stern_angle == (
        ref.hull.stern_angle
    )
    with pytest.raises(ValueError, match="bow_angle"):
        paper.case_scenario(paper.CaseOptions(bow_angle_deg=17.0, bow_form="stem"))
    sc = paper.case_scenario(paper.CaseOptions(domain=(300.0, 80.0)), thickness=0.8)
    assert (sc.domain.length, sc.domain.width, sc.ice.thickness) == (300.0, 80.0, 0.8)
    sc = paper.case_scenario(normal_stiffness=1174e3)
    assert sc.contact.normal_stiffness == 1174e3


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"bow_form": "round"}, "bow_form"),
        ({"bow_angle_deg": 90.0}, "bow_angle_deg"),
        ({"bow_angle_deg": math.nan}, "bow_angle_deg"),
        ({"hull_friction": -0.1}, "hull_friction"),
        ({"domain": (200.0,)}, "domain"),
        ({"domain": (200.0, -1.0)}, "domain"),
    ],
)
def test_case_options_refuse(kw, name):
    with pytest.raises(ValueError, match=name):
        paper.CaseOptions(**kw)


def test_golden_writer_reproduces_the_committed_record(tmp_path):
    # the golden file is the code's own output: writing it again gives the same bytes
    summ = paper.reproduce(
        sim.Scenario.paper_reference(),
        tmp_path / "out",
        duration=20.0,
        golden_dir=tmp_path / "gold",
        plots=False,
        progress=False,
    )
    assert summ["golden_records"] == [str(tmp_path / "gold" / "reference_20s_seed0.json")]
    new = (tmp_path / "gold" / "reference_20s_seed0.json").read_text()
    assert new == (GOLDEN_DIR / "reference_20s_seed0.json").read_text()


def test_golden_records_of_a_longer_run_are_its_prefixes(tmp_path):
    # a 30 s run writes the 20 s record (its first 20 s) and its own
    sc = sim.Scenario.paper_reference()
    hist = sim.Simulation(sc, seed=0).run(30.0)
    paths = paper.write_golden(hist, sc.solver.dt, 0, tmp_path, [20.0, 30.0])
    assert [p.name for p in paths] == ["reference_20s_seed0.json", "reference_30s_seed0.json"]
    assert paths[0].read_text() == (GOLDEN_DIR / "reference_20s_seed0.json").read_text()


def test_golden_refusals(tmp_path):
    with pytest.raises(ValueError, match="reference case only"):
        paper.reproduce(
            paper.case_scenario(paper.CaseOptions(bow_form="stem")),
            tmp_path / "o",
            duration=20.0,
            golden_dir=tmp_path / "g",
        )
    with pytest.raises(ValueError, match="duration >= 20"):
        paper.reproduce(
            sim.Scenario.paper_reference(), tmp_path / "o", duration=5.0, golden_dir=tmp_path
        )
    assert not (tmp_path / "o").exists() and not (tmp_path / "g").exists()
    with pytest.raises(ValueError, match="no pyproject.toml of the iceship project"):
        paper.project_golden_dir(tmp_path)
    root = Path(__file__).resolve().parents[3]
    assert paper.project_golden_dir(root) == root / "tests" / "golden"


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"duration": 0.0}, "duration"),
        ({"duration": -5.0}, "duration"),
        ({"duration": math.inf}, "duration"),
        ({"write_states": -1.0}, "write_states"),
        ({"write_states": 1e-9}, "write_states"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
    ],
)
def test_reproduce_refuses_before_work(tmp_path, kw, name):
    with pytest.raises(ValueError, match=name):
        paper.reproduce(sim.Scenario.paper_reference(), tmp_path / "o", **kw)
    assert not (tmp_path / "o").exists()


def test_writable_dir(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    for bad in (f, f / "below"):
        with pytest.raises(ValueError, match="--out .* is a file"):
            outputs.writable_dir(bad)
    assert outputs.writable_dir(tmp_path / "a" / "b").is_dir()


def _row(value, seed, **kw):
    case = paper.SweepCase("speed", value, seed, 1.0, 0.005)
    r = {"param": "speed", "value": value, "seed": seed, "n_floes": 10}
    r.update(paper.sweep_setup(1.0, 0.005, case.scenario()))
    r.update(kw)
    return r


def test_sweep_table_round_trip_and_legacy_fill(tmp_path):
    rows = [_row(0.4, 0, F_max_x_kN=1.5), _row(0.2, 1, F_max_x_kN=2.5)]
    path = tmp_path / "sweep.csv"
    paper.write_sweep_csv(path, paper.merge_sweep([], rows))
    back = paper.read_sweep(path, "speed")
    assert back == paper.merge_sweep([], rows)  # typed cells, sorted by (value, seed)
    # a table from before the bow-form and hull-friction columns: read as what it ran with
    old = [{k: v for k, v in r.items() if k not in ("bow_form", "hull_friction")} for r in rows]
    paper.write_sweep_csv(path, old)
    legacy = paper.read_sweep(path, "speed")
    assert {r["bow_form"] for r in legacy} == {"stem"}
    assert {r["hull_friction"] for r in legacy} == {0.35}
    # a new row replaces the old one of the same (value, seed)
    merged = paper.merge_sweep(back, [_row(0.4, 0, F_max_x_kN=9.0)])
    assert [r["F_max_x_kN"] for r in merged] == [2.5, 9.0]


def test_sweep_refuses_foreign_tables(tmp_path):
    path = tmp_path / "sweep.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a sweep table"):
        paper.read_sweep(path, "speed")
    paper.write_sweep_csv(path, [_row(0.4, 0)])
    with pytest.raises(ValueError, match="holds a 'speed' sweep"):
        paper.read_sweep(path, "thickness")
    path.write_text("param,value,seed\nspeed,abc,0\n")
    with pytest.raises(ValueError, match="line 2"):
        paper.read_sweep(path, "speed")
    for kw, name in (({"seeds": 0}, "seeds"), ({"jobs": 0}, "jobs"), ({"duration": 0}, "dur")):
        with pytest.raises(ValueError, match=name):
            paper.sweep("speed", tmp_path / "s", values=[0.4], **kw)
    with pytest.raises(ValueError, match="param"):
        paper.sweep("colour", tmp_path / "s")


def test_sweep_case_rows_and_scenarios():
    c = paper.SweepCase("normal_stiffness", 293.5e3, 0, 1.0, 0.005)
    assert c.scenario().contact.normal_stiffness == 293.5e3
    c = paper.SweepCase("concentration", 0.5, 0, 1.0, 0.005, paper.CaseOptions(bow_form="stem"))
    sc = c.scenario()
    assert sc.ice.concentration == 0.5 and sc.hull.bow_form == "stem"
    assert dataclasses.replace(c, value=0.6).scenario().ice.concentration == 0.6
