"""One live run per workflow directory, even after ``snakemake --unlock``.

Snakemake's own lock (``.snakemake/locks/``) stops a second run while the first holds it; but
``snakemake --unlock`` removes it without asking whether its owner is still alive, and a second
run started after that works side by side with the first: with ``--rerun-incomplete`` it takes
the chunks the first run is writing for incomplete and deletes them. So each run records itself
in ``.snakemake/replicate_run.json`` when its jobs are about to start (the ``onstart`` hook, main
process only: not on a dry run, not in a cluster job) and removes the record when it ends; a run
that finds the record of a live run refuses to start and names that run's process.

A record whose process is gone (a SIGKILLed run) is stale and simply replaced, and so is a record
naming another directory (it came along when the directory was copied while its run was alive).
A process is the recorded one only if its start time matches too (process ids are reused).
When the recorded run's process was its process group's leader (started from a shell), a job
process left running in that group after its parent was killed also counts as alive. A record written on another
host cannot be checked from here: the run refuses and says how to clear it.
"""

from __future__ import annotations

import json
import os
import socket
import sys
from pathlib import Path

#: Where a run records itself, relative to the workflow's working directory.
RECORD = Path(".snakemake") / "replicate_run.json"


class RunAlive(RuntimeError):
    """Another run of this directory is alive; the message names it and what to do."""


def _start_time(pid: int) -> float | None:
    import psutil

    try:
        return psutil.Process(pid).create_time()
    except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
        return None


def _directory(workdir: str | Path) -> str:
    return str(Path(workdir).resolve())


def _this_run(workdir: str | Path) -> dict:
    pid = os.getpid()
    try:
        pgid = os.getpgid(pid)
    except OSError:
        pgid = None
    return {
        "pid": pid,
        "pgid": pgid,
        "start_time": _start_time(pid),
        "host": socket.gethostname(),
        "command": " ".join(sys.argv),
        # a copy of the directory (made while the run was alive) carries the record along; the
        # run it names works on the original, not on the copy
        "directory": _directory(workdir),
    }


def _alive_processes(record: dict) -> list[int]:
    """Live processes of the recorded run: its main process, or (if it led its process group)
    any process of that group started after it."""
    import psutil

    pid, start = record.get("pid"), record.get("start_time")
    if not isinstance(pid, int) or not isinstance(start, (int, float)):
        return []
    alive = []
    main = _start_time(pid)
    if main is not None and abs(main - start) < 1.0:
        alive.append(pid)
    if record.get("pgid") == pid:
        for process in psutil.process_iter(["pid", "create_time"]):
            other = process.info["pid"]
            if other in (pid, os.getpid()) or (process.info["create_time"] or 0) < start - 1.0:
                continue
            try:
                if os.getpgid(other) == pid:
                    alive.append(other)
            except OSError:
                continue
    return alive


def live_run(workdir: str | Path = ".") -> tuple[dict, list[int]] | None:
    """The record of a run of ``workdir`` that is (or, on another host, may be) alive, with its
    live process ids; ``None`` if there is none or the record is stale."""
    path = Path(workdir) / RECORD
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):  # none, or half-written by a run killed mid-write: stale
        return None
    if not isinstance(record, dict) or record.get("pid") == os.getpid():
        return None
    recorded_dir = record.get("directory")
    if isinstance(recorded_dir, str) and recorded_dir != _directory(workdir):
        return None  # the record was copied here with the directory: its run works elsewhere
    if record.get("host") != socket.gethostname():
        return record, []
    alive = _alive_processes(record)
    return (record, alive) if alive else None


def _describe(record: dict, alive: list[int], path: Path) -> str:
    command = record.get("command", "?")
    if not alive:
        return (
            f"{path}: a run of this directory on host {record.get('host')!r} (process "
            f"{record.get('pid')}, `{command}`) may still be alive; this host cannot check. Make "
            f"sure it has ended (e.g. on that host: `ps -p {record.get('pid')}`), then delete "
            f"{path} and rerun."
        )
    others = [p for p in alive if p != record.get("pid")]
    main = (
        f"process {record['pid']} (`{command}`)"
        if record.get("pid") in alive
        else f"the job process(es) {', '.join(map(str, others))} of run {record.get('pid')} "
        f"(`{command}`), whose main process is gone"
    )
    return (
        f"another run of this directory is still alive: {main}. `snakemake --unlock` does not "
        f"stop it, and running beside it would delete what it is writing. Wait for it to end, "
        f"or stop it (`kill {' '.join(map(str, alive))}`), then rerun."
    )


def claim(workdir: str | Path = ".") -> None:
    """Record this process as the live run of ``workdir``; :class:`RunAlive` if another is."""
    path = Path(workdir) / RECORD
    found = live_run(workdir)
    if found is not None:
        raise RunAlive(_describe(*found, path))
    from replicate.io import write_json

    write_json(path, _this_run(workdir))


def release(workdir: str | Path = ".") -> None:
    """Remove this process's record (a record of another process is left alone)."""
    path = Path(workdir) / RECORD
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return
    if isinstance(record, dict) and record.get("pid") == os.getpid():
        path.unlink(missing_ok=True)
