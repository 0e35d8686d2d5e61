"""Bad input is rejected before anything runs, with a message a user can act on.

Every malformed case file or workflow setting must raise :class:`replicate.settings.errors.ConfigError`
(a ``ValueError``) whose message names the FILE, the KEY, the BAD VALUE and WHAT IS ALLOWED. They go
straight through ``load_case`` / ``load_workflow_config`` (fast); tests/workflow/
test_config_snakemake.py drives ``snakemake`` in a temporary copy of the workflow and checks that
it stops before any job.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
import yaml

from replicate.analysis.classify import ClassificationThresholds
from replicate.analysis.sweep import SweepResolution
from replicate.physics.case_loading import load_case
from replicate.results.summary import SummarySettings
from replicate.settings.errors import ConfigError
from replicate.study.load import load_workflow_config

from helpers import assert_names_everything, drop_key, set_key


# ---------------------------------------------------------------------------------------------
# Control: the shipped files are valid (otherwise every rejection below would prove nothing).


def test_paper_case_is_valid(repo_root):
    case = load_case(repo_root / "data" / "cases" / "paper.yaml")
    assert case.name == "paper"
    assert all(math.isfinite(v) for v in case.parameters.values())


def test_shipped_workflow_config_is_valid(repo_root):
    settings = load_workflow_config(path=repo_root / "workflow" / "config.yaml")
    assert settings["resolution"] in {"paper", "ci"}
    assert "paper" in settings["cases"]


# ---------------------------------------------------------------------------------------------
# One source per setting: defaults only in workflow/schemas/config.schema.yaml, resolutions that
# inherit (`extends`) instead of copying, the old key names read with a deprecation note.


def _schema_sweep_defaults(repo_root) -> dict:
    # read from the schema file directly, not through the code under test
    schema = yaml.safe_load((repo_root / "workflow" / "schemas" / "config.schema.yaml").read_text())
    return {k: v["default"] for k, v in schema["$defs"]["sweep_resolution"]["properties"].items()}


def test_sweep_resolution_has_no_defaults_of_its_own():
    """The dataclass once said rtol 1e-9 and 300 transient periods while the profiles said 1e-6
    and 20: its fields have no defaults now, so a resolution can only come from the schema's."""
    with_defaults = [f.name for f in dataclasses.fields(SweepResolution)
                     if f.default is not dataclasses.MISSING
                     or f.default_factory is not dataclasses.MISSING]
    assert with_defaults == []


def test_an_empty_sweep_mapping_gets_the_schema_defaults(repo_root):
    defaults = _schema_sweep_defaults(repo_root)
    assert SweepResolution.from_mapping({}).as_dict() == defaults
    # the calibrated lengths and tolerances of docs/calibration.md, section 3
    assert (defaults["transient_periods"], defaults["transient_min_time"]) == (20, 2000.0)
    assert (defaults["rtol"], defaults["atol"]) == (1e-6, 1e-8)


def test_case_thresholds_take_their_defaults_from_the_case_schema(repo_root):
    """The classification and summary thresholds were given twice (the dataclasses and the case
    schema, agreeing by luck): now only the schema gives them."""
    schema = yaml.safe_load((repo_root / "workflow" / "schemas" / "case.schema.yaml").read_text())
    props = schema["properties"]
    classification = {k: v["default"] for k, v in
                      props["sweep"]["properties"]["classification"]["properties"].items()}
    summary = {k: v["default"] for k, v in props["summary"]["properties"].items()}
    for cls in (ClassificationThresholds, SummarySettings):
        with_defaults = [f.name for f in dataclasses.fields(cls)
                         if f.default is not dataclasses.MISSING and f.name != "tiny"]
        assert with_defaults == [], cls
    built = dataclasses.asdict(ClassificationThresholds.from_mapping({}))
    assert {k: built[k] for k in classification} == classification
    built = dataclasses.asdict(SummarySettings.from_mapping({}, b=0.5))
    assert built == {**summary, "b": 0.5, "fit_domain_systems": ("B",)}


def _schema_continuation(repo_root) -> dict:
    schema = yaml.safe_load((repo_root / "workflow" / "schemas" / "config.schema.yaml").read_text())
    return schema["$defs"]["continuation"]["properties"]


def test_continuation_settings_have_no_defaults_of_their_own():
    """OrbitStudySettings held every continuation default in Python (the schema none), and the
    solvers it builds had their own, different ones (Newton tol 1e-9 against 1e-8, ds_min 1e-7
    against 1e-5): now only the schema gives them. The solvers keep defaults only for the
    constants of the method, which are no workflow setting."""
    from replicate.analysis.orbits.continuation import ContinuationSettings
    from replicate.analysis.orbits.shooting import ShootingSettings
    from replicate.analysis.orbits.tracing import OrbitStudySettings

    def with_defaults(cls):
        return {f.name for f in dataclasses.fields(cls)
                if f.default is not dataclasses.MISSING
                or f.default_factory is not dataclasses.MISSING}

    assert with_defaults(OrbitStudySettings) == set()
    assert with_defaults(ShootingSettings) == {"max_iterations", "max_step"}
    assert with_defaults(ContinuationSettings) == {"ds_max", "stall_steps", "max_corrector",
                                                   "max_turn", "fd_step"}


def test_an_empty_continuation_mapping_gets_the_schema_defaults(repo_root):
    from replicate.analysis.orbits.tracing import OrbitStudySettings

    props = _schema_continuation(repo_root)
    assert [k for k, v in props.items() if "default" not in v] == []
    defaults = {k: v["default"] for k, v in props.items()}
    built = OrbitStudySettings.from_mapping({})
    assert dataclasses.asdict(built) == defaults
    # the values the published-resolution results were computed with (the dataclass's old
    # defaults), typed as the schema declares them
    assert defaults == {"max_period": 16, "max_branches": 60, "ds": 0.02, "ds_min": 1e-5,
                        "max_omega_step": 0.005, "max_points": 4000, "rtol": 1e-10,
                        "atol": 1e-12, "method": "auto", "tol": 1e-8, "membership_rtol": 1e-5,
                        "seed_transient": 300, "basin_grid": 200, "basin_max_periods": 300,
                        "end_outside_fit_domain": False, "seed_from_sweeps": True}
    assert all(type(defaults[k]) is type(v) for k, v in dataclasses.asdict(built).items())
    # the solvers get the same numbers
    assert (built.shooting.tol, built.shooting.options.rtol, built.shooting.options.atol) == \
        (1e-8, 1e-10, 1e-12)
    branch = built.continuation_settings(0.1, 3.0)
    assert (branch.ds, branch.ds_min, branch.max_omega_step, branch.max_points, branch.tol) == \
        (0.02, 1e-5, 0.005, 4000, 1e-8)


def test_continuation_method_auto_follows_the_backlash_function():
    """``method: auto`` is DOP853 for a polynomial backlash function only (where it measured
    faster at the shooting's tolerance), DOPRI5 for f_PL, the smoothed dead zone and any other
    kind; an explicit method is never overridden; unbound, ``auto`` integrates with DOPRI5."""
    from replicate.analysis.orbits.tracing import OrbitStudySettings
    from replicate.physics import backlash_family as bf

    auto = OrbitStudySettings.from_mapping({})
    assert auto.method == "auto" and auto.options.method == "dopri5"
    functions = {"dop853": [bf.Polynomial(coefficients=(0.1, 0.2)),
                            bf.Polynomial(coefficients=(0.1, 0.2), linear_beyond=3.0)],
                 "dopri5": [bf.PiecewiseLinear(b=1.0), bf.PiecewiseLinear(b=1.0, k=0.5),
                            bf.SmoothedDeadZone(epsilon=0.2)]}
    for method, backlashes in functions.items():
        for backlash in backlashes:
            bound = auto.for_field(backlash)
            assert (bound.method, bound.options.method, bound.shooting.options.method,
                    bound.continuation_settings(0.1, 3.0).options.method) == (method,) * 4
    for method in ("dopri5", "dop853"):
        fixed = OrbitStudySettings.from_mapping({"method": method})
        for backlash in functions["dop853"] + functions["dopri5"]:
            assert fixed.for_field(backlash).options.method == method


@pytest.mark.parametrize("given, expected", [
    ({"max_periods": 4}, ["continuation settings", "unknown key(s) `max_periods` (value 4)",
                          "allowed keys are", "'max_period'"]),
    ({"max_period": 0}, ["continuation settings", "`max_period`", "bad value 0", ">= 1"]),
    ({"rtol": 1e-3}, ["continuation settings", "`rtol`", "bad value 0.001", "<= 1e-06"]),
    ({"basin_grid": 2.5}, ["continuation settings", "`basin_grid`", "bad value 2.5",
                           "must be an integer"]),
    ({"seed_from_sweeps": "no"}, ["`seed_from_sweeps`", "bad value 'no'", "true or false"]),
])
def test_a_bad_continuation_setting_is_refused_by_name(given, expected):
    """Settings built in Python (CLI, tests, map rows) are checked against the same schema as
    the workflow's settings file."""
    from replicate.analysis.orbits.tracing import OrbitStudySettings

    with pytest.raises(ValueError) as info:
        OrbitStudySettings.from_mapping(given)
    for part in expected:
        assert part in str(info.value), (part, str(info.value))


def test_continuation_overrides_keep_what_they_do_not_name(repo_root):
    """`robustness.continuation` and `maps.continuation` override single keys of the
    resolution's `continuation`: the schema's defaults must not be filled into them, or ci's
    `max_omega_step: 0.02` would fall back to the default 0.005 for its variants and map rows."""
    resolved = load_workflow_config(root=repo_root)["resolutions"]["ci"]
    assert resolved["continuation"]["max_omega_step"] == 0.02
    assert resolved["robustness"]["continuation"] == {"max_period": 2, "max_branches": 6,
                                                      "seed_from_sweeps": False}
    assert resolved["maps"]["continuation"] == {"max_period": 2, "max_branches": 6,
                                                "seed_from_sweeps": False}


@pytest.mark.parametrize("where", ["robustness", "maps"])
def test_a_bad_continuation_override_stops_the_workflow_by_name(repo_root, where):
    data = yaml.safe_load((repo_root / "workflow" / "config.yaml").read_text())
    data["resolutions"]["ci"].setdefault(where, {})["continuation"] = {"max_perod": 2, "ds": -1}
    with pytest.raises(ConfigError) as info:
        load_workflow_config(data=data, root=repo_root)
    message = str(info.value)
    assert f"resolutions.ci.{where}.continuation" in message
    assert "continuation.max_perod` (did you mean `max_period`?)" in message
    assert "bad value -1" in message


def test_no_resolution_repeats_what_it_inherits(repo_root):
    """No copied blocks: a key set in a resolution differs from what it would inherit (the
    resolution it extends, else the schema's default)."""
    raw = yaml.safe_load((repo_root / "workflow" / "config.yaml").read_text())["resolutions"]
    defaults = _schema_sweep_defaults(repo_root)
    resolved = load_workflow_config(root=repo_root)["resolutions"]
    for name, block in raw.items():
        inherited = resolved[block["extends"]]["sweep"] if "extends" in block else defaults
        repeated = {k: v for k, v in block.get("sweep", {}).items() if inherited.get(k) == v}
        assert repeated == {}, f"resolutions.{name}.sweep repeats {repeated}"


def test_ci_extends_paper(repo_root):
    """ci inherits every paper setting it does not set, through nested mappings too."""
    settings = load_workflow_config(root=repo_root)["resolutions"]
    paper, ci = settings["paper"], settings["ci"]
    assert ci["sweep"]["points"] == 200 and paper["sweep"]["points"] == 2000
    assert {k: v for k, v in ci["sweep"].items() if k not in ("points", "chunks")} == {
        k: v for k, v in paper["sweep"].items() if k not in ("points", "chunks")
    }
    # robustness.sweep: ci sets points and chunks, paper's longer continuation transient stays
    assert ci["robustness"]["sweep"]["continuation_transient_periods"] == 200
    assert ci["robustness"]["continuation"]["seed_from_sweeps"] is False
    assert ci["robustness"]["continuation"]["max_period"] == 2
    assert "extends" not in ci


def test_a_new_resolution_can_extend_ci(workflow_config_data, repo_root):
    workflow_config_data["resolutions"]["quick"] = {
        "extends": "ci", "description": "smoke test", "sweep": {"points": 20}
    }
    workflow_config_data["resolution"] = "quick"
    settings = load_workflow_config(data=workflow_config_data, root=repo_root)
    quick = settings["resolutions"]["quick"]
    assert quick["sweep"]["points"] == 20 and quick["sweep"]["chunks"] == 2
    assert quick["continuation"]["max_period"] == 4


def test_deprecated_profile_key_on_the_command_line_is_read_with_a_note(workflow_config_data):
    workflow_config_data["profile"] = "ci"  # --config profile=ci over the file's `resolution`
    notes = []
    settings = load_workflow_config(
        data=workflow_config_data, sources={"profile": "--config profile=ci"}, notes=notes
    )
    assert settings["resolution"] == "ci" and "profile" not in settings
    assert len(notes) == 1
    assert_names_everything(
        notes[0], "--config profile=ci: key `profile` is deprecated",
        "will be removed in the next release", "call it `resolution`",
    )


def test_deprecated_file_of_the_old_form_is_read_with_notes(workflow_config_data, tmp_path,
                                                            write_yaml):
    workflow_config_data["profile"] = workflow_config_data.pop("resolution")
    workflow_config_data["profiles"] = workflow_config_data.pop("resolutions")
    path = write_yaml(tmp_path / "config.yaml", workflow_config_data)
    notes = []
    settings = load_workflow_config(path=path, notes=notes)
    assert settings["resolution"] == "paper"
    assert settings["resolutions"]["ci"]["sweep"]["points"] == 200
    assert [n.split(": key ")[1].split(" ")[0] for n in notes] == ["`profile`", "`profiles`"]
    assert all(n.startswith(str(path)) for n in notes)


def test_deprecated_and_new_key_that_disagree_in_one_file(workflow_config_data, tmp_path,
                                                          write_yaml):
    workflow_config_data["profile"] = "ci"
    path = write_yaml(tmp_path / "config.yaml", workflow_config_data)
    with pytest.raises(ConfigError) as excinfo:
        load_workflow_config(path=path)
    assert_names_everything(
        str(excinfo.value), str(path), "key `profile` (the deprecated name of `resolution`)",
        "'ci'", "gives `resolution` 'paper'", "give only `resolution`",
    )


# ---------------------------------------------------------------------------------------------
# Case files: one mutation of data/cases/paper.yaml each -> (key, bad value, what is allowed).

BAD_CASES = [
    pytest.param(
        lambda d: set_key(d, "unstated.beta_deg.value", 95),
        "unstated.beta_deg.value", "95", "must be < 90",
        id="helix-angle-95-deg",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.beta_deg.value", 0.0),
        "unstated.beta_deg.value", "0.0", "must be > 0",
        id="helix-angle-zero",
    ),
    pytest.param(
        lambda d: set_key(d, "published_overrides.xi33", -0.05),
        "published_overrides.xi33", "-0.05", "must be >= 0",
        id="negative-mesh-damping",
    ),
    pytest.param(
        lambda d: set_key(d, "published_overrides.xi11", -0.02),
        "published_overrides.xi11", "-0.02", "must be >= 0",
        id="negative-axial-damping",
    ),
    pytest.param(
        lambda d: set_key(d, "published_overrides.k", 1.0),
        "published_overrides.k", "1.0", "must be < 1",
        id="stiffness-fluctuation-1",
    ),
    pytest.param(
        lambda d: set_key(d, "published_overrides.k33", 0),
        "published_overrides.k33", "0", "must be > 0",
        id="zero-mesh-stiffness",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.mu_p.value", 0),
        "unstated.mu_p.value", "0", "must be > 0",
        id="mass-ratio-zero",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.e_a.value", -0.1),
        "unstated.e_a.value", "-0.1", "must be >= 0",
        id="negative-error-amplitude",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.mu_g.reason", "guess"),
        "unstated.mu_g.reason", "'guess'", "must have at least 10 characters",
        id="reason-too-short",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.e_a.value", "large"),
        "unstated.e_a.value", "'large'", "must be a number",
        id="non-numeric-value",
    ),
    pytest.param(
        lambda d: set_key(d, "fit.half_widths.step", "1e-2"),
        "fit.half_widths.step", "'1e-2'", "write it unquoted with a decimal point, e.g. 0.01",
        id="number-read-as-text",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.phi.value", True),
        "unstated.phi.value", "True", "must be a number",
        id="boolean-for-number",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.f_z", 0.0),
        "unstated.f_z", "0.0", "must be a mapping",
        id="unstated-without-reason-mapping",
    ),
    pytest.param(
        lambda d: set_key(d, "backlash.system_b.coefficients", "measured"),
        "backlash.system_b.coefficients", "'measured'", "must be one of 'published', 'fitted'",
        id="unknown-coefficient-source",
    ),
    pytest.param(
        lambda d: set_key(d, "backlash.system_b.order", 4),
        "backlash.system_b.order", "4", "must be one of 3, 5, 7, 9",
        id="unknown-order-4",
    ),
    pytest.param(
        lambda d: set_key(d, "backlash.system_b.order", "7"),
        "backlash.system_b.order", "'7'", "must be one of 3, 5, 7, 9",
        id="order-as-text",
    ),
    pytest.param(
        lambda d: set_key(d, "unstated.mu_p.value", float("nan")),
        "unstated.mu_p.value", "nan", "must be a finite number",
        id="nan-value",
    ),
    pytest.param(
        lambda d: set_key(d, "published_overrides.f_m", float("inf")),
        "published_overrides.f_m", "inf", "must be a finite number",
        id="inf-value",
    ),
    pytest.param(
        lambda d: set_key(d, "fit.half_widths", {"start": 3.0, "stop": 2.0, "step": 0.05}),
        "fit.half_widths.stop", "2.0", "must be >= fit.half_widths.start (3.0)",
        id="half-widths-stop-below-start",
    ),
    pytest.param(
        lambda d: set_key(d, "fit.half_widths", {"start": 0.5, "stop": 2.0, "step": 0.05}),
        "fit.half_widths.start", "0.5", "must be > 1",
        id="half-width-inside-backlash",
    ),
    pytest.param(
        lambda d: set_key(d, "fit.half_widths", {"start": 1.5, "stop": 2.0, "step": 0}),
        "fit.half_widths.step", "0", "must be >= 0.001",
        id="zero-half-width-step",
    ),
    pytest.param(
        lambda d: set_key(d, "fit.spacings", []),
        "fit.spacings", "[]", "must have at least 1 item",
        id="no-sample-spacings",
    ),
    pytest.param(
        lambda d: set_key(d, "fit.methods", ["discrete", "galerkin"]),
        "fit.methods.1", "'galerkin'", "must be one of 'discrete', 'continuous'",
        id="unknown-fit-method",
    ),
    pytest.param(
        lambda d: set_key(d, "sweep.omega", {"start": 2.0, "stop": 2.0}),
        "sweep.omega.stop", "2.0", "must be > sweep.omega.start (2.0)",
        id="empty-frequency-range",
    ),
    pytest.param(
        lambda d: set_key(d, "sweep.omega", {"start": 0.0, "stop": 3.0}),
        "sweep.omega.start", "0.0", "must be >= 0.001",
        id="non-positive-frequency",
    ),
    pytest.param(
        lambda d: set_key(d, "sweep.initial_state", "origin"),
        "sweep.initial_state", "'origin'", "must be 'rest' or must be a list",
        id="initial-state-neither-rest-nor-list",
    ),
    pytest.param(
        lambda d: set_key(d, "sweep.initial_state", [0.0, 0.0, 0.0]),
        "sweep.initial_state", "[0.0, 0.0, 0.0]", "must be 'rest' or must have at least 6 items",
        id="initial-state-too-short",
    ),
    pytest.param(
        lambda d: set_key(d, "sweep.classification.max_period", 2.5),
        "sweep.classification.max_period", "2.5", "must be an integer",
        id="fractional-max-period",
    ),
    pytest.param(
        lambda d: set_key(d, "diagnostics", [1.2, -0.5]),
        "diagnostics.1", "-0.5", "must be > 0",
        id="negative-diagnostics-frequency",
    ),
    pytest.param(
        lambda d: set_key(d, "robustness.orders", [7, 4]),
        "robustness.orders.1", "4", "must be one of 3, 5, 7, 9",
        id="robustness-order-4",
    ),
]


@pytest.mark.parametrize(("mutate", "key", "bad_value", "allowed"), BAD_CASES)
def test_bad_case_value_is_rejected(
    tmp_path, paper_case_data, write_yaml, mutate, key, bad_value, allowed
):
    mutate(paper_case_data)
    path = write_yaml(tmp_path / "bad_case.yaml", paper_case_data)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert isinstance(excinfo.value, ValueError)
    assert_names_everything(
        str(excinfo.value), str(path), f"key `{key}`", f"bad value {bad_value}", allowed
    )


def test_unknown_top_level_key(tmp_path, paper_case_data, write_yaml):
    paper_case_data["sweeps"] = {"omega": [0.1, 3.0]}
    path = write_yaml(tmp_path / "typo.yaml", paper_case_data)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value),
        str(path),
        "unknown key(s) `sweeps`",
        "at the top level",
        "allowed at the top level are",
        "backlash, basins, decomposition, description, diagnostics, extends, fit",
    )


def test_unknown_nested_key_suggests_the_right_one(tmp_path, paper_case_data, write_yaml):
    paper_case_data["backlash"]["system_b"]["ordr"] = 9
    path = write_yaml(tmp_path / "typo.yaml", paper_case_data)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value),
        str(path),
        "`backlash.system_b.ordr`",
        "did you mean `order`?",
        "allowed under `backlash.system_b` are coefficients, order",
    )


def test_unknown_published_parameter_override(tmp_path, paper_case_data, write_yaml):
    paper_case_data["published_overrides"] = {"xi44": 0.1}
    path = write_yaml(tmp_path / "typo.yaml", paper_case_data)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value), str(path), "`published_overrides.xi44`", "xi11, xi22, xi33"
    )


@pytest.mark.parametrize(
    ("dotted", "required_where"),
    [
        ("unstated.e_a", "required under `unstated` are beta_deg, mu_p"),
        ("unstated.mu_p.reason", "required under `unstated.mu_p` are value, reason"),
        ("description", "required at the top level are description, unstated"),
    ],
)
def test_missing_required_key(tmp_path, paper_case_data, write_yaml, dotted, required_where):
    drop_key(paper_case_data, dotted)
    path = write_yaml(tmp_path / "incomplete.yaml", paper_case_data)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value), str(path), f"missing required key(s) `{dotted}`", required_where
    )


def test_every_problem_is_listed_at_once(tmp_path, paper_case_data, write_yaml):
    set_key(paper_case_data, "unstated.beta_deg.value", 95)
    set_key(paper_case_data, "published_overrides.xi33", -1)
    set_key(paper_case_data, "backlash.system_b.order", 4)
    path = write_yaml(tmp_path / "many.yaml", paper_case_data)
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    message = str(excinfo.value)
    assert "(3 problems)" in message
    assert_names_everything(
        message, "unstated.beta_deg.value", "published_overrides.xi33", "backlash.system_b.order"
    )


def test_yaml_syntax_error_names_file_line_and_problem(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text(
        'description: "broken"\n'
        "unstated:\n"
        "  beta_deg: {value: 15.0, reason: \"a reason that is long enough\"\n"
        "  mu_p: {value: 0.25}\n"
    )
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value), str(path), "YAML syntax error", "line 4", "must be valid YAML", "mu_p"
    )


def test_key_given_twice_is_rejected(tmp_path, repo_root):
    text = (repo_root / "data" / "cases" / "paper.yaml").read_text()
    path = tmp_path / "twice.yaml"
    path.write_text(text + "description: \"a second description\"\n")
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value), str(path), "key 'description' is given twice", "give each key once"
    )


def test_case_file_that_is_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- beta_deg\n- 15\n")
    with pytest.raises(ConfigError) as excinfo:
        load_case(path)
    assert_names_everything(
        str(excinfo.value), str(path), "key `<top level>`", "['beta_deg', 15]", "must be a mapping"
    )


def test_missing_case_file(tmp_path):
    path = tmp_path / "absent.yaml"
    with pytest.raises(ConfigError, match="file not found") as excinfo:
        load_case(path)
    assert str(path) in str(excinfo.value)


# ---------------------------------------------------------------------------------------------
# Workflow settings (workflow/config.yaml).

BAD_CONFIGS = [
    pytest.param(
        lambda d: set_key(d, "resolution", "fast"),
        "resolution", "'fast'", "must be one of 'paper', 'ci' (the names under `resolutions`)",
        id="unknown-resolution",
    ),
    pytest.param(
        lambda d: set_key(d, "cases", ["paper", "ghost"]),
        "cases", "'ghost'", "each case must be a file data/cases/<name>.yaml",
        id="case-without-file",
    ),
    pytest.param(
        lambda d: set_key(d, "cases", []),
        "cases", "[]", "must have at least 1 item",
        id="no-cases",
    ),
    pytest.param(
        lambda d: set_key(d, "cases", "paper"),
        "cases", "'paper'", "must be a list (for a single item write [paper])",
        id="cases-not-a-list",
    ),
    pytest.param(
        lambda d: set_key(d, "cases", ["paper", "paper"]),
        "cases", "['paper', 'paper']", "must not repeat items",
        id="case-listed-twice",
    ),
    pytest.param(
        lambda d: set_key(d, "cases", ["../paper"]),
        "cases.0", "'../paper'", "must match the pattern",
        id="case-name-with-path",
    ),
    pytest.param(
        lambda d: set_key(d, "resolutions.ci.description", 3),
        "resolutions.ci.description", "3", "must be text",
        id="resolution-description-not-text",
    ),
    pytest.param(
        lambda d: set_key(d, "resolutions.ci.sweep.points", 1),
        "resolutions.ci.sweep.points", "1", "must be >= 2",
        id="sweep-with-one-point",
    ),
    pytest.param(
        lambda d: set_key(d, "resolutions.ci.extends", "papr"),
        "resolutions.ci.extends", "'papr'", "must name another resolution (paper)",
        id="extends-unknown-resolution",
    ),
    pytest.param(
        lambda d: set_key(d, "resolutions.paper.extends", "ci"),
        "resolutions.ci.extends", "'paper'",
        "the resolutions paper -> ci -> paper extend each other in a cycle",
        id="extends-cycle",
    ),
    pytest.param(
        lambda d: set_key(d, "resolutions.ci.extends", "ci"),
        "resolutions.ci.extends", "'ci'", "the resolutions ci -> ci extend each other in a cycle",
        id="extends-itself",
    ),
]


@pytest.mark.parametrize(("mutate", "key", "bad_value", "allowed"), BAD_CONFIGS)
def test_bad_workflow_setting_is_rejected(
    tmp_path, workflow_config_data, write_yaml, mutate, key, bad_value, allowed
):
    mutate(workflow_config_data)
    path = write_yaml(tmp_path / "config.yaml", workflow_config_data)
    with pytest.raises(ConfigError) as excinfo:
        load_workflow_config(path=path)
    assert isinstance(excinfo.value, ValueError)
    assert_names_everything(
        str(excinfo.value), str(path), f"key `{key}`", f"bad value {bad_value}", allowed
    )


def test_settings_that_contradict_each_other_once_inherited(workflow_config_data, tmp_path,
                                                           write_yaml):
    """ci sets record_min_periods; paper, which it extends, a smaller record_periods."""
    workflow_config_data["resolutions"]["ci"]["sweep"]["record_min_periods"] = 64
    workflow_config_data["resolutions"]["paper"]["sweep"]["record_periods"] = 48
    path = write_yaml(tmp_path / "config.yaml", workflow_config_data)
    with pytest.raises(ConfigError) as excinfo:
        load_workflow_config(path=path)
    message = str(excinfo.value)
    assert_names_everything(
        message, str(path), "key `resolutions.ci.sweep` (with what it inherits from paper) is "
        "invalid: `record_min_periods` must be <= record_periods (48), got 64",
    )
    assert "resolutions.paper.sweep`" not in message  # paper alone is valid


def test_unknown_workflow_setting_suggests_the_right_one(tmp_path, workflow_config_data, write_yaml):
    workflow_config_data["resolutoin"] = "ci"
    path = write_yaml(tmp_path / "config.yaml", workflow_config_data)
    with pytest.raises(ConfigError) as excinfo:
        load_workflow_config(path=path)
    assert_names_everything(
        str(excinfo.value), str(path), "`resolutoin`", "did you mean `resolution`?",
        "cases, resolution, resolutions"
    )


def test_missing_workflow_setting(tmp_path, workflow_config_data, write_yaml):
    del workflow_config_data["resolution"]
    path = write_yaml(tmp_path / "config.yaml", workflow_config_data)
    with pytest.raises(ConfigError) as excinfo:
        load_workflow_config(path=path)
    assert_names_everything(
        str(excinfo.value), str(path), "missing required key(s) `resolution`",
        "cases, resolution, resolutions"
    )


def test_command_line_value_is_blamed_on_the_command_line(workflow_config_data):
    workflow_config_data["resolution"] = "draft"
    with pytest.raises(ConfigError) as excinfo:
        load_workflow_config(
            data=workflow_config_data, sources={"resolution": "--config resolution=draft"}
        )
    message = str(excinfo.value)
    assert_names_everything(
        message, "--config resolution=draft: key `resolution`", "'draft'", "'paper', 'ci'"
    )
    assert "config.yaml" not in message
