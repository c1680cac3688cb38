"""map_cases: the process pool and Ray tasks give the same results, as each case finishes."""

import importlib.util
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import sim
from sim.study.backends import map_cases

HAS_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(
    not HAS_RAY, reason="Ray is not installed (pip install -e .[ray]); .ci/run installs it"
)


def _square(x):
    return x * x


def _fail_on_two(x):
    if x == 2:
        raise RuntimeError("case two")
    return x


def _load_case(case):
    """5 s of the reference case at one drift speed and seed: the load record and statistics."""
    speed, seed = case
    s = sim.Simulation(sim.Scenario.paper_reference(speed=speed), seed=seed)
    h = s.run(5.0)
    st = sim.study.loads.peak_statistics(h.t, h.force)
    return {
        "force": np.asarray(h.force),
        "F_max": np.asarray(st.F_max),
        "F_mean": np.asarray(st.F_mean),
        "F_window_peak_mean": np.asarray(st.F_window_peak_mean),
        "max_overlap": s.max_overlap,
    }


LOAD_CASES = [(0.4, 0), (0.6, 1)]


def test_process_backend_yields_every_index_once():
    cases = [3, 1, 4, 1, 5]
    got = list(map_cases(_square, cases, workers=2, quiet=True, warm=None))
    assert sorted(i for i, _ in got) == list(range(len(cases)))
    assert dict(got) == {i: c * c for i, c in enumerate(cases)}


def test_process_backend_raises_the_case_error():
    with pytest.raises(RuntimeError, match="case two"):
        list(map_cases(_fail_on_two, [1, 2, 3], workers=2, quiet=True, warm=None))


def test_warm_runs_once_before_the_cases():
    calls = []
    it = map_cases(_square, [1, 2], workers=1, quiet=True, warm=lambda: calls.append(1))
    assert calls == []  # a generator: nothing before the first result is asked for
    assert dict(it) == {0: 1, 1: 4} and calls == [1]


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"backend": "dask"}, "backend must be one of"),
        ({"workers": 0}, "workers must be an integer >= 1"),
        ({"workers": 1.5}, "workers must be an integer >= 1"),
        ({"address": "127.0.0.1:6379"}, "needs backend='ray'"),
    ],
)
def test_bad_arguments(kw, match):
    with pytest.raises(ValueError, match=match):
        next(map_cases(_square, [1], quiet=True, warm=None, **kw))


@pytest.mark.skipif(HAS_RAY, reason="checks the message shown when Ray is missing")
def test_ray_missing_names_the_extra():
    with pytest.raises(ImportError, match=r"--backend ray.*pip install -e \.\[ray\]"):
        next(map_cases(_square, [1], backend="ray", quiet=True, warm=None))


@needs_ray
def test_ray_backend_equals_process_backend_bitwise():
    from sim.study.backends import import_ray

    ray = import_ray(local=True)
    from ray import cloudpickle

    # the test module is not importable in Ray's workers: send its functions by value
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    proc = dict(map_cases(_load_case, LOAD_CASES, backend="process", workers=2, quiet=True))
    rays = dict(map_cases(_load_case, LOAD_CASES, backend="ray", workers=2, quiet=True))
    assert not ray.is_initialized()  # the local instance is stopped after the cases
    assert sorted(proc) == sorted(rays) == [0, 1]
    for i in proc:
        for k, v in proc[i].items():
            np.testing.assert_array_equal(rays[i][k], v, err_msg=k, strict=True)
    # the two cases differ: the comparison is not between two empty records
    assert not np.array_equal(proc[0]["force"], proc[1]["force"])
    assert np.abs(proc[0]["F_max"]).max() > 0.0


@needs_ray
@pytest.mark.skipif(shutil.which("ss") is None, reason="needs ss (iproute2) to list sockets")
def test_local_ray_listens_on_loopback_only():
    from sim.study.backends import LOCAL_RAY_HOST, import_ray, ray_init

    ray = import_ray(local=True)
    assert ray_init(None, 1)
    try:
        pids = {str(p) for p in _ray_pids()}
        out = subprocess.run(["ss", "-tulnpH"], capture_output=True, text=True, check=True).stdout
        ours = [ln for ln in out.splitlines() if any(f"pid={p}," in ln for p in pids)]
        assert ours, "no listening socket of Ray's processes found"
        for ln in ours:
            local = ln.split()[4]
            host = local.rsplit(":", 1)[0].strip("[]").removeprefix("::ffff:")
            assert host == LOCAL_RAY_HOST, ln
    finally:
        ray.shutdown()


def _ray_pids():
    """The pids of this process and its descendants (Ray's GCS, raylet, workers, agents)."""
    out = subprocess.run(["ps", "-eo", "pid=,ppid="], capture_output=True, text=True).stdout
    children: dict[int, list[int]] = {}
    for ln in out.splitlines():
        pid, ppid = map(int, ln.split())
        children.setdefault(ppid, []).append(pid)
    todo, seen = [os.getpid()], set()
    while todo:
        p = todo.pop()
        if p not in seen:
            seen.add(p)
            todo.extend(children.get(p, []))
    return seen


@needs_ray
def test_ray_sweep_table_equals_the_process_sweep(tmp_path):
    # the same cases on both backends: the same sweep.csv, row for row, but for wall_s
    from sim.study import paper

    tables = {}
    for backend in ("process", "ray"):
        out = tmp_path / backend
        paper.sweep("speed", out, values=[0.3, 0.5], duration=5.0, jobs=2, quiet=True,
                    backend=backend)  # fmt: skip
        lines = (out / "sweep.csv").read_text().splitlines()
        head = lines[0].split(",")
        w = head.index("wall_s")
        tables[backend] = [[c for i, c in enumerate(ln.split(",")) if i != w] for ln in lines]
    assert len(tables["ray"]) == 3 and tables["ray"] == tables["process"]
