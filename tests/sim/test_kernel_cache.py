"""The kernels' numba cache lives in a directory keyed by the package's source."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba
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
    code = "import sim; s = sim.Simulation(sim.Scenario.paper_reference(), seed=0); s.step(1)"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = [
        subprocess.run(
            [sys.executable, "-c", code],
            env=env,
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        )
        for _ in range(2)
    ]
    assert "compiling the physics kernels for this machine, once" in runs[0].stderr
    assert "compiling the physics kernels" not in runs[1].stderr
