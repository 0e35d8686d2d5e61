"""Benchmark: CPU cost of one sweep point, per system and motion class, on the two sweep paths.

    python benchmarks/bench_sweep_points.py                 # the ci grid (200 points), ~3 min
    python benchmarks/bench_sweep_points.py --points 60     # a quicker, coarser grid

Every point of the profile's independent Omega grid (the paper case, its initial state and
transient) is run on the general 6-state path (``equations: full``) and on the reduced mesh
path (``equations: mesh``) in turn, in this one process, so the ratios compare like with like on
a machine shared with other jobs. The full path's time is also split into its transient and
record (``sweep._record_x5``) and the rest (the Lyapunov phase). Points are grouped by the full
path's class: period-1, period-n (n >= 2), chaotic, quasi-periodic, unresolved, failed. The
agreement of the two paths on the whole grid (same class and period; exponents within
``4 sigma + 1e-3``) is counted too. Then the continuation sweep up the same grid (one sequential
job of the workflow) is timed on each path, with the same agreement count.

Times are process CPU seconds (less disturbed by other jobs than wall time), after one warm-up
point per path (compilation, cache loading). Results:
``benchmarks/results/bench_sweep_points.json`` (machine, load average at start and end, per
class and system: points, mean and median ms per point on each path, their ratio, the full
path's Lyapunov share; per point: Omega, classes, exponents, times).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import statistics
import sys
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import yaml

from bench_integrators import machine_info  # noqa: E402  (benchmarks/ is the script's path)
from replicate.analysis import sweep
from replicate.analysis.classify import ClassificationThresholds

REPO = Path(__file__).resolve().parents[1]


def class_label(rec: dict) -> str:
    if rec["motion_class"] == "periodic":
        return "period-1" if rec["period"] == 1 else "period-n"
    return rec["motion_class"]


def timed(fn, *args, **kwargs):
    start = time.process_time()
    out = fn(*args, **kwargs)
    return out, time.process_time() - start


def agree(full: dict, mesh: dict) -> bool:
    if (full["motion_class"], full["period"]) != (mesh["motion_class"], mesh["period"]):
        return False
    if full["status"] or mesh["status"]:
        return full["status"] == mesh["status"]
    err = math.hypot(full["largest_lyapunov_err"], mesh["largest_lyapunov_err"])
    return abs(full["largest_lyapunov"] - mesh["largest_lyapunov"]) <= 4 * err + 1e-3


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="ci", choices=["paper", "ci"])
    parser.add_argument("--points", type=int, default=None, help="grid points (default: the profile's)")
    parser.add_argument("--systems", default="AB")
    args = parser.parse_args(argv)

    config = yaml.safe_load((REPO / "workflow" / "config.yaml").read_text())
    settings = dict(config["profiles"][args.profile]["sweep"])
    if args.points:
        settings["points"] = args.points
    resolution = sweep.SweepResolution.from_mapping(settings)
    paths = {eq: replace(resolution, equations=eq) for eq in sweep.EQUATIONS}
    case = sweep.load_sweep_case(REPO / "data" / "cases" / "paper.yaml")
    thresholds = ClassificationThresholds.from_mapping(case.settings["sweep"]["classification"])
    grid = sweep.case_grid(case, resolution)
    load_start = os.getloadavg()
    wall_start = time.perf_counter()
    points = []
    for system in args.systems:
        template = sweep.sweep_field(case, system, grid[0])
        y0 = sweep.initial_state(case, template, system)
        z0 = sweep.mesh_start(case, template, system)
        # warm-up: compile or load every kernel once, untimed
        for eq, res in paths.items():
            sweep.simulate_point(template, y0, 2, res, thresholds,
                                 **({"mesh_initial_state": z0} if eq == "mesh" else {}))
        for index, omega in enumerate(grid):
            field = sweep._at_omega(template, omega)
            n_tr = sweep.transient_periods(omega, resolution.transient_periods,
                                           resolution.transient_min_time)
            full, t_full = timed(sweep.simulate_point, field, y0, n_tr, paths["full"], thresholds)
            mesh, t_mesh = timed(sweep.simulate_point, field, y0, n_tr, paths["mesh"],
                                 thresholds, mesh_initial_state=z0)
            n_record = sweep.record_periods(omega, resolution)
            _, t_record = timed(sweep._record_x5, field, y0, n_tr, n_record,
                                sweep.integrator_options(resolution))
            points.append({
                "system": system, "point_index": index, "omega": float(omega),
                "class_full": class_label(full), "period_full": full["period"],
                "class_mesh": class_label(mesh), "period_mesh": mesh["period"],
                "lle_full": full["largest_lyapunov"], "lle_err_full": full["largest_lyapunov_err"],
                "lle_mesh": mesh["largest_lyapunov"], "lle_err_mesh": mesh["largest_lyapunov_err"],
                "agree": agree(full, mesh),
                "cpu_full": t_full, "cpu_mesh": t_mesh, "cpu_full_record": t_record,
            })
        print(f"system {system}: {len(grid)} points done", flush=True)
    # continuation (the sequential jobs on the workflow's critical path): the whole up sweep on
    # each path, timed as one job would run it
    continuation = []
    for system in args.systems:
        frames = {}
        for eq, res in paths.items():
            frames[eq], seconds = timed(sweep.run_points, case, system, range(len(grid)), res,
                                        mode="continuation", direction="up")
            continuation.append({"system": system, "equations": eq, "points": len(grid),
                                 "seconds": round(seconds, 2),
                                 "ms_per_point": round(1e3 * seconds / len(grid), 2)})
        same = sum(agree(f, m) for (_, f), (_, m) in zip(frames["full"].iterrows(),
                                                         frames["mesh"].iterrows()))
        continuation[-1]["agree_with_full"] = same
        print(f"system {system}: continuation up done", flush=True)
    wall = time.perf_counter() - wall_start
    load_end = os.getloadavg()

    groups = defaultdict(list)
    for pt in points:
        groups[pt["system"], pt["class_full"]].append(pt)
        groups[pt["system"], "all"].append(pt)
    summary = []
    for (system, label), rows in sorted(groups.items()):
        full = [r["cpu_full"] for r in rows]
        mesh = [r["cpu_mesh"] for r in rows]
        record = [r["cpu_full_record"] for r in rows]
        summary.append({
            "system": system, "class": label, "points": len(rows),
            "full_ms_mean": round(1e3 * statistics.fmean(full), 2),
            "full_ms_median": round(1e3 * statistics.median(full), 2),
            "mesh_ms_mean": round(1e3 * statistics.fmean(mesh), 2),
            "mesh_ms_median": round(1e3 * statistics.median(mesh), 2),
            "full_over_mesh": round(sum(full) / sum(mesh), 2),
            "full_lyapunov_share": round(1.0 - sum(record) / sum(full), 3),
            "full_seconds_total": round(sum(full), 2),
            "mesh_seconds_total": round(sum(mesh), 2),
            "agree": sum(r["agree"] for r in rows),
        })
    record = {
        "profile": args.profile,
        "points_per_system": len(grid),
        "resolution": resolution.as_dict(),
        "machine": machine_info(),
        "load_average_start": [round(x, 2) for x in load_start],
        "load_average_end": [round(x, 2) for x in load_end],
        "wall_seconds": round(wall, 1),
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "summary": summary,
        "continuation_up": continuation,
        "points": points,
    }
    out = REPO / "benchmarks" / "results" / "bench_sweep_points.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=1) + "\n")
    print(f"{'sys':3} {'class':15} {'pts':>4} {'full ms':>8} {'mesh ms':>8} {'ratio':>6} "
          f"{'lyap%':>6} {'agree':>5}")
    for row in summary:
        print(f"{row['system']:3} {row['class']:15} {row['points']:4d} {row['full_ms_mean']:8.1f} "
              f"{row['mesh_ms_mean']:8.1f} {row['full_over_mesh']:6.2f} "
              f"{100 * row['full_lyapunov_share']:6.1f} {row['agree']:5d}")
    for row in continuation:
        print(f"continuation up {row['system']} {row['equations']:4}: {row['seconds']:7.2f} s, "
              f"{row['ms_per_point']:6.1f} ms/point"
              + (f", {row['agree_with_full']} of {row['points']} agree" if "agree_with_full" in row else ""))
    print(f"load {load_start} -> {load_end}; written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
