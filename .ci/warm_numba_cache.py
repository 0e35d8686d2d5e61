"""Compile the package's numba kernels into the on-disk cache (NUMBA_CACHE_DIR) once, before the
stages that use them start side by side: otherwise each of them (and each of the first parallel
jobs of a workflow run) compiles the same kernel at the same time, and only one result is kept.

The kernels are found, not listed: every getter that ``replicate.ode.cache.compiled`` returned
to a module of the package (``<module>.<name> = compiled(...)``), in every module of the
package. One process compiles them all: the engine functions that every kernel inlines are not
cached on their own (``replicate.ode.cache.engine_jit``), so the first kernel compiled in a
process pays for them (measured on a cold cache: the first kernel 39 CPU s, the five others
24 s together) and a second process would pay again.

The 2-state kernel of the mesh equation (``replicate.ode.two_state``) is compiled per set of
model functions, one per backlash kind, on its first call: it is warmed by integrating one
period of each named case's systems (``data/cases/*.yaml``) and of a tabulated mesh force (the
kind no named case uses), about 10 CPU s per kind. It shares
no kernel with the getters, so a second process compiles it beside them.

    python .ci/warm_numba_cache.py          # both parts, side by side
    python .ci/warm_numba_cache.py --mesh   # the 2-state kernels only
"""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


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


def warm_mesh_kernels() -> None:
    """One period of the mesh equation of every system of every named case: compiles the 2-state
    kernel of each backlash kind the workflow integrates. A case whose field cannot be built
    here is named and skipped (the workflow's own jobs then compile its kernel)."""
    from replicate.physics.case_loading import load_case

    done = set()
    with tempfile.TemporaryDirectory() as scratch:
        cases = [(path, load_case(path)) for path in sorted(Path("data/cases").glob("*.yaml"))]
        cases.append(_tabulated_case(Path(scratch)))
        _warm(cases, done)


def _tabulated_case(scratch):
    """The paper case with one system whose mesh force is a table (the backlash kind a user's
    measured force takes, which no named case uses: the new-case tests and any such case would
    compile its kernel in their first job)."""
    import numpy as np
    import yaml

    from replicate.physics import backlash_family
    from replicate.physics.case_loading import load_case

    knots = np.linspace(-6.0, 6.0, 25)
    force = backlash_family.PiecewiseLinear(b=1.0, k=0.8).evaluate(knots)
    import shutil

    # a root of its own (the table must lie inside it), with what the loader reads there
    shutil.copytree("workflow/schemas", scratch / "workflow" / "schemas")
    shutil.copytree("data/published", scratch / "data" / "published")
    (scratch / "data" / "tables").mkdir(parents=True)
    (scratch / "data" / "cases").mkdir(parents=True)
    (scratch / "data" / "tables" / "force.csv").write_text(
        "D,f\n" + "".join(f"{float(d)!r},{float(f)!r}\n" for d, f in zip(knots, force)))
    data = yaml.safe_load(Path("data/cases/paper.yaml").read_text())
    data.pop("backlash", None)
    data["systems"] = [{"name": "T", "label": "tabulated mesh force",
                        "backlash": {"kind": "tabulated", "table": "data/tables/force.csv"}}]
    data["studies"] = {"claims": False, "maps": False, "robustness": False}
    path = scratch / "data" / "cases" / "tabulated.yaml"
    path.write_text(yaml.safe_dump(data))
    return path, load_case(path, root=scratch)


def _warm(cases, done) -> None:
    import numpy as np

    from replicate.analysis import sweep
    from replicate.ode import integrate_periods
    from replicate.physics import model

    for path, case in cases:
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


def main(argv: list[str]) -> int:
    if argv == ["--mesh"]:
        warm_mesh_kernels()
        return 0
    if argv:
        print(f"usage: python .ci/warm_numba_cache.py (got {' '.join(argv)!r})")
        return 2
    # The two parts share no kernel: the 2-state kernels in a second process, beside the getters
    # (about 45 and 50 CPU s: the stage takes half the wall time on two cores).
    mesh = subprocess.Popen([sys.executable, __file__, "--mesh"])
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


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
