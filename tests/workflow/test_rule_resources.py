"""Heavy rules record what they cost and get more time when resubmitted (issue 12).

Each rule that integrates the model writes a Snakemake ``benchmark:`` file (under the git-ignored
``benchmarks/results/rules/``), and its ``runtime`` grows with the attempt, so that the SLURM profile's ``retries`` can succeed after
a job was killed for exceeding its time.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
#: the rules whose jobs integrate the model
HEAVY = ("sweep_independent_chunk", "sweep_continuation", "fit_setup", "diagnostics_figure",
         "diagnostics_class_figures", "robustness_variant", "bifurcation_curves")


@pytest.fixture(scope="module")
def workflow():
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    snakefile = REPO / "Snakefile"
    with SnakemakeApi(OutputSettings()) as api:
        yield api.workflow(
            resource_settings=ResourceSettings(),
            config_settings=ConfigSettings(config={"resolution": "ci"}),
            snakefile=snakefile,
            workdir=REPO,
        )._workflow


def _runtime(rule, attempt: int):
    resource = rule.resources["runtime"]
    # a Resource wraps the rule's callable (the pinned Snakemake keeps it as `_evaluator`)
    evaluate = getattr(resource, "_evaluator", None)
    assert evaluate is not None, f"rule {rule.name}: runtime is a constant ({resource!r}), not a function of the attempt"
    return evaluate(None, attempt=attempt)


@pytest.mark.parametrize("name", HEAVY)
def test_heavy_rule_writes_a_benchmark(workflow, name):
    rule = workflow.get_rule(name)
    assert rule.benchmark is not None, f"rule {name} has no benchmark: directive"
    # git-ignored, like logs/ and results/: a run leaves the tree clean
    assert str(rule.benchmark).startswith("benchmarks/results/rules/{case")
    assert "benchmarks/results/rules/" in (REPO / ".gitignore").read_text()


def test_every_benchmarked_rule_gets_more_time_when_resubmitted(workflow):
    """A rule worth benchmarking is one whose jobs may run into their time limit."""
    benchmarked = [rule for rule in workflow.rules if rule.benchmark is not None]
    assert {r.name for r in benchmarked} >= set(HEAVY)
    for rule in benchmarked:
        first, second = _runtime(rule, 1), _runtime(rule, 2)
        assert first > 0 and second == 2 * first, f"rule {rule.name}: runtime {first}, then {second}"


def test_slurm_profile_retries_so_the_longer_attempt_happens():
    profile = yaml.safe_load((REPO / "profiles" / "slurm" / "config.yaml").read_text())
    assert profile["retries"] >= 1
