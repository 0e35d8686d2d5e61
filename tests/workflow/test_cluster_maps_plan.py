"""The full maps as the SLURM profile submits them (issue 11, docs/cluster.md), checked without
SLURM by a dry run: the profile and workflow/maps_full.yaml parse together, the plan has one
cluster job per row of the issue's full grid (the paper case), and every other job of `maps`
runs on the submitting host (a SLURM job costs tens of seconds of status checks however short it is).
tests/cluster/run_slurm.sh runs the maps on a real SLURM cluster."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]

#: The issue's full grid, counted by hand: e_a = 0.10, 0.12, ..., 0.60 (the case's 0.28 is on
#: it) and phi = k pi/8 for k = 0, ..., 15 (2 pi is phi = 0 again).
FULL_E_A_ROWS = {f"e_a={k / 100:g}" for k in range(10, 61, 2)}
FULL_PHI_ROWS = 16


def _localrules() -> set[str]:
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    with SnakemakeApi(OutputSettings()) as api:
        workflow = api.workflow(
            resource_settings=ResourceSettings(),
            config_settings=ConfigSettings(config={"resolution": "ci"}),
            snakefile=REPO / "Snakefile",
            workdir=REPO,
        )._workflow
        # the `localrules:` of the Snakefile (Workflow.is_local says True for every rule when
        # the executor is local, as it is here)
        return set(workflow._localrules)


def _planned_jobs(stdout: str) -> list[tuple[str, str, dict[str, str]]]:
    """(rule, output line, resources) of each job a dry run prints."""
    jobs = []
    for block in re.split(r"^(?=(?:local)?rule \S+:$)", stdout, flags=re.M):
        head = re.match(r"(?:local)?rule (\S+):$", block, re.M)
        if not head:
            continue
        output = re.search(r"^\s*output: (.*)$", block, re.M)
        resources = re.search(r"^\s*resources: (.*)$", block, re.M)
        jobs.append((
            head.group(1),
            output.group(1) if output else "",
            dict(kv.split("=", 1) for kv in resources.group(1).split(", ")) if resources else {},
        ))
    return jobs


def test_full_maps_through_the_slurm_profile_are_one_cluster_job_per_row(workflow_copy):
    shutil.copytree(REPO / "profiles", workflow_copy / "profiles")
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", "maps", "--dry-run", "--profile", "profiles/slurm",
         "--configfile", "workflow/maps_full.yaml"],
        cwd=workflow_copy, env=dict(os.environ, MPLBACKEND="Agg"), stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600,
    )
    assert result.returncode == 0, result.stdout
    jobs = _planned_jobs(result.stdout)
    local = _localrules()

    cluster_rules = {rule for rule, _, _ in jobs if rule not in local}
    assert cluster_rules == {"map_row"}, f"SLURM jobs of rules other than map_row: {cluster_rules}"

    # the paper case's rows (other cases of workflow/config.yaml may have maps of their own)
    rows = Counter(re.search(r"results/paper/maps/([a-z_]+=[-0-9.]+)/", out).group(1)
                   for rule, out, _ in jobs if rule == "map_row" and out.startswith("results/paper/"))
    assert max(rows.values()) == 1, "a row planned twice"
    assert {r for r in rows if r.startswith("e_a=")} == FULL_E_A_ROWS
    assert sum(r.startswith("phi=") for r in rows) == FULL_PHI_ROWS
    assert len(rows) == len(FULL_E_A_ROWS) + FULL_PHI_ROWS  # no row of another parameter

    # A row asks for its own time and memory, more than the profile gives a rule that declares
    # nothing (sized for light rules).
    defaults = yaml.safe_load((REPO / "profiles/slurm/config.yaml").read_text())["default-resources"]
    for rule, out, resources in jobs:
        if rule == "map_row":
            for key in ("runtime", "mem_mb"):
                assert int(resources[key]) > int(defaults[key]), (out, key, resources[key])
