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
the copy's verdicts can be compared with the pin: ``python -m replicate.results.pinned --report
<copy>/results/paper/claims_report.json --summary <copy>/results/paper/tables/comparison_summary.csv``.

Wall times depend on whatever else runs on the machine: the script records the load average at
start and end next to the times, so a slow run on a busy machine is recognisable as such.

``--summarise DIR --run-output FILE [--time FILE]`` times nothing: it reads a finished run in
``DIR`` (e.g. a fresh clone run with ``/usr/bin/time -v snakemake -c2 all ... > FILE``) and prints,
per Snakemake rule, its jobs and the wall and CPU seconds of their ``benchmark:`` files; the
rules come from the run's own output (each job's ``rule``, ``log`` and ``benchmark`` lines), and
``--time`` adds the whole run's wall and CPU seconds from GNU time's report; ``--compare OTHER``
compares every file of its ``results/`` with another run's (bytes, else pandas frame equality).

``--stages DIR`` times nothing either: it reads the per-job ``benchmark:`` files of a finished run
in ``DIR`` (``benchmarks/results/rules/`` below it) and prints the per-stage table of issue 24
(stage, jobs, wall and CPU seconds, a floor estimate with its basis, the ratio to it; see
:func:`stage_table`); ``--out FILE`` also writes it as JSON.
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


#: Stage of a ``benchmark:`` file, from its path below ``benchmarks/results/rules/<case>/``
#: (first match wins; the rules are workflow/rules/*.smk).
STAGES = (
    ("robustness variants", re.compile(r"^robustness[/_]")),
    ("case sweeps", re.compile(r"^sweep/")),
    ("continuation", re.compile(r"^continuation_")),
    ("basins", re.compile(r"^basins_")),
    ("maps", re.compile(r"^maps/")),
    ("diagnostics", re.compile(r"^figures/diagnostics_")),
    ("fit set-up", re.compile(r"^fit_setup")),
)
#: Process CPU of a job that imports the package, loads its kernels from numba's cache and
#: computes two points, measured per process through Snakemake (issue 24): no job costs less.
JOB_FLOOR_SECONDS = 1.03


def stage_of(relative: str) -> str:
    for stage, pattern in STAGES:
        if pattern.search(relative):
            return stage
    return "other"


def read_benchmark(tsv: Path) -> dict | None:
    header, *rows = tsv.read_text().splitlines()
    if not rows:
        return None
    values = dict(zip(header.split("\t"), rows[-1].split("\t")))
    return {"wall_seconds": float(values.get("s", 0) or 0),
            "cpu_seconds": float(values.get("cpu_time", 0) or 0)}


#: The levers of issue 24 whose measured shares the floor applies (:func:`stage_table`).
LEVERS = ("null_reuse", "basins")


def stage_table(work: Path, levers_in: tuple[str, ...] = ()) -> list[dict]:
    """Per stage of the run in ``work``: its jobs, the summed wall seconds of their
    ``benchmark:`` files (a job as a process, start-up included: with a core per job, as at
    ``-c2`` on two cores, its process CPU) and Snakemake's sampled ``cpu_time`` (a lower bound:
    the sampling misses the last part of a job and all of a short one), a floor estimate and
    the ratio of the wall seconds to it.

    The floor is what the stage could not do without: ``jobs x JOB_FLOOR_SECONDS`` (start-up
    and the kernels of a job; fewer jobs, issue 24 lever 7, would lower it) plus its work
    (wall minus that start-up) scaled by the share that the measured levers of issue 24 keep:
    a robustness null variant keeps its X5 work only (12 %, issue 24), the smooth systems'
    basin panels B 0.40, E 0.45 (events off, DOP853) and C 0.78 (events off; measured by
    bench_basins.py at the ci resolution); everything else 1.0 (no lever measured).
    The floor is an estimate of *today's* work at its floor, not a target. ``levers_in``: the
    levers (:data:`LEVERS`) the run has in already, whose work is not scaled again.
    """
    root = work / "benchmarks" / "results" / "rules"
    rows = {}
    for tsv in sorted(root.rglob("*.tsv")) if root.is_dir() else ():
        case, *rest = tsv.relative_to(root).with_suffix("").parts
        relative = "/".join(rest)
        values = read_benchmark(tsv)
        if values is None:
            continue
        stage = stage_of(relative)
        row = rows.setdefault(stage, {"stage": stage, "jobs": 0, "wall_seconds": 0.0,
                                      "cpu_seconds": 0.0, "floor_seconds": 0.0})
        row["jobs"] += 1
        row["wall_seconds"] += values["wall_seconds"]
        row["cpu_seconds"] += values["cpu_seconds"]
        work_s = max(0.0, values["wall_seconds"] - JOB_FLOOR_SECONDS)
        row["floor_seconds"] += JOB_FLOOR_SECONDS + work_s * _kept_share(relative, levers_in)
    bases = {
        "robustness variants": "jobs x 1.03 s + work; a null variant's work x 0.12 (its X5)"
        + (" [in the run: x 1]" if "null_reuse" in levers_in else ""),
        "basins": "jobs x 1.03 s + work; B x 0.40, E x 0.45 (events off, DOP853), C x 0.78 "
        "(events off; bench_basins_ci.json)" + (" [in the run: x 1]" if "basins" in levers_in else ""),
    }
    out = []
    for row in sorted(rows.values(), key=lambda r: -r["wall_seconds"]):
        floor = row["floor_seconds"]
        out.append({**{k: round(v, 1) if isinstance(v, float) else v for k, v in row.items()},
                    "floor_basis": bases.get(row["stage"], "jobs x 1.03 s + work x 1.0"),
                    "ratio": round(row["wall_seconds"] / floor, 2) if floor else None})
    total = {k: round(sum(r[k] for r in out), 1)
             for k in ("wall_seconds", "cpu_seconds", "floor_seconds")}
    out.append({"stage": "all benchmarked jobs", "jobs": sum(r["jobs"] for r in out), **total,
                "floor_basis": "sum of the stages",
                "ratio": round(total["wall_seconds"] / total["floor_seconds"], 2)
                if total["floor_seconds"] else None})
    return out


def _kept_share(relative: str, levers_in: tuple[str, ...]) -> float:
    """The share of a job's work the measured levers keep (see :func:`stage_table`)."""
    variant = re.match(r"^robustness/([^/]+)/", relative)
    if variant and "null_reuse" not in levers_in:
        name = variant.group(1).split("=")[0]
        return 0.12 if name in ("beta_deg", "mu_p", "mu_g", "e_0") else 1.0
    basin = re.match(r"^basins_(\w+)$", relative)
    if basin and "basins" not in levers_in:
        return {"B": 0.40, "E": 0.45, "C": 0.78}.get(basin.group(1), 1.0)
    return 1.0


def markdown_stages(rows: list[dict]) -> str:
    lines = ["| stage | jobs | wall s (benchmark) | CPU s (sampled) | floor s | floor basis | ratio |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['stage']} | {r['jobs']} | {r['wall_seconds']:.1f} | "
                     f"{r['cpu_seconds']:.1f} | {r['floor_seconds']:.1f} | {r['floor_basis']} | "
                     f"{r['ratio']} |")
    return "\n".join(lines)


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
    parser.add_argument("--stages", type=Path, metavar="DIR",
                        help="time nothing: the per-stage table of the finished run in DIR")
    parser.add_argument("--out", type=Path, help="with --stages: write the table as JSON here")
    parser.add_argument("--levers-in", nargs="*", default=[], choices=LEVERS,
                        help="with --stages: the levers the run has in (not applied again)")
    args = parser.parse_args(argv)
    if args.stages:
        rows = stage_table(args.stages, tuple(args.levers_in))
        print(markdown_stages(rows))
        if args.out:
            record = {"workdir": str(args.stages), "levers_in": args.levers_in,
                      "machine": machine_info(),
                      "load_average": [round(x, 2) for x in os.getloadavg()],
                      "date": dt.datetime.now().isoformat(timespec="seconds"), "stages": rows}
            args.out.parent.mkdir(parents=True, exist_ok=True)
            args.out.write_text(json.dumps(record, indent=2) + "\n")
        return 0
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
