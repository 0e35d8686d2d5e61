"""Reuse of identical systems (workflow/rules/common.smk): a system of a study case whose sweep,
continuation and basin jobs would compute what the same system of an earlier case computes takes
that case's outputs. Dry runs of a copy of the workflow: the decomposition case's A and B take the
paper case's, its C, D, E compute their own, a changed parameter or `reuse_identical_systems:
false` turns the reuse off; then a real run at a tiny resolution: the taken outputs equal, value
for value, what the decomposition case computes itself with the reuse off."""

from __future__ import annotations

import re
import shutil

import pandas as pd
import yaml

from conftest import TINY_STUDY_TAKEN, run_snakemake
from replicate.io import read_csv, read_json, read_parquet


def _jobs(stdout: str) -> dict[str, tuple[str, str]]:
    """``{output file: (rule, inputs)}`` of every job of a dry run."""
    jobs = {}
    for block in re.split(r"\n(?=rule |localrule |checkpoint )", stdout):
        head = re.match(r"(?:local)?(?:rule|checkpoint) (\w+):", block)
        outputs = re.search(r"^\s*output: (.*)$", block, re.M)
        if head and outputs:
            inputs = re.search(r"^\s*input: (.*)$", block, re.M)
            for path in outputs.group(1).split(", "):
                jobs[path.removesuffix(" (update)")] = (head.group(1),
                                                         inputs.group(1) if inputs else "")
    return jobs


def _planned(workdir, *config):
    from test_robustness_workflow import dry_run

    result = dry_run(workdir, "all", config=("resolution=ci", *config))
    assert result.returncode == 0, result.stdout
    return _jobs(result.stdout)


def test_the_decomposition_takes_the_paper_cases_a_and_b(ci_plan, workflow_copy):
    _, result = ci_plan  # the unmodified copy's plan
    assert result.returncode == 0, result.stdout
    jobs = _jobs(result.stdout)
    for system in "AB":
        rule, inputs = jobs[f"results/decomposition/sweep/sweep_{system}.parquet"]
        assert (rule, inputs) == ("sweep_gather", f"results/paper/sweep/sweep_{system}.parquet")
        rule, inputs = jobs[f"results/decomposition/continuation/branches_{system}.parquet"]
        assert rule == "continuation"
        assert inputs.split(", ")[0] == f"results/paper/continuation/branches_{system}.parquet"
        # the paper case's five tables, nothing of its own
        assert all(p.startswith("results/paper/") for p in inputs.split(", "))
        assert len(inputs.split(", ")) == 5
        rule, inputs = jobs[f"results/decomposition/continuation/basins_{system}.parquet"]
        assert rule == "basins" and inputs.startswith("results/paper/continuation/basins_")
        assert f"results/decomposition/sweep/{system}/continuation_up.parquet" not in jobs
    for system in "CDE":  # systems of its own
        assert f"results/decomposition/sweep/{system}/continuation_up.parquet" in jobs
        _, inputs = jobs[f"results/decomposition/continuation/branches_{system}.parquet"]
        assert inputs.startswith(f"results/decomposition/sweep/sweep_{system}.parquet")
    # the paper case's own jobs compute, as before
    assert "results/paper/sweep/A/continuation_up.parquet" in jobs

    # off: every case computes its own
    jobs = _planned(workflow_copy, "reuse_identical_systems=False")
    for system in "AB":
        assert f"results/decomposition/sweep/{system}/continuation_up.parquet" in jobs
        _, inputs = jobs[f"results/decomposition/sweep/sweep_{system}.parquet"]
        assert "results/paper/" not in inputs


def test_a_parameter_that_differs_ends_the_reuse(workflow_copy, write_yaml):
    # the helix angle does not enter the mesh dynamics, but it enters what the sweep jobs compute
    path = workflow_copy / "data" / "cases" / "decomposition.yaml"
    case = yaml.safe_load(path.read_text())
    case["unstated"] = {"beta_deg": {"value": 20.0, "reason": "a test of the reuse"}}
    write_yaml(path, case)
    jobs = _planned(workflow_copy)
    for system in "AB":
        assert f"results/decomposition/sweep/{system}/continuation_up.parquet" in jobs
        _, inputs = jobs[f"results/decomposition/sweep/sweep_{system}.parquet"]
        assert "results/paper/" not in inputs


def test_the_taken_outputs_equal_the_decomposition_cases_own(tiny_study_copy):
    # the tiny study took them (conftest.TINY_STUDY_TAKEN), built with the reuse on
    workflow_copy = tiny_study_copy
    # computed by the paper case, not by the decomposition case
    assert (workflow_copy / "results/paper/sweep/A/continuation_up.parquet").is_file()
    assert not (workflow_copy / "results/decomposition/sweep/A").exists()
    log = (workflow_copy / "logs/decomposition/sweep/sweep_A.log").read_text()
    assert "taken from results/paper/sweep/sweep_A.parquet" in log
    shutil.move(workflow_copy / "results/decomposition", workflow_copy / "taken")

    own = run_snakemake(workflow_copy, *TINY_STUDY_TAKEN,
                        config={"reuse_identical_systems": "False"}, extra=("--cores", "2"))
    assert own.returncode == 0, own.stdout
    assert (workflow_copy / "results/decomposition/sweep/A/continuation_up.parquet").is_file()
    for target in TINY_STUDY_TAKEN:
        mine = workflow_copy / target
        other = workflow_copy / "taken" / target.removeprefix("results/decomposition/")
        if target.endswith(".parquet"):
            pd.testing.assert_frame_equal(read_parquet(other), read_parquet(mine))
        elif target.endswith(".json"):
            assert read_json(other) == read_json(mine)
        else:
            assert other.read_bytes() == mine.read_bytes(), target
        if target.endswith((".parquet", ".csv")):
            frame = read_parquet(mine) if target.endswith(".parquet") else read_csv(mine)
            if "case" in frame.columns:
                assert set(frame["case"]) <= {"decomposition"}
            if "basins" in target or "sweep/" in target:
                assert len(frame) > 0, target  # a comparison of empty tables could not fail
