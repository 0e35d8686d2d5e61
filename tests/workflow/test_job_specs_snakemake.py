"""Through Snakemake, the rerun key and what a job computes are the same thing: a case setting only
one rule reads reruns only that rule, and its output changes (tests/unit/test_job_specs.py gives
scripts params that disagree with the case file)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

from conftest import run_snakemake
from replicate.io import read_json

# --------------------------------------------------------------------------------------------
# through Snakemake: the rerun key and what the job computes are the same thing

FIT_JOB = "results/paper/fit/fit_setup.json"
CHUNK_JOB = "results/paper/sweep/A/independent/chunk_0.parquet"


def _params_changed(workdir: Path, *targets: str) -> list[str]:
    """The outputs among ``targets``' jobs whose recorded params differ from the current ones
    (``snakemake --summary`` status; `--list-changes params` of Snakemake 9.27 lists every file)."""
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", *targets, "--summary", "--cores", "1"],
        cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=600,
    )
    assert result.returncode == 0, result.stderr
    rows = [line.split("\t") for line in result.stdout.splitlines()[1:] if "\t" in line]
    return sorted(row[0] for row in rows if row[4] == "params changed")


def test_a_setting_only_one_rule_uses_reruns_only_that_rule(tiny_build_copy, write_yaml):
    """From a copy of the session's tiny build, which holds both jobs' outputs."""
    workflow_copy = tiny_build_copy
    before = read_json(workflow_copy / FIT_JOB)
    chunk_bytes = (workflow_copy / CHUNK_JOB).read_bytes()
    assert _params_changed(workflow_copy, FIT_JOB, CHUNK_JOB) == []

    # `fit.spacings` is read by the fit_setup job only
    case_path = workflow_copy / "data" / "cases" / "paper.yaml"
    case = yaml.safe_load(case_path.read_text())
    case["fit"]["spacings"] = [0.002, 0.05]
    write_yaml(case_path, case)
    assert _params_changed(workflow_copy, FIT_JOB, CHUNK_JOB) == [FIT_JOB]
    rerun = run_snakemake(workflow_copy, FIT_JOB, CHUNK_JOB)
    assert rerun.returncode == 0, rerun.stdout
    after = read_json(workflow_copy / FIT_JOB)
    assert before["search_space"]["spacings"] != after["search_space"]["spacings"] == [0.002, 0.05]
    assert (workflow_copy / CHUNK_JOB).read_bytes() == chunk_bytes  # not rerun

    # control: a model parameter is read by the sweep, not by the fit
    case["unstated"]["e_a"]["value"] = 0.05
    write_yaml(case_path, case)
    assert _params_changed(workflow_copy, FIT_JOB, CHUNK_JOB) == [CHUNK_JOB]
    assert _params_changed(workflow_copy, FIT_JOB) == []
