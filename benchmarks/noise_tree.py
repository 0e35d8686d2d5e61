"""A noise reference of the sweeps: the fixed-transient path (``--transient adaptive``: the
resolution's own) with the integrator's rtol changed by a relative 1e-3 (a null change: the period test's tolerance is 1e-3 of the amplitude, 1000
times the integrator's rtol), written in a result tree's layout, so that
``compare_paper_trees.py --noise`` can tell a change of a performance lever from the noise the
reference path itself shows where the sweep is sensitive (continuation through chaos and tori).

    python benchmarks/noise_tree.py OUT_RESULTS paper/A decomposition/C ... [--modes continuation]
        [--transient fixed|adaptive]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from replicate.analysis import sweep
from replicate.io import write_parquet

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("sweeps", nargs="+", help="case/system, e.g. paper/A")
    parser.add_argument("--modes", nargs="+", default=["continuation"])
    parser.add_argument("--rtol-factor", type=float, default=1 - 1e-3)
    parser.add_argument("--transient", choices=["fixed", "adaptive"], default="fixed")
    args = parser.parse_args(argv)
    resolution = sweep.SweepResolution.from_mapping({"chunks": 1, "transient": args.transient})
    resolution = replace(resolution, rtol=resolution.rtol * args.rtol_factor)
    for item in args.sweeps:
        case_name, system = item.split("/")
        case = sweep.load_sweep_case(REPO / "data" / "cases" / f"{case_name}.yaml")
        base = args.out / case_name / "sweep" / system
        if "independent" in args.modes:
            frame = sweep.run_points(case, system, range(resolution.points), resolution)
            write_parquet(base / "independent" / "chunk_0.parquet", frame)
        if "continuation" in args.modes:
            for direction in ("up", "down"):
                indices = list(range(resolution.points))[:: 1 if direction == "up" else -1]
                frame = sweep.sort_frame(sweep.run_points(
                    case, system, indices, resolution, mode="continuation", direction=direction))
                write_parquet(base / f"continuation_{direction}.parquet", frame)
                print(f"{item} {direction}: {frame['motion_class'].value_counts().to_dict()}",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
