"""Benchmark: where one system's bifurcation analysis (the `continuation` job) spends its time.

    python benchmarks/profile_continuation.py <workdir> --system A [--resolution paper]

``<workdir>`` is a workflow directory whose ``results/<case>/sweep/sweep_<system>.parquet`` (and,
for System B, ``results/<case>/fit/fit_setup.json``) are built, e.g. a clone after
``snakemake -c2 results/paper/sweep/sweep_A.parquet``. The job's own function
(``replicate.analysis.orbits.tracing.run_case_study``) runs there once without and once under
cProfile, with the resolution's continuation settings; its outputs go to a temporary directory.
Printed and written to ``benchmarks/results/profile_continuation_<case>_<system>.json``: the CPU
seconds of the plain run, and for the profiled one the cumulative share of the run's time of each
stage (branch tracing, the bifurcation location by bisection, the membership of the sweep points,
the branch table) and of the kernels under them (the stroboscopic map with and without its
monodromy), with call counts. Shares, not seconds, compare across machines and loads.
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import datetime as dt
import json
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_integrators import machine_info  # noqa: E402

REPO = Path(__file__).resolve().parents[1]

#: (label, file suffix, function name) of the stages and kernels reported.
STAGES = [
    ("whole job", "orbits/tracing.py", "run_case_study"),
    ("branch tracing (seeded from the sweeps included)", "orbits/tracing.py", "trace"),
    ("  corrector steps (Newton with the monodromy)", "orbits/continuation.py", "correct"),
    ("  bifurcation location by bisection", "orbits/bifurcations.py", "bisect"),
    ("  is the new point's orbit traced already (joins, shifted orbits)", "orbits/tracing.py",
     "_traced_already"),
    ("membership of the sweep points: Newton from each sample", "orbits/tracing.py", "on_branch"),
    ("membership: the sweep integrator's spread", "orbits/tracing.py", "sweep_integrator_spread"),
    ("branch table (X5 maxima, D extremes of every point)", "orbits/tracing.py", "branch_table"),
    ("stroboscopic map, all calls", "orbits/shooting.py", "stroboscopic_map"),
    ("  with its monodromy (variational equations)", "lyapunov.py", "tangent_map"),
    ("  n-fold map without (integrate_periods)", "ode/api.py", "integrate_periods"),
    ("periodic orbit by shooting (find_periodic_orbit)", "orbits/shooting.py", "find_periodic_orbit"),
]


def _job(workdir: Path, case: str, system: str, resolution: str, out: Path):
    from replicate.analysis.orbits.tracing import OrbitStudySettings, run_case_study
    from replicate.analysis.sweep import SweepResolution
    from replicate.study.load import load_workflow_config

    settings = load_workflow_config(root=workdir)["resolutions"][resolution]
    sweep_resolution = SweepResolution.from_mapping(settings["sweep"], root=workdir).as_dict()
    orbit_settings = dataclasses.asdict(OrbitStudySettings.from_mapping(settings["continuation"]))
    setup = workdir / "results" / case / "fit" / "fit_setup.json"

    def run():
        return run_case_study(
            str(workdir / "data" / "cases" / f"{case}.yaml"), system,
            workdir / "results" / case / "sweep" / f"sweep_{system}.parquet", orbit_settings,
            out / "branches.parquet", out / "points.csv", out / "membership.csv",
            out / "validation.json", out / "jumps.csv",
            fit_setup=str(setup) if system == "B" and setup.is_file() else None,
            root=workdir, sweep_resolution=sweep_resolution)

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workdir", type=Path)
    parser.add_argument("--system", required=True)
    parser.add_argument("--case", default="paper")
    parser.add_argument("--resolution", default="paper")
    args = parser.parse_args()
    workdir = args.workdir.resolve()
    machine = machine_info()
    with tempfile.TemporaryDirectory() as tmp:
        run = _job(workdir, args.case, args.system, args.resolution, Path(tmp))
        run()  # numba's cache loaded (or compiled) outside the timed runs
        start = time.process_time()
        study = run()
        cpu = time.process_time() - start
        profile = cProfile.Profile()
        profile.enable()
        run()
        profile.disable()
    stats = pstats.Stats(profile).stats
    total = max(cum for (path, _, name), (_, _, _, cum, _) in stats.items()
                if name == "run_case_study")
    stages = []
    for label, suffix, name in STAGES:
        calls = cum = 0.0
        for (path, _, func), (_, ncalls, _, cumtime, _) in stats.items():
            if func == name and path.endswith(suffix):
                calls += ncalls
                cum = max(cum, cumtime)  # a recursive function's outermost entry
        stages.append({"stage": label, "function": f"{suffix}:{name}", "calls": int(calls),
                       "share": round(cum / total, 3)})
    result = {
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": {**machine, "load_average_at_end": list(os.getloadavg())},
        "case": args.case, "system": args.system, "resolution": args.resolution,
        "cpu_seconds": round(cpu, 1),
        "branches": len(study.branches), "membership_rows": len(study.membership),
        "stages": stages,
        "note": "share = cumulative time of the function under cProfile over the whole job's; "
                "nested stages (indented) are parts of the stage above them",
    }
    out = REPO / "benchmarks" / "results" / f"profile_continuation_{args.case}_{args.system}.json"
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"{args.case} {args.system} ({args.resolution}): {cpu:.1f} CPU s, "
          f"{result['branches']} branches, {result['membership_rows']} membership rows")
    for s in stages:
        print(f"  {s['share']:6.1%}  {s['calls']:7d} calls  {s['stage']}")
    print(f"written {out.relative_to(REPO)}")


if __name__ == "__main__":
    main()
