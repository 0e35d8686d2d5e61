"""The claims through Snakemake: a bad claims file stops the workflow before any job, and a failed
claims_report job keeps the previous report."""

import pandas as pd

from conftest import PAPER_RUN_DATA
from helpers import claims_with, first_comparison


def test_snakemake_rejects_bad_claims_before_any_job_and_keeps_the_old_report(
    workflow_copy, snakemake
):
    """Before: claims.yaml was read only by the claims_report job, after every sweep, and that
    job removed the previous report first. Now the run stops while the workflow is parsed."""
    report = workflow_copy / "results" / "paper" / "claims_report.md"
    report.parent.mkdir(parents=True)
    report.write_text("the previous good report\n")

    def change(claims):
        raw, pred = first_comparison(claims)
        del pred["right"]
        return raw["id"]

    path, claim_id = claims_with(workflow_copy / "data" / "published", change)
    for dry_run in (True, False):
        result = snakemake(workflow_copy, "results/paper/claims_report.md", dry_run=dry_run,
                           config={"resolution": "ci"})
        assert result.returncode != 0, result.stdout
        assert f"claim `{claim_id}`" in result.stdout and "missing key(s) `right`" in result.stdout
        assert "Nothing was run" in result.stdout
        assert "Traceback" not in result.stdout
    assert report.read_text() == "the previous good report\n"
    assert not (workflow_copy / "logs").exists()


def test_failed_claims_report_job_keeps_the_previous_report(workflow_copy, snakemake):
    """The claims_report job replaces its report only with a whole new one: when it fails (here
    its summary table is damaged), Snakemake restores the previous report (outputs flagged
    update() in workflow/rules/claims.smk); before, it removed the report when the job started."""
    import os

    from replicate import io
    from replicate.results.summary import SummarySettings, summarize, wide_table

    points = pd.read_parquet(PAPER_RUN_DATA / "paper_sweep_slim.parquet")
    summary = workflow_copy / "results" / "paper" / "tables" / "comparison_summary.csv"
    io.write_csv(summary, wide_table(summarize(points, SummarySettings.from_mapping({}, b=1.0)).table))
    target = "results/paper/claims_report.md"
    only = ("--allowed-rules", "claims_report")
    built = snakemake(workflow_copy, target, extra=only, config={"resolution": "ci"})
    assert built.returncode == 0, built.stdout
    reports = [workflow_copy / target, workflow_copy / "results" / "paper" / "claims_report.json"]
    before = [p.read_bytes() for p in reports]

    stat = summary.stat()
    data = summary.read_bytes()
    summary.write_bytes(data[: len(data) // 2])
    os.utime(summary, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    failed = snakemake(workflow_copy, target, extra=(*only, "--forcerun", "claims_report"),
                       config={"resolution": "ci"})
    assert failed.returncode != 0, failed.stdout
    assert f"{summary.relative_to(workflow_copy)}: not a whole CSV file" in failed.stdout
    assert "Restored previous version" in failed.stdout
    assert [p.read_bytes() for p in reports] == before
