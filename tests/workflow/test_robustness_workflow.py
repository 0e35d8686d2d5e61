"""The robustness study runs its variants through the functions of the per-step rules, in one job
per variant: one derived case per variant under results/<case>/robustness/<variant>/, at the
robustness resolution, System A shared by the polynomial-order variants, and bad settings rejected
before anything runs (dry runs of a copy of the workflow); then a real run at a tiny resolution:
each variant's job writes every file the per-step rules would, the reference variant equals the
case built by those rules, and a changed input reruns only the variants that read it."""

from __future__ import annotations

import re

from conftest import run_snakemake


def dry_run(workdir, *targets, config=()):
    """The dry run of ``targets``, every job listed (``config``: ``key=value`` strings)."""
    return run_snakemake(workdir, *targets, dry_run=True, quiet=False, timeout=600,
                         config=dict(item.split("=", 1) for item in config))


def planned_outputs(stdout: str) -> set[str]:
    # an output flagged update() is listed as "<path> (update)"
    return {
        p.strip().removesuffix(" (update)")
        for line in re.findall(r"^\s*output: (.*)$", stdout, re.M)
        for p in line.split(",")
    }


def test_variants_are_derived_cases_in_one_job_each(ci_plan):
    workflow_copy, result = ci_plan  # the unmodified copy's plan
    assert result.returncode == 0, result.stdout
    out = planned_outputs(result.stdout)
    # ci resolution: the first value of each parameter and the first order (case file `robustness:`)
    from replicate.physics.case_loading import load_case
    from replicate.results.robustness import variants as robustness_variants

    grid = robustness_variants(load_case(workflow_copy / "data" / "cases" / "paper.yaml"), "first")
    variants = [v.name for v in grid]
    assert len(variants) >= 3 and variants[0] == "reference"
    order_variant = next(v.name for v in grid if v.order is not None)
    parameter_variant = next(v.name for v in grid if v.unstated)
    for v in variants:
        base = f"results/paper/robustness/{v}"
        assert f"results/paper/robustness/variants/{v}.yaml" in out
        assert f"{base}/sweep/sweep_B.parquet" in out
        assert f"{base}/claims_report.json" in out
        # every intermediate of the per-step rules is still a file (the variant's job writes it)
        assert f"{base}/sweep/B/continuation_up.parquet" in out
        # robustness settings of the ci resolution: one chunk
        assert f"{base}/sweep/B/independent/chunk_0.parquet" in out
        assert f"{base}/sweep/B/independent/chunk_1.parquet" not in out
    # System A does not depend on System B's polynomial: the order variant reuses the reference's
    assert f"results/paper/robustness/{order_variant}/sweep/sweep_A.parquet" not in out
    assert f"results/paper/robustness/{parameter_variant}/sweep/sweep_A.parquet" in out
    # the variants share the case's fit: no fit job for a variant
    assert not any(re.match(r"results/paper/robustness/.*/fit/", p) for p in out)
    for target in ("tables/claims_robustness.csv", "figures/claims_robustness.png"):
        assert f"results/paper/{target}" in out
    # one job per variant; the per-step rules run the case alone
    jobs = planned_jobs(result.stdout)
    variant_rules = ("robustness_variant", "robustness_variant_system_b")
    variant_jobs = sorted(case for rule, case in jobs if rule in variant_rules)
    assert variant_jobs == sorted(f"paper/robustness/{v}" for v in variants)
    assert [case for rule, case in jobs if rule == "robustness_variant_system_b"] == [
        f"paper/robustness/{order_variant}"]
    per_step = ("sweep_independent_chunk", "sweep_continuation", "sweep_gather", "continuation",
                "comparison_summary", "claims_report")
    # (the study cases: the paper's and the decomposition, which has no robustness study)
    assert {case for rule, case in jobs if rule in per_step} == {"paper", "decomposition"}
    assert not any(p.startswith("results/decomposition/robustness") for p in out)


def test_robustness_can_be_switched_off_and_bad_overrides_are_rejected(workflow_copy, workflow_config_data, write_yaml):
    config = workflow_config_data
    config["resolutions"]["ci"]["robustness"]["enabled"] = False
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    result = dry_run(workflow_copy, "all", config=["resolution=ci"])
    assert result.returncode == 0, result.stdout
    assert not any("robustness" in p for p in planned_outputs(result.stdout))

    config["resolutions"]["ci"]["robustness"] = {"sweep": {"pointz": 10}}
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    result = dry_run(workflow_copy, "all", config=["resolution=ci"])
    assert result.returncode != 0
    assert "resolutions.ci.robustness.sweep" in result.stdout and "pointz" in result.stdout


# --------------------------------------------------------------------------------------------
# one job per variant, through Snakemake at a tiny resolution

REFERENCE = "results/paper/robustness/reference"
ORDER = "results/paper/robustness/order=3"
PHI = "results/paper/robustness/phi=1.5708"


def sweep_outputs(base: str, system: str) -> list[str]:
    """What the per-step rules write for one system of a case (sweep.smk, continuation.smk)."""
    return [
        f"{base}/sweep/{system}/independent/chunk_0.parquet",
        f"{base}/sweep/{system}/independent/chunk_1.parquet",
        f"{base}/sweep/{system}/continuation_up.parquet",
        f"{base}/sweep/{system}/continuation_down.parquet",
        f"{base}/sweep/sweep_{system}.parquet",
        f"{base}/continuation/branches_{system}.parquet",
        f"{base}/tables/bifurcation_points_{system}.csv",
        f"{base}/continuation/membership_{system}.csv",
        f"{base}/continuation/validation_{system}.json",
        f"{base}/continuation/sweep_jumps_{system}.csv",
    ]


def planned_jobs(stdout: str) -> list[tuple[str, str]]:
    """``(rule, case wildcard)`` of every job of a dry run."""
    jobs = []
    for block in re.split(r"\n(?=rule |localrule |checkpoint )", stdout):
        head = re.match(r"(?:local)?(?:rule|checkpoint) (\w+):", block)
        if head:
            case = re.search(r"^\s*wildcards: .*?case=([^,\n]+)", block, re.M)
            jobs.append((head.group(1), case.group(1) if case else ""))
    return jobs


def test_a_variant_is_one_job_writing_what_the_per_step_rules_write(tiny_study):
    workdir, _ = tiny_study
    for base, systems in ((REFERENCE, "AB"), (PHI, "AB"), (ORDER, "B")):
        expected = [p for s in systems for p in sweep_outputs(base, s)] + [
            f"{base}/tables/comparison_summary.csv", f"{base}/claims_report.json"]
        missing = [p for p in expected if not (workdir / p).is_file()]
        assert not missing, missing
        # each step logged to its own file, as its rule would
        logs = workdir / base.replace("results/", "logs/", 1)
        chunk_log = logs / "sweep/B/independent/chunk_1.log"
        assert "points/s" in chunk_log.read_text()
    # the order variant shares the reference's System A: it sweeps none of its own
    assert not (workdir / ORDER / "sweep" / "A").exists()
    assert not (workdir / ORDER / "sweep" / "sweep_A.parquet").exists()
    rules = workdir / "benchmarks/results/rules/paper/robustness"
    benchmarks = sorted(p.parent.name for p in rules.glob("*/robustness_variant.tsv"))
    assert benchmarks == ["order=3", "phi=1.5708", "reference"]


def test_the_reference_variant_equals_the_case_through_the_per_step_rules(tiny_study):
    """At equal settings the reference variant is the case itself: its one job and the case's
    per-step jobs give the same tables (pandas equality, the rows' `case` column aside), the same
    summary and the same verdicts (bytes)."""
    import pandas as pd

    from replicate.io import read_json

    workdir, _ = tiny_study
    compared = 0
    for system in "AB":
        for case_file, variant_file in zip(sweep_outputs("results/paper", system),
                                           sweep_outputs(REFERENCE, system)):
            if case_file.endswith(".json"):
                assert read_json(workdir / variant_file) == read_json(workdir / case_file)
                continue
            read = pd.read_parquet if case_file.endswith(".parquet") else pd.read_csv
            variant, case = read(workdir / variant_file), read(workdir / case_file)
            if "case" in case.columns:  # the rows name their case
                assert set(case.pop("case")) == {"paper"}
                assert set(variant.pop("case")) == {"reference"}
            pd.testing.assert_frame_equal(variant, case, obj=variant_file)
            compared += len(case)
    assert compared > 0
    for name in ("tables/comparison_summary.csv", "claims_report.json"):
        case_bytes = (workdir / "results/paper" / name).read_bytes()
        assert (workdir / REFERENCE / name).read_bytes() == case_bytes


def test_a_changed_input_reruns_only_the_variants_that_read_it(tiny_study_copy):
    """The reference's System A is an input of the order variant only: rewritten (other bytes,
    the same table), it reruns that variant's job alone, which writes the same bytes again. A
    variant's missing intermediate, asked for, reruns that variant alone; its case file, touched,
    reruns nothing (ancient). (Touching the table would rerun nothing either: Snakemake compares
    the checksum it recorded for the input.)"""
    import os
    import time

    import pyarrow.parquet as pq

    from conftest import TINY_STUDY_CASE_FILES, TINY_STUDY_VARIANT_REPORTS, run_snakemake

    workdir = tiny_study_copy
    targets = (*TINY_STUDY_CASE_FILES, *TINY_STUDY_VARIANT_REPORTS)

    def planned(*also):
        result = dry_run(workdir, *targets, *also)
        assert result.returncode == 0, result.stdout
        return sorted(planned_jobs(result.stdout))

    assert planned() == []
    (workdir / "results/paper/robustness/variants/phi=1.5708.yaml").touch()
    assert planned() == []

    order_files = sorted((workdir / ORDER).rglob("*.*"))
    before = {p: p.read_bytes() for p in order_files}
    time.sleep(0.01)
    shared = workdir / f"{REFERENCE}/sweep/sweep_A.parquet"
    table = pq.read_table(shared)
    pq.write_table(table, shared, compression="gzip")
    assert pq.read_table(shared).equals(table)
    others = {p: p.stat().st_mtime_ns for d in (REFERENCE, PHI) for p in (workdir / d).rglob("*.*")}
    assert planned() == [("robustness_variant_system_b", "paper/robustness/order=3")]
    result = run_snakemake(workdir, *targets)
    assert result.returncode == 0, result.stdout
    assert {p: p.read_bytes() for p in order_files} == before
    assert {p: p.stat().st_mtime_ns for p in others} == others

    # a missing intermediate that is asked for (Snakemake checks only the outputs it needs)
    os.remove(workdir / PHI / "sweep/B/continuation_up.parquet")
    assert planned(f"{PHI}/sweep/B/continuation_up.parquet") == [
        ("robustness_variant", "paper/robustness/phi=1.5708")]
