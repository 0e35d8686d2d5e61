"""What one `snakemake` invocation costs before it runs a job, in CPU seconds (process and
waited-for children, ``resource.getrusage(RUSAGE_CHILDREN)``), in a temporary copy of the
workflow: the interpreter, ``import snakemake``, the Snakefile's imports of the package, a parse
refused at its first check (an unknown case), a dry run of ``all`` at the ci resolution, and a
dry run of a complete tiny build (tests/conftest.py's ``tiny_build``, "nothing to be done").
The workflow layer's tests start about a hundred such invocations; this is their floor.

    python benchmarks/bench_snakemake_startup.py [--repeat 3] [--no-tiny-build]

Writes benchmarks/results/bench_snakemake_startup.json (the smallest of ``--repeat`` runs of
each, the machine and its load average).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def cpu_of(cmd: list[str], cwd: Path) -> float:
    start = children_cpu()
    subprocess.run(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, env=dict(os.environ, MPLBACKEND="Agg"))
    return children_cpu() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-tiny-build", action="store_true",
                        help="skip the dry run of a complete tiny build (it builds one first)")
    parser.add_argument("--out",
                        default=str(REPO / "benchmarks/results/bench_snakemake_startup.json"))
    args = parser.parse_args()
    from conftest import TINY_BUILD_TARGETS, copy_workflow, run_snakemake, tiny_workflow_copy

    py = sys.executable
    sm = [py, "-m", "snakemake"]
    imports = ("import replicate.results.claims, replicate.physics.case_loading, "
               "replicate.study.load, replicate.analysis.orbits.tracing, replicate.analysis.sweep, "
               "replicate.results.robustness, replicate.figures.diagnostic_keys, "
               "replicate.results.summary, replicate.results.maps.grid")
    load = [os.getloadavg()]
    with tempfile.TemporaryDirectory() as tmp:
        wf = copy_workflow(Path(tmp) / "wf")
        cases = {
            "python -c pass": [py, "-c", "pass"],
            "import snakemake.api": [py, "-c", "import snakemake.api"],
            "the Snakefile's imports of replicate": [py, "-c", imports],
            "snakemake --version": [*sm, "--version"],
            "snakemake -n, refused at parse (unknown case)":
                [*sm, "--cores", "1", "--dry-run", "--config", "cases=[ghost]"],
            "snakemake -n all --config resolution=ci (plans every job)":
                [*sm, "all", "--cores", "1", "--dry-run", "--quiet", "progress", "rules",
                 "--config", "resolution=ci"],
        }
        if not args.no_tiny_build:
            tiny = tiny_workflow_copy(Path(tmp) / "tiny")
            built = run_snakemake(tiny, *TINY_BUILD_TARGETS, extra=("--cores", "2"))
            assert built.returncode == 0, built.stdout
        results = {}
        for name, cmd in cases.items():
            results[name] = round(min(cpu_of(cmd, wf) for _ in range(args.repeat)), 3)
            print(f"{results[name]:7.2f} CPU s  {name}", flush=True)
        if not args.no_tiny_build:
            name = "snakemake -n of the complete tiny build (nothing to be done)"
            cmd = [*sm, *TINY_BUILD_TARGETS, "--cores", "1", "--dry-run"]
            results[name] = round(min(cpu_of(cmd, tiny) for _ in range(args.repeat)), 3)
            print(f"{results[name]:7.2f} CPU s  {name}", flush=True)
    load.append(os.getloadavg())
    record = {"what": __doc__.splitlines()[0], "cpu_s_min_of_repeats": results,
              "repeat": args.repeat, "machine": platform.processor() or platform.machine(),
              "cpus": os.cpu_count(), "load_average_start_end": load,
              "date": time.strftime("%Y-%m-%dT%H:%M:%S")}
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
