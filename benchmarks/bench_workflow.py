"""Benchmark: wall time of ``snakemake -c2 all`` from an empty ``results/``, and where it goes.

    python benchmarks/bench_workflow.py --resolution paper      # target: < 10 min on 2 cores
    python benchmarks/bench_workflow.py --resolution ci         # target: well under 5 min
    python benchmarks/bench_workflow.py --resolution ci --sweep equations=mesh --keep

The workflow (Snakefile, workflow/, data/) is copied to a temporary directory, so the checkout's
results are untouched and every job runs. The numba cache is the machine's (compiled kernels are
loaded, not rebuilt: that is what a user's second run sees; pass ``--cold-cache`` to point numba at
an empty cache directory instead). Per job, the time between the first and the last line of its
log file is attributed to its rule; the sweep jobs' logs also give points per second. Results go
to ``benchmarks/results/workflow_<resolution>.json`` and are printed.

Per rule, Snakemake's ``benchmark:`` files of the heavy rules (``workflow/rules/*.smk``,
``benchmarks/results/rules/...`` inside the copy) give each job's wall and CPU seconds as a
process, start-up included: ``startup_seconds`` = benchmark wall minus log span is what the job
spends before its first and after its last log line (Python, pandas, numba, the case), the share
fewer, longer jobs would save. ``--sweep key=value`` overrides one key of the resolution's sweep
resolution in the copy (e.g. ``equations=mesh``); the file name then carries it. With ``--keep``,
the copy's verdicts can be compared with the pin: ``python -m replicate.pinned --report
<copy>/results/paper/claims_report.json --summary <copy>/results/paper/tables/comparison_summary.csv``.

Wall times depend on whatever else runs on the machine: the script records the load average at
start and end next to the times, so a slow run on a busy machine is recognisable as such.

``--summarise DIR --run-output FILE [--time FILE]`` times nothing: it reads a finished run in
``DIR`` (e.g. a fresh clone run with ``/usr/bin/time -v snakemake -c2 all ... > FILE``) and prints,
per Snakemake rule, its jobs and the wall and CPU seconds of their ``benchmark:`` files; the
rules come from the run's own output (each job's ``rule``, ``log`` and ``benchmark`` lines), and
``--time`` adds the whole run's wall and CPU seconds from GNU time's report; ``--compare OTHER``
compares every file of its ``results/`` with another run's (bytes, else pandas frame equality).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from bench_integrators import machine_info  # benchmarks/ is the script's directory

REPO = Path(__file__).resolve().parents[1]
STAMP = re.compile(r"^(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) ")
RATE = re.compile(r"(\d+)/(\d+) points, ([\d.]+) points/s, (\d+) failed")


def copy_workflow(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", ".snakemake")
    for part in ("Snakefile", "workflow", "data"):
        src = REPO / part
        if src.is_dir():
            shutil.copytree(src, dest / part, ignore=ignore)
        else:
            shutil.copy2(src, dest / part)


def set_sweep(dest: Path, resolution: str, overrides: list[str]) -> None:
    """Override keys of ``resolutions.<resolution>.sweep`` in the copy's workflow/config.yaml."""
    import yaml

    path = dest / "workflow" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    for item in overrides:
        key, _, value = item.partition("=")
        if not key or not _:
            raise SystemExit(f"--sweep expects key=value, got {item!r}")
        config["resolutions"][resolution]["sweep"][key] = yaml.safe_load(value)
    path.write_text(yaml.safe_dump(config, sort_keys=False))


def rule_benchmarks(work: Path) -> dict:
    """Snakemake benchmark files of the copy, summed per rule (numbers stripped as for logs)."""
    root = work / "benchmarks" / "results" / "rules"
    out = defaultdict(lambda: {"jobs": 0, "wall_seconds": 0.0, "cpu_seconds": 0.0,
                               "max_rss_mb": 0.0})
    for tsv in sorted(root.rglob("*.tsv")) if root.is_dir() else ():
        header, *rows = tsv.read_text().splitlines()
        names = header.split("\t")
        if not rows:
            continue
        values = dict(zip(names, rows[-1].split("\t")))
        key = re.sub(r"\d+", "N", "/".join(tsv.relative_to(root).with_suffix("").parts[1:]))
        entry = out[key]
        entry["jobs"] += 1
        entry["wall_seconds"] += float(values.get("s", 0) or 0)
        entry["cpu_seconds"] += float(values.get("cpu_time", 0) or 0)
        rss = values.get("max_rss", "NA")
        if rss not in ("NA", "-", ""):
            entry["max_rss_mb"] = max(entry["max_rss_mb"], float(rss))
    return out


JOB_HEAD = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):$")


def jobs_of_run(text: str) -> list[dict]:
    """Every job a Snakemake run announced in its output: rule, log files, benchmark file."""
    jobs, current = [], None
    for line in text.splitlines():
        head = JOB_HEAD.match(line)
        if head:
            current = {"rule": head.group(1), "logs": [], "benchmark": None}
            jobs.append(current)
        elif current is not None and line.startswith("    "):
            key, _, value = line.strip().partition(": ")
            if key == "log":
                current["logs"] = [p.strip() for p in value.split(",")]
            elif key == "benchmark":
                current["benchmark"] = value.strip()
        else:
            current = None
    return jobs


def gnu_time(path: Path) -> dict:
    """Wall, user and system seconds and peak memory from a ``/usr/bin/time -v`` report."""
    fields = {}
    for line in path.read_text().splitlines():
        key, _, value = line.strip().rpartition(": ")
        fields[key] = value
    h_m_s = [float(x) for x in fields["Elapsed (wall clock) time (h:mm:ss or m:ss)"].split(":")]
    wall = sum(x * 60 ** k for k, x in enumerate(reversed(h_m_s)))
    user, system = float(fields["User time (seconds)"]), float(fields["System time (seconds)"])
    return {"wall_seconds": round(wall, 1), "cpu_seconds": round(user + system, 1),
            "user_seconds": user, "system_seconds": system,
            "max_rss_mb": round(int(fields["Maximum resident set size (kbytes)"]) / 1024, 1)}


def per_rule_of_run(work: Path, jobs: list[dict]) -> dict:
    """Per rule: jobs, and the summed wall and CPU seconds of their benchmark files (a job as a
    process, start-up included) and of their logs' spans (first to last line, every step)."""
    out = defaultdict(lambda: {"jobs": 0, "benchmarked_jobs": 0, "wall_seconds": 0.0,
                               "cpu_seconds": 0.0, "log_span_seconds": 0.0})
    for job in jobs:
        entry = out[job["rule"]]
        entry["jobs"] += 1
        for log in job["logs"]:
            if (work / log).is_file():
                entry["log_span_seconds"] += log_span(work / log) or 0.0
        tsv = work / job["benchmark"] if job["benchmark"] else None
        if tsv is not None and tsv.is_file():
            header, *rows = tsv.read_text().splitlines()
            values = dict(zip(header.split("\t"), rows[-1].split("\t")))
            entry["benchmarked_jobs"] += 1
            entry["wall_seconds"] += float(values.get("s", 0) or 0)
            entry["cpu_seconds"] += float(values.get("cpu_time", 0) or 0)
    rounded = {rule: {k: round(v, 1) if isinstance(v, float) else v for k, v in entry.items()}
               for rule, entry in out.items()}
    return dict(sorted(rounded.items(), key=lambda kv: (-kv[1]["cpu_seconds"], kv[0])))


def summarise(work: Path, run_output: Path, time_report: Path | None) -> dict:
    jobs = jobs_of_run(run_output.read_text(errors="replace"))
    per_rule = per_rule_of_run(work, jobs)
    record = {
        "workdir": str(work),
        "jobs": len(jobs),
        "benchmarked_cpu_seconds": round(sum(r["cpu_seconds"] for r in per_rule.values()), 1),
        "per_rule": per_rule,
    }
    if time_report is not None:
        record["run"] = gnu_time(time_report)
    return record


def compare_results(work: Path, other: Path) -> dict:
    """Every file under ``results/`` of two runs: the same bytes, or (parquet and CSV tables)
    equal as pandas frames although the bytes differ, or different, or in one run only."""
    import pandas as pd

    def files(root):
        return {p.relative_to(root).as_posix() for p in (root / "results").rglob("*") if p.is_file()}

    mine, theirs = files(work), files(other)
    out = {"same_bytes": 0, "equal_frames": [], "different": [],
           "only_in_first": sorted(mine - theirs), "only_in_second": sorted(theirs - mine)}
    for name in sorted(mine & theirs):
        a, b = work / name, other / name
        if a.read_bytes() == b.read_bytes():
            out["same_bytes"] += 1
            continue
        read = {".parquet": pd.read_parquet, ".csv": pd.read_csv}.get(a.suffix)
        try:
            same = read is not None and read(a).equals(read(b))
        except Exception:  # noqa: BLE001 - an unreadable file is simply "different"
            same = False
        out["equal_frames" if same else "different"].append(name)
    return out


def log_span(path: Path) -> float | None:
    stamps = []
    for line in path.read_text(errors="replace").splitlines():
        match = STAMP.match(line)
        if match:
            stamps.append(dt.datetime.strptime(match.group(1), "%Y-%m-%d %H:%M:%S,%f"))
    if len(stamps) < 2:
        return None
    return (stamps[-1] - stamps[0]).total_seconds()


def rule_of(log: Path, logs: Path) -> str:
    """Group logs by their path below logs/<case>/ with numbers and the case stripped."""
    rel = log.relative_to(logs).with_suffix("")
    parts = list(rel.parts[1:]) or list(rel.parts)
    return re.sub(r"\d+", "N", "/".join(parts))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", default="paper", choices=["paper", "ci"])
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--target", nargs="+", default=["all"], help="snakemake targets")
    parser.add_argument("--cold-cache", action="store_true")
    parser.add_argument("--keep", action="store_true", help="keep the temporary workflow copy")
    parser.add_argument("--sweep", nargs="*", default=[], metavar="KEY=VALUE",
                        help="override keys of the resolution's sweep settings in the copy")
    parser.add_argument("--summarise", type=Path, metavar="DIR",
                        help="time nothing: summarise the finished run in DIR (see the docstring)")
    parser.add_argument("--run-output", type=Path, help="with --summarise: the run's output")
    parser.add_argument("--time", type=Path, help="with --summarise: its /usr/bin/time -v report")
    parser.add_argument("--compare", type=Path, metavar="OTHER",
                        help="with --summarise: compare every file of results/ with run OTHER's")
    args = parser.parse_args(argv)
    if args.summarise:
        if args.run_output is None:
            parser.error("--summarise needs --run-output")
        record = summarise(args.summarise, args.run_output, args.time)
        if args.compare:
            record["compared_with"] = str(args.compare)
            record["results"] = compare_results(args.summarise, args.compare)
        print(json.dumps(record, indent=2))
        return 0

    work = Path(tempfile.mkdtemp(prefix="bench_workflow_"))
    copy_workflow(work)
    if args.sweep:
        set_sweep(work, args.resolution, args.sweep)
    env = dict(os.environ, MPLBACKEND="Agg")
    if args.cold_cache:
        env["NUMBA_CACHE_DIR"] = str(work / ".numba-cache")
    cmd = [sys.executable, "-m", "snakemake", *args.target, "--cores", str(args.cores),
           "--config", f"resolution={args.resolution}", "--quiet", "rules"]
    load_start = os.getloadavg()
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    load_end = os.getloadavg()
    if proc.returncode != 0:
        print(proc.stdout[-5000:], proc.stderr[-5000:], sep="\n")
        print(f"snakemake failed (exit {proc.returncode}); workflow copy kept in {work}")
        return proc.returncode

    logs = work / "logs"
    per_rule = defaultdict(lambda: {"jobs": 0, "seconds": 0.0})
    points = defaultdict(lambda: {"points": 0, "seconds": 0.0, "failed": 0})
    for log in sorted(logs.rglob("*.log")):
        span = log_span(log)
        key = rule_of(log, logs)
        per_rule[key]["jobs"] += 1
        per_rule[key]["seconds"] += span or 0.0
        rates = RATE.findall(log.read_text(errors="replace"))
        if rates:
            done, total, _, failed = rates[-1]
            points[key]["points"] += int(done)
            points[key]["failed"] += int(failed)
            points[key]["seconds"] += span or 0.0
    job_seconds = sum(v["seconds"] for v in per_rule.values())
    benchmarks = rule_benchmarks(work)
    for key, entry in benchmarks.items():
        span = per_rule.get(key, {}).get("seconds")
        entry["startup_seconds"] = (round(entry["wall_seconds"] - span, 1)
                                    if span is not None else None)
        for name in ("wall_seconds", "cpu_seconds", "max_rss_mb"):
            entry[name] = round(entry[name], 1)
    record = {
        "resolution": args.resolution,
        "cores": args.cores,
        "target": args.target,
        "sweep_overrides": args.sweep,
        "cold_cache": args.cold_cache,
        "wall_seconds": round(wall, 1),
        "job_seconds_sum": round(job_seconds, 1),
        "load_average_start": [round(x, 2) for x in load_start],
        "load_average_end": [round(x, 2) for x in load_end],
        "cpu_count": os.cpu_count(),
        "machine": machine_info(),
        "per_rule": {k: {"jobs": v["jobs"], "seconds": round(v["seconds"], 1)}
                     for k, v in sorted(per_rule.items(), key=lambda kv: -kv[1]["seconds"])},
        "rule_benchmarks": dict(sorted(benchmarks.items(), key=lambda kv: -kv[1]["wall_seconds"])),
        "sweep_points": {
            k: {**v, "seconds": round(v["seconds"], 1),
                "seconds_per_point": round(v["seconds"] / v["points"], 4) if v["points"] else None}
            for k, v in sorted(points.items())
        },
        "date": dt.datetime.now().isoformat(timespec="seconds"),
    }
    suffix = "" if args.target == ["all"] else "_partial"
    for item in args.sweep:
        suffix += "_" + re.sub(r"[^A-Za-z0-9.]+", "-", item)
    out = REPO / "benchmarks" / "results" / f"workflow_{args.resolution}{suffix}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    print(f"wall time {wall / 60:.1f} min ({args.resolution}, -c{args.cores}); written {out}")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    else:
        print(f"workflow copy kept in {work}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
