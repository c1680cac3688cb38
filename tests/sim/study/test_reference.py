"""The moored-ship reference case: golden load records and the paper's numbers.

Golden files are written only by ``iceship reproduce --write-golden`` (the code itself); the
tests re-run the case and compare bitwise under the pinned numpy/numba/llvmlite of
``.ci/constraints.txt`` (otherwise the 20 s record's load statistics within a measured
tolerance, see ``STATS_RTOL``). The full 600 s record and the paper comparison
run only with ICESHIP_FULL=1 (CI sets it).
"""

import dataclasses
import json
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import sim
from sim.study.paper import golden_path, golden_record

GOLDEN_DIR = Path(__file__).resolve().parents[2] / "golden"

FULL = os.environ.get("ICESHIP_FULL") == "1"
PAPER = {"x": (155.1, 87.2), "y": (138.2, 91.6), "z": (31.7, 19.5)}


CONSTRAINTS = Path(__file__).resolve().parents[3] / ".ci" / "constraints.txt"
# Load statistics of the 20 s record away from the pinned versions: relative tolerance,
# each statistic against the largest of its kind (force, moment). Measured: a 1e-12 m shift
# of one floe (x of floe 0, 100, 200 or 300 of seed 0) changes them by at most 3.7e-10 of
# that scale over the 20 s (mean Mz; mean Fy 2.9e-11; three of the floes change nothing);
# round-off of other numpy/numba/llvmlite versions perturbs every floe at each step, hence
# a margin of 1e3 on the measured spread.
STATS_RTOL = 1e3 * 3.7e-10


def pinned_versions():
    """Whether numpy, numba and llvmlite are the versions of .ci/constraints.txt."""
    import llvmlite
    import numba

    have = {"numpy": np.__version__, "numba": numba.__version__, "llvmlite": llvmlite.__version__}
    pins = {}
    for line in CONSTRAINTS.read_text().splitlines():
        line = line.split("#")[0].strip()
        if "==" in line:
            name, ver = line.split("==")
            pins[name.strip()] = ver.strip()
    return all(pins.get(k) == v for k, v in have.items())


def load_statistics(force, moment):
    """(mean, max |.|, std) per component of the decimated force (m, 3) and moment (m, 3)."""
    f, m = np.asarray(force), np.asarray(moment)
    fs = np.concatenate([f.mean(0), np.abs(f).max(0), f.std(0)])
    ms = np.concatenate([m.mean(0), np.abs(m).max(0), m.std(0)])
    return fs, ms


def _check_golden(duration, seed):
    path = golden_path(duration, seed, GOLDEN_DIR)
    assert path.exists(), f"missing golden file {path}: run iceship reproduce --write-golden"
    gold = json.loads(path.read_text())
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=seed)
    hist = s.run(duration)
    rec = golden_record(hist, s.dt)
    assert rec["n_steps"] == gold["n_steps"]
    assert np.array_equal(np.array(rec["t_s"]), np.array(gold["t_s"]))
    for got, want in zip(
        load_statistics(rec["force_N"], rec["moment_N_m"]),
        load_statistics(gold["force_N"], gold["moment_N_m"]),
        strict=True,
    ):
        scale = np.abs(want).max()
        assert np.all(np.abs(got - want) <= STATS_RTOL * scale), (got, want)
    if pinned_versions():
        assert np.array_equal(np.array(rec["force_N"]), np.array(gold["force_N"]))
        assert np.array_equal(np.array(rec["moment_N_m"]), np.array(gold["moment_N_m"]))
        assert rec["sha256_full_rate"] == gold["sha256_full_rate"]


def test_reference_case_short_golden():
    # the load statistics always; bitwise under the pinned numpy/numba/llvmlite
    _check_golden(20.0, 0)


def test_golden_statistics_tolerance_can_fail():
    gold = json.loads(golden_path(20.0, 0, GOLDEN_DIR).read_text())
    f = np.array(gold["force_N"])
    m = np.array(gold["moment_N_m"])
    fs, ms = load_statistics(f, m)
    # a 0.1 % change of the force record is far outside the tolerance
    fs2, _ = load_statistics(f * 1.001, m)
    assert np.any(np.abs(fs2 - fs) > STATS_RTOL * np.abs(fs).max())


@pytest.mark.full
@pytest.mark.skipif(not FULL, reason="full 600 s record: set ICESHIP_FULL=1 (CI does)")
def test_reference_case_full_golden():
    _check_golden(600.0, 0)


def _case(args):
    kw, seed, *form = args
    sc = sim.Scenario.paper_reference(**kw)
    if form:  # the hull's bow form ("stem"; default: the wedge)
        sc = sc.replace(hull=dataclasses.replace(sc.hull, bow_form=form[0]))
    s = sim.Simulation(sc, seed=seed)
    h = s.run(600.0)
    st = sim.study.loads.peak_statistics(h.t, h.force)
    return st.F_max / 1e3, st.F_window_peak_mean / 1e3, st.F_mean / 1e3


ENDS = [("speed", 0.2), ("speed", 0.8)]
STEM_ENDS = [("thickness", 0.4), ("thickness", 1.0)]  # with bow_form="stem"


@pytest.fixture(scope="module")
def paper_runs():
    """Reference case over 3 seeds, the ends of the speed range and, with the stem bow, of the
    thickness range (2 seeds)."""
    jobs = [({}, s) for s in range(3)] + [({k: v}, s) for k, v in ENDS for s in range(2)]
    jobs += [({k: v}, s, "stem") for k, v in STEM_ENDS for s in range(2)]
    with ProcessPoolExecutor(max_workers=2) as ex:
        res = list(ex.map(_case, jobs))
    ref = (np.array([r[0] for r in res[:3]]), np.array([r[1] for r in res[:3]]))
    ends = {}
    for (kw, *_), r in zip(jobs[3:], res[3:], strict=True):
        ends.setdefault(next(iter(kw.items())), []).append(r)
    for k, a in enumerate("xyz"):
        print(
            f"{a}: F_max {ref[0][:, k].mean():.1f} +- {ref[0][:, k].std(ddof=1):.1f} "
            f"(paper {PAPER[a][0]}), F'_max {ref[1][:, k].mean():.1f} +- "
            f"{ref[1][:, k].std(ddof=1):.1f} (paper {PAPER[a][1]})"
        )
    return ref, ends


full = pytest.mark.skipif(not FULL, reason="10-minute runs: set ICESHIP_FULL=1 (CI does)")


@pytest.mark.full
@full
def test_paper_F_max_x_within_factor_1p5(paper_runs):
    fmax = paper_runs[0][0][:, 0].mean()
    assert PAPER["x"][0] / 1.5 <= fmax <= PAPER["x"][0] * 1.5


@pytest.mark.full
@full
def test_paper_F_window_peak_x_within_factor_1p5(paper_runs):
    fwin = paper_runs[0][1][:, 0].mean()
    assert PAPER["x"][1] / 1.5 <= fwin <= PAPER["x"][1] * 1.5


def _end_mean(ends, key, k=1):
    return np.mean([r[k][0] for r in ends[key]])


@pytest.mark.full
@full
def test_paper_trend_speed(paper_runs):
    ends = paper_runs[1]
    for k in (0, 1):  # F_max and F'_max, x
        assert _end_mean(ends, ("speed", 0.8), k) > 2.0 * _end_mean(ends, ("speed", 0.2), k)


@pytest.mark.full
@full
@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="known difference from the paper with the stem bow (bow_form='stem'): its loads "
    "are set by the drag on the ice held under the bow (area-driven, nearly independent of "
    "H), so they do not grow with thickness (docs/paper.md, F'_max,x over 3 seeds: "
    "H = 0.4 m 140 kN, H = 1.0 m 130 kN, ratio 0.93)",
)
def test_paper_trend_thickness(paper_runs):
    # the paper: strong, roughly exponential growth from H = 0.4 to 1.0 m; "strong" = 1.5x
    # (the speed test asks 2x over its range), far beyond the seed-to-seed spread
    ends = paper_runs[1]
    for k in (0, 1):  # F_max and F'_max, x
        assert _end_mean(ends, ("thickness", 1.0), k) > 1.5 * _end_mean(ends, ("thickness", 0.4), k)


@pytest.fixture(scope="module")
def wedge_runs():
    """The ends of the thickness range with the default (wedge) bow, 3 seeds each."""
    assert sim.Scenario.paper_reference().hull.bow_form == "wedge"
    jobs = [({"thickness": h}, s) for h in (0.4, 1.0) for s in range(3)]
    with ProcessPoolExecutor(max_workers=2) as ex:
        res = list(ex.map(_case, jobs))
    return {h: res[3 * k : 3 * k + 3] for k, h in enumerate((0.4, 1.0))}


@pytest.mark.full
@full
def test_paper_trend_thickness_wedge(wedge_runs):
    # the default (wedge) bow turns the floes aside instead of pushing them under, and the
    # load grows with H (docs/paper.md: +50 % F_max, +64 % F'_max, +61 % mean over 5 seeds)
    def mean(h, k, stat=1):
        return np.mean([r[stat][k] for r in wedge_runs[h]])

    assert mean(1.0, 0) > 1.5 * mean(0.4, 0)  # F'_max,x (window-peak mean)
    assert mean(1.0, 0, stat=2) > 1.5 * mean(0.4, 0, stat=2)  # mean F_x
    # the record's single peak is an extreme value (sd ~10 % over seeds): a looser bound
    assert mean(1.0, 0, stat=0) > 1.3 * mean(0.4, 0, stat=0)


def test_paper_reference_variants():
    text = sim.Scenario.paper_reference()
    assert (text.domain.length, text.domain.width) == (200.0, 70.0)
    assert text.ice.concentration == 0.7 and text.water.current == (0.4, 0.0)
    s = sim.Simulation(text, seed=0)
    # C = 70 % of the open water (domain minus the hull's waterplane), met by count
    open_area = 200.0 * 70.0 - s.hull_geometry.waterplane_area
    assert abs(s.n_floes * np.pi * 2.5**2 / open_area - 0.7) < 0.01
    table = sim.Scenario.paper_reference(variant="table")
    assert (table.domain.length, table.domain.width) == (600.0, 250.0)
    assert sim.Simulation(table, seed=0).n_floes == 1600
    with pytest.raises(ValueError, match="variant"):
        sim.Scenario.paper_reference(variant="nope")
