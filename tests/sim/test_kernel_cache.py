"""The kernels' numba cache lives in a directory keyed by the package's source."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numba

import sim
from sim import kernel_cache
from sim.step.world_step import world_step

ROOT = Path(__file__).resolve().parents[2]


def test_digest_changes_with_any_source_file(tmp_path):
    for p in (ROOT / "sim").glob("*.py"):
        shutil.copy(p, tmp_path / p.name)
    d0 = kernel_cache.source_digest(tmp_path)
    assert kernel_cache.source_digest(tmp_path) == d0  # deterministic
    with open(tmp_path / "rotation.py", "a") as fh:
        fh.write("\n# an edit\n")
    d1 = kernel_cache.source_digest(tmp_path)
    assert d1 != d0
    (tmp_path / "new_module.py").write_text("")
    assert kernel_cache.source_digest(tmp_path) not in (d0, d1)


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
