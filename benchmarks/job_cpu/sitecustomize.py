"""Per-process CPU probe for ``benchmarks/bench_job_cpu.py`` (never on the package's path).

Python imports ``sitecustomize`` at start-up from ``sys.path``; with this directory on
``PYTHONPATH`` and ``JOB_CPU_LOG`` set, every Python process (Snakemake and each of its script
jobs) appends one JSON line to that file at exit: its own user and system CPU seconds
(``os.times``; children not included), its wall time and, for a script job, its rule and
wildcards (from the ``snakemake`` object the job's script holds). What runs after ``atexit``
(the interpreter's teardown, about 0.1-0.2 s of a job) is not counted.
"""

import atexit
import json
import os
import sys
import time

_START = time.time()


def _record() -> None:
    path = os.environ.get("JOB_CPU_LOG")
    if not path:
        return
    times = os.times()
    record = {"argv": sys.argv[:3], "user": times.user, "system": times.system,
              "wall": time.time() - _START}
    job = getattr(sys.modules.get("__main__"), "snakemake", None)
    if job is not None:
        try:
            record["rule"] = job.rule
            record["wildcards"] = dict(job.wildcards.items())
        except Exception:  # noqa: BLE001 - a probe: a job without them is recorded without them
            pass
    with open(path, "a") as handle:  # one short line per process: appends do not interleave
        handle.write(json.dumps(record) + "\n")


atexit.register(_record)
