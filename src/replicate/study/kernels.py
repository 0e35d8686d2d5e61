"""The package's numba kernels compiled once, before the jobs of a run fan out.

On a cold numba cache the first parallel jobs of a run each compile the same kernels at the
same time, and only one result is kept: in a fresh clone's paper-resolution ``snakemake -c2
all`` the first two sweep jobs of each backlash kind took 70-110 s instead of 7-40 s
(``benchmarks/README.md``). :func:`warm` compiles every kernel getter of the package (what
``replicate.ode.cache.compiled`` returned to a module) and the 2-state kernel of each backlash
kind the given cases use, in two processes (the two parts share no kernel: a second process
beside the first halves the wall time on two cores), into the cache every job then loads. The
workflow's ``onstart`` hook calls it when :func:`cold` says the cache holds no kernel of this
engine; ``.ci/warm_numba_cache.py`` calls it before CI's stages start side by side.

    python -m replicate.study.kernels [CASE_FILE ...]          # both parts, side by side
    python -m replicate.study.kernels --mesh [CASE_FILE ...]   # the 2-state kernels only
    python -m replicate.study.kernels --tabulated ...          # also a tabulated mesh force

One process compiles all the getters: the engine functions every kernel inlines are not cached
on their own (``replicate.ode.cache.engine_jit``), so the first kernel compiled in a process
pays for them (on a cold cache: the first kernel 39 CPU s, the five others 24 s together), and a
second process would pay again.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The package directory (``replicate/``), whose engine files the cache check looks at.
_PACKAGE = Path(__file__).resolve().parents[1]


def cold() -> bool:
    """Whether numba's cache holds no compiled general integration kernel newer than the
    engine's and the model's sources (``replicate/ode``, ``replicate/physics``,
    ``replicate/_numba.py``): a fresh clone, an empty ``NUMBA_CACHE_DIR``, or an edit since.

    A cheap look at the cache's index files, without importing numba (the hook runs in
    Snakemake's own process): where ``NUMBA_CACHE_DIR`` is set, the directory
    :class:`replicate.ode.cache.PackageCacheLocator` gives the kernel's file; else numba's
    ``__pycache__`` beside it. ``False`` where neither can be told (a read-only ``__pycache__``
    sends numba's cache elsewhere): the jobs then compile on their own, as without the check."""
    from replicate.settings.paths import kernel_cache_dir

    api = _PACKAGE / "ode" / "api.py"
    cache_dir = os.environ.get("NUMBA_CACHE_DIR")
    if cache_dir:
        where = kernel_cache_dir(cache_dir, api)
    else:
        where = api.parent / "__pycache__"
        if where.exists() and not os.access(where, os.W_OK):
            return False
    indexes = list(where.glob("api._integrate_kernel-*.nbi"))
    if not indexes:
        return True
    sources = [*(_PACKAGE / "ode").glob("*.py"), *(_PACKAGE / "physics").rglob("*.py"),
               _PACKAGE / "_numba.py"]
    newest_source = max(p.stat().st_mtime for p in sources)
    return max(p.stat().st_mtime for p in indexes) < newest_source


def kernel_getters() -> list[tuple[str, object]]:
    """``(module.name, getter)`` of every kernel getter of the package, in a fixed order."""
    import replicate

    found = {}
    for info in pkgutil.walk_packages(replicate.__path__, "replicate."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            wrapped = getattr(value, "__wrapped__", None)
            if getattr(wrapped, "__qualname__", "") == "compiled.<locals>.get":
                found.setdefault(id(value), (f"{info.name}.{name}", value))
    return sorted(found.values(), key=lambda item: item[0])


def warm_mesh_kernels(case_files, *, tabulated: bool = False, root=None) -> None:
    """One period of the mesh equation of every system of the cases ``case_files``: compiles
    the 2-state kernel of each backlash kind they use (about 10-20 CPU s each on a cold cache);
    ``tabulated``: also that of a tabulated mesh force (the kind a user's measured force takes,
    which no named case uses). A case whose field cannot be built here is named and skipped
    (its first job then compiles its kernel)."""
    from replicate.physics.case_loading import load_case

    done = set()
    with tempfile.TemporaryDirectory() as scratch:
        paths = [Path(root or ".", path) for path in case_files]  # (an absolute path stays)
        cases = [(path, load_case(path, root=root)) for path in paths]
        if tabulated:
            cases.append(_tabulated_case(Path(scratch), Path(root or ".")))
        for path, case in cases:
            _warm_case(path, case, done)


def _warm_case(path: Path, case, done: set) -> None:
    import numpy as np

    from replicate.analysis import sweep
    from replicate.ode import integrate_periods
    from replicate.physics import model

    for system in case.system_names:
        start = time.process_time()
        try:
            mesh = model.mesh_field_from(sweep.sweep_field(case, system, 1.0))
        except Exception as exc:  # noqa: BLE001 - a warm-up only: say it and go on
            print(f"{path.stem} {system}: not warmed ({type(exc).__name__}: {exc})")
            continue
        if (mesh.rhs, mesh.jac) in done:
            continue
        done.add((mesh.rhs, mesh.jac))
        integrate_periods(mesh, np.array([0.1, 0.0]), n_record=1, extremum_component=0,
                          max_extrema=16, inside_signs=model.CONTACT_LOSS_SIGNS)
        print(f"2-state kernel of {path.stem} {system}: "
              f"{time.process_time() - start:.1f} CPU s", flush=True)


def _tabulated_case(scratch: Path, root: Path):
    """The paper case with one system whose mesh force is a table, in a root of its own under
    ``scratch`` (the table must lie inside it), with what the loader reads there."""
    import numpy as np
    import yaml

    from replicate.physics import backlash_family
    from replicate.physics.case_loading import load_case

    knots = np.linspace(-6.0, 6.0, 25)
    force = backlash_family.PiecewiseLinear(b=1.0, k=0.8).evaluate(knots)
    shutil.copytree(root / "workflow" / "schemas", scratch / "workflow" / "schemas")
    shutil.copytree(root / "data" / "published", scratch / "data" / "published")
    (scratch / "data" / "tables").mkdir(parents=True)
    (scratch / "data" / "cases").mkdir(parents=True)
    (scratch / "data" / "tables" / "force.csv").write_text(
        "D,f\n" + "".join(f"{float(d)!r},{float(f)!r}\n" for d, f in zip(knots, force)))
    data = yaml.safe_load((root / "data" / "cases" / "paper.yaml").read_text())
    data.pop("backlash", None)
    data["systems"] = [{"name": "T", "label": "tabulated mesh force",
                        "backlash": {"kind": "tabulated", "table": "data/tables/force.csv"}}]
    data["studies"] = {"claims": False, "maps": False, "robustness": False}
    path = scratch / "data" / "cases" / "tabulated.yaml"
    path.write_text(yaml.safe_dump(data))
    return path, load_case(path, root=scratch)


def warm(case_files, *, tabulated: bool = False, root=None) -> int:
    """Both parts (see the module docstring): the 2-state kernels of ``case_files`` (of the
    workflow directory ``root``; default: the package's) in a second process, the getters in
    this one. Returns 0, or 1 naming what failed."""
    options = [*(["--tabulated"] if tabulated else []), *(["--root", str(root)] if root else [])]
    mesh = subprocess.Popen([sys.executable, "-m", "replicate.study.kernels", "--mesh", *options,
                             *map(str, case_files)])
    getters = kernel_getters()
    if not getters:
        mesh.wait()
        print("no kernel getters found in the package (replicate.ode.cache.compiled)")
        return 1
    for name, get in getters:
        start = time.process_time()
        get()
        print(f"{name}: {time.process_time() - start:.1f} CPU s", flush=True)
    if mesh.wait() != 0:
        print(f"the 2-state kernels' warm-up failed (exit {mesh.returncode})")
        return 1
    return 0


def main(argv: list[str]) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m replicate.study.kernels",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("case_files", nargs="*", help="case files whose backlash kinds to warm")
    parser.add_argument("--mesh", action="store_true", help="the 2-state kernels only")
    parser.add_argument("--tabulated", action="store_true",
                        help="also the 2-state kernel of a tabulated mesh force")
    parser.add_argument("--root", help="the workflow directory the case files belong to")
    args = parser.parse_args(argv)
    if args.mesh:
        warm_mesh_kernels(args.case_files, tabulated=args.tabulated, root=args.root)
        return 0
    return warm(args.case_files, tabulated=args.tabulated, root=args.root)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
