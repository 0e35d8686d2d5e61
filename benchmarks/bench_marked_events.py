"""Benchmark: sweep points of the smooth systems with the crossings of D = -/+ b marked on the
dense output (the setting ``contact_crossings: mark_where_smooth``) against landed on (the
default, ``land``), in one process.

    python benchmarks/bench_marked_events.py [--points 100] [--rounds 3]

Per system (paper case B, decomposition case E), ``--points`` independent points spread over
the 2000-point paper grid (every ``2000 / points``-th) and as many consecutive points of an
upward continuation from the middle of the grid, at the paper resolution: process CPU seconds
of each mode, the smallest of ``--rounds`` alternated rounds, their ratio, and the points whose
class or period differ between the two modes (with the tight-tolerance answer, rtol 1e-10, for
each of them: which mode agrees with it). Writes ``benchmarks/results/bench_marked_events.json``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_integrators import machine_info  # noqa: E402

from replicate.analysis import sweep  # noqa: E402
from replicate.io import write_json  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results" / "bench_marked_events.json"
SYSTEMS = (("paper", "B"), ("decomposition", "E"))

warnings.filterwarnings("ignore", message="First-class function type feature is experimental")


def run(case, system, indices, resolution, mode, how):
    """The frame of ``indices`` with the crossings landed on (``mode = "land"``) or marked
    (``"mark"``: the setting ``contact_crossings: mark_where_smooth``)."""
    setting = {"land": "land", "mark": "mark_where_smooth"}[mode]
    resolution = replace(resolution, contact_crossings=setting)
    if how == "independent":
        return sweep.run_points(case, system, indices, resolution)
    return sweep.run_points(case, system, indices, resolution, mode="continuation",
                            direction="up")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    resolution = sweep.SweepResolution.from_mapping({"chunks": 1})
    tight = replace(resolution, rtol=1e-10, atol=1e-12)
    load_start = os.getloadavg()
    rows = []
    for case_name, system in SYSTEMS:
        case = sweep.load_sweep_case(REPO / "data" / "cases" / f"{case_name}.yaml")
        stride = resolution.points // args.points
        middle = resolution.points // 2
        for how, indices in (("independent", list(range(0, resolution.points, stride))),
                             ("continuation", list(range(middle, middle + args.points)))):
            best = {"land": float("inf"), "mark": float("inf")}
            frames = {}
            for _ in range(args.rounds):
                for mode in ("land", "mark"):
                    start = time.process_time()
                    frames[mode] = run(case, system, indices, resolution, mode, how)
                    best[mode] = min(best[mode], time.process_time() - start)
            land, mark = frames["land"], frames["mark"]
            changed = []
            for i in range(len(land)):
                a, b = land.iloc[i], mark.iloc[i]
                if (a["motion_class"], a["period"]) != (b["motion_class"], b["period"]):
                    index = int(a["point_index"])
                    # the independent point again at rtol 1e-10 (a continuation point depends
                    # on the states handed along, so only its two answers are listed)
                    truth = None
                    if how == "independent":
                        t = run(case, system, [index], tight, "land", how).iloc[0]
                        truth = [t["motion_class"], int(t["period"])]
                    changed.append({"point_index": index, "omega": float(a["omega"]),
                                    "land": [a["motion_class"], int(a["period"])],
                                    "mark": [b["motion_class"], int(b["period"])],
                                    "rtol_1e-10": truth})
            row = {"case": case_name, "system": system, "sweep": how, "points": len(indices),
                   "land_cpu_s": best["land"], "mark_cpu_s": best["mark"],
                   "mark_over_land": best["mark"] / best["land"], "class_changed": changed}
            rows.append(row)
            print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()},
                  flush=True)
    write_json(RESULTS, {
        "what": " ".join(__doc__.split("\n\n")[0].split()), "date": dt.datetime.now(dt.timezone.utc).isoformat(),
        "machine": machine_info(), "load_average_start": load_start,
        "load_average_end": os.getloadavg(), "rounds": args.rounds, "rows": rows,
    })
    return 0


if __name__ == "__main__":
    sys.exit(main())
