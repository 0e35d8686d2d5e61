"""Benchmark: the shooting's Runge-Kutta pair per backlash kind (issue 24, lever 3), DOPRI5
against DOP853 at the continuation's tolerances (rtol 1e-10, atol 1e-12), in one process.

For each system of the decomposition case (A: f_PL, B: the polynomial, C: the smoothed dead
zone, D: f_PL with k = 0.5372, E: the polynomial continued linearly) and each Omega of a grid,
the period-1 orbit is found once (DOPRI5); then the map with its monodromy,
``stroboscopic_map(..., monodromy=True)`` (what every corrector and Newton step integrates), is
timed with either method, interleaved, the smallest CPU time (``time.process_time``) of
``--repeats``; the ratio DOP853 / DOPRI5 per system is the median over the grid. The two
methods' images and monodromy matrices are compared (largest difference), so that a faster
method is not a less accurate one.

    python benchmarks/bench_shooting_method.py            # ~1 min
    python benchmarks/bench_shooting_method.py --quick    # a smoke run

Output: ``benchmarks/results/bench_shooting_method.json`` and a printed table.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import json
import sys
import time
from pathlib import Path

import numpy as np

from bench_integrators import machine_info  # benchmarks/ is the script's directory

REPO = Path(__file__).resolve().parents[1]


def best_cpu(func, repeats):
    best, out = float("inf"), None
    for _ in range(repeats):
        t = time.process_time()
        out = func()
        best = min(best, time.process_time() - t)
    return best, out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)

    from replicate.analysis.orbits.shooting import find_periodic_orbit, stroboscopic_map
    from replicate.analysis.orbits.tracing import GearOrbitStudy, OrbitStudySettings
    from replicate.ode import integrate_periods
    from replicate.physics import model
    from replicate.physics.case_loading import load_case

    case = load_case(REPO / "data" / "cases" / "decomposition.yaml")
    settings = OrbitStudySettings.from_mapping({})
    omegas = [0.4, 1.2, 2.5] if args.quick else [0.3, 0.5, 0.8, 1.2, 1.6, 2.0, 2.5, 3.0]
    repeats = 2 if args.quick else args.repeats
    out = {"date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
           "machine": machine_info(), "rtol": settings.rtol, "atol": settings.atol,
           "omegas": omegas, "repeats": repeats, "systems": {}}
    print(f"{'system':>6} {'kinks':>5} {'auto':>7} {'dopri5 ms':>10} {'dop853 ms':>10} "
          f"{'ratio':>6} {'|dP|':>8} {'|dM|/|M|':>9}")
    for system in ("A", "B", "C", "D", "E"):
        study = GearOrbitStudy(case, system, settings, omega_range=(0.1, 3.5))
        kinks = model.events_are_kinks(study.p0)
        opts = {m: dataclasses.replace(settings, method=m).options for m in ("dopri5", "dop853")}
        rows = []
        for om in omegas:
            field_ = study.mesh_field(om)
            z = integrate_periods(field_, np.array([1.5, 0.0]), n_transient=300, n_record=1,
                                  options=opts["dopri5"]).final_state
            orbit = find_periodic_orbit(field_, z, 1, settings=dataclasses.replace(
                settings, method="dopri5").shooting)
            if not orbit.ok:
                continue
            times, evs = {}, {}
            for _ in range(repeats):  # interleaved
                for m, o in opts.items():
                    t, ev = best_cpu(lambda: stroboscopic_map(field_, orbit.state, 1, options=o),
                                     1)
                    times[m] = min(times.get(m, np.inf), t)
                    evs[m] = ev
            d_image = float(np.max(np.abs(evs["dop853"].image - evs["dopri5"].image)))
            d_mono = float(np.max(np.abs(evs["dop853"].monodromy - evs["dopri5"].monodromy))
                           / np.max(np.abs(evs["dopri5"].monodromy)))
            rows.append({"omega": om, "dopri5_cpu_s": times["dopri5"],
                         "dop853_cpu_s": times["dop853"],
                         "ratio": times["dop853"] / times["dopri5"],
                         "image_difference": d_image, "monodromy_relative_difference": d_mono})
        ratio = float(np.median([r["ratio"] for r in rows]))
        entry = {"kinks": kinks, "auto": study.settings.method, "median_ratio": ratio,
                 "dopri5_ms_median": 1e3 * float(np.median([r["dopri5_cpu_s"] for r in rows])),
                 "dop853_ms_median": 1e3 * float(np.median([r["dop853_cpu_s"] for r in rows])),
                 "max_image_difference": max(r["image_difference"] for r in rows),
                 "max_monodromy_relative_difference":
                     max(r["monodromy_relative_difference"] for r in rows),
                 "points": rows}
        out["systems"][system] = entry
        print(f"{system:>6} {str(kinks):>5} {entry['auto']:>7} {entry['dopri5_ms_median']:10.3f} "
              f"{entry['dop853_ms_median']:10.3f} {ratio:6.2f} "
              f"{entry['max_image_difference']:8.1e} "
              f"{entry['max_monodromy_relative_difference']:9.1e}")
    out["machine"]["load_average_at_end"] = list(__import__("os").getloadavg())
    path = REPO / "benchmarks" / "results" / "bench_shooting_method.json"
    if not args.quick:
        path.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {path.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
