"""Benchmark: the continuation's dG/dOmega from the variational equations against the central
difference it replaces (issue 24, lever 6), in one process.

Per system of the decomposition case (A, B as the paper's; C, the smoothed dead zone):

* **per corrector iteration**: ``Continuation.linearise`` at orbits over the Omega range,
  either way, interleaved, the smallest CPU time (``time.process_time``) of ``--repeats``:
  *central difference* = the map with its monodromy plus two maps at Omega -/+ h (the general
  path, no ``omega_field``); *column* = one integration of the mesh equation with Omega as a
  state (``model.mesh_omega_field``) and its variational equations;
* **per branch**: the period-1 branch from the low-Omega orbit traced by
  ``GearOrbitStudy.trace`` (its stopping rules and bifurcation location included), either way:
  CPU seconds, points, and the Omega of every located bifurcation point (the largest
  difference between the two ways is printed).

    python benchmarks/bench_omega_derivative.py            # ~2 min
    python benchmarks/bench_omega_derivative.py --quick    # a smoke run

Output: ``benchmarks/results/bench_omega_derivative.json`` and a printed table.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from bench_integrators import machine_info  # benchmarks/ is the script's directory

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)

    from replicate.analysis.orbits.continuation import Continuation
    from replicate.analysis.orbits.shooting import find_periodic_orbit
    from replicate.analysis.orbits.tracing import GearOrbitStudy, OrbitStudySettings
    from replicate.ode import integrate_periods
    from replicate.physics.case_loading import load_case

    case = load_case(REPO / "data" / "cases" / "decomposition.yaml")
    settings = OrbitStudySettings.from_mapping({})
    omegas = [0.4, 1.6] if args.quick else [0.3, 0.6, 0.9, 1.2, 1.6, 2.0, 2.5, 3.0]
    repeats = 2 if args.quick else args.repeats
    out = {"date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
           "machine": machine_info(), "repeats": repeats, "omegas": omegas, "systems": {}}
    for system in ("A", "B", "C"):
        study = GearOrbitStudy(case, system, settings, omega_range=(0.1, 3.0))
        cs = study.settings.continuation_settings(*study.omega_range)
        ways = {"central_difference": Continuation(study.mesh_field, 1, cs),
                "column": Continuation(study.mesh_field, 1, cs,
                                       omega_field=study.mesh_omega_field)}
        rows = []
        for om in omegas:
            field_ = study.mesh_field(om)
            z = integrate_periods(field_, np.array([1.5, 0.0]), n_transient=300, n_record=1,
                                  options=study.settings.options).final_state
            orbit = find_periodic_orbit(field_, z, 1, settings=study.shooting)
            if not orbit.ok:
                continue
            x = np.append(orbit.state, om)
            best = {k: np.inf for k in ways}
            results = {}
            for _ in range(repeats):
                for k, cont in ways.items():
                    t = time.process_time()
                    results[k] = cont.linearise(x)
                    best[k] = min(best[k], time.process_time() - t)
            d_fd, d_col = results["central_difference"][2], results["column"][2]
            rows.append({"omega": om, **{f"{k}_cpu_s": v for k, v in best.items()},
                         "ratio": best["column"] / best["central_difference"],
                         "relative_difference": float(np.max(np.abs(d_col - d_fd))
                                                      / np.max(np.abs(d_fd)))})
        entry = {"method": study.settings.method,
                 "linearise_median_ratio": float(np.median([r["ratio"] for r in rows])),
                 "linearise": rows}
        # whole period-1 branch, each way (the column is the study's own; None = the general path)
        guess = integrate_periods(study.mesh_field(0.1), np.array([1.0, 0.0]), n_transient=300,
                                  n_record=1, options=study.settings.options).final_state
        branch = {}
        for k in ("central_difference", "column"):
            s = GearOrbitStudy(case, system, OrbitStudySettings.from_mapping({"max_period": 1}),
                               omega_range=(0.1, 3.0) if not args.quick else (0.1, 0.8))
            if k == "central_difference":
                s.mesh_omega_field = None  # Continuation(omega_field=None): the central difference
            t = time.process_time()
            tb = s.trace(guess, 0.1, 1, "bench")
            branch[k] = {"cpu_s": time.process_time() - t, "points": len(tb.branch.points),
                         "bifurcations": [(bp.kind, bp.omega) for bp in tb.bifurcations]}
        fd_b, col_b = branch["central_difference"]["bifurcations"], branch["column"]["bifurcations"]
        same_kinds = [k for k, _ in fd_b] == [k for k, _ in col_b]
        entry["branch"] = {**branch, "ratio": branch["column"]["cpu_s"]
                           / branch["central_difference"]["cpu_s"],
                           "same_bifurcation_kinds": same_kinds,
                           "largest_omega_difference": (
                               {kind: max(abs(a[1] - b[1]) for a, b in zip(fd_b, col_b)
                                          if a[0] == kind) for kind, _ in fd_b}
                               if same_kinds else None)}
        out["systems"][system] = entry
        print(f"{system} ({entry['method']}): linearise column / central difference "
              f"{entry['linearise_median_ratio']:.2f} (median of {len(rows)}; largest relative "
              f"difference {max(r['relative_difference'] for r in rows):.1e}); branch "
              f"{branch['central_difference']['cpu_s']:.2f} -> {branch['column']['cpu_s']:.2f} s "
              f"({entry['branch']['ratio']:.2f}), points {branch['central_difference']['points']}"
              f" / {branch['column']['points']}, bifurcations {len(fd_b)} / {len(col_b)}, same "
              f"kinds {same_kinds}, largest Omega difference "
              f"{entry['branch']['largest_omega_difference']}", flush=True)
    out["machine"]["load_average_at_end"] = list(os.getloadavg())
    if not args.quick:
        path = REPO / "benchmarks" / "results" / "bench_omega_derivative.json"
        path.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {path.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
