"""The run's plan (replicate.study.plan.RunPlan), built from the repository's own settings at the
`ci` resolution: every setting a job takes is the one the settings give, composed once, with the
tolerance null variant scaled there; the basins and diagnostics take theirs from it at the values
they had as literals before the plan passed them (analysis/orbits/basins.py: rtol 1e-8, atol
1e-10; the diagnostics window: the integrator's defaults DOPRI5 and state bound 1e8)."""

from __future__ import annotations

from pathlib import Path

import pytest

from replicate.settings.strict_yaml import load_yaml
from replicate.study import layout
from replicate.study.load import load_run
from replicate.study.plan import RunPlan

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def plan():
    config = {**load_yaml(ROOT / "workflow" / "config.yaml"), "resolution": "ci"}
    settings, cases = load_run(config, ROOT, {}, [])
    return RunPlan(settings, cases, ROOT)


def test_the_tolerance_variant_is_scaled_in_the_plan_and_nothing_else(plan):
    config = load_yaml(ROOT / "workflow" / "config.yaml")
    given = config["resolutions"]["ci"]["robustness"]["sweep"]
    tolerance = [n for n, (_, v) in plan.variants.items() if v.tolerance_factor is not None]
    assert tolerance, "the paper case's robustness study has a tolerance variant"
    name = tolerance[0]
    factor = plan.variants[name][1].tolerance_factor
    reference = name.rsplit("/", 1)[0] + "/reference"
    assert plan.sweep(name).points == plan.sweep(reference).points == given["points"]
    assert plan.sweep(name).rtol == plan.sweep(reference).rtol * factor
    assert plan.sweep(name).atol == plan.sweep(reference).atol * factor
    assert plan.continuation(name).rtol == plan.continuation(reference).rtol * factor
    # the study case's own sweeps are the resolution's, not the variants'
    assert plan.sweep("paper").points == config["resolutions"]["ci"]["sweep"]["points"]


def test_basins_and_diagnostics_take_the_values_they_had_from_the_plan(plan):
    assert plan.basin_integrator() == {"rtol": 1e-8, "atol": 1e-10}
    integrator = plan.diagnostics_settings("paper", "A")["integrator"]
    sweep = plan.sweep("paper")
    assert integrator == {"rtol": sweep.rtol, "atol": sweep.atol, "method": "dopri5",
                          "state_bound": 1e8}


def test_provenance_names_the_resolution_and_the_integrators(plan):
    record = plan.provenance("paper")
    assert record["resolution"] == "ci"
    sweep = plan.sweep("paper")
    assert record["integrator"]["sweep"]["rtol"] == sweep.rtol
    assert record["integrator"]["sweep"]["method"] == sweep.method
    assert record["integrator"]["basins"] == {"rtol": 1e-8, "atol": 1e-10}
    assert "commit" not in record  # added by the job: a new commit reruns nothing


def test_every_target_is_a_layout_path(plan):
    targets = plan.all_targets()
    assert targets and all(t.startswith(layout.case_dir(t.split("/")[1]) + "/") for t in targets)
    assert layout.result("sweep", "paper", system="A") in targets
    assert layout.result("report_json", "paper") in targets
