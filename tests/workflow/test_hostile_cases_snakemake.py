"""The hostile case files of issue 28 where the user meets them: `snakemake -n` with the case
selected. Each is refused while the workflow is parsed, naming the file and the key, before any
job; a table refused for its location is never quoted (the unit tests, tests/unit/
test_table_security.py and test_case_systems.py, cover every variant)."""

from __future__ import annotations

import copy
import re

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


def _two_systems(paper_case_data, second):
    return _case(paper_case_data, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "X", "label": "x", "backlash": second}])


#: A bad backlash function as the second system of a case: (its backlash entry, the message)
BAD_BACKLASH = {
    "epsilon-1e-300": ({"kind": "smoothed_dead_zone", "epsilon": 1e-300},
                       "key `systems.1.backlash.epsilon` has bad value 1e-300: must be >= 1e-06"),
    "order-with-listed-coefficients": ({"kind": "polynomial", "coefficients": [1.0, 0.1],
                                        "order": 9},
                                       "key `systems.1.backlash.order` has bad value 9"),
    "huge-coefficient": ({"kind": "polynomial", "coefficients": [1.0, 1e300]},
                         "key `systems.1.backlash.coefficients.1` has bad value 1e+300: "
                         "must be <= 1000000"),
    "bom-table": ({"kind": "tabulated", "table": "data/tables/bom.csv"}, "byte-order mark"),
}


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    """Every hostile case file of this module's parse-time refusals, each its own case in one
    copy of the workflow, selected together and planned by one `snakemake -n all`: the parse
    reports the problems of every selected case, each line naming the file it blames, so each
    test below still asserts its own case's refusal (on the lines naming its file). One parse
    instead of one per case: each costs about 2 CPU s of Snakemake start-up and parse.

    Returns ``(workflow copy, the refused plan's output, {case name: its case file})``."""
    from conftest import REPO, copy_workflow, run_snakemake

    root = tmp_path_factory.mktemp("hostile")
    workdir = copy_workflow(root / "wf")
    paper = yaml.safe_load((REPO / "data" / "cases" / "paper.yaml").read_text())
    cases = workdir / "data" / "cases"
    tables = workdir / "data" / "tables"
    tables.mkdir()
    (tables / "bom.csv").write_bytes(b"\xef\xbb\xbfD,f\n-2,-1\n-1,0\n1,0\n2,1\n")
    secret = root / "secret.csv"
    secret.write_text(f"{SECRET}\nD,f\n-2,-1\n-1,0\n1,0\n2,1\n")
    (tables / "m.csv").symlink_to(secret)
    written = {}

    def write(name, data):
        written[name] = cases / f"{name}.yaml"
        written[name].write_text(yaml.safe_dump(data, sort_keys=False))

    for how, given in (("absolute", str(secret)), ("link", "data/tables/m.csv")):
        write(f"table_{how}", _case(paper, [
            {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
            {"name": "T", "label": "t", "backlash": {"kind": "tabulated", "table": given}}]))
    write("factor_total", _case(paper, [
        {"name": "A", "label": "a", "backlash": {"kind": "piecewise_linear"}},
        {"name": "B", "label": "b", "backlash": {"kind": "polynomial"}}],
        decomposition={"reference": "A", "target": "B",
                       "factors": [{"name": "total", "label": "t", "from": "A", "to": "B"}]}))
    write("no_rest_state", _two_systems(paper, {"kind": "polynomial", "coefficients": [-1.0]}))
    for name, (second, _) in BAD_BACKLASH.items():
        write(name.replace("-", "_"), _two_systems(paper, second))
    # the `extends` problems: a two-file cycle, a bad value inherited from a parent, a chain
    # past the bound (1200 files exhausted the recursion once)
    write("ping", {"extends": "pong"})
    write("pong", {"extends": "ping"})
    base = copy.deepcopy(paper)
    base["sweep"] = {"omega": {"start": 0.0001, "stop": 3.0}}
    write("base", base)
    write("child", {"extends": "base"})
    for k in range(1, 20):
        write(f"c{k}", {"extends": f"c{k - 1}" if k > 1 else "paper"})
    selected = [name for name in written
                if name not in ("pong", "base") and not re.fullmatch(r"c([1-9]|1[0-8])", name)]
    result = run_snakemake(workdir, "all", dry_run=True, timeout=300,
                           config={"cases": f"[{','.join(selected)}]", "resolution": "ci"})
    output = result.stdout
    assert result.returncode != 0, output
    assert "Nothing was run" in output, output
    assert "Traceback (most recent call last)" not in output, output
    assert "RecursionError" not in output, output
    return workdir, output, written


def _blamed(plan, name) -> str:
    """The lines of the plan's output that name the case file of ``name`` (one per problem)."""
    _, output, written = plan
    lines = [line for line in output.splitlines() if f"{written[name]}:" in line]
    assert lines, (f"{written[name]} is not named", output)
    return "\n".join(lines)


@pytest.mark.parametrize("how", ["absolute", "link"])
def test_a_table_outside_the_workflow_is_refused_and_not_quoted(how, plan):
    assert "key `systems.1.backlash.table`" in _blamed(plan, f"table_{how}")
    _, output, _ = plan
    assert "s3cr3t" not in output and "TOKEN" not in output


def test_a_factor_named_total_is_refused(plan):
    assert "key `decomposition.factors[0].name` has bad value 'total'" in _blamed(
        plan, "factor_total")


def test_a_system_without_a_rest_state_is_refused(plan):
    blamed = _blamed(plan, "no_rest_state")
    assert "key `systems.1.backlash`" in blamed and "loaded static equilibrium" in blamed


@pytest.mark.parametrize("name", list(BAD_BACKLASH))
def test_a_bad_backlash_function_is_refused_by_name(name, plan):
    assert BAD_BACKLASH[name][1] in _blamed(plan, name.replace("-", "_"))


def test_extends_problems_are_named_where_they_are(plan):
    """A two-file cycle is named as a cycle; a bad value a case inherits is blamed on the file
    that gives it; a chain past the bound is refused."""
    _, output, written = plan
    assert "closes a cycle of `extends`: ping -> pong -> ping" in output
    assert f"{written['base']} (extended by child.yaml): key `sweep.omega.start`" in output
    assert "an `extends` chain may hold at most 16 files" in output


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
    # the file as the workflow names it, relative to its root
    assert f"{path.relative_to(workflow_copy)}: key `systems.1.backlash` (system E, the fit of " \
        "order 7)" in log, log
    assert f"{path}: key" not in log, log
    assert "linear_beyond" in log
    assert not list((workflow_copy / "results" / "hostile").glob("sweep/E/**/*.parquet"))

