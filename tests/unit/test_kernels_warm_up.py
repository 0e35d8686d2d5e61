"""The workflow compiles the numba kernels before its jobs fan out only on a cold cache
(replicate.study.kernels.cold, called by the Snakefile's onstart hook): a look at the cache's
index files, without importing numba."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import replicate
from replicate.study import kernels

PACKAGE = Path(replicate.__file__).resolve().parent


def _index_dir(cache: Path) -> Path:
    # where replicate.ode.cache.PackageCacheLocator puts the general kernel's entries (written
    # out here, not taken from the function both use, so that a change of the layout shows)
    api = PACKAGE / "ode" / "api.py"
    return cache / "replicate" / "ode" / f"api_{hashlib.sha256(api.read_bytes()).hexdigest()[:16]}"


def test_the_cache_is_cold_without_an_index_newer_than_the_engine(tmp_path, monkeypatch):
    cache = tmp_path / "numba-cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(cache))
    assert kernels.cold()  # empty
    index = _index_dir(cache) / "api._integrate_kernel-54.py311.nbi"
    index.parent.mkdir(parents=True)
    index.write_bytes(b"")
    assert not kernels.cold()  # written after every source
    sources = [*(PACKAGE / "ode").glob("*.py"), *(PACKAGE / "physics").rglob("*.py")]
    older = min(p.stat().st_mtime for p in sources) - 60.0
    os.utime(index, (older, older))
    assert kernels.cold()  # the engine or the model changed since


def test_the_check_imports_no_numba():
    # it runs in Snakemake's own process, on every real run
    script = ("import sys; from replicate.study.kernels import cold; cold(); "
              "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False", out.stdout + out.stderr
