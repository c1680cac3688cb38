"""Output files: directories checked before work, files written atomically."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.study.outputs import atomic_path, writable_dir, write_atomic


def test_write_atomic_replaces_whole_file(tmp_path: Path) -> None:
    target = tmp_path / "a.json"
    target.write_text("old")
    write_atomic(target, '{"new": 1}')
    assert target.read_text() == '{"new": 1}'
    write_atomic(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def test_failed_write_keeps_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "a.csv"
    target.write_text("kept")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("stopped while writing")
    assert target.read_text() == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


def test_temporary_names_are_unique(tmp_path: Path) -> None:
    target = tmp_path / "a.csv"
    with atomic_path(target) as t1, atomic_path(target) as t2:
        assert t1 != t2
        t1.write_text("1")
        t2.write_text("2")
    assert target.read_text() == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


def test_writable_dir_refuses_a_file(tmp_path: Path) -> None:
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(ValueError, match="--out"):
        writable_dir(f / "sub")
