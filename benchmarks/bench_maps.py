"""Benchmark: what the reduced two-parameter maps add to ``snakemake -c2 all`` (docs/maps.md).

    python benchmarks/bench_maps.py --resolution paper   # budget: at most 60 s wall on 2 cores

The workflow is copied to a temporary directory (as ``bench_workflow.py`` does); the only input
of the maps, System B's fit setup, is built first and not timed; then ``snakemake -c2 maps`` is
timed: every job it runs is one ``all`` adds for the maps. Per row job the rule's ``benchmark:``
file gives its wall and CPU seconds. Wall times depend on what else runs on the machine: the load
average at start and end is recorded beside them, and the CPU seconds, less disturbed by other
jobs, give the wall time the maps would take on two free cores (CPU sum / 2). Results go to
``benchmarks/results/maps_<resolution>.json`` and are printed.
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_workflow import REPO, copy_workflow  # noqa: E402


def row_costs(workdir: Path, case: str = "paper") -> dict:
    """{row: {wall, cpu}} from the map rows' Snakemake benchmark files."""
    out = {}
    for path in sorted((workdir / "benchmarks" / "results" / "rules" / case / "maps").glob("*.tsv")):
        with path.open() as handle:
            rows = list(csv.DictReader(handle, delimiter="\t"))
        out[path.stem] = {"wall": round(float(rows[-1]["s"]), 1),
                          "cpu": round(float(rows[-1]["cpu_time"]), 1)}
    return out


def summarise(workdir: Path, resolution: str, cores: int, wall: float, load_start, load_end,
              jobs: int | None = None) -> dict:
    rows = row_costs(workdir)
    cpu = sum(r["cpu"] for r in rows.values())
    return {
        "resolution": resolution,
        "cores": cores,
        "target": ["maps"],
        "wall_seconds": round(wall, 1),
        "jobs": jobs,
        "row_jobs": len(rows),
        "row_cpu_seconds_sum": round(cpu, 1),
        "row_cpu_seconds_sum_e_a": round(sum(r["cpu"] for k, r in rows.items() if k.startswith("e_a=")), 1),
        "row_cpu_seconds_sum_phi": round(sum(r["cpu"] for k, r in rows.items() if k.startswith("phi=")), 1),
        "rows_on_two_free_cores_seconds": round(cpu / 2, 1),
        "load_average_start": [round(float(x), 2) for x in load_start],
        "load_average_end": [round(float(x), 2) for x in load_end],
        "cpu_count": os.cpu_count(),
        "rows": rows,
        "date": dt.datetime.now().isoformat(timespec="seconds"),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", default="paper", choices=["paper", "ci"])
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="bench_maps_"))
    copy_workflow(work)
    env = dict(os.environ, MPLBACKEND="Agg")
    base = [sys.executable, "-m", "snakemake", "--cores", str(args.cores), "--config",
            f"resolution={args.resolution}", "--quiet", "rules"]
    subprocess.run([*base, "results/paper/fit/fit_setup.json"], cwd=work, env=env, check=True,
                   capture_output=True)
    load_start = os.getloadavg()
    start = time.perf_counter()
    proc = subprocess.run([*base, "maps"], cwd=work, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    load_end = os.getloadavg()
    if proc.returncode != 0:
        print(proc.stdout[-5000:], proc.stderr[-5000:], sep="\n")
        return proc.returncode
    record = summarise(work, args.resolution, args.cores, wall, load_start, load_end)
    out = REPO / "benchmarks" / "results" / f"maps_{args.resolution}.json"
    out.write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
