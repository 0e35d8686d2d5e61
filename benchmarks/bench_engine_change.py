"""An engine change, timed against the engine it replaces, both in one process.

Timings taken in separate processes on the shared machine differ by tens of percent from one
minute to the next (other jobs); this script loads the engine of another revision next to the
current one and times the same calls of both in turn (interleaved, minimum CPU time over
``--repeats`` rounds). The other revision's ``src/replicate`` is exported with ``git archive``
into a directory of the system's temporary folder as the package ``replicate_base`` (its imports
renamed), kept there so that its compiled kernels are cached once per revision.

    python benchmarks/bench_engine_change.py --base main [--repeats 7]

Calls: ``integrate_periods`` on Systems A and B at Omega = 2 (300 periods; DOPRI5 at rtol 1e-6,
the sweep's setting, and DOP853 at 1e-9), as the sweep instruments them (kink events, time
inside, the observable D, extrema of X5) and bare; a short run (50 periods, rtol 1e-4: the
fixed cost of a call); fixed-step RK4 (100000 steps); a Lyapunov spectrum (60 periods); two
whole sweep points (``sweep.independent_point``, full and mesh path). Prints base and new CPU
milliseconds and their ratio (results are compared by ``check_engine_bits.py``, not here).
"""

from __future__ import annotations

import argparse
import importlib
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
#: Where base revisions are exported, one directory per commit (kept, so that the base's numba
#: cache, keyed on the source path, is reused by the next run).
EXPORTS = Path(tempfile.gettempdir()) / "replicate_engine_base"


def export_base(rev: str) -> tuple[str, Path]:
    """``src/replicate`` of ``rev`` as the package ``replicate_base`` (imports renamed), with
    that revision's ``workflow/`` and ``data/`` as its data; returns the commit and the
    directory to put on ``sys.path``."""
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", rev], check=True,
                            capture_output=True, text=True).stdout.strip()
    target = EXPORTS / commit
    package = target / "src" / "replicate_base"
    if not package.is_dir():
        target.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(REPO), "archive", commit, "src/replicate",
                                  "workflow", "data"], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(target)], input=archive, check=True)
        for path in (target / "src" / "replicate").rglob("*.py"):
            path.write_text(re.sub(r"\breplicate(?=[. ])", "replicate_base", path.read_text()))
        # an installed package's data layout (replicate.settings.paths.default_root)
        (target / "src" / "replicate" / "_data").mkdir()
        for name in ("workflow", "data"):
            (target / "src" / "replicate" / "_data" / name).symlink_to(target / name)
        (target / "src" / "replicate").rename(package)
    return commit, target / "src"


def _module(pkg: str, new: str, old: str):
    """``pkg.<new>``, or ``pkg.<old>`` in a revision from before the layer packages (issue 23),
    where the flat modules were ``replicate.sweep`` and the like."""
    try:
        return importlib.import_module(f"{pkg}.{new}")
    except ModuleNotFoundError:
        return importlib.import_module(f"{pkg}.{old}")


def calls(pkg: str) -> dict:
    sweep = _module(pkg, "analysis.sweep", "sweep")
    model = _module(pkg, "physics.model", "model")
    ode = importlib.import_module(pkg + ".ode")
    lyapunov = _module(pkg, "analysis.lyapunov", "lyapunov")
    case = sweep.load_sweep_case(REPO / "data" / "cases" / "paper.yaml")
    out = {}
    for system in ("A", "B"):
        instrumented = sweep.sweep_field(case, system, 2.0)
        bare = model.gear_model(case, system, 2.0)
        y0 = model.rest_state(bare.params, system)
        for method, rtol in (("dopri5", 1e-6), ("dop853", 1e-9)):
            opts = ode.IntegratorOptions(rtol=rtol, atol=rtol * 1e-3, method=method)
            out[f"{system} {method} {rtol:g} instrumented"] = (
                lambda f=instrumented, y0=y0, o=opts: ode.integrate_periods(
                    f, y0, n_record=300, extremum_component=4,
                    inside_signs=model.CONTACT_LOSS_SIGNS, max_events=10, options=o))
            out[f"{system} {method} {rtol:g} bare"] = (
                lambda f=bare, y0=y0, o=opts: ode.integrate_periods(f, y0, n_record=300,
                                                                   options=o))
    field_b = model.gear_model(case, "B", 2.0)
    y0 = model.rest_state(field_b.params, "B")
    short = ode.IntegratorOptions(rtol=1e-4, atol=1e-7)
    out["B 50 periods rtol 1e-4"] = lambda: ode.integrate_periods(field_b, y0, n_record=50,
                                                                  options=short)
    out["B RK4 100000 steps"] = lambda: ode.integrate_rk4(
        field_b, y0, step=field_b.period / 400, n_steps=100_000, steps_per_sample=100_000)
    out["B Lyapunov spectrum"] = lambda: lyapunov.lyapunov_spectrum(
        field_b, y0, n_intervals=60, options=ode.IntegratorOptions(rtol=1e-6))
    resolution = sweep.SweepResolution.from_mapping({})
    out["point A 1.5 full"] = lambda: sweep.independent_point(case, "A", 1.5, resolution)
    out["point B 2.0 mesh"] = lambda: sweep.independent_point(
        case, "B", 2.0, replace(resolution, equations="mesh"))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="main", help="revision to compare with")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    commit, path = export_base(args.base)
    sys.path.insert(0, str(path))
    base = calls("replicate_base")
    import replicate

    new = calls("replicate")
    for run in (*base.values(), *new.values()):  # compile or load every kernel, untimed
        run()
    best = {side: dict.fromkeys(base, float("inf")) for side in ("base", "new")}
    for _ in range(args.repeats):
        for name in base:
            for side, runs in (("base", base), ("new", new)):
                start = time.process_time()
                runs[name]()
                best[side][name] = min(best[side][name], time.process_time() - start)
    print(f"base {args.base} = {commit[:10]}, new = {Path(replicate.__file__).parent}")
    print(f"{'':34s} {'base ms':>9s} {'new ms':>9s} {'new/base':>8s}")
    for name in base:
        b, n = best["base"][name], best["new"][name]
        print(f"{name:34s} {b * 1e3:9.3f} {n * 1e3:9.3f} {n / b:8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
