"""Benchmark: the start-up floor of a workflow job (what every job pays before its own work), this
checkout's package against another source tree's, alternated in one session.

A job of the workflow is a new Python process: the interpreter, ``snakemake.script`` (the
``snakemake`` object of the job), :mod:`replicate.study.jobs` and what its function imports, and
for most jobs the case file read and validated. Each probe below is that floor for one kind of
job, run in a fresh process with ``PYTHONPATH`` set to one tree's ``src``; its CPU seconds
(user + system of the child, ``resource.getrusage(RUSAGE_CHILDREN)``, or the part a probe times
itself and prints) are the smallest of
``--repeat`` runs, the two trees alternated run by run so that a slow phase of the machine
affects both alike.

    python benchmarks/bench_job_startup.py --reference-src ../main/src [--repeat 7]

Writes ``benchmarks/results/bench_job_startup.json``: per probe both trees' CPU seconds and
their ratio (this tree / the reference).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

from bench_integrators import machine_info  # benchmarks/ is the script's directory

REPO = Path(__file__).resolve().parents[1]

#: probe name -> the code of its process (run from the repository root)
PROBES = {
    "figure job (figure_lle)": (
        "import snakemake.script\n"
        "from replicate.study import jobs\n"
        "from replicate.figures.lle import make\n"
        "import matplotlib.pyplot\n"
    ),
    "table job (claims_report)": (
        "import snakemake.script\n"
        "from replicate.study import jobs\n"
        "from replicate.results.claims import write_report\n"
    ),
    "sweep job (imports and the case)": (
        "import snakemake.script\n"
        "from replicate.study import jobs\n"
        "from replicate.analysis.sweep import run_independent_chunk\n"
        "from replicate.physics.case_loading import load_case\n"
        "load_case('data/cases/paper.yaml', root='.')\n"
    ),
    # in-process CPU of the read alone (the probe prints it): YAML parsing and schema validation
    "case file read and validated (alone)": (
        "import time\n"
        "from replicate.physics.case_loading import load_case\n"
        "start = time.process_time()\n"
        "load_case('data/cases/paper.yaml', root='.')\n"
        "print(time.process_time() - start)\n"
    ),
}


def _tree_name(src: Path) -> str:
    """The reference tree by its commit (a path of this machine would mean nothing elsewhere)."""
    run = subprocess.run(["git", "-C", str(src), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(src), "status", "--porcelain", "--", "."],
                           capture_output=True, text=True).stdout.strip()
    if run.returncode != 0:
        return f"a source tree named {src.name!r} (not a git checkout)"
    return f"src of commit {run.stdout.strip()}" + (" with uncommitted changes" if dirty else "")


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_probe(code: str, src: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # as in CI (.ci/run): byte code written and reused
    start = children_cpu()
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", code], cwd=REPO, env=env,
                         check=True, capture_output=True, text=True).stdout.strip()
    # a probe that prints its own CPU seconds times a part of the process; else the whole process
    return float(out) if out else children_cpu() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reference-src", type=Path, required=True,
                        help="the other tree's src/ directory (e.g. a clone of main)")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--out", type=Path,
                        default=REPO / "benchmarks" / "results" / "bench_job_startup.json")
    args = parser.parse_args(argv)
    trees = {"this": REPO / "src", "reference": args.reference_src.resolve()}
    rows = []
    for name, code in PROBES.items():
        best = {key: float("inf") for key in trees}
        for src in trees.values():  # once each, so that byte code is written before timing
            run_probe(code, src)
        for _ in range(args.repeat):
            for key, src in trees.items():
                best[key] = min(best[key], run_probe(code, src))
        row = {"probe": name, "this_cpu_s": round(best["this"], 3),
               "reference_cpu_s": round(best["reference"], 3),
               "ratio": round(best["this"] / best["reference"], 3)}
        rows.append(row)
        print(f"{name:36s} this {row['this_cpu_s']:.3f} s  reference {row['reference_cpu_s']:.3f} s"
              f"  ratio {row['ratio']:.2f}", flush=True)
    record = {"what": __doc__.split("\n\n")[0], "machine": machine_info(),
              "reference_src": _tree_name(args.reference_src), "repeat": args.repeat,
              "probes": rows}
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    print(f"-> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
