"""Benchmark: the adaptive transient (``sweep_resolution.transient: adaptive``) against the fixed
one, on sweeps of every system, in one process.

    python benchmarks/bench_adaptive_transient.py                  # 200 points per sweep
    python benchmarks/bench_adaptive_transient.py --points 60      # quicker

For each system (paper case A, B; decomposition case C, D, E) the independent sweep and the
continuation sweep up of the case's Omega range on ``--points`` points (the paper resolution's
lengths and tolerances otherwise) are run with ``transient: fixed`` and ``transient: adaptive``
in turn, in this one process, after an untimed warm-up, so the ratio compares like with like
on a shared machine. Recorded per sweep: process CPU seconds of each, their ratio, points whose
class or period differs (split into those the fixed transient left ``unresolved``, which the
extension exists to resolve, and the others), unresolved counts, and the transient a point
used (median, 90th percentile and maximum, in time units, over the periodic points), from the
mesh outcomes. Results: ``benchmarks/results/bench_adaptive_transient.json``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from bench_integrators import machine_info  # noqa: E402  (benchmarks/ is the script's path)
from replicate.analysis import sweep

REPO = Path(__file__).resolve().parents[1]
SWEEPS = [("paper", "A"), ("paper", "B"), ("decomposition", "C"), ("decomposition", "D"),
          ("decomposition", "E")]


def run(case, system, resolution, mode):
    outcomes = []
    indices = range(resolution.points)
    kwargs = ({} if mode == "independent"
              else dict(mode="continuation", direction="up"))
    start = time.process_time()
    frame = sweep.run_points(case, system, list(indices), resolution, mesh_outcomes=outcomes,
                             **kwargs)
    return frame, outcomes, time.process_time() - start


def compare(fixed, adaptive):
    changed = ((fixed["motion_class"] != adaptive["motion_class"])
               | (fixed["period"] != adaptive["period"])).to_numpy()
    was_unresolved = (fixed["motion_class"] == "unresolved").to_numpy()
    return {
        "changed_from_unresolved": int(np.sum(changed & was_unresolved)),
        "changed_otherwise": int(np.sum(changed & ~was_unresolved)),
        "changes": [
            {"point_index": int(fixed["point_index"].iloc[i]),
             "omega": float(fixed["omega"].iloc[i]),
             "fixed": f"{fixed['motion_class'].iloc[i]}/{fixed['period'].iloc[i]}",
             "adaptive": f"{adaptive['motion_class'].iloc[i]}/{adaptive['period'].iloc[i]}"}
            for i in np.flatnonzero(changed)],
        "unresolved_fixed": int(np.sum(was_unresolved)),
        "unresolved_adaptive": int(np.sum(adaptive["motion_class"] == "unresolved")),
    }


def transient_times(frame, outcomes, grid):
    periodic = set(frame.loc[frame["motion_class"] == "periodic", "point_index"])
    times = [o["transient_periods"] * sweep.mesh_period(grid[o["point_index"]])
             for o in outcomes if o["point_index"] in periodic and "transient_periods" in o]
    if not times:
        return {}
    return {"median": round(float(np.median(times)), 1),
            "p90": round(float(np.percentile(times, 90)), 1), "max": round(max(times), 1)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--sweeps", nargs="*", default=[f"{c}/{s}" for c, s in SWEEPS])
    parser.add_argument("--out", type=Path,
                        default=REPO / "benchmarks/results/bench_adaptive_transient.json")
    args = parser.parse_args(argv)
    resolution = sweep.SweepResolution.from_mapping({"points": args.points, "chunks": 1})
    paths = {m: replace(resolution, transient=m) for m in ("fixed", "adaptive")}
    load_start = os.getloadavg()
    wall_start = time.perf_counter()
    rows = []
    for item in args.sweeps:
        case_name, system = item.split("/")
        case = sweep.load_sweep_case(REPO / "data" / "cases" / f"{case_name}.yaml")
        grid = sweep.case_grid(case, resolution)
        for res in paths.values():  # warm-up: every kernel compiled or loaded, untimed
            sweep.run_points(case, system, [0, 1], replace(res, points=2))
        for mode in ("independent", "continuation"):
            result = {}
            for name, res in paths.items():
                result[name] = run(case, system, res, mode)
            (f_frame, _, f_cpu), (a_frame, a_out, a_cpu) = result["fixed"], result["adaptive"]
            f_frame, a_frame = sweep.sort_frame(f_frame), sweep.sort_frame(a_frame)
            row = {"case": case_name, "system": system, "mode": mode, "points": args.points,
                   "cpu_fixed": round(f_cpu, 2), "cpu_adaptive": round(a_cpu, 2),
                   "adaptive_over_fixed": round(a_cpu / f_cpu, 3),
                   "periodic_transient_time_adaptive": transient_times(a_frame, a_out, grid),
                   **compare(f_frame, a_frame)}
            rows.append(row)
            print(f"{case_name}/{system} {mode}: fixed {f_cpu:.1f} s, adaptive {a_cpu:.1f} s "
                  f"({row['adaptive_over_fixed']}), changed {row['changed_otherwise']} "
                  f"(+{row['changed_from_unresolved']} unresolved resolved), unresolved "
                  f"{row['unresolved_fixed']} -> {row['unresolved_adaptive']}", flush=True)
    total_fixed = sum(r["cpu_fixed"] for r in rows)
    total_adaptive = sum(r["cpu_adaptive"] for r in rows)
    record = {
        "benchmark": "bench_adaptive_transient.py",
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": machine_info(),
        "load_average_start": [round(v, 2) for v in load_start],
        "load_average_end": [round(v, 2) for v in os.getloadavg()],
        "wall_seconds": round(time.perf_counter() - wall_start, 1),
        "resolution": paths["adaptive"].as_dict(),
        "cpu_fixed_total": round(total_fixed, 2),
        "cpu_adaptive_total": round(total_adaptive, 2),
        "adaptive_over_fixed_total": round(total_adaptive / total_fixed, 3),
        "sweeps": rows,
    }
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    print(f"total: fixed {total_fixed:.1f} s, adaptive {total_adaptive:.1f} s "
          f"({record['adaptive_over_fixed_total']}); written {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
