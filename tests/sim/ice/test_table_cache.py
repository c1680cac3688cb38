"""A broken on-disk hydrodynamic table is detected, reported in one line and rebuilt."""

from __future__ import annotations

import io

import numpy as np
import pytest

from sim.ice import hydro, table_cache
from sim.step import driver

R, r = 1.1, 0.2  # a small floe: its table builds in a fraction of a second
N_H = 21


@pytest.fixture
def cache(monkeypatch, tmp_path):
    """An empty table cache in a temporary ICESHIP_CACHE_DIR, no table in memory."""
    monkeypatch.setenv("ICESHIP_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(driver, "_TABLES", {})
    return tmp_path


def _cached(cache):
    (path,) = cache.glob("hydro_*.npz")
    return path


def _rebuilt(cache, capfd):
    """The table after a new process would read the cache (memory cleared), and stderr."""
    driver._TABLES.clear()
    t = driver.hydro_table(R, r, N_H)
    return t, capfd.readouterr().err


def test_a_whole_table_is_read_back_silently(cache, capfd):
    t0 = driver.hydro_table(R, r, N_H)
    path = _cached(cache)
    t1, err = _rebuilt(cache, capfd)
    assert err == ""
    for f in hydro.HydroTable._fields:
        assert np.array_equal(getattr(t0, f), getattr(t1, f))
    assert table_cache.table_problem(t1, R, r, N_H) is None
    assert path.exists()


@pytest.mark.parametrize("damage", ["truncate", "random"])
def test_a_truncated_or_garbage_file_is_rebuilt_with_a_warning(cache, capfd, damage):
    t0 = driver.hydro_table(R, r, N_H)
    path = _cached(cache)
    data = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    else:
        path.write_bytes(np.random.default_rng(0).bytes(len(data)))
    t1, err = _rebuilt(cache, capfd)
    assert err.count("\n") == 1 and "hydrodynamic table" in err and "rebuilding" in err
    assert str(path) in err
    assert np.array_equal(t1.vma, t0.vma)
    _, err = _rebuilt(cache, capfd)  # healed: the next start reads it silently
    assert err == ""


def test_arrays_that_disagree_with_the_header_are_rebuilt(cache, capfd):
    t0 = driver.hydro_table(R, r, N_H)
    path = _cached(cache)
    short = t0._asdict()
    short["vma"] = t0.vma[:, :-3]  # shorter than its n_h
    short["offset"] = t0.offset[:, :-3]
    np.savez(path, **short)
    t1, err = _rebuilt(cache, capfd)
    assert "vma" in err and "rebuilding" in err
    assert t1.vma.shape == t0.vma.shape
    other = dict(t0._asdict(), n_h=np.int64(t0.n_h - 3))  # the header cut with them
    other["vma"], other["offset"] = short["vma"], short["offset"]
    np.savez(path, **other)
    _, err = _rebuilt(cache, capfd)
    assert "header n_h" in err


def test_table_problem_names_what_disagrees():
    t = hydro.build_hydro_table(R, r, n_h=N_H)
    assert table_cache.table_problem(t, R, r, N_H) is None
    assert "header n_h" in table_cache.table_problem(t, R, r, N_H + 1)
    assert "R = " in table_cache.table_problem(t, R + 0.1, r - 0.1, N_H)
    bad = t._replace(offset=np.where(t.offset == 0.0, np.nan, t.offset))
    assert table_cache.table_problem(bad, R, r, N_H) == "offset is not finite"
    bad = t._replace(h0=t.h0.astype(np.float32))
    assert "h0" in table_cache.table_problem(bad, R, r, N_H)
    out = io.StringIO()
    assert table_cache.read_table(table_cache.Path("/nonexistent/x.npz"), R, r, N_H, out) is None
    assert out.getvalue() == ""  # absent: nothing to say
