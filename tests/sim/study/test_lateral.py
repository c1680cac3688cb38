"""The lateral-load study: its hypotheses, its CSV and its table."""

import csv

import numpy as np
import pytest

from sim.study import lateral


def test_every_hypothesis_changes_one_thing():
    ref = lateral.hypothesis_scenario("reference")
    for name, h in lateral.HYPOTHESES.items():
        if h.build is None:
            assert h.status == lateral.PENDING
            with pytest.raises(ValueError, match="pending"):
                lateral.hypothesis_scenario(name)
            continue
        sc = lateral.hypothesis_scenario(name)
        changed = [f for f in ("ice", "water", "contact", "domain", "hull", "vessel")
                   if getattr(sc, f) != getattr(ref, f)]  # fmt: skip
        assert len(changed) == (0 if name == "reference" else 1), (name, changed)
    assert lateral.hypothesis_scenario("walls_100m").domain.lateral_walls
    assert not lateral.hypothesis_scenario("periodic_100m").domain.lateral_walls
    assert lateral.hypothesis_scenario("floe_mu_0.5").contact.hull_mu == ref.contact.hull_mu


def test_largest_peaks_are_apart():
    t = np.arange(1000) * 0.1
    f = np.zeros(1000)
    f[[100, 101, 500, 800, 802]] = [5.0, 6.0, -4.0, 3.0, 2.5]
    assert lateral.largest_peaks(t, f, 3, apart=1.0) == [101, 500, 800]


def test_study_smoke_writes_its_csv_and_table(tmp_path):
    rc = lateral.main(["--out", str(tmp_path), "--seeds", "1", "--duration", "2",
                       "--only", "reference", "--only", "walls_70m"])  # fmt: skip
    assert rc == 0
    with open(tmp_path / "lateral.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["hypothesis"] for r in rows] == ["reference", "walls_70m"]
    for r in rows:
        for a in ("x", "y", "z", "port_y", "stbd_y"):
            for k in ("F_max", "F_window_peak_mean", "F_mean"):
                assert f"{k}_{a}_kN" in r
    assert float(rows[0]["F_max_x_kN"]) > 0.0  # the ice reaches the bow in 2 s
    assert (tmp_path / "disks" / "reference_seed0.npz").exists()
    text = lateral.table(lateral.read_rows(tmp_path / "lateral.csv"))
    assert "fresh inflow" in text and "pending" in text and "| 1 |" in text
    # a second call resumes: nothing left to run
    assert lateral.study(tmp_path, ["reference"], 1, 0, 2.0, quiet=True)[0]["seed"] == 0


def test_mechanism_figures_and_peaks(tmp_path):
    info = lateral.mechanism("reference", 0, 12.0, tmp_path)
    for f in info["figures"]:
        assert (tmp_path / f).stat().st_size > 1000
    ts = [p[0] for p in info["peaks"]]
    # up to three peaks at least 5 s apart (a short record may hold fewer)
    assert 2 <= len(ts) <= 3 and ts == sorted(ts)
    assert all(b - a >= 5.0 for a, b in zip(ts, ts[1:], strict=False))
    for t, *_, xc in info["peaks"]:
        assert 0.0 < t <= 12.0 and -27.5 <= xc <= 27.5
    assert info["row"]["hypothesis"] == "reference"
