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


def _two_systems(paper_case_data, second):
    return _case(paper_case_data, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "X", "label": "x", "backlash": second}])


@pytest.mark.parametrize(
    "second, expected",
    [
        ({"kind": "smoothed_dead_zone", "epsilon": 1e-300},
         "key `systems.1.backlash.epsilon` has bad value 1e-300: must be >= 1e-06"),
        ({"kind": "polynomial", "coefficients": [1.0, 0.1], "order": 9},
         "key `systems.1.backlash.order` has bad value 9"),
        ({"kind": "polynomial", "coefficients": [1.0, 1e300]},
         "key `systems.1.backlash.coefficients.1` has bad value 1e+300: must be <= 1000000"),
        ({"kind": "tabulated", "table": "data/tables/bom.csv"}, "byte-order mark"),
    ],
    ids=["epsilon-1e-300", "order-with-listed-coefficients", "huge-coefficient", "bom-table"],
)
def test_a_bad_backlash_function_is_refused_by_name(second, expected, workflow_copy, snakemake,
                                                    write_yaml, paper_case_data):
    (workflow_copy / "data" / "tables").mkdir()
    (workflow_copy / "data" / "tables" / "bom.csv").write_bytes(
        b"\xef\xbb\xbfD,f\n-2,-1\n-1,0\n1,0\n2,1\n")
    output = _plan(snakemake, workflow_copy, write_yaml, _two_systems(paper_case_data, second))
    assert expected in output, output


def test_extends_problems_are_named_where_they_are(workflow_copy, snakemake, write_yaml,
                                                  paper_case_data):
    """A two-file cycle is named as a cycle; a bad value a case inherits is blamed on the file
    that gives it; a chain past the bound is refused (1200 files exhausted the recursion)."""
    cases = workflow_copy / "data" / "cases"
    write_yaml(cases / "ping.yaml", {"extends": "pong"})
    write_yaml(cases / "pong.yaml", {"extends": "ping"})
    result = snakemake(workflow_copy, "all", dry_run=True,
                       config={"cases": "[ping]", "resolution": "ci"}, timeout=300)
    assert result.returncode != 0 and "closes a cycle of `extends`: ping -> pong -> ping" in \
        result.stdout, result.stdout

    base = copy.deepcopy(paper_case_data)
    base["sweep"] = {"omega": {"start": 0.0001, "stop": 3.0}}
    write_yaml(cases / "base.yaml", base)
    write_yaml(cases / "child.yaml", {"extends": "base"})
    result = snakemake(workflow_copy, "all", dry_run=True,
                       config={"cases": "[child]", "resolution": "ci"}, timeout=300)
    assert result.returncode != 0
    assert (f"{cases / 'base.yaml'} (extended by child.yaml): key `sweep.omega.start`"
            in result.stdout), result.stdout

    for k in range(1, 20):
        write_yaml(cases / f"c{k}.yaml", {"extends": f"c{k - 1}" if k > 1 else "paper"})
    result = snakemake(workflow_copy, "all", dry_run=True,
                       config={"cases": "[c19]", "resolution": "ci"}, timeout=300)
    assert result.returncode != 0 and "an `extends` chain may hold at most 16 files" in \
        result.stdout, result.stdout
    assert "RecursionError" not in result.stdout
