"""The kernels' numba cache lives in a directory keyed by the package's source."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

import sim
from sim import kernel_cache
from sim.step.world_step import world_step

ROOT = Path(__file__).resolve().parents[2]


def test_digest_changes_with_any_source_file(tmp_path):
    shutil.copytree(ROOT / "sim", tmp_path / "sim", ignore=shutil.ignore_patterns("__pycache__"))
    tree = tmp_path / "sim"
    d0 = kernel_cache.source_digest(tree)
    assert kernel_cache.source_digest(tree) == d0  # deterministic
    assert d0 == kernel_cache.source_digest()  # the copy digests as the package does
    with open(tree / "rotation.py", "a") as fh:
        fh.write("\n# an edit\n")
    d1 = kernel_cache.source_digest(tree)
    assert d1 != d0
    # a kernel in a subpackage, imported by the step of another one
    with open(tree / "contact" / "geometry.py", "a") as fh:
        fh.write("\n# an edit\n")
    d2 = kernel_cache.source_digest(tree)
    assert d2 not in (d0, d1)
    (tree / "step" / "new_module.py").write_text("")
    d3 = kernel_cache.source_digest(tree)
    assert d3 not in (d0, d1, d2)
    # the same file under another subpackage is another tree
    (tree / "step" / "new_module.py").rename(tree / "ship" / "new_module.py")
    assert kernel_cache.source_digest(tree) not in (d0, d1, d2, d3)


def test_kernels_cache_under_the_keyed_directory():
    keyed = kernel_cache.cache_dir()
    assert keyed.name == f"numba-{kernel_cache.source_digest()}"
    for fn in (world_step, sim.contact.geometry.contact_geometry_scalar, sim.ship.hull._sdf_kernel):
        path = Path(fn._cache._cache_path)
        assert keyed in path.parents, (fn, path)


def test_config_is_restored_after_import(tmp_path):
    # a fresh interpreter: the user's setting survives the import of the package
    code = (
        "import numba; before = numba.config.CACHE_DIR; import sim; "
        "print(before == numba.config.CACHE_DIR, sim.kernel_cache.cache_dir())"
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert out[0] == "True"
    # with NUMBA_CACHE_DIR set, the keyed directory is inside it
    assert Path(out[1]).parent == tmp_path
    assert numba.config.CACHE_DIR == os.environ.get("NUMBA_CACHE_DIR", "")


def test_compile_notice_only_for_an_uncompiled_cache(tmp_path):
    import io

    empty = tmp_path / "numba-0"
    out = io.StringIO()
    assert not kernel_cache.kernels_compiled(empty)
    assert kernel_cache.announce_compile(empty, out)
    assert out.getvalue().startswith("compiling the physics kernels for this machine, once")
    assert str(empty) in out.getvalue()
    # numba's layout of a compiled kernel step, as the real cache below has it
    (empty / "step_0a1b").mkdir(parents=True)
    (empty / "step_0a1b" / "world_step.world_step-474.py311.nbi").write_bytes(b"")
    out = io.StringIO()
    assert kernel_cache.kernels_compiled(empty)
    assert not kernel_cache.announce_compile(empty, out)
    assert out.getvalue() == ""


def test_the_real_cache_reads_as_compiled_after_a_step():
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    s.step(1)
    assert kernel_cache.kernels_compiled(kernel_cache.cache_dir())


@pytest.mark.skipif(
    not os.environ.get("ICESHIP_FULL"), reason="compiles every kernel (ICESHIP_FULL=1)"
)
def test_first_start_says_it_compiles_and_the_second_loads(tmp_path):
    # the README's main command, cut to 2 steps: the notice comes before its progress bar
    cache = tmp_path / "cache"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    env.pop("ICESHIP_FULL", None)

    def evaluate(k):
        argv = ["evaluate", "--agent", "baseline", "--episodes", "1", "--max-steps", "2"]
        argv += ["--gif-every", "10", "--out", str(tmp_path / f"run{k}")]
        return subprocess.run(
            [sys.executable, "-m", "agents.cli", *argv],
            env=env,
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        )

    first = evaluate(0)
    notice = "compiling the physics kernels for this machine, once"
    assert notice in first.stderr
    bar = first.stderr.find("0/2")  # the progress bar's first display
    assert bar > first.stderr.index(notice), first.stderr
    (keyed,) = cache.glob("numba-*")
    assert str(keyed) in first.stderr
    assert kernel_cache.kernels_compiled(keyed)
    second = evaluate(1)
    assert "compiling the physics kernels" not in second.stderr
    assert "0/2" in second.stderr
    # a script of the simulation alone loads the same cache
    code = "import sim; s = sim.Simulation(sim.Scenario.paper_reference(), seed=0); s.step(1)"
    third = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert "compiling the physics kernels" not in third.stderr


def _fake_cache(root: Path) -> Path:
    """A keyed directory laid out as numba's: an index and a data file of one kernel."""
    import pickle

    d = root / "numba-0" / "step_0a1b"
    d.mkdir(parents=True)
    (d / "world_step.world_step-474.py311.nbi").write_bytes(
        pickle.dumps("0.68.1") + pickle.dumps((("stamp", 1), {"sig": "x.nbc"}))
    )
    (d / "world_step.world_step-474.py311.1.nbc").write_bytes(
        pickle.dumps(("library", "object", bytes(range(256)) * 8))
    )
    return root / "numba-0"


def test_an_intact_cache_passes_and_its_manifest_is_recorded(tmp_path):
    keyed = _fake_cache(tmp_path)
    assert kernel_cache.cache_problem(keyed) is None  # not listed yet, but reads back
    kernel_cache.record_manifest(keyed)
    listed = kernel_cache.read_manifest(keyed)
    assert sorted(listed) == [
        "step_0a1b/world_step.world_step-474.py311.1.nbc",
        "step_0a1b/world_step.world_step-474.py311.nbi",
    ]
    assert kernel_cache.cache_problem(keyed) is None
    assert kernel_cache.heal(keyed) is None and keyed.is_dir()


@pytest.mark.parametrize("damage", ["truncate", "random", "bytes_inside", "foreign"])
def test_a_broken_cache_file_is_found_and_the_directory_rebuilt(tmp_path, damage):
    import io
    import pickle

    keyed = _fake_cache(tmp_path)
    kernel_cache.record_manifest(keyed)
    nbc = next(keyed.rglob("*.nbc"))
    data = nbc.read_bytes()
    if damage == "truncate":  # UnpicklingError in numba on every start
        nbc.write_bytes(data[: len(data) // 2])
    elif damage == "random":
        nbc.write_bytes(np.random.default_rng(0).bytes(len(data)))
    elif damage == "bytes_inside":  # still unpickles: machine code LLVM would abort on
        i = len(data) // 2
        nbc.write_bytes(data[:i] + b"\xff" * 16 + data[i + 16 :])
        pickle.loads(nbc.read_bytes())
    else:  # a file that is not in the manifest and is not numba's
        (nbc.parent / "other.other-1.py311.2.nbc").write_bytes(b"\x80\x05garbage")
    problem = kernel_cache.cache_problem(keyed)
    assert problem is not None and ".nbc" in problem
    out = io.StringIO()
    assert kernel_cache.heal(keyed, out) == problem
    assert out.getvalue().count("\n") == 1
    assert "compiled-kernel cache" in out.getvalue() and "rebuilding" in out.getvalue()
    assert not keyed.exists()  # numba compiles into it again


def test_an_index_rewritten_by_numba_is_not_a_fault(tmp_path):
    import pickle

    keyed = _fake_cache(tmp_path)
    kernel_cache.record_manifest(keyed)
    nbi = next(keyed.rglob("*.nbi"))
    # numba adds a variant: a new index, still a valid one
    nbi.write_bytes(pickle.dumps("0.68.1") + pickle.dumps((("stamp", 1), {"a": 1, "b": 2})))
    assert kernel_cache.cache_problem(keyed) is None
    nbi.write_bytes(nbi.read_bytes()[:-5])  # a truncated index is one
    assert "nbi" in kernel_cache.cache_problem(keyed)


def test_the_real_cache_has_no_problem():
    s = sim.Simulation(sim.Scenario.paper_reference(), seed=0)
    s.step(1)
    keyed = kernel_cache.cache_dir()
    assert kernel_cache.cache_problem(keyed) is None
    assert any(keyed.rglob("*.nbc"))


@pytest.mark.skipif(
    not os.environ.get("ICESHIP_FULL"), reason="compiles every kernel (ICESHIP_FULL=1)"
)
def test_a_corrupted_kernel_cache_heals_on_the_next_start(tmp_path):
    code = "import sim; s = sim.Simulation(sim.Scenario.paper_reference(), seed=0); s.step(1)"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))

    def run():
        return subprocess.run(
            [sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True
        )

    first = run()
    assert first.returncode == 0, first.stderr
    (keyed,) = tmp_path.glob("numba-*")
    assert kernel_cache.read_manifest(keyed)  # written at the exit of the first run
    big = max(keyed.rglob("*.nbc"), key=lambda p: p.stat().st_size)
    data = big.read_bytes()
    i = len(data) // 2  # bytes inside the machine code: an LLVM abort without the check
    big.write_bytes(data[:i] + np.random.default_rng(0).bytes(64) + data[i + 64 :])
    second = run()
    assert second.returncode == 0, second.stderr
    assert "compiled-kernel cache" in second.stderr and "rebuilding" in second.stderr
    third = run()
    assert third.returncode == 0 and "compiled-kernel cache" not in third.stderr


# Kernels the env's first step may compile more than once, each with its reason; any other
# kernel of sim with a second specialisation is a first run's compile paid twice.
_SPECIALISED = {
    "sim.contact.geometry._arc_in_disk": "a literal flag choosing the arc's side",
    "sim.contact.geometry._sample_dir": "the literal -1 (no sample) on one path; a lookup",
}

_LIST_SPECIALISATIONS = r"""
import json, sys
import gymnasium as gym
import iceship_env
from numba.core.registry import CPUDispatcher

env = gym.make("PackIceShip-v0")
env.reset(seed=0)
env.step(env.action_space.sample())
out = {}
for name, mod in list(sys.modules.items()):
    if not name.startswith("sim.") or mod is None:
        continue
    for attr in vars(mod).values():
        if isinstance(attr, CPUDispatcher) and attr.py_func.__module__ == name:
            out[f"{name}.{attr.py_func.__qualname__}"] = len(attr.signatures)
print(json.dumps(out))
"""


@pytest.mark.skipif(
    not os.environ.get("ICESHIP_FULL"), reason="compiles every kernel (ICESHIP_FULL=1)"
)
def test_the_env_step_types_each_kernel_once(tmp_path):
    """A first run's env step compiles one specialisation per kernel (an empty cache).

    A literal argument (``f(..., 0)``, ``f(..., False)`` from jitted code) makes numba compile
    a callee again for that value; the first run's compile pays each copy in full. (From a
    filled cache the callees are not loaded at all: the step's code holds them.)
    """
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", _LIST_SPECIALISATIONS], capture_output=True,
                       text=True, cwd=ROOT, env=env, timeout=1800)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    counts = json.loads(r.stdout.strip().splitlines()[-1])
    assert "sim.step.world_step.world_step" in counts
    assert counts["sim.step.world_step._settle_history"] == 1  # 6 with literal exits
    extra = {k: n for k, n in counts.items() if n > 1 and k not in _SPECIALISED}
    assert not extra, extra
