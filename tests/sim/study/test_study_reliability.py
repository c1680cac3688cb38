"""Failed cases reported as text, workers that die with their parent, locked and checked
sweep tables, atomic writes under a file-size limit."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from sim.study import paper
from sim.study.backends import CaseError, CaseFailure, map_cases
from sim.study.outputs import file_lock

ROOT = Path(__file__).resolve().parents[3]


class ThreeArgError(Exception):
    """An exception that pickles but cannot be unpickled (like a 3-argument __init__)."""

    def __init__(self, what, t, floe):
        super().__init__(f"{what} at t = {t} s (floe {floe})")


def _fail_with_three_args(x):
    if x == 2:
        raise ThreeArgError("kinetic energy blow-up", 0.1, 7)
    return x


def test_a_failed_case_is_reported_with_its_message_and_the_others_finish():
    got = dict(map_cases(_fail_with_three_args, [1, 2, 3], workers=1, quiet=True, warm=None,
                         keep_going=True))  # fmt: skip
    assert got[0] == 1 and got[2] == 3
    f = got[1]
    assert isinstance(f, CaseFailure) and f.index == 1 and f.case == "2"
    assert f.type_name == "ThreeArgError"
    assert f.message == "kinetic energy blow-up at t = 0.1 s (floe 7)"
    assert "_fail_with_three_args" in f.traceback


def test_without_keep_going_the_first_failure_is_raised_with_its_message():
    with pytest.raises(CaseError, match=r"case 1 2: ThreeArgError: kinetic energy blow-up"):
        list(map_cases(_fail_with_three_args, [1, 2, 3], workers=2, quiet=True, warm=None))


POOL_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, time
    from sim.study.backends import map_cases

    # Ctrl-C as a terminal delivers it, whatever disposition the test process passed down
    signal.signal(signal.SIGINT, signal.default_int_handler)

    def nap(x):
        os.write(1, f"worker {os.getpid()}\\n".encode())  # one write: no interleaving
        time.sleep(120)
        return x

    if __name__ == "__main__":
        for _ in map_cases(nap, [1, 2, 3, 4], workers=2, quiet=True, warm=None):
            pass
    """
)


def _start_pool(tmp_path):
    script = tmp_path / "pool.py"
    script.write_text(POOL_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,  # noqa
                         env=env, cwd=tmp_path)  # fmt: skip
    lines = [p.stdout.readline() for _ in range(2)]
    assert all(ln.startswith("worker") for ln in lines), lines
    pids = [int(ln.split()[1]) for ln in lines]
    return p, pids


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (dead, not yet reaped) counts as gone
    stat = Path(f"/proc/{pid}/stat")
    return not (stat.exists() and stat.read_text().split(") ")[1].startswith("Z"))


def _gone_within(pids, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not any(_alive(q) for q in pids):
            return True
        time.sleep(0.1)
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl is Linux's")
def test_workers_die_with_their_parent_even_on_sigkill(tmp_path):
    p, pids = _start_pool(tmp_path)
    p.kill()
    p.wait(5)
    try:
        assert _gone_within(pids, 5.0), "a worker outlived its killed parent"
    finally:
        for q in pids:
            if _alive(q):
                os.kill(q, signal.SIGKILL)


@pytest.mark.parametrize("signals", [[signal.SIGINT], [signal.SIGINT, signal.SIGINT],
                                     [signal.SIGTERM]])  # fmt: skip
def test_interrupts_end_the_pool_within_seconds(tmp_path, signals):
    p, pids = _start_pool(tmp_path)
    t0 = time.monotonic()
    if signals == [signal.SIGTERM]:  # a bare script: SIGTERM kills it, the workers follow
        p.send_signal(signal.SIGTERM)
    else:
        for s in signals:
            p.send_signal(s)
            time.sleep(0.5)
    try:
        p.wait(10)
        assert time.monotonic() - t0 < 8.0
        assert _gone_within(pids, 5.0), "a worker was left behind"
    finally:
        if p.poll() is None:
            p.kill()
        for q in pids:
            if _alive(q):
                os.kill(q, signal.SIGKILL)


ROW = {
    "param": "speed", "value": 0.4, "seed": 0, "n_floes": 10, "duration_s": 1.0, "dt_s": 0.005,
    "bow_angle_deg": 52.0, "bow_form": "wedge", "domain_length_m": 200.0,
    "domain_width_m": 70.0, "hull_friction": 0.35, "wall_s": 1.0, "F_max_x_kN": 3.0,
    "F_mean_x_kN": -1.0, "max_overlap_m": 0.01, "n_submerged_end": 0,
}  # fmt: skip


def _table(path, **change):
    row = {**ROW, **change}
    paper.write_sweep_csv(path, [ROW | {"seed": 5}, row])
    return path


@pytest.mark.parametrize(
    "change, column",
    [
        ({"seed": 1.5}, "seed"),
        ({"seed": -1}, "seed"),
        ({"value": float("nan")}, "value"),
        ({"value": -0.4}, "value"),
        ({"F_max_x_kN": float("inf")}, "F_max_x_kN"),
        ({"n_floes": "many"}, "n_floes"),
        ({"bow_form": "round"}, "bow_form"),
    ],
)
def test_append_refuses_a_bad_row_naming_its_line_and_column(tmp_path, change, column):
    p = _table(tmp_path / "sweep.csv", **change)
    with pytest.raises(ValueError, match=rf"line 3, column '{column}'"):
        paper.read_sweep(p, "speed")


def test_append_refuses_a_truncated_last_line(tmp_path):
    p = _table(tmp_path / "sweep.csv")
    text = p.read_text()
    p.write_text(text[:-2])  # the last value cut off, no line end
    with pytest.raises(ValueError, match="line 3 is cut short"):
        paper.read_sweep(p, "speed")
    p.write_text(text[: text.rindex(",")] + "\n")  # a row with a cell missing
    with pytest.raises(ValueError, match="line 3: no cell for column 'n_submerged_end'"):
        paper.read_sweep(p, "speed")


def test_a_good_table_reads_back_typed(tmp_path):
    rows = paper.read_sweep(_table(tmp_path / "sweep.csv"), "speed")
    assert [r["seed"] for r in rows] == [5, 0] and isinstance(rows[1]["seed"], int)
    assert rows[1]["F_mean_x_kN"] == -1.0


LOCK_SCRIPT = textwrap.dedent(
    """
    import sys, time
    from sim.study import paper
    from sim.study.outputs import file_lock

    out, first = sys.argv[1], int(sys.argv[2])
    csv, lock = out + "/sweep.csv", out + "/.sweep.csv.lock"
    row = {"param": "speed", "value": 0.4, "seed": 0, "n_floes": 1}
    new = []
    for s in range(first, first + 15):
        new.append(dict(row, seed=s))
        with file_lock(lock):
            import os
            old = paper.read_sweep(csv, "speed") if os.path.exists(csv) else []
            time.sleep(0.01)
            paper.write_sweep_csv(csv, paper.merge_sweep(old, new))
    """
)


def test_locked_read_merge_write_keeps_every_row_of_concurrent_writers(tmp_path):
    script = tmp_path / "w.py"
    script.write_text(LOCK_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    ps = [subprocess.Popen([sys.executable, str(script), str(tmp_path), str(k)], env=env)
          for k in (0, 100)]  # fmt: skip
    assert [p.wait(120) for p in ps] == [0, 0]
    rows = paper.read_sweep(tmp_path / "sweep.csv", "speed")
    assert sorted(r["seed"] for r in rows) == [*range(15), *range(100, 115)]
    with file_lock(tmp_path / ".sweep.csv.lock"):  # free again
        pass


FSIZE_SCRIPT = textwrap.dedent(
    """
    import resource, signal, sys
    from sim.study import paper

    path = sys.argv[1]
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    rows = [{"param": "speed", "value": 0.4, "seed": s, "n_floes": 1} for s in range(2000)]
    try:
        paper.write_sweep_csv(path, rows)
    except OSError as e:
        print("ERROR", e)
        sys.exit(3)
    """
)


def test_a_file_size_limit_gives_a_clear_error_and_leaves_no_stale_file(tmp_path):
    target = tmp_path / "sweep.csv"
    target.write_text("old table\n")
    script = tmp_path / "f.py"
    script.write_text(FSIZE_SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, str(script), str(target)], env=env, capture_output=True,
                       text=True, timeout=120)  # fmt: skip
    assert r.returncode == 3, r.stderr
    assert f"{target} could not be written" in r.stdout and "File too large" in r.stdout
    assert target.read_text() == "old table\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.py", "sweep.csv"]


def test_sweep_append_keeps_the_rows_another_writer_added_meanwhile(tmp_path, monkeypatch):
    import sim.study.backends as backends

    ref = paper.case_scenario(paper.CaseOptions(), dt=0.005)
    setup = paper.sweep_setup(1.0, 0.005, ref)

    def row(value, seed):
        return {"param": "speed", "value": value, "seed": seed, "n_floes": 1, **setup}

    csv = tmp_path / "sweep.csv"

    def fake_map_cases(fn, cases, **kw):
        for i, c in enumerate(cases):
            # another study appends its row between two of this one's
            with file_lock(tmp_path / ".sweep.csv.lock"):
                old = paper.read_sweep(csv, "speed") if csv.exists() else []
                paper.write_sweep_csv(csv, paper.merge_sweep(old, [row(0.9, 100 + i)]))
            yield i, row(c.value, c.seed)

    monkeypatch.setattr(backends, "map_cases", fake_map_cases)
    monkeypatch.setattr(paper, "plot_sweep", lambda *a, **k: None)
    got = paper.sweep("speed", tmp_path, values=[0.3, 0.5], duration=1.0, append=True,
                      quiet=True)  # fmt: skip
    table = paper.read_sweep(csv, "speed")
    want = [(0.3, 0), (0.5, 0), (0.9, 100), (0.9, 101)]
    assert sorted((r["value"], r["seed"]) for r in table) == want
    assert sorted((r["value"], r["seed"]) for r in got) == want
