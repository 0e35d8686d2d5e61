"""Kernels compiled once, for the contract signature, and cached on disk across processes.

A kernel (a top-level compiled function called from Python) is compiled for one explicit
signature whose function arguments have the first-class function type of the contract
(:mod:`replicate.ode.contract`), so one compiled kernel serves every model and numba's on-disk
cache can store it (measured: a fresh process loads it in about 1 ms instead of 10-30 s of
compilation; ``tests/reference/test_integrate.py::test_kernels_load_from_cache_in_a_new_process``).

numba itself checks only the file that defines a kernel, but a kernel's machine code includes
every engine function it calls (the stepper, controller, events, ... in the other files of this
package) and depends on the flags in ``replicate/_numba.py``. The cache here is therefore also
keyed on a digest of the contents of all of those files (:data:`CORE_FILES`); a kernel defined
elsewhere (:mod:`replicate.analysis.lyapunov`) adds its own file to them.

In a ``NUMBA_CACHE_DIR``, an entry lies under its source file's path inside the package and
that file's contents (:class:`PackageCacheLocator`), not under the absolute path numba's own
locator digests: every copy of the same sources (a checkout, the package installed from it)
shares it (``tests/reference/test_integrate.py::test_kernels_load_from_cache_in_a_new_process``).
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

from numba.core import config as numba_config
from numba.core.caching import (CompileResultCacheImpl, FunctionCache, IndexDataCacheFile,
                                 UserProvidedCacheLocator)

from replicate import _numba as _numba_module
from replicate._numba import jit
from replicate.settings.paths import kernel_cache_dir

#: Every file of the engine package, and the module that sets numba's flags.
CORE_FILES = (*sorted(str(p) for p in Path(__file__).resolve().parent.glob("*.py")),
              _numba_module.__file__)


class PackageCacheLocator(UserProvidedCacheLocator):
    """Where a kernel of this package is cached in ``NUMBA_CACHE_DIR``: under the source file's
    path inside the package and a digest of its contents, where numba's own locator takes a
    digest of the file's absolute directory. A checkout and an installed copy of the same
    sources then share one cache (``.ci/run`` warms it once for both); files of different
    contents never share a directory, and each key of a kernel has an index file of its own
    (:class:`DependencyAwareCache`), so two versions of the package do not evict each other's
    entries (a numba upgrade still does). Every version of a file leaves a directory behind.
    Files outside the directory that holds the package, or no ``NUMBA_CACHE_DIR``: numba's own
    locators."""

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        self._cache_path = str(kernel_cache_dir(numba_config.CACHE_DIR, py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        if not numba_config.CACHE_DIR or kernel_cache_dir(".", py_file) is None:
            return None
        return super().from_function(py_func, py_file)


class _PackageCacheImpl(CompileResultCacheImpl):
    _locator_classes = [PackageCacheLocator, *CompileResultCacheImpl._locator_classes]


class DependencyAwareCache(FunctionCache):
    """numba's on-disk cache, invalidated also when one of ``dependencies`` changes.

    The index key carries a digest of the dependencies' contents (see the module docstring),
    and so does the name of the index file: each key has an index of its own. numba's index
    holds every key of a function, and two processes that save different keys at once can
    both take the same data file number, so that one key's entry names the other's machine
    code (``IndexDataCacheFile.save`` reads, numbers and rewrites the index without a lock);
    writers of one key write the same bytes. ``key_parts``: what else tells apart the entries
    of one function (the bound model functions of a 2-state kernel). The entries are located by
    :class:`PackageCacheLocator`.
    """

    _impl_class = _PackageCacheImpl

    def __init__(self, py_func, dependencies, key_parts=()):
        super().__init__(py_func)
        digest = hashlib.sha256()
        for path in dependencies:
            content = Path(path).read_bytes()
            digest.update(f"{Path(path).name}:{len(content)}:".encode())
            digest.update(content)
        self._dependency_digest = digest.hexdigest()
        file_digest = hashlib.sha256(repr((self._dependency_digest, *key_parts)).encode())
        self._cache_file = IndexDataCacheFile(
            cache_path=self._cache_path,
            filename_base=f"{self._impl.filename_base}-{file_digest.hexdigest()[:16]}",
            source_stamp=self._impl.locator.get_source_stamp())

    def _index_key(self, sig, codegen):
        return super()._index_key(sig, codegen) + (self._dependency_digest,)


def compiled(py_func, signature, dependencies=CORE_FILES):
    """``py_func`` compiled for ``signature`` only, on first use, cached on disk.

    Returns a getter (compilation is deferred so that importing the module compiles nothing).
    The dispatcher accepts no other signature: a model function passed as an argument is
    converted to the first-class function type of the contract instead of specialising the
    kernel (that is what makes the cache work across processes).
    """

    @functools.cache
    def get():
        dispatcher = jit(py_func)
        dispatcher._cache = DependencyAwareCache(py_func, dependencies)
        dispatcher.compile(signature)
        dispatcher.disable_compile()
        return dispatcher

    return get


def engine_jit(func=None, **overrides):
    """``replicate._numba.jit`` without numba's own on-disk cache, for every compiled function
    that a kernel calls (in this package, and helpers of kernels elsewhere that call into it).

    numba would key such a function's cache entry on its own file only, yet its machine code
    inlines and links callees from other files: after an edit of a callee the entry would be
    stale, and a kernel recompiled because its dependency digest changed would link the stale
    code. Uncached, these functions reach the disk only inside the kernels (:func:`compiled`),
    whose entries are keyed on every file they depend on.
    """
    return jit(func, **{**overrides, "cache": False})
