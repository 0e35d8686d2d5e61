"""Faults, in a temporary copy of the workflow at a tiny resolution (issue 6, "Faults"): the
session's tiny build (``conftest.tiny_build``) is the clean run, copied by the tests that start
from a complete run.

* interruption: ``snakemake -c2`` SIGKILLed (the whole process group) in the middle of the
  independent sweep; the rerun completes, does not redo the chunks that had finished, and writes
  the same bytes as an uninterrupted run;
* caching: after a complete run nothing is to be done; a change to a figure's workflow script
  reruns only that figure; a change to a model parameter reruns the sweep but not the fit (the
  fit rules read only the case's fit settings, as params). A change to the package code
  (``src/replicate/``, e.g. the figure module the script calls) reruns nothing: Snakemake tracks
  a rule's script, not the modules it imports. Not tested here (the copy runs the installed
  package); the README says to use ``--forcerun`` after editing the package;
* damaged intermediates: nothing is deleted while the workflow is parsed (not by ``-n``, not by
  ``--unlock``, and never a file no rule makes); a truncated or bit-flipped parquet, a truncated
  JSON, is refused by the job that reads it with an error naming the file and
  ``--forcerun <file>``, which rebuilds it and what depends on it, to the same bytes as a clean
  run (replicate.io readers; docs/validation.md).

Determinism across ``-c1``/``-c2`` and chunk counts, and failed (diverging) points flagged in the
table with the figures still built, are tested in tests/workflow/test_sweep_workflow.py; bad input in
tests/unit/test_config.py.
"""

from __future__ import annotations

import base64
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from conftest import (
    TINY_BUILD_CHUNKS as CHUNKS,
    TINY_BUILD_TARGETS as TARGETS,
    run_snakemake,
    tiny_workflow_copy as make_copy,
)

SWEEP, FIGURE, FIT, TABLE1 = TARGETS
CHUNK_DIR = "results/paper/sweep/A/independent"
CHUNK_FILES = [f"{CHUNK_DIR}/chunk_{k}.parquet" for k in range(CHUNKS)]
#: Compared byte for byte with the clean run.
COMPARED = (SWEEP, FIGURE, "results/paper/figures/bifurcation_A.pdf", *CHUNK_FILES, FIT, TABLE1)


def build(workdir: Path, *extra: str) -> subprocess.CompletedProcess:
    result = run_snakemake(workdir, *TARGETS, extra=("--cores", "2", *extra))
    assert result.returncode == 0, result.stdout
    return result


def planned_jobs(workdir: Path) -> dict[str, int]:
    """The job-stats table of a dry run: rule -> count ({} if nothing is to be done)."""
    cmd = [sys.executable, "-m", "snakemake", *TARGETS, "--cores", "1", "--dry-run"]
    result = subprocess.run(
        cmd, cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    assert result.returncode == 0, result.stdout
    if "Nothing to be done" in result.stdout:
        return {}
    table = result.stdout.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", table, re.M)}


def mtimes(workdir: Path, names) -> dict[str, int]:
    return {name: (workdir / name).stat().st_mtime_ns for name in names}


def marked_incomplete(workdir: Path, name: str) -> bool:
    """Whether Snakemake still marks ``name`` as being written (its .snakemake/incomplete)."""
    marker = base64.b64encode(name.encode()).decode()
    return (workdir / ".snakemake" / "incomplete" / marker).exists()


@pytest.fixture(scope="module")
def clean_run(tiny_build) -> Path:
    """The clean, uninterrupted run: the session's tiny build (conftest), read only."""
    return tiny_build


def assert_same_bytes(workdir: Path, reference: Path) -> None:
    for name in COMPARED:
        assert (workdir / name).read_bytes() == (reference / name).read_bytes(), name


def test_sigkill_mid_sweep_then_rerun_finishes_only_the_rest(clean_run, tmp_path):
    workdir = make_copy(tmp_path / "wf")
    cmd = [sys.executable, "-m", "snakemake", *TARGETS, "--cores", "2"]
    process = subprocess.Popen(
        cmd,
        cwd=workdir,
        env=dict(os.environ, MPLBACKEND="Agg"),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    finished: list[str] = []
    try:
        deadline = time.monotonic() + 300
        while not finished and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
            finished = [
                name
                for name in CHUNK_FILES
                if (workdir / name).exists() and not marked_incomplete(workdir, name)
            ]
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    assert finished, "no chunk finished before the run ended or the deadline"
    assert not (workdir / SWEEP).exists(), "killed too late: the gather had already run"
    assert len(finished) < CHUNKS
    before = mtimes(workdir, finished)

    # A SIGKILLed Snakemake leaves its lock behind: `--unlock` first, then the same command with
    # --rerun-incomplete (as the cluster profile sets it). Without it the rerun also passed in
    # trials (atomic writes leave no output of a killed job), but a kill between a job's rename
    # and Snakemake's bookkeeping would leave an output marked incomplete, which stops a rerun.
    unlock = run_snakemake(workdir, *TARGETS, extra=("--unlock",))
    assert unlock.returncode == 0, unlock.stdout
    rerun = build(workdir, "--rerun-incomplete")
    assert mtimes(workdir, finished) == before, "a chunk that had finished was rerun"
    assert_same_bytes(workdir, clean_run)
    assert planned_jobs(workdir) == {}, rerun.stdout


def test_complete_run_has_nothing_to_do_and_a_figure_script_change_reruns_only_the_figure(clean_run, tmp_path):
    workdir = tmp_path / "wf"
    shutil.copytree(clean_run, workdir, symlinks=True)
    assert planned_jobs(workdir) == {}
    # No figure style is a setting (the style lives in src/replicate/figures/_sweep_style.py,
    # which Snakemake does not track: an edit there reruns nothing, see the README); the
    # figure's script is tracked (rerun trigger `code`).
    script = workdir / "workflow" / "scripts" / "figure_bifurcation.py"
    script.write_text(script.read_text() + "# a style change\n")
    assert planned_jobs(workdir) == {"figure_bifurcation": 1}


def _change_e_a(workdir: Path) -> None:
    path = workdir / "data" / "cases" / "paper.yaml"
    case = yaml.safe_load(path.read_text())
    case["unstated"]["e_a"]["value"] = 1.25 * case["unstated"]["e_a"]["value"]
    path.write_text(yaml.safe_dump(case, sort_keys=False))


@pytest.fixture(scope="module")
def jobs_after_a_model_parameter_change(clean_run, tmp_path_factory) -> dict[str, int]:
    """The jobs a dry run plans in a copy of the clean run after a change of e_a (one dry run
    for the two tests below)."""
    workdir = tmp_path_factory.mktemp("e_a") / "wf"
    shutil.copytree(clean_run, workdir, symlinks=True)
    _change_e_a(workdir)
    return planned_jobs(workdir)


def test_model_parameter_change_reruns_the_sweep(jobs_after_a_model_parameter_change):
    jobs = jobs_after_a_model_parameter_change
    assert jobs.get("sweep_independent_chunk") == CHUNKS, jobs
    assert jobs.get("sweep_gather") == 1 and jobs.get("figure_bifurcation") == 1, jobs


def test_model_parameter_change_does_not_rerun_the_fit(jobs_after_a_model_parameter_change):
    assert "fit_setup" not in jobs_after_a_model_parameter_change


def _run(workdir: Path, *extra: str) -> subprocess.CompletedProcess:
    return run_snakemake(workdir, *TARGETS, extra=("--cores", "2", *extra))


def _refused_naming(result: subprocess.CompletedProcess, name: str) -> None:
    assert result.returncode != 0, result.stdout
    assert f"{name}: not a whole" in result.stdout, result.stdout
    assert f"--forcerun {name}" in result.stdout, result.stdout


def test_parsing_deletes_nothing(clean_run, tmp_path):
    """Not a dry run, not --unlock, not a run: a damaged output stays (for its reader to refuse),
    and a file no rule makes (a Git LFS pointer in results/archive/) is never touched."""
    workdir = tmp_path / "wf"
    shutil.copytree(clean_run, workdir, symlinks=True)
    pointer = workdir / "results" / "archive" / "a.parquet"
    pointer.parent.mkdir(parents=True)
    text = "version https://git-lfs.github.com/spec/v1\noid sha256:0\nsize 12\n"
    pointer.write_text(text)
    chunk = workdir / CHUNK_FILES[0]
    stat = chunk.stat()
    chunk.write_bytes(chunk.read_bytes()[:100])
    os.utime(chunk, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    for extra in (("--dry-run",), ("--unlock",), ()):
        result = _run(workdir, *extra)
        assert result.returncode == 0, result.stdout
        assert pointer.read_text() == text, extra
        assert chunk.stat().st_size == 100, extra


def _inside_a_data_page(path) -> int:
    """A byte offset inside the compressed body of a data page (covered by its checksum): near
    the end of the largest column chunk of the first row group, past its page headers. A fixed
    fraction of the file can land in a page header, which no checksum covers."""
    import pyarrow.parquet as pq

    group = pq.ParquetFile(path).metadata.row_group(0)
    chunk = max((group.column(i) for i in range(group.num_columns)),
                key=lambda c: c.total_compressed_size)
    start = chunk.dictionary_page_offset if chunk.has_dictionary_page else chunk.data_page_offset
    return int(start + chunk.total_compressed_size - 16)


@pytest.mark.parametrize(
    "name, damage, keep_mtime",
    [
        # a chunk cut short like a real truncation (new mtime): the gather reruns and refuses it
        (CHUNK_FILES[1], "truncate", False),
        # the gathered table with one byte flipped inside a data page (its footer intact) and its
        # old mtime, which Snakemake's own checks do not see: refused when a figure reruns
        (SWEEP, "flip", True),
        # a truncated JSON intermediate: table1 reruns and refuses it
        (FIT, "truncate", False),
    ],
    ids=["chunk-truncated", "gathered-table-bit-flip", "fit-setup-json-truncated"],
)
def test_damaged_intermediate_is_refused_by_its_reader_and_rebuilt_by_forcerun(
    clean_run, tmp_path, name, damage, keep_mtime
):
    workdir = tmp_path / "wf"
    shutil.copytree(clean_run, workdir, symlinks=True)
    damaged = workdir / name
    stat = damaged.stat()
    data = bytearray(damaged.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    else:
        data[_inside_a_data_page(damaged)] ^= 0xFF
    damaged.write_bytes(bytes(data))
    if keep_mtime:
        os.utime(damaged, ns=(stat.st_atime_ns, stat.st_mtime_ns))
        # nothing is to be done until a consumer reruns: a figure-code change makes one
        script = workdir / "workflow" / "scripts" / "figure_bifurcation.py"
        script.write_text(script.read_text() + "# a style change\n")
    _refused_naming(_run(workdir), name)
    assert damaged.read_bytes() == bytes(data), "the damaged file was changed or deleted"
    # the recipe the message gives
    rebuilt = _run(workdir, "--forcerun", name)
    assert rebuilt.returncode == 0, rebuilt.stdout
    assert damaged.stat().st_mtime_ns > stat.st_mtime_ns
    others = [chunk for chunk in CHUNK_FILES if chunk != name]
    assert mtimes(workdir, others) == mtimes(clean_run, others), "an intact chunk was rebuilt"
    assert_same_bytes(workdir, clean_run)
    assert planned_jobs(workdir) == {}


def test_second_run_is_refused_while_the_first_is_alive_even_after_unlock(clean_run, tmp_path):
    """The README's resume recipe tried on a run that is in fact still going: `--unlock` removes
    its lock, but the rerun refuses to start, naming the live run's process, and deletes nothing;
    the first run then finishes with the clean run's bytes."""
    workdir = make_copy(tmp_path / "wf")
    cmd = [sys.executable, "-m", "snakemake", *TARGETS, "--cores", "1"]
    first = subprocess.Popen(
        cmd,
        cwd=workdir,
        env=dict(os.environ, MPLBACKEND="Agg"),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        record = workdir / ".snakemake" / "replicate_run.json"
        deadline = time.monotonic() + 300
        while not record.exists() and first.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert record.exists() and first.poll() is None, "the first run ended before the test"
        unlock = run_snakemake(workdir, *TARGETS, extra=("--unlock",))
        assert unlock.returncode == 0, unlock.stdout
        second = run_snakemake(workdir, *TARGETS, extra=("--cores", "2", "--rerun-incomplete"))
        # The refusal, naming the first run's process, shows that it was alive when the second
        # checked; it may well have finished since (asserting that it is still running here
        # failed on a loaded machine, where the two Snakemake start-ups took longer than it).
        ended = "" if first.poll() is None else "(the first run has ended since) "
        assert second.returncode != 0, ended + second.stdout
        assert "another run of this directory is still alive" in second.stdout, \
            ended + second.stdout
        assert f"process {first.pid} " in second.stdout, second.stdout
        assert "Nothing was run" in second.stdout
        assert first.wait(timeout=600) == 0
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
            first.wait()
    assert not record.exists(), "the first run did not remove its record"
    assert_same_bytes(workdir, clean_run)
    assert planned_jobs(workdir) == {}
