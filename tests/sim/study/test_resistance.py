"""The ice resistance study: its cases, CSV, fit, published formula and Galilean pair."""

import csv
import math

import numpy as np
import pytest

from sim.study import resistance as rs


def test_published_formula_against_a_hand_value():
    # V 1 m/s, h 0.5 m, C 0.5, B 20 m, rho_i 900: Fr = 1 / sqrt(9.81 * 0.25) = 0.63855
    fr = 1.0 / math.sqrt(9.81 * 0.5 * 0.5)
    hand = 0.5 * 4.4 * fr**-0.8267 * 900.0 * 20.0 * 0.5 * 1.0 * 0.5**2
    got = rs.published_resistance(1.0, 0.5, 0.5, 20.0, "slender", ice_density=900.0)
    assert math.isclose(float(got), hand, rel_tol=1e-12)
    assert math.isclose(hand, 7172.2, rel_tol=1e-4)  # [N]: 0.5 * 4.4 * 1.44892 * 2250
    blunt = rs.published_resistance(1.0, 0.5, 0.5, 20.0, "blunt", ice_density=900.0)
    assert math.isclose(float(blunt), 0.5 * 16.1 * fr**-1.7937 * 900.0 * 20 * 0.5 * 0.5**3)
    with pytest.raises(ValueError, match="form"):
        rs.published_resistance(1.0, 0.5, 0.5, 20.0, "round")


def test_published_exponents_are_those_of_the_formula():
    for form in rs.PUBLISHED:
        e = rs.published_exponents(form)
        r0 = rs.published_resistance(1.0, 0.5, 0.5, 20.0, form)
        for name, args in (
            ("speed", (2.0, 0.5, 0.5)),
            ("thickness", (1.0, 1.0, 0.5)),
            ("concentration", (1.0, 0.5, 1.0)),
        ):
            r1 = rs.published_resistance(*args, 20.0, form)
            assert math.isclose(math.log(r1 / r0) / math.log(2.0), e[name], rel_tol=1e-12)


def test_fit_recovers_known_exponents():
    rng = np.random.default_rng(3)
    rows = []
    for v in (0.5, 1.0, 1.5, 2.0):
        for c in (0.4, 0.55, 0.7):
            for h in (0.4, 0.6, 0.8):
                for _ in range(3):
                    r = 50.0 * v**1.2 * h**1.5 * c**2.5 * math.exp(rng.normal(0.0, 0.05))
                    rows.append(
                        {
                            "resistance_mean_kN": r,
                            "speed_m_s": v,
                            "thickness_m": h,
                            "concentration": c,
                        }
                    )
    fit = rs.fit_exponents(rows)
    for name, p in (("speed", 1.2), ("thickness", 1.5), ("concentration", 2.5)):
        assert abs(fit["exponents"][name] - p) < 3.0 * fit["se"][name], name
        assert 0.0 < fit["se"][name] < 0.1
    assert abs(fit["coefficient"] - 50.0) < 5.0 and fit["n"] == len(rows)
    # a factor held fixed is left out; a non-positive mean is dropped
    one = [dict(r, thickness_m=0.6) for r in rows] + [dict(rows[0], resistance_mean_kN=-1.0)]
    fit = rs.fit_exponents(one)
    assert math.isnan(fit["exponents"]["thickness"]) and fit["dropped"] == 1


def test_cases_and_scenarios():
    cases = rs.cases_of(
        [0.5, 1.0],
        [0.6],
        [0.6],
        [10.0],
        hulls=("ship",),
        modes=("towed", "fixed"),
        seeds=2,
        duration=10.0,
        transient=2.0,
    )
    assert len(cases) == 2 * 2 * 2
    towed = next(c for c in cases if c.mode == "towed").scenario()
    fixed = next(c for c in cases if c.mode == "fixed").scenario()
    assert towed.vessel.towing.speed == 0.5 and towed.water.current == (0.0, 0.0)
    assert towed.domain.window == "follow" and towed.domain.ice_inflow == "fresh"
    assert fixed.vessel is None and fixed.water.current == (0.5, 0.0)
    assert fixed.domain.window == "fixed" and fixed.hull_heading == math.pi
    with pytest.raises(ValueError, match="transient"):
        rs.ResistanceCase("ship", "towed", 1.0, 0.6, 0.6, 10.0, 0, 10.0, 10.0)
    with pytest.raises(ValueError, match="hull"):
        rs.ResistanceCase("barge", "towed", 1.0, 0.6, 0.6, 10.0, 0, 10.0, 1.0)


def _rows(mode, means, v=1.0):
    return [
        {
            "hull": "paper",
            "mode": mode,
            "speed_m_s": v,
            "concentration": 0.6,
            "thickness_m": 0.6,
            "floe_diameter_m": 10.0,
            "seed": k,
            "resistance_mean_kN": m,
            "resistance_sd_kN": 1.0,
            "resistance_peak_kN": 2 * m,
        }
        for k, m in enumerate(means)
    ]


def test_summary_and_galilean_table():
    rows = _rows("towed", [10.0, 12.0, 14.0]) + _rows("fixed", [11.0, 13.0, 15.0])
    s = rs.summary(rows)
    t = next(p for p in s if p["mode"] == "towed")
    assert t["mean_kN"] == 12.0 and math.isclose(t["se_kN"], 2.0 / math.sqrt(3.0))
    (g,) = rs.galilean_table(rows)
    assert g["diff_kN"] == -1.0 and math.isclose(g["combined_se_kN"], 2.0 * math.sqrt(2.0 / 3.0))
    assert g["within_2se"]
    far = _rows("towed", [10.0, 10.1, 9.9]) + _rows("fixed", [20.0, 20.1, 19.9])
    assert not rs.galilean_table(far)[0]["within_2se"]


def test_galilean_pair_runs_on_a_tiny_case(tmp_path):
    """The towed hull and the fixed hull in drifting ice, one short run each."""
    cases = rs.cases_of(
        [1.0],
        [0.5],
        [0.5],
        [10.0],
        hulls=("paper",),
        modes=("towed", "fixed"),
        seeds=1,
        duration=4.0,
        transient=1.0,
    )
    res = rs.resistance_study(cases, tmp_path, quiet=True)
    assert res["ran"] == 2 and not res["failures"]
    (g,) = rs.galilean_table(res["rows"])
    assert g["towed_seeds"] == g["fixed_seeds"] == 1
    for r in res["rows"]:
        assert r["n_samples"] == round(3.0 / r["dt_s"])
        assert r["resistance_peak_kN"] >= r["resistance_mean_kN"]
    towed = next(r for r in res["rows"] if r["mode"] == "towed")
    assert math.isclose(towed["distance_m"], 4.0, rel_tol=1e-9)


def test_cli_writes_the_csv_with_its_columns_and_resumes(tmp_path, capsys):
    from agents import cli

    argv = [
        "resistance",
        "--speed",
        "1.0",
        "--concentration",
        "0.5",
        "--thickness",
        "0.5",
        "--floe-diameter",
        "10",
        "--seeds",
        "1",
        "--duration",
        "3",
        "--transient",
        "1",
        "--hull",
        "paper",
        "--out",
        str(tmp_path),
        "--quiet",
    ]
    assert cli.main(argv) == 0
    with open(tmp_path / "resistance.csv") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        assert tuple(reader.fieldnames) == rs.COLUMNS
    assert len(rows) == 1 and rows[0]["hull"] == "paper" and rows[0]["seed"] == "0"
    assert float(rows[0]["resistance_peak_kN"]) >= float(rows[0]["resistance_mean_kN"])
    assert (tmp_path / "resistance.png").stat().st_size > 0
    with open(tmp_path / "summary.csv") as f:
        (point,) = list(csv.DictReader(f))
    assert point["seeds"] == "1" and point["mean_kN"] == rows[0]["resistance_mean_kN"]
    before = (tmp_path / "resistance.csv").read_text()
    res = rs.resistance_study(
        rs.cases_of(
            [1.0], [0.5], [0.5], [10.0], hulls=("paper",), seeds=1, duration=3.0, transient=1.0
        ),
        tmp_path,
        quiet=True,
    )
    assert res["ran"] == 0 and res["skipped"] == 1  # a rerun skips the finished run
    assert (tmp_path / "resistance.csv").read_text() == before
    assert cli.main(["resistance", "--table", str(tmp_path / "resistance.csv")]) == 0
    assert "| paper | towed | 1 |" in capsys.readouterr().out
