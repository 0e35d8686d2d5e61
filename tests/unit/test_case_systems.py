"""Systems as a list in the case file (issue 15): what a case may say about its systems, what is
refused before any job (naming the file, the key, the bad value and what is allowed), and the
decomposition case's numbers, recomputed here from the published polynomial."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from replicate.physics import backlash_family, model
from replicate.physics.backlash import (
    odd_polynomial_derivative_values,
    odd_polynomial_values,
    read_adopted_polynomial,
    coefficient_array,
    system_coefficients,
)
from replicate.physics.case_loading import load_case
from replicate.results.claims import case_system_problems, load_claims
from replicate.settings.errors import ConfigError

from helpers import assert_names_everything

PAPER_SYSTEMS = [
    {"name": "A", "label": "dead zone", "backlash": {"kind": "piecewise_linear"}},
    {"name": "B", "label": "polynomial", "backlash": {"kind": "polynomial"}},
]


@pytest.fixture
def systems_case(paper_case_data):
    """The paper's case with a systems list (A and B as the paper's), the studies that need
    exactly A and B switched off."""
    data = copy.deepcopy(paper_case_data)
    data.pop("backlash")
    data["studies"] = {"robustness": False, "maps": False}
    data["systems"] = copy.deepcopy(PAPER_SYSTEMS)
    return data


def _load(tmp_path, write_yaml, data, name="case"):
    return load_case(write_yaml(tmp_path / f"{name}.yaml", data))


def test_a_case_without_a_systems_list_has_the_papers_two(repo_root):
    case = load_case(repo_root / "data" / "cases" / "paper.yaml")
    assert case.system_names == ("A", "B")
    assert case.system("A")["backlash"] == {"kind": "piecewise_linear", "k": 1.0}
    assert case.system("B")["backlash"] == {"kind": "polynomial", "coefficients": "published",
                                            "order": 7}
    assert case.fit_domain_systems == ("B",)


def test_a_systems_list_gives_the_same_fields_as_the_papers_systems(tmp_path, write_yaml,
                                                                     systems_case, repo_root):
    listed = _load(tmp_path, write_yaml, systems_case)
    paper = load_case(repo_root / "data" / "cases" / "paper.yaml")
    for system in ("A", "B"):
        a, b = model.gear_model(listed, system, 1.3), model.gear_model(paper, system, 1.3)
        assert a.rhs is b.rhs and np.array_equal(a.params, b.params)
    # the schema's defaults of each kind are filled in
    assert listed.system("A")["backlash"]["k"] == 1.0
    assert listed.system("B")["backlash"]["coefficients"] == "published"


def _with(system):
    return lambda data: data["systems"].append(system)


def _table(tmp_path, text):
    path = tmp_path / "table.csv"
    path.write_text(text)
    return str(path)


BAD = [
    pytest.param(_with({"name": "X", "label": "x", "backlash": {"kind": "cubic"}}),
                 "systems.2.backlash.kind", "'cubic'", "must be one of 'piecewise_linear'",
                 id="unknown-function"),
    pytest.param(_with({"name": "X", "label": "x",
                        "backlash": {"kind": "piecewise_linear", "k": -0.5}}),
                 "systems.2.backlash.k", "-0.5", "must be > 0", id="negative-stiffness"),
    pytest.param(_with({"name": "X", "label": "x",
                        "backlash": {"kind": "smoothed_dead_zone", "epsilon": 0.0}}),
                 "systems.2.backlash.epsilon", "0.0", "must be >= 1e-06", id="epsilon-zero"),
    pytest.param(_with({"name": "X", "label": "x",
                        "backlash": {"kind": "smoothed_dead_zone", "epsilon": 2.5}}),
                 "systems.2.backlash.epsilon", "2.5", "must be <= 2 b = 2.0",
                 id="corners-overlap"),
    pytest.param(_with({"name": "A", "label": "again",
                        "backlash": {"kind": "piecewise_linear", "k": 2.0}}),
                 "systems.2.name", "'A'", "already systems.0's", id="named-twice"),
    pytest.param(_with({"name": "X", "label": "x",
                        "backlash": {"kind": "piecewise_linear", "b": 0.5}}),
                 "systems.2.backlash.b", "0.5", "the case's half backlash b = 1.0",
                 id="another-half-backlash"),
    pytest.param(_with({"name": "2X", "label": "x", "backlash": {"kind": "piecewise_linear"}}),
                 "systems.2.name", "'2X'", "must match the pattern", id="bad-name"),
    pytest.param(lambda data: data.update(backlash={"system_b": {"coefficients": "fitted"}}),
                 "backlash", "{'system_b'", "dropped with `backlash: null`",
                 id="backlash-beside-systems"),
    pytest.param(_with({"name": "P", "label": "p",
                        "backlash": {"kind": "polynomial", "coefficients": [1.0, 0.1],
                                     "order": 9}}),
                 "systems.2.backlash.order", "9", "listed coefficients give their order",
                 id="order-of-listed-coefficients"),
    pytest.param(_with({"name": "C", "label": "c",
                        "backlash": {"kind": "smoothed_dead_zone", "epsilon": 1e-300}}),
                 "systems.2.backlash.epsilon", "1e-300", "must be >= 1e-06",
                 id="corner-narrower-than-the-integrator-resolves"),
    pytest.param(lambda data: data.update(studies={"maps": False}),
                 "studies.robustness", "True", "set `studies.robustness: false`",
                 id="robustness-with-other-systems"),
    pytest.param(lambda data: data.update(decomposition={
        "reference": "A", "target": "Q",
        "factors": [{"name": "f", "label": "f", "from": "A", "to": "B"}]}),
                 "decomposition.target", "'Q'", "must be one of the case's systems",
                 id="decomposition-of-a-missing-system"),
    pytest.param(lambda data: data.update(decomposition={
        "reference": "A", "target": "B",
        "factors": [{"name": "total", "label": "f", "from": "A", "to": "B"}]}),
                 "decomposition.factors[0].name", "'total'", "a fixed column of the table",
                 id="factor-named-total"),
    pytest.param(lambda data: (data["systems"].append(
        {"name": "soft", "label": "x", "backlash": {"kind": "piecewise_linear", "k": 0.5}}),
        data.update(studies={"robustness": False, "maps": False}, decomposition={
            "reference": "A", "target": "B",
            "factors": [{"name": "soft", "label": "f", "from": "A", "to": "soft"}]})),
                 "decomposition.factors[0].name", "'soft'", "a system of the case",
                 id="factor-named-like-a-system"),
]


@pytest.mark.parametrize(("mutate", "key", "bad_value", "allowed"), BAD)
def test_bad_systems_are_rejected(tmp_path, write_yaml, systems_case, mutate, key, bad_value,
                                  allowed):
    if key == "studies.robustness":  # needs a system besides A and B
        systems_case["systems"].append({"name": "X", "label": "x",
                                        "backlash": {"kind": "piecewise_linear", "k": 2.0}})
    mutate(systems_case)
    path = write_yaml(tmp_path / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(str(excinfo.value), str(path), f"key `{key}`",
                            f"bad value {bad_value}", allowed)


@pytest.mark.parametrize("rows, allowed", [
    ("D,f\n0,0\n1,1\n2,2\n", "needs at least 4 points (rows), got 3"),
    ("D,f\n0,0\n1,1\n2,0.5\n3,3\n", "row 4: f must be non-decreasing"),
], ids=["too-short", "not-monotone"])
def test_a_bad_table_is_rejected_naming_the_case_key_and_the_row(workflow_copy, write_yaml,
                                                                 systems_case, rows, allowed):
    table = workflow_copy / "data" / "tables" / "mesh.csv"
    table.parent.mkdir(parents=True)
    table.write_text(rows)
    systems_case["systems"].append({"name": "T", "label": "measured",
                                    "backlash": {"kind": "tabulated",
                                                 "table": "data/tables/mesh.csv"}})
    path = write_yaml(workflow_copy / "data" / "cases" / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path, root=workflow_copy)
    assert_names_everything(str(excinfo.value), str(path), "key `systems.2.backlash.table`",
                            "bad value 'data/tables/mesh.csv'", allowed)


def test_a_claim_naming_a_system_the_case_lacks_is_a_problem(tmp_path, write_yaml, systems_case):
    systems_case["systems"][1]["name"] = "P"  # the polynomial, not named B
    case = _load(tmp_path, write_yaml, systems_case)
    problems = case_system_problems(load_claims(), case)
    assert problems and all("names system(s) B" in p and str(case.path) in p
                            and "studies.claims: false" in p for p in problems)
    # every claim that compares A with B is named (the A-only claims are not)
    assert any("'B_fewer_jumps'" in p for p in problems)
    assert not any("'A_all_regimes'" in p for p in problems)
    # with the paper's names nothing is missing
    systems_case["systems"][1]["name"] = "B"
    assert case_system_problems(load_claims(), _load(tmp_path, write_yaml, systems_case)) == []


def test_a_case_extends_another_and_a_null_removes_a_key(tmp_path, write_yaml, paper_case_data):
    write_yaml(tmp_path / "base.yaml", paper_case_data)
    child = {"extends": "base", "description": "the base with another e_a",
             "unstated": {"e_a": {"value": 0.2, "reason": "a child case's own value"}},
             "robustness": None}
    case = _load(tmp_path, write_yaml, child, "child")
    assert case.parameters["e_a"] == 0.2
    # the merged case is whole: a derived case written from it needs no base file
    assert "extends" not in case.settings
    from replicate.settings.case import extended_files

    assert extended_files(tmp_path / "child.yaml") == [tmp_path / "base.yaml"]
    assert case.parameters["phi"] == paper_case_data["unstated"]["phi"]["value"]
    assert case.settings["robustness"]["parameters"] == {}  # removed, then the schema's default
    with pytest.raises(ConfigError, match="does not exist"):
        _load(tmp_path, write_yaml, {**child, "extends": "nowhere"}, "orphan")
    with pytest.raises(ConfigError, match="it extends itself"):
        _load(tmp_path, write_yaml, {**child, "extends": "loop"}, "loop")
    write_yaml(tmp_path / "ping.yaml", {**child, "extends": "pong"})
    with pytest.raises(ConfigError, match="closes a cycle of `extends`: pong -> ping -> pong"):
        _load(tmp_path, write_yaml, {**child, "extends": "ping"}, "pong")


def test_an_extends_chain_is_bounded(tmp_path, write_yaml, paper_case_data):
    """A chain longer than MAX_EXTENDS_DEPTH files is refused by name (1200 files exhausted the
    recursion before), and one of that length is read."""
    from replicate.settings.case import MAX_EXTENDS_DEPTH

    write_yaml(tmp_path / "c0.yaml", paper_case_data)
    for k in range(1, MAX_EXTENDS_DEPTH + 1):
        write_yaml(tmp_path / f"c{k}.yaml", {"extends": f"c{k - 1}"})
    assert load_case(tmp_path / f"c{MAX_EXTENDS_DEPTH - 1}.yaml").parameters
    with pytest.raises(ConfigError, match=f"at most {MAX_EXTENDS_DEPTH} files"):
        load_case(tmp_path / f"c{MAX_EXTENDS_DEPTH}.yaml")


# --- the decomposition case's numbers ---------------------------------------------------------


@pytest.fixture(scope="module")
def decomposition(repo_root):
    return load_case(repo_root / "data" / "cases" / "decomposition.yaml")


@pytest.fixture(scope="module")
def published(repo_root):
    return coefficient_array(read_adopted_polynomial(repo_root))


def test_the_decomposition_case_is_the_paper_case_with_three_more_systems(decomposition,
                                                                          repo_root):
    paper = load_case(repo_root / "data" / "cases" / "paper.yaml")
    assert dict(decomposition.parameters) == dict(paper.parameters)
    assert decomposition.system_names == ("A", "B", "C", "D", "E")
    for system in ("A", "B"):
        assert np.array_equal(model.gear_model(decomposition, system, 1.0).params,
                              model.gear_model(paper, system, 1.0).params)


def test_system_d_has_the_polynomials_stiffness_at_its_operating_point(decomposition, published):
    d_star = model.rest_displacement(model.gear_model(decomposition, "B", 1.0).params, "B")
    k = decomposition.system("D")["backlash"]["k"]
    assert k == pytest.approx(float(odd_polynomial_derivative_values(d_star, published)), abs=5e-5)


def test_system_c_is_smooth_and_as_stiff_as_a_at_the_operating_point(decomposition, published):
    p = decomposition.parameters
    fn = backlash_family.from_mapping(decomposition.system("C")["backlash"], b=p["b"])
    d_star = p["b"] + p["f_m"] / p["k33"]
    # the corner band ends at the operating point: the slope there is exactly A's
    assert fn.epsilon / 2 == pytest.approx(p["f_m"] / p["k33"])
    assert fn.slope(np.array([d_star]))[0] == 1.0
    # its largest distance from f_PL lies within the polynomial's
    x = np.linspace(0.0, 3.0, 30001)
    poly_deviation = np.max(np.abs(odd_polynomial_values(x, published) - np.maximum(x - 1.0, 0.0)))
    assert fn.sup_error <= poly_deviation


def test_system_e_is_the_polynomial_inside_and_linear_outside(decomposition, published):
    fn = backlash_family.from_mapping(decomposition.system("E")["backlash"],
                                      b=decomposition.parameters["b"])
    edge = fn.linear_beyond
    assert edge == 3.0
    inside = np.linspace(-edge, edge, 601)
    assert np.array_equal(fn.evaluate(inside), odd_polynomial_values(inside, published))
    outside = np.array([3.5, 5.0, -4.0])
    p3, s3 = odd_polynomial_values(3.0, published), odd_polynomial_derivative_values(3.0, published)
    expected = np.sign(outside) * (p3 + s3 * (np.abs(outside) - 3.0))
    assert fn.evaluate(outside) == pytest.approx(expected, rel=1e-14)
    assert fn.slope(outside) == pytest.approx(np.full(3, s3), rel=1e-14)
    # the numbers its label and reason quote
    assert (round(float(p3), 4), round(float(s3), 4)) == (2.0067, 1.3457)


@pytest.mark.parametrize("edge", [0.8, 3.0])
def test_linear_continuation_slope_is_the_difference_of_its_values(published, edge):
    fn = backlash_family.Polynomial(coefficients=tuple(published), linear_beyond=edge)
    x = np.array([-5.0, -edge - 0.3, -0.5, 0.2, edge - 0.1, edge + 0.1, 4.0])
    h = 1e-6
    numeric = (fn.evaluate(x + h) - fn.evaluate(x - h)) / (2 * h)
    assert fn.slope(x) == pytest.approx(numeric, rel=1e-7, abs=1e-8)
    # continuous in value at the edge
    left, right = fn.evaluate(np.array([edge - 1e-12, edge + 1e-12]))
    assert math.isclose(left, right, abs_tol=1e-10)


def test_a_rest_state_beyond_the_linear_part_is_refused(tmp_path, write_yaml, systems_case):
    systems_case["systems"][1]["backlash"]["linear_beyond"] = 0.5  # D* = 1.013 lies beyond
    path = write_yaml(tmp_path / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:  # at load, before any job
        load_case(path)
    assert_names_everything(str(excinfo.value), str(path), "key `systems.1.backlash.linear_beyond`",
                            "bad value 0.5", "D* = 1.01339 lies beyond it", "must be > |D*|")
    # and the engine refuses such a function itself, whoever builds it
    fn = backlash_family.Polynomial(coefficients=tuple(system_coefficients(
        _load(tmp_path, write_yaml, {**systems_case, "systems": PAPER_SYSTEMS}, "ok"), "B")),
        linear_beyond=0.5)
    case = _load(tmp_path, write_yaml, {**systems_case, "systems": PAPER_SYSTEMS}, "ok")
    with pytest.raises(ValueError, match="choose linear_beyond > \\|D\\*\\|"):
        model.rest_displacement(model.backlash_model(case, fn, 1.0).params, "B")


@pytest.mark.parametrize("name", ["AB", "unit", "residual"])
def test_a_reserved_system_name_is_refused(tmp_path, write_yaml, systems_case, name):
    systems_case["systems"].append({"name": name, "label": "x",
                                    "backlash": {"kind": "piecewise_linear", "k": 2.0}})
    path = write_yaml(tmp_path / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(str(excinfo.value), str(path), "key `systems.2.name`",
                            f"bad value {name!r}", "the summary and its tables use that name")


def test_names_that_differ_only_in_case_are_refused(tmp_path, write_yaml, systems_case):
    systems_case["systems"].append({"name": "a", "label": "x",
                                    "backlash": {"kind": "piecewise_linear", "k": 2.0}})
    path = write_yaml(tmp_path / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(str(excinfo.value), "key `systems.2.name`", "bad value 'a'",
                            "already systems.0's", "case-insensitive")


def test_a_case_without_a_polynomial_has_no_order_variants(tmp_path, write_yaml, systems_case):
    from replicate.results.robustness import variants

    systems_case["systems"][1]["backlash"] = {"kind": "smoothed_dead_zone", "epsilon": 0.2}
    case = _load(tmp_path, write_yaml, systems_case)
    assert case.fit_domain_systems == ()
    assert not [v for v in variants(case) if v.order is not None]
    paper = _load(tmp_path, write_yaml, {**systems_case, "systems": PAPER_SYSTEMS}, "paper_like")
    # the published polynomial: each fitted order is a variant (7 included: fitted, not printed)
    assert [v.order for v in variants(paper) if v.order is not None] == [3, 5, 7, 9]


@pytest.mark.parametrize(
    "backlash, allowed",
    [
        ({"kind": "polynomial", "coefficients": [-1.0]}, "no static equilibrium of positive slope"),
        ({"kind": "polynomial", "coefficients": [0.0, 0.0]}, "no static equilibrium of positive slope"),
        ({"kind": "tabulated", "table": "data/tables/flat.csv"}, "never reaches f_m / k33"),
    ],
    ids=["negative-slope", "zero", "flat-table"],
)
def test_a_system_without_a_static_equilibrium_is_refused_at_parse_time(
        workflow_copy, write_yaml, systems_case, backlash, allowed):
    """Every sweep starts from the loaded rest state: a function that has none is refused when
    the case is loaded, naming the system's key, not in the first sweep job."""
    (workflow_copy / "data" / "tables").mkdir()
    (workflow_copy / "data" / "tables" / "flat.csv").write_text("D,f\n-2,0\n-1,0\n1,0\n2,0\n")
    systems_case["systems"].append({"name": "X", "label": "x", "backlash": backlash})
    path = write_yaml(workflow_copy / "data" / "cases" / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path, root=workflow_copy)
    assert_names_everything(str(excinfo.value), str(path), "key `systems.2.backlash`", allowed,
                            "loaded static equilibrium")


def test_problems_of_every_stage_are_reported_at_once(tmp_path, write_yaml, systems_case):
    """A cross-check problem (the sweep range) and a physics problem (a function without a rest
    state) of one file come in one error, not one per run."""
    systems_case["sweep"] = {"omega": {"start": 2.0, "stop": 1.0}}
    systems_case["systems"].append({"name": "X", "label": "x",
                                    "backlash": {"kind": "polynomial", "coefficients": [-1.0]}})
    path = write_yaml(tmp_path / "bad.yaml", systems_case)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    message = str(excinfo.value)
    assert message.startswith("invalid study case (2 problems)")
    assert_names_everything(message, "key `sweep.omega.stop`", "key `systems.2.backlash`")


def test_a_problem_of_an_extended_case_is_blamed_on_its_file(tmp_path, write_yaml,
                                                             paper_case_data):
    """A bad value the child inherits is the parent file's to fix; one the child gives is the
    child's."""
    base = copy.deepcopy(paper_case_data)
    base["sweep"] = {"omega": {"start": 0.0001, "stop": 3.0}}
    write_yaml(tmp_path / "base.yaml", base)
    child = write_yaml(tmp_path / "child.yaml", {"extends": "base", "fit": {"spacings": [-1.0]}})
    with pytest.raises(ConfigError) as excinfo:
        load_case(child)
    message = str(excinfo.value)
    assert (f"{tmp_path / 'base.yaml'} (extended by child.yaml): key `sweep.omega.start` has bad "
            "value 0.0001") in message
    assert f"{child}: key `fit.spacings.0` has bad value -1.0" in message


def test_a_fitted_system_without_a_rest_state_is_refused_by_the_fit_check(repo_root):
    """The rule the case's loading cannot apply to a fitted polynomial (no fit yet), applied with
    the fit: linear_beyond below the rest displacement (about 1.1 b here) is refused, naming the
    case file and key; a fit whose function has its rest state passes."""
    from replicate.physics.case_loading import fitted_system_problems

    fit = {7: coefficient_array(read_adopted_polynomial(repo_root))}
    parameters = {"f_m": 0.1, "k33": 1.0, "b": 1.0}

    def check(linear_beyond):
        backlash = {"kind": "polynomial", "coefficients": "fitted", "order": 7}
        if linear_beyond:
            backlash["linear_beyond"] = linear_beyond
        return fitted_system_problems(
            {"case_file": "data/cases/x.yaml", "parameters": parameters,
             "systems": {"E": {"key": "systems.4.backlash", "backlash": backlash}}}, fit)

    assert check(None) == [] and check(3.0) == []
    (problem,) = check(0.5)
    assert_names_everything(problem, "data/cases/x.yaml: key `systems.4.backlash`", "system E",
                            "order 7", "linear_beyond", "loaded static equilibrium")
