"""The standard manoeuvres in ice: the command, its JSON and plots, open water and ice."""

import json
import math

import pytest

from sim.study import manoeuvre_ice as mi


def test_open_water_turning_circle_measures(tmp_path):
    res = mi.run_manoeuvre("turning", "none", propeller=0.6, duration=400.0)
    assert res["error"] is None and res["window"] is None
    assert math.isclose(res["approach_speed"], res["open_water_speed"], rel_tol=1e-4)
    # a 35 deg turn: heading through 180 deg, the measures within MSC.137(76)'s limits
    assert res["heading_change_deg"] > 180.0
    assert 0.0 < res["advance"] < res["imo_limits"]["advance"]
    assert 0.0 < res["tactical_diameter"] < res["imo_limits"]["tactical_diameter"]
    assert 0.0 < res["speed_loss"] < 1.0
    mi.write_outputs(res, tmp_path)
    data = json.loads((tmp_path / "manoeuvre.json").read_text())
    for key in ("advance", "transfer", "tactical_diameter", "speed_loss", "approach_speed"):
        assert key in data
    for f in ("track.png", "ice_load.png", "track.csv"):
        assert (tmp_path / f).stat().st_size > 0


def test_open_water_zigzag_overshoots():
    res = mi.run_manoeuvre("zigzag", "none", propeller=0.6, duration=300.0)
    assert res["first_overshoot_deg"] > 0.0 and res["second_overshoot_deg"] > 0.0
    assert res["first_overshoot_deg"] < res["imo_limits"]["zigzag10_first"]


def test_preset_scenarios_hold_the_transit_ship():
    for preset in ("calm", "moderate", "severe"):
        sc = mi.preset_scenario(preset)
        assert sc.vessel.mooring.kind == "none" and sc.vessel.propulsion is not None
        assert sc.water.current == (0.0, 0.0) and sc.domain.ice_inflow == "fresh"
        assert sc.domain.window == mi.window_kind()
    assert mi.preset_scenario("severe").ice.distribution is not None
    # a turning ship needs the window to follow in x and y: square, about the ship
    assert mi.window_kind() == "follow_xy"
    dom = mi.preset_scenario("calm").domain
    assert (dom.length, dom.width) == mi.WINDOW_XY
    strip = mi.preset_scenario("calm", window="follow").domain
    assert (strip.length, strip.width) == mi.WINDOW
    with pytest.raises(ValueError, match="preset"):
        mi.preset_scenario("arctic")
    with pytest.raises(ValueError, match="kind"):
        mi.run_manoeuvre("spiral", "none")


def test_zigzag_in_ice_short_run_records_the_ice_loads(tmp_path):
    from agents import cli

    argv = [
        "manoeuvre",
        "--kind",
        "zigzag",
        "--preset",
        "calm",
        "--out",
        str(tmp_path),
        "--approach",
        "2",
        "--duration",
        "3",
    ]
    assert cli.main(argv) == 0
    data = json.loads((tmp_path / "manoeuvre.json").read_text())
    assert data["preset"] == "calm" and data["ice"]["concentration"] == 0.4
    assert data["approach_speed"] > 0.0 and "mean_resistance" in data
    lines = (tmp_path / "track.csv").read_text().splitlines()
    assert lines[0].split(",") == list(mi.TRACK_COLUMNS) and len(lines) == 1 + 11


def test_cli_choices_agree_with_sim():
    from agents import cli
    from sim.study import resistance

    assert cli.MANOEUVRE_KINDS == mi.KINDS
    assert ("none", *cli.PRESETS) == mi.PRESETS
    assert cli.RESISTANCE_HULLS == resistance.HULLS
    assert cli.RESISTANCE_MODES == resistance.MODES
