"""The robustness study runs its variants through the ordinary sweep rules (dry runs of a copy of
the workflow): one derived case per variant under results/<case>/robustness/<variant>/, at the
robustness resolution, System A shared by the polynomial-order variants, and bad settings
rejected before anything runs."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest


def dry_run(workdir, *targets, config=()):
    cmd = [sys.executable, "-m", "snakemake", *targets, "--cores", "1", "--dry-run"]
    if config:
        cmd += ["--config", *config]
    return subprocess.run(
        cmd, cwd=workdir, env=dict(os.environ, MPLBACKEND="Agg"), stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600,
    )


def planned_outputs(stdout: str) -> set[str]:
    # an output flagged update() is listed as "<path> (update)"
    return {
        p.strip().removesuffix(" (update)")
        for line in re.findall(r"^\s*output: (.*)$", stdout, re.M)
        for p in line.split(",")
    }


@pytest.mark.workflow
def test_variants_are_derived_cases_through_the_sweep_rules(workflow_copy):
    result = dry_run(workflow_copy, "all", config=["resolution=ci"])
    assert result.returncode == 0, result.stdout
    out = planned_outputs(result.stdout)
    # ci resolution: the first value of each parameter and the first order (case file `robustness:`)
    from replicate.config import load_case
    from replicate.robustness import variants as robustness_variants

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
        # the variant's continuation sweeps come from the same rule as the case's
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


@pytest.mark.workflow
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
