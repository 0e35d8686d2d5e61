"""Benchmark: process CPU per rule of a workflow run, measured per process (not Snakemake's
sampled ``benchmark:`` columns, which miss most of a job shorter than their sampling interval).

    python benchmarks/bench_job_cpu.py --resolution ci            # `all` at the ci resolution
    python benchmarks/bench_job_cpu.py --resolution paper --keep /tmp/run   # keep the run

The workflow (Snakefile, workflow/, data/) is copied to a temporary directory and run there with
``snakemake -c2 <target>`` from an empty ``results/``, with ``benchmarks/job_cpu`` on
``PYTHONPATH``: its ``sitecustomize`` makes every Python process write its own CPU seconds at
exit (:mod:`job_cpu.sitecustomize`). Per rule: jobs, CPU seconds, and the least CPU of one of
its jobs (the rule's start-up floor: imports, kernels loaded from numba's cache); and the
Snakemake process's own CPU. The numba cache is the machine's (``NUMBA_CACHE_DIR``), as a
user's second run sees it; the byte code of the imports is written (``PYTHONDONTWRITEBYTECODE``
unset), as after a plain ``pip install``. Results go to
``benchmarks/results/job_cpu_<resolution>.json`` and are printed.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from bench_integrators import machine_info  # benchmarks/ is the script's directory
from bench_workflow import copy_workflow

HERE = Path(__file__).resolve().parent
REPO = HERE.parent


def per_rule(records: list[dict]) -> tuple[list[dict], float]:
    """Rows (rule, jobs, CPU s, least CPU s of a job), most CPU first, and Snakemake's own CPU."""
    by_rule: dict[str, list[float]] = defaultdict(list)
    snakemake_cpu = 0.0
    for record in records:
        cpu = record["user"] + record["system"]
        if "rule" in record:
            by_rule[record["rule"]].append(cpu)
        else:
            snakemake_cpu += cpu
    rows = [{"rule": rule, "jobs": len(cpus), "cpu_s": round(sum(cpus), 1),
             "least_job_cpu_s": round(min(cpus), 2)} for rule, cpus in by_rule.items()]
    return sorted(rows, key=lambda row: -row["cpu_s"]), round(snakemake_cpu, 1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--resolution", default="ci")
    parser.add_argument("--target", default="all")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--keep", type=Path, metavar="DIR",
                        help="run in DIR (a new directory) and keep it, results and logs included")
    args = parser.parse_args(argv)
    if args.keep is not None and args.keep.exists():
        parser.error(f"--keep {args.keep}: exists; give a new directory")
    out = args.out or REPO / "benchmarks" / "results" / f"job_cpu_{args.resolution}.json"
    with tempfile.TemporaryDirectory(prefix="bench_job_cpu_") as tmp:
        work = args.keep.resolve() if args.keep is not None else Path(tmp) / "wf"
        work.mkdir(parents=True)
        copy_workflow(work)
        log = Path(tmp) / "jobs.jsonl"
        env = dict(os.environ, JOB_CPU_LOG=str(log), MPLBACKEND="Agg",
                   PYTHONPATH=os.pathsep.join(
                       [str(HERE / "job_cpu"), *filter(None, [os.environ.get("PYTHONPATH")])]))
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        machine = machine_info()
        start = time.perf_counter()
        run = subprocess.run(
            [sys.executable, "-m", "snakemake", args.target, "--cores", str(args.cores),
             "--quiet", "progress", "--config", f"resolution={args.resolution}"],
            cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        wall = time.perf_counter() - start
        if run.returncode != 0:
            print(run.stdout[-4000:])
            return run.returncode
        records = [json.loads(line) for line in log.read_text().splitlines()]
    rows, snakemake_cpu = per_rule(records)
    jobs_cpu = round(sum(row["cpu_s"] for row in rows), 1)
    result = {
        "what": f"snakemake -c{args.cores} {args.target} --config resolution={args.resolution} "
                "from an empty results/ in a copy of the workflow; process CPU of every job "
                "(benchmarks/job_cpu/sitecustomize.py), per rule",
        "date": dt.date.today().isoformat(),
        "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO,
                                 capture_output=True, text=True).stdout.strip(),
        "machine": {**machine, "load_average_at_end": list(os.getloadavg())},
        "wall_s": round(wall, 1),
        "jobs": sum(row["jobs"] for row in rows),
        "jobs_cpu_s": jobs_cpu,
        "snakemake_process_cpu_s": snakemake_cpu,
        "rules": rows,
    }
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"{args.target} at {args.resolution}: {result['jobs']} jobs, {jobs_cpu} CPU s in jobs, "
          f"Snakemake {snakemake_cpu} CPU s, {result['wall_s']} s wall")
    print(f"{'rule':32s} {'jobs':>5s} {'CPU s':>8s} {'least/job':>10s}")
    for row in rows:
        print(f"{row['rule']:32s} {row['jobs']:5d} {row['cpu_s']:8.1f} {row['least_job_cpu_s']:10.2f}")
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
