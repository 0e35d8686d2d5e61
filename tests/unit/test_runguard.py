"""replicate.runguard: which records of an earlier run block a new one (tests/workflow/test_faults.py has
the real two-run case through snakemake)."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys

import pytest

from replicate import runguard


def _write(tmp_path, **record):
    path = tmp_path / runguard.RECORD
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record))
    return path


def test_live_process_blocks_and_is_named(tmp_path):
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        _write(tmp_path, pid=sleeper.pid, pgid=None, start_time=runguard._start_time(sleeper.pid),
               host=socket.gethostname(), command="snakemake all")
        with pytest.raises(runguard.RunAlive, match=f"process {sleeper.pid} \\(`snakemake all`\\)"):
            runguard.claim(tmp_path)
    finally:
        sleeper.kill()
        sleeper.wait()


@pytest.mark.parametrize(
    "record",
    [
        {"pid": 2**22 + 12345, "start_time": 1.0},  # a process that is gone
        {"pid": os.getppid(), "start_time": 1.0},  # a live process, but started at another time: pid reused
        {},  # no pid at all
    ],
    ids=["gone", "pid-reused", "empty"],
)
def test_stale_record_is_replaced(tmp_path, record):
    path = _write(tmp_path, host=socket.gethostname(), pgid=None, command="x", **record)
    runguard.claim(tmp_path)
    assert json.loads(path.read_text())["pid"] == os.getpid()
    runguard.release(tmp_path)
    assert not path.exists()


def test_half_written_record_is_stale(tmp_path):
    path = tmp_path / runguard.RECORD
    path.parent.mkdir(parents=True)
    path.write_text('{"pid": 12')
    runguard.claim(tmp_path)
    assert json.loads(path.read_text())["pid"] == os.getpid()


def test_record_from_another_host_blocks_with_instructions(tmp_path):
    path = _write(tmp_path, pid=1, pgid=1, start_time=1.0, host="elsewhere", command="snakemake all")
    with pytest.raises(runguard.RunAlive) as info:
        runguard.claim(tmp_path)
    assert "host 'elsewhere'" in str(info.value) and f"delete {path}" in str(info.value)


def test_release_leaves_another_runs_record(tmp_path):
    path = _write(tmp_path, pid=os.getpid() + 1, host="h", start_time=1.0, command="x")
    runguard.release(tmp_path)
    assert path.exists()


def test_record_copied_with_its_directory_does_not_block_the_copy(tmp_path):
    """A directory copied while its run was alive carries that run's record; the copy is another
    directory, so the live run does not block it (the original stays blocked)."""
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    original, copy = tmp_path / "original", tmp_path / "copy"
    try:
        record = dict(pid=sleeper.pid, pgid=None, start_time=runguard._start_time(sleeper.pid),
                      host=socket.gethostname(), command="snakemake all",
                      directory=str(original.resolve()))
        _write(original, **record)
        _write(copy, **record)
        with pytest.raises(runguard.RunAlive):
            runguard.claim(original)
        runguard.claim(copy)
        assert json.loads((copy / runguard.RECORD).read_text())["directory"] == str(copy.resolve())
    finally:
        sleeper.kill()
        sleeper.wait()


def test_record_without_a_directory_still_blocks(tmp_path):
    """A record written before records named their directory is taken as this directory's."""
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        _write(tmp_path, pid=sleeper.pid, pgid=None, start_time=runguard._start_time(sleeper.pid),
               host=socket.gethostname(), command="snakemake all")
        with pytest.raises(runguard.RunAlive):
            runguard.claim(tmp_path)
    finally:
        sleeper.kill()
        sleeper.wait()
