"""A pytest plugin that writes what each test costs in CPU seconds: its own process's
(``time.process_time``) and its children's (``resource.getrusage(RUSAGE_CHILDREN)``: every
snakemake run and the jobs it waits for), setup (fixtures) and call separately, and each
``snakemake`` invocation through ``conftest.run_snakemake`` with its kind (dry run, a run that
was refused, a run that built something).

    pytest -m workflow -p benchmarks.cpu_per_test   # from the repository root
    CPU_PER_TEST_OUT=out.json pytest ...            # default: benchmarks/results/cpu_per_test.json

Only children that have ended and been waited for are counted (``subprocess.run`` does); a
process a test starts with ``Popen`` counts when it is waited for. CPU, not wall time: the
machine is shared, and the sum of CPU over the stages is what bounds ``.ci/run`` on two cores.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import time
from pathlib import Path

import pytest

_RECORDS: dict[str, dict] = {}
_CALLS: list[dict] = []
_CURRENT: list[str] = [""]


def _children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _clock() -> tuple[float, float, float]:
    return time.perf_counter(), time.process_time(), _children()


def _record(nodeid: str, phase: str, start, end) -> None:
    entry = _RECORDS.setdefault(nodeid, {"test": nodeid})
    entry[f"{phase}_wall_s"] = round(end[0] - start[0], 3)
    entry[f"{phase}_self_cpu_s"] = round(end[1] - start[1], 3)
    entry[f"{phase}_children_cpu_s"] = round(end[2] - start[2], 3)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    _CURRENT[0] = item.nodeid
    start = _clock()
    yield
    _record(item.nodeid, "setup", start, _clock())


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    start = _clock()
    yield
    _record(item.nodeid, "call", start, _clock())


def pytest_configure(config):
    """Wrap conftest.run_snakemake (once the test modules have imported it) to time each call."""
    try:
        import conftest
    except ImportError:
        return
    original = getattr(conftest, "run_snakemake", None)
    if original is None or getattr(original, "_timed", False):
        return

    def timed(workdir, *targets, **kwargs):
        start = _clock()
        result = original(workdir, *targets, **kwargs)
        end = _clock()
        if kwargs.get("dry_run"):
            kind = "dry run"
        elif result.returncode != 0:
            kind = "refused or failed run"
        else:
            kind = "run"
        _CALLS.append({"test": _CURRENT[0], "kind": kind, "targets": list(targets),
                       "extra": list(kwargs.get("extra", ())), "rc": result.returncode,
                       "wall_s": round(end[0] - start[0], 3),
                       "cpu_s": round(end[2] - start[2], 3)})
        return result

    timed._timed = True
    conftest.run_snakemake = timed


def pytest_sessionfinish(session):
    if not _RECORDS:
        return
    out = Path(os.environ.get("CPU_PER_TEST_OUT", "benchmarks/results/cpu_per_test.json"))
    tests = sorted(_RECORDS.values(), key=lambda r: -sum(
        v for k, v in r.items() if k.endswith("cpu_s")))
    for entry in tests:
        entry["cpu_s"] = round(sum(v for k, v in entry.items() if k.endswith("cpu_s")), 3)
    kinds: dict[str, dict] = {}
    for call in _CALLS:
        kind = kinds.setdefault(call["kind"], {"calls": 0, "cpu_s": 0.0})
        kind["calls"] += 1
        kind["cpu_s"] = round(kind["cpu_s"] + call["cpu_s"], 3)
    record = {
        "what": "CPU seconds per test (self + waited-for children) and per "
                "conftest.run_snakemake call",
        "machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
        "load_average_end": os.getloadavg(),
        "total_cpu_s": round(sum(t["cpu_s"] for t in tests), 1),
        "run_snakemake_by_kind": kinds,
        "tests": tests,
        "run_snakemake_calls": _CALLS,
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=1) + "\n")
