"""Bad settings stop Snakemake while the workflow is parsed, before any job, with the message of
tests/unit/test_config.py; the deprecated `profile` key still selects a resolution."""

from __future__ import annotations

import subprocess
import sys

from helpers import assert_names_everything, set_key

# ---------------------------------------------------------------------------------------------
# Through Snakemake: the workflow stops at parse time, before any job, with the same message.


def assert_stopped_before_any_job(result, workflow_dir, *parts: str) -> None:
    output = result.stdout
    assert result.returncode != 0, output
    assert_names_everything(output, *parts)
    assert "Nothing was run" in output or "YAML syntax error" in output, output
    produced = [p for p in (workflow_dir / "results").rglob("*") if p.is_file()]
    assert produced == [], produced
    assert not (workflow_dir / "logs").exists()
    assert "Traceback (most recent call last)" not in output, output


def test_snakemake_rejects_bad_case_file(workflow_copy, paper_case_data, write_yaml, snakemake):
    set_key(paper_case_data, "unstated.beta_deg.value", 95)
    set_key(paper_case_data, "published_overrides.xi33", -0.05)
    case_file = write_yaml(workflow_copy / "data" / "cases" / "paper.yaml", paper_case_data)
    # A real run, not a dry run: nothing may be built.
    result = snakemake(workflow_copy, "all")
    assert_stopped_before_any_job(
        result,
        workflow_copy,
        str(case_file),
        "key `unstated.beta_deg.value` has bad value 95: must be < 90",
        "key `published_overrides.xi33` has bad value -0.05: must be >= 0",
    )


def test_snakemake_rejects_bad_resolution_on_command_line(workflow_copy, snakemake):
    result = snakemake(workflow_copy, "all", config={"resolution": "fast"})
    assert_stopped_before_any_job(
        result,
        workflow_copy,
        "--config resolution=fast",
        "key `resolution` has bad value 'fast': must be one of 'paper', 'ci'",
    )


def test_snakemake_reads_the_deprecated_profile_key_with_a_message(workflow_copy, snakemake):
    """`--config profile=ci` (the old name) still selects the ci resolution, for one release."""
    # a dry run that lists its jobs (the fixture's runs are quiet about them)
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", "results/paper/sweep/sweep_A.parquet", "--cores", "1",
         "--dry-run", "--config", "profile=ci"],
        cwd=workflow_copy, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    assert result.returncode == 0, result.stdout
    assert_names_everything(
        result.stdout,
        "--config profile=ci: key `profile` is deprecated",
        "call it `resolution` (on the command line: --config resolution=ci)",
        "chunk_1.parquet",  # ci: 2 chunks; paper: 8
    )
    assert "chunk_2.parquet" not in result.stdout


def test_snakemake_rejects_case_without_file(workflow_copy, snakemake):
    result = snakemake(workflow_copy, dry_run=True, config={"cases": "[paper,ghost]"})
    assert_stopped_before_any_job(
        result,
        workflow_copy,
        "--config cases=",
        "key `cases` has bad value 'ghost'",
        str(workflow_copy / "data" / "cases" / "ghost.yaml"),
        "available cases are decomposition, paper",
    )


def test_snakemake_rejects_bad_case_among_good_ones(workflow_copy, paper_case_data, write_yaml,
                                                    snakemake):
    set_key(paper_case_data, "backlash.system_b.coefficients", "measured")
    bad = write_yaml(workflow_copy / "data" / "cases" / "variant.yaml", paper_case_data)
    result = snakemake(workflow_copy, "all", config={"cases": "[paper,variant]"})
    assert_stopped_before_any_job(
        result,
        workflow_copy,
        str(bad),
        "key `backlash.system_b.coefficients` has bad value 'measured'",
        "must be one of 'published', 'fitted'",
    )


def test_snakemake_rejects_broken_workflow_config(workflow_copy, snakemake):
    config_file = workflow_copy / "workflow" / "config.yaml"
    config_file.write_text("cases: [paper\nresolution: ci\n")
    result = snakemake(workflow_copy, dry_run=True)
    assert_stopped_before_any_job(
        result, workflow_copy, str(config_file), "YAML syntax error", "line 2", "valid YAML"
    )


def test_snakemake_accepts_the_unmodified_copy(ci_plan):
    """Control for the rejections above: a copy, unmodified, plans its jobs (the session's plan
    of `all` at the ci resolution)."""
    _, result = ci_plan
    assert result.returncode == 0, result.stdout
    assert "Job stats:" in result.stdout, result.stdout


def test_snakemake_rejects_a_case_lacking_a_system_its_claims_name(workflow_copy, paper_case_data,
                                                                   write_yaml, snakemake):
    """The claims compare systems A and B: a case that judges them (`studies.claims`, on by
    default) but names its polynomial P stops before any job, naming the claims, the system
    and the way out."""
    paper_case_data.pop("backlash")
    paper_case_data["studies"] = {"robustness": False, "maps": False}
    paper_case_data["systems"] = [
        {"name": "A", "label": "dead zone", "backlash": {"kind": "piecewise_linear"}},
        {"name": "P", "label": "polynomial", "backlash": {"kind": "polynomial"}},
    ]
    bad = write_yaml(workflow_copy / "data" / "cases" / "renamed.yaml", paper_case_data)
    result = snakemake(workflow_copy, "all", config={"cases": "[renamed]"})
    assert_stopped_before_any_job(
        result,
        workflow_copy,
        str(bad),
        "claim 'B_fewer_jumps' names system(s) B, which case 'renamed' lacks (its systems: A, P)",
        "set `studies.claims: false`",
    )


def test_the_paper_target_plans_the_paper_case_alone(workflow_copy):
    """``snakemake paper``: the paper case's tables, figures, sweeps, continuation, basins,
    claims and diagnostics, and no job of the robustness study, the maps, their curves or the
    decomposition case."""
    from test_robustness_workflow import dry_run, planned_outputs

    result = dry_run(workflow_copy, "paper", config=["resolution=ci"])
    assert result.returncode == 0, result.stdout
    out = planned_outputs(result.stdout)
    for target in ("claims_report.json", "tables/table1_fit_coefficients.csv",
                   "continuation/branches_A.parquet",
                   "continuation/basins_B.parquet", "figures/bifurcation_A.png",
                   "figures/comparison_AB.pdf"):
        assert f"results/paper/{target}" in out, target
    assert all(p.startswith("results/paper/") for p in out), sorted(out)[:5]
    assert not any(part in p for p in out for part in ("/robustness/", "/maps/", "/curves/"))
