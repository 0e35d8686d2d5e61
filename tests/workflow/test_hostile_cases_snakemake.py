"""The hostile case files of issue 28 where the user meets them: `snakemake -n` with the case
selected. Each is refused while the workflow is parsed, naming the file and the key, before any
job; a table refused for its location is never quoted (the unit tests, tests/unit/
test_table_security.py and test_case_systems.py, cover every variant)."""

from __future__ import annotations

import copy

import pytest
import yaml

SECRET = "TOKEN=s3cr3t-do-not-print"


def _case(paper_case_data, systems, **extra):
    case = copy.deepcopy(paper_case_data)
    case.pop("backlash")
    case["systems"] = systems
    case["studies"] = {"claims": False, "maps": False, "robustness": False}
    case.update(extra)
    return case


def _plan(snakemake, workflow_copy, write_yaml, case):
    path = write_yaml(workflow_copy / "data" / "cases" / "hostile.yaml", case)
    result = snakemake(workflow_copy, "all", dry_run=True,
                       config={"cases": "[hostile]", "resolution": "ci"}, timeout=300)
    output = result.stdout
    assert result.returncode != 0, output
    assert str(path) in output and "Nothing was run" in output, output
    assert "Traceback (most recent call last)" not in output, output
    return output


@pytest.mark.parametrize("how", ["absolute", "link"])
def test_a_table_outside_the_workflow_is_refused_and_not_quoted(how, workflow_copy, tmp_path,
                                                                snakemake, write_yaml,
                                                                paper_case_data):
    secret = tmp_path / "secret.csv"
    secret.write_text(f"{SECRET}\nD,f\n-2,-1\n-1,0\n1,0\n2,1\n")
    given = str(secret)
    if how == "link":
        (workflow_copy / "data" / "tables").mkdir()
        (workflow_copy / "data" / "tables" / "m.csv").symlink_to(secret)
        given = "data/tables/m.csv"
    case = _case(paper_case_data, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "T", "label": "t", "backlash": {"kind": "tabulated", "table": given}}])
    output = _plan(snakemake, workflow_copy, write_yaml, case)
    assert "key `systems.1.backlash.table`" in output
    assert "s3cr3t" not in output and "TOKEN" not in output


def test_a_factor_named_total_is_refused(workflow_copy, snakemake, write_yaml, paper_case_data):
    case = _case(paper_case_data, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "B", "label": "b", "backlash": {"kind": "polynomial"}}],
        decomposition={"reference": "A", "target": "B",
                       "factors": [{"name": "total", "label": "t", "from": "A", "to": "B"}]})
    output = _plan(snakemake, workflow_copy, write_yaml, case)
    assert "key `decomposition.factors[0].name` has bad value 'total'" in output


def test_a_system_without_a_rest_state_is_refused(workflow_copy, snakemake, write_yaml,
                                                  paper_case_data):
    case = _case(paper_case_data, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "P", "label": "p", "backlash": {"kind": "polynomial", "coefficients": [-1.0]}}])
    output = _plan(snakemake, workflow_copy, write_yaml, case)
    assert "key `systems.1.backlash`" in output and "loaded static equilibrium" in output


def test_a_fitted_system_without_a_rest_state_stops_before_its_sweeps(workflow_copy, snakemake,
                                                                      write_yaml, paper_case_data):
    """The parse cannot build a fitted polynomial; the first job that knows the fit
    (table1_check) refuses it, naming the case file and key, and no sweep of it runs."""
    from conftest import TINY_SWEEP_RESOLUTION

    case = _case(paper_case_data, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "E", "label": "e", "backlash": {"kind": "polynomial", "coefficients": "fitted",
                                                  "order": 7, "linear_beyond": 0.5}}])
    path = write_yaml(workflow_copy / "data" / "cases" / "hostile.yaml", case)
    config = yaml.safe_load((workflow_copy / "workflow" / "config.yaml").read_text())
    config["resolutions"]["ci"]["sweep"] = {**TINY_SWEEP_RESOLUTION, "points": 4, "chunks": 1,
                                            "modes": ["independent"]}
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    result = snakemake(workflow_copy, "results/hostile/sweep/sweep_E.parquet",
                       config={"cases": "[hostile]", "resolution": "ci"}, timeout=600)
    assert result.returncode != 0, result.stdout
    log = (workflow_copy / "logs" / "hostile" / "table1_check.log").read_text()
    assert f"{path}: key `systems.1.backlash` (system E, the fit of order 7)" in log, log
    assert "linear_beyond" in log
    assert not list((workflow_copy / "results" / "hostile").glob("sweep/E/**/*.parquet"))
