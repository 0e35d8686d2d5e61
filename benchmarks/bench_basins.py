"""Benchmark: the basin panels of a finished run, recomputed with the integrator settings before
and after the change of issue 24 (lever 3), in one process, every label checked.

    python benchmarks/bench_basins.py --run <checkout with a ci run> [--max-periods 150] [--repeats 2]

For every panel of ``<run>/results/<case>/continuation/basins_<system>.parquet`` (its Omega,
grid axes and attractors are in the table, so the inputs are the run's own) the panel is
labelled twice per repeat, interleaved: **before** = DOPRI5 with the field's events located
(what ``run_case_basins`` did for every system), **after** = what it does now
(``replicate.analysis.orbits.run_case_basins``: on a field without kinks on its event surfaces the
events are not located, and a polynomial field is integrated with DOP853), and the two alternatives
for a field without kinks: events off with DOPRI5 (``no_events_dopri5``) or with DOP853
(``no_events_dop853``). The CPU seconds (``time.process_time``, the smallest over the
repeats) and the ratio after / before are printed per panel, and each set of labels is compared
with the run's, cell by cell. ``--max-periods`` must be the run's ``basin_max_periods`` (150 at
the ci resolution, 300 at the paper's) for the labels to be comparable. Output:
``benchmarks/results/bench_basins_<name>.json`` (``--name``, default ``ci``).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from bench_integrators import machine_info  # benchmarks/ is the script's directory

REPO = Path(__file__).resolve().parents[1]


def panels(run: Path):
    import pandas as pd

    for path in sorted((run / "results").glob("*/continuation/basins_*.parquet")):
        case, system = path.parts[-3], path.stem.removeprefix("basins_")
        for row in pd.read_parquet(path).itertuples(index=False):
            yield case, system, row


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, required=True, help="a finished run's directory")
    parser.add_argument("--max-periods", type=int, default=150)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--name", default="ci")
    args = parser.parse_args(argv)

    from replicate.analysis.orbits.basins import basin_options, basins
    from replicate.physics import model
    from replicate.physics.backlash_family import Polynomial
    from replicate.physics.case_loading import load_case
    from replicate.settings.defaults import settings_defaults

    tolerances = settings_defaults("basins", REPO)
    OPTIONS = basin_options(tolerances["rtol"], tolerances["atol"])
    SMOOTH_OPTIONS = basin_options(tolerances["rtol"], tolerances["atol"], "dop853")

    load_start = os.getloadavg()
    fields, results = {}, []
    for case_name, system, row in panels(args.run):
        if (case_name, system) not in fields:
            case = load_case(REPO / "data" / "cases" / f"{case_name}.yaml", root=REPO)
            full = model.gear_model(case, system, 1.0, root=REPO)
            fields[case_name, system] = model.mesh_field_from(full)
        mesh = fields[case_name, system]
        field = dataclasses.replace(mesh, params=model.with_omega(mesh.params, row.omega),
                                    period=model.mesh_period(row.omega))
        attractors = [np.asarray(a["points"], dtype=np.float64)
                      for a in json.loads(row.attractors)]
        kinks = model.events_are_kinks(field.params)
        polynomial = isinstance(model.backlash_of(field.params), Polynomial)
        settings = {"before": {"options": OPTIONS, "locate_events": True},
                    "after": {"options": SMOOTH_OPTIONS if polynomial else OPTIONS,
                              "locate_events": kinks},
                    "no_events_dop853": {"options": SMOOTH_OPTIONS, "locate_events": kinks},
                    # the alternative for a smooth field: its events off, DOPRI5 kept
                    "no_events_dopri5": {"options": OPTIONS, "locate_events": kinks}}
        stored = np.asarray(row.labels, dtype=np.int64).reshape(row.rows, row.cols)
        seconds = {k: [] for k in settings}
        labels = {}
        for _ in range(args.repeats):
            for name, kwargs in settings.items():
                started = time.process_time()
                labels[name] = basins(field, row.d, row.rate, attractors,
                                      max_periods=args.max_periods, **kwargs)
                seconds[name].append(time.process_time() - started)
        entry = {"case": case_name, "system": system, "omega": float(row.omega),
                 "kinks": bool(kinks), "cells": int(stored.size),
                 **{f"{k}_cpu_seconds": round(min(v), 3) for k, v in seconds.items()},
                 **{f"{k}_cells_differing_from_run": int(np.sum(labels[k] != stored))
                    for k in settings}}
        entry["ratio"] = round(entry["after_cpu_seconds"] / entry["before_cpu_seconds"], 3)
        for name in ("no_events_dopri5", "no_events_dop853"):
            entry[f"ratio_{name}"] = round(
                entry[f"{name}_cpu_seconds"] / entry["before_cpu_seconds"], 3)
        results.append(entry)
        print(f"{case_name:14s} {system} Omega {row.omega:.6f}: before {entry['before_cpu_seconds']:.2f} s,"
              f" after {entry['after_cpu_seconds']:.2f} s, ratio {entry['ratio']:.2f} (events off, DOPRI5:"
              f" {entry['ratio_no_events_dopri5']:.2f}, DOP853 {entry['ratio_no_events_dop853']:.2f});"
              f" cells differing"
              f" from the run: before {entry['before_cells_differing_from_run']}, after "
              f"{entry['after_cells_differing_from_run']}, events off DOPRI5 "
              f"{entry['no_events_dopri5_cells_differing_from_run']}, DOP853 "
              f"{entry['no_events_dop853_cells_differing_from_run']} of {entry['cells']}",
              flush=True)
    record = {"run": str(args.run), "max_periods": args.max_periods, "repeats": args.repeats,
              "load_average_start": [round(x, 2) for x in load_start],
              "load_average_end": [round(x, 2) for x in os.getloadavg()],
              "machine": machine_info(), "date": dt.datetime.now().isoformat(timespec="seconds"),
              "panels": results}
    out = REPO / "benchmarks" / "results" / f"bench_basins_{args.name}.json"
    out.write_text(json.dumps(record, indent=2) + "\n")
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
