# Validation of the workflow settings and the study cases (before any job runs), and the input
# functions `get_*` shared by the rule files.
import functools
import re
from dataclasses import asdict, replace
from pathlib import Path
from types import SimpleNamespace

from snakemake.exceptions import WorkflowError
from snakemake.logging import logger
from snakemake.utils import validate

from replicate.claims import case_system_problems, load_claims
from replicate.case_loading import load_case
from replicate.settings.case import extended_files as extended_case_files
from replicate.settings.case import is_fitted
from replicate.settings.errors import ConfigError
from replicate.settings.strict_yaml import load_yaml
from replicate.settings.workflow import DEPRECATED_KEYS
from replicate.study.load import load_workflow_config
from replicate.io import read_csv
from replicate.orbits.analysis import OrbitStudySettings, basin_figure_paths
from replicate.sweep import SweepResolution
from replicate.sweep import axial_level as sweep_axial_level
from replicate.sweep import case_spec as sweep_case_spec
from replicate.sweep import check_sweep_settings
from replicate.sweep import job_settings as sweep_job_settings
from replicate.sweep import part_paths as sweep_part_paths
from replicate.sweep import resolution_text as sweep_resolution_text
from replicate import robustness as robustness_design
from replicate.figures.diagnostic_keys import figure_keys as diagnostics_figure_keys
from replicate.summary import SummarySettings

WORKFLOW_ROOT = Path(workflow.basedir)


def _leaf_keys(data, prefix=()):
    """Dotted paths of every leaf of a nested mapping (a mapping's own path if it is empty)."""
    if isinstance(data, dict) and data:
        for key, value in data.items():
            yield from _leaf_keys(value, prefix + (str(key),))
    elif prefix:
        yield ".".join(prefix)


def _command_line_sources():
    """Settings given on the command line, mapped (by dotted key) to where they came from. Each
    --configfile is read again with the workflow's own YAML loader, which refuses what
    Snakemake's takes silently (a key given twice, an alias bomb), naming the file."""
    settings = workflow.config_settings
    sources, problems = {}, []
    for path in settings.configfiles:
        try:
            data = load_yaml(path)
        except ConfigError as exc:
            problems.append(f"--configfile {exc}")
            continue
        for key in _leaf_keys(data):
            sources[key] = f"--configfile {path}"
    for key, value in settings.config.items():
        for sub in _leaf_keys({key: value}):
            sources[sub] = f"--config {key}={value}"
        sources[str(key)] = f"--config {key}={value}"
    if problems:
        raise WorkflowError("\n".join(problems) + "\nNothing was run.")
    return sources


_SOURCES = _command_line_sources()


def _load_settings_and_cases():
    """Validate everything a run reads, once, before any job; stop with one readable message
    listing every problem. The settings come back resolved: each resolution with its `extends`
    chain applied and every default (workflow/schemas/config.schema.yaml) filled in."""
    notes = []
    try:
        settings = load_workflow_config(
            config, root=WORKFLOW_ROOT, sources=_SOURCES, notes=notes
        )
    except ConfigError as exc:
        raise WorkflowError(f"{exc}\nNothing was run.") from None
    for note in notes:
        logger.warning(f"Warning: {note}")
    cases, problems = {}, []
    for name in settings["cases"]:
        try:
            cases[name] = load_case(
                WORKFLOW_ROOT / "data" / "cases" / f"{name}.yaml", root=WORKFLOW_ROOT
            )
        except ConfigError as exc:
            problems.append(str(exc))
    # The claims too, now rather than in the claims_report job after every sweep, and the
    # systems they name against each case that judges them.
    try:
        claims = load_claims(root=WORKFLOW_ROOT)
    except ConfigError as exc:
        problems.append(str(exc))
    else:
        for case in cases.values():
            if case.settings["studies"]["claims"]:
                problems += case_system_problems(claims, case)
    if problems:
        raise WorkflowError("\n".join(problems) + "\nNothing was run.")
    return settings, cases


# Our validator reads the settings (its messages name the file, key, bad value and what is
# allowed); Snakemake's own `validate` would fill the schema's defaults into every resolution
# before its `extends` is applied, so it checks only the cases (a second, independent reading).
_settings, CASES = _load_settings_and_cases()
for _deprecated in DEPRECATED_KEYS:
    config.pop(_deprecated, None)
config.update(_settings)
for _case in CASES.values():
    validate(_case.as_dict(), "../schemas/case.schema.yaml")
RESOLUTION = config["resolution"]
#: The selected resolution, resolved: every sweep and robustness setting present.
SETTINGS = config["resolutions"][RESOLUTION]


# Robustness variants (replicate.robustness): derived cases named `<case>/robustness/<variant>`,
# swept and judged by the ordinary rules at the resolution's robustness settings. Their case files
# are written by rule robustness_variant_case; the Case objects are built here from the same data.
ROBUSTNESS = SETTINGS["robustness"]
ROBUSTNESS_SUBSET = ROBUSTNESS["subset"]


def variant_case_file(name):
    base, variant = robustness_design.split_case_name(name)
    return f"results/{base}/robustness/variants/{variant}.yaml"


VARIANTS = {}
for _base, _case in CASES.items():
    _variants = robustness_design.variants(_case, ROBUSTNESS_SUBSET)
    if (
        ROBUSTNESS["enabled"]
        and _case.settings["studies"]["robustness"]
        and len(_variants) > 1
    ):
        for _variant in _variants:
            _name = robustness_design.variant_case_name(_base, _variant.name)
            VARIANTS[_name] = (_base, _variant)
VARIANT_CASES = {
    _name: robustness_design.variant_case(
        CASES[_base],
        _variant,
        WORKFLOW_ROOT / variant_case_file(_name),
        root=WORKFLOW_ROOT,
    )
    for _name, (_base, _variant) in VARIANTS.items()
}
BASE_CASE_PATTERN = "|".join(re.escape(name) for name in CASES)
#: Every system name of the cases (a case's own systems are case_systems(case)).
SYSTEM_PATTERN = "|".join(
    sorted({re.escape(name) for case in CASES.values() for name in case.system_names})
)


wildcard_constraints:
    case="|".join(re.escape(name) for name in [*CASES, *VARIANT_CASES]),
    order="3|5|7|9",


def get_case_file(wildcards):
    if wildcards.case in VARIANT_CASES:
        return variant_case_file(wildcards.case)
    return f"data/cases/{wildcards.case}.yaml"


def get_extended_case_files(wildcards):
    """The case files a study case's file extends (`extends:`): read by a job that loads it, so
    declared beside it (none for a variant's generated file, which is whole)."""
    if wildcards.case in VARIANT_CASES:
        return []
    path = WORKFLOW_ROOT / "data" / "cases" / f"{wildcards.case}.yaml"
    return [str(p.relative_to(WORKFLOW_ROOT)) for p in extended_case_files(path)]


def get_case(wildcards):
    if wildcards.case in VARIANT_CASES:
        return VARIANT_CASES[wildcards.case]
    return CASES[wildcards.case]


def get_fit_settings(wildcards):
    """What the fit rules read from a case: its `fit:` search space and the published b. Passed
    as params (not the case file as input) so that editing a model parameter reruns no fit.
    """
    case = get_case(wildcards)
    return {"fit": case.as_dict()["fit"], "b": case.published["b"].value}


def get_fitted_systems(wildcards):
    """The systems of a case built from this workflow's fit, for the rest-state check of rule
    table1_check (replicate.case_loading.fitted_system_problems): their functions and the load
    that fixes the rest state, and the keys to name; params, not the case file, so that an edit
    elsewhere in the case reruns neither the check nor the sweeps waiting for it."""
    case = get_case(wildcards)
    listed = "systems" in case.as_dict()
    fitted = {}
    for i, name in enumerate(case.system_names):
        function = case.system(name)["backlash"]
        if is_fitted(function):
            key = f"systems.{i}.backlash" if listed else "backlash.system_b"
            fitted[name] = {"key": key, "backlash": dict(function)}
    return {
        "case_file": str(case.path),
        "systems": fitted,
        "parameters": {k: case.parameters[k] for k in ("f_m", "k33", "b")},
    }


def _fit_case(case):
    """Whose fit results a case uses: a robustness variant shares its base case's fit (the
    variant changes no fit setting)."""
    return robustness_design.split_case_name(case)[0]


def _variant_file_input(wildcards):
    """A variant's generated case file, as an input so that it exists before the job; ancient:
    the job's params carry what it depends on, so rewriting the file reruns nothing."""
    if wildcards.case in VARIANT_CASES:
        return {"variant_case": ancient(variant_case_file(wildcards.case))}
    return {}


def _sweep_resolution(variant):
    """The sweep settings of the selected resolution (``resolutions.<resolution>.sweep``); for a
    robustness variant (``variant`` true) with the resolution's ``robustness.sweep`` overrides.
    """
    settings = dict(SETTINGS["sweep"])
    if variant:
        settings.update(ROBUSTNESS["sweep"])
    return SweepResolution.from_mapping(settings, root=WORKFLOW_ROOT)


def get_sweep_resolution(case=None):
    """The sweep settings of ``case`` (:func:`_sweep_resolution`, a tolerance variant's scaled)."""
    return _scaled_tolerances(_sweep_resolution(case in VARIANT_CASES), case)


def _scaled_tolerances(settings, case):
    """The tolerance null variant: rtol and atol times its factor (a dataclass copy)."""
    factor = VARIANTS[case][1].tolerance_factor if case in VARIANTS else None
    if factor is None:
        return settings
    return replace(settings, rtol=settings.rtol * factor, atol=settings.atol * factor)


def get_sweep_resolution_dict(wildcards):
    return get_sweep_resolution(wildcards.case).as_dict()


def get_sweep_settings(wildcards):
    return sweep_job_settings(
        get_case(wildcards), wildcards.system, get_sweep_resolution(wildcards.case)
    )


def case_systems(case):
    """The names of the systems of case ``case`` (a study case or a robustness variant)."""
    return get_case(SimpleNamespace(case=case)).system_names


def get_sweep_inputs(wildcards):
    """The files the system's backlash function is built from: a fitted polynomial this
    workflow's fit table, a published one the paper's adopted polynomial, a table its CSV file;
    a piecewise-linear or smoothed function reads no file."""
    inputs = _variant_file_input(wildcards)
    function = get_case(wildcards).system(wildcards.system)["backlash"]
    if is_fitted(function):
        fit = _fit_case(wildcards.case)
        inputs["fit_results"] = f"results/{fit}/tables/table1_fit_coefficients.csv"
        # the fit's check, which refuses a fitted function without a rest state
        inputs["fit_checked"] = f"results/{fit}/tables/table1_check.ok"
    elif (
        function["kind"] == "polynomial" and function.get("coefficients") == "published"
    ):
        inputs["adopted"] = "data/published/adopted_polynomial.csv"
    elif function["kind"] == "tabulated":
        # keyed by system: a job reading several systems (decomposition, variants) has them all
        inputs[f"table_{wildcards.system}"] = function["table"]
    return inputs


def _fit_setup_input(wildcards):
    """The fit set-up (its half-width B) for a system whose function is the fit's polynomial."""
    if wildcards.system in get_case(wildcards).fit_domain_systems:
        return {"setup": f"results/{_fit_case(wildcards.case)}/fit/fit_setup.json"}
    return {}


def get_sweep_gather_inputs(wildcards):
    if reused_from(wildcards):
        return get_reused_inputs(wildcards, rules.sweep_gather)
    inputs = {
        "parts": sweep_part_paths(
            wildcards.case, wildcards.system, get_sweep_resolution(wildcards.case)
        ),
        **_variant_file_input(wildcards),
        **_fit_setup_input(wildcards),
    }
    return inputs


def get_continuation_inputs(wildcards):
    """The system's sweep table (seeds and membership), and what its field needs."""
    if reused_from(wildcards):
        return get_reused_inputs(wildcards, rules.continuation)
    return {
        "sweep": f"results/{wildcards.case}/sweep/sweep_{wildcards.system}.parquet",
        **get_sweep_inputs(wildcards),
        **_fit_setup_input(wildcards),
    }


def get_orbit_case(wildcards):
    """What the continuation and basins jobs read of the case (sweep.case_spec), as params: the
    model, the Omega range, System B's polynomial and the case's extra basin frequencies.
    """
    spec = sweep_case_spec(get_case(wildcards), wildcards.system, sections=("basins",))
    # the path as the rules name it (relative): a moved workflow directory reruns nothing
    return {**spec, "case_file": get_case_file(wildcards)}


def get_continuation_settings(wildcards):
    """The resolution's ``continuation`` settings (OrbitStudySettings), all keys filled."""
    settings = dict(SETTINGS["continuation"])
    if wildcards.case in VARIANT_CASES:
        settings.update(ROBUSTNESS.get("continuation", {}))
    return asdict(
        _scaled_tolerances(OrbitStudySettings.from_mapping(settings), wildcards.case)
    )


def get_basin_inputs(wildcards):
    """The continued branches (attractors, coexistence points) and the sweep grid."""
    if reused_from(wildcards):
        return get_reused_inputs(wildcards, rules.basins)
    inputs = {
        "branches": f"results/{wildcards.case}/continuation/branches_{wildcards.system}.parquet",
        "sweep": f"results/{wildcards.case}/sweep/sweep_{wildcards.system}.parquet",
        **get_sweep_inputs(wildcards),
    }
    return inputs


# Reuse of identical systems: the sweep, continuation and basin jobs of a system of a study case
# depend on the case only through their params and input files (the get_* functions above). When
# all of these equal those of the same system of an earlier case in `cases` (the decomposition
# case's A and B are the paper case's), the jobs would compute the same numbers: the later case
# takes the earlier one's outputs (replicate.io.copy_for_case renames their `case` field) instead
# of recomputing them. `reuse_identical_systems: false` recomputes them, e.g. to check the two.


#: The rules whose jobs a reused system does not run (the sweep parts, their gathering, the
#: bifurcation analysis, the basins): the identity of a system's jobs is read from their params.
REUSE_RULES = (
    "sweep_independent_chunk",
    "sweep_continuation",
    "sweep_gather",
    "continuation",
    "basins",
)


def _without_case_file(value):
    """A params value with the case file's name left out (the file's own path differs per case;
    the jobs build the case from the params, not from the file)."""
    if isinstance(value, dict):
        return {k: v for k, v in value.items() if k != "case_file"}
    return value


def _system_job_identity(case, system):
    """Everything the jobs of REUSE_RULES compute from for ``(case, system)``: every param of
    those rules (read from the rules themselves, so that a param added later counts), the case
    file's name and the reuse itself aside, and their input files, with the case's own directory
    under results/ written as ``<case>`` (its files there, the fit's, follow from the fit
    settings, part of the identity)."""
    w = SimpleNamespace(case=case, system=system)
    params = {
        f"{name}.{key}": _without_case_file(value(w) if callable(value) else value)
        for name in REUSE_RULES
        for key, value in getattr(rules, name).params.items()
        if key not in ("case_file", "reused_from")
    }
    own = f"results/{_fit_case(case)}/"
    inputs = {
        key: str(path).replace(own, "results/<case>/")
        for key, path in {**get_sweep_inputs(w), **_fit_setup_input(w)}.items()
    }
    return repr((sorted(params.items()), get_fit_settings(w), sorted(inputs.items())))


@functools.cache
def _reused_systems():
    """``{(case, system): earlier case}`` for every system a study case takes from another
    (computed when a job is first planned: the rules' params are defined by then)."""
    if not config["reuse_identical_systems"]:
        return {}
    reused, first = {}, {}
    for case in CASES:
        for system in case_systems(case):
            identity = _system_job_identity(case, system)
            if identity in first:
                reused[(case, system)] = first[identity]
            else:
                first[identity] = case
    return reused


def reused_from(wildcards):
    """The case whose outputs the system's jobs take (``""``: they compute their own)."""
    return _reused_systems().get((wildcards.case, wildcards.system), "")


def get_reused_inputs(wildcards, rule):
    """A reused system's job reads the earlier case's outputs of the same rule, one per output,
    named ``reused_<output name>``."""
    source = SimpleNamespace(case=reused_from(wildcards), system=wildcards.system)
    return {
        f"reused_{name}": str(pattern).format(**vars(source))
        for name, pattern in rule.output.items()
    }


def get_continuation_targets(case):
    return [f"results/{case}/tables/basins.csv"] + [
        path
        for system in case_systems(case)
        for path in (
            f"results/{case}/continuation/branches_{system}.parquet",
            f"results/{case}/tables/bifurcation_points_{system}.csv",
            f"results/{case}/continuation/validation_{system}.json",
            f"results/{case}/figures/continuation_{system}.png",
            f"results/{case}/figures/continuation_{system}.pdf",
        )
    ]


def get_sweep_resolution_text(wildcards):
    return sweep_resolution_text(RESOLUTION, get_sweep_resolution(wildcards.case))


def get_axial_level(wildcards):
    return sweep_axial_level(get_case(wildcards))


def get_summary_inputs(wildcards):
    """Per system of the case, its sweep table and bifurcation analysis (``sweep_<system>``,
    ``points_<system>``, ...); an `order=n` variant (the polynomial systems only) reuses its
    reference's other systems."""
    own = variant_systems(wildcards.case)
    inputs = {}
    for system in case_systems(wildcards.case):
        base = f"results/{wildcards.case}"
        if system not in own:
            reference = robustness_design.variant_case_name(
                VARIANTS[wildcards.case][0], robustness_design.REFERENCE
            )
            base = f"results/{reference}"
        inputs[f"sweep_{system}"] = f"{base}/sweep/sweep_{system}.parquet"
        inputs[f"points_{system}"] = f"{base}/tables/bifurcation_points_{system}.csv"
        inputs[f"branches_{system}"] = f"{base}/continuation/branches_{system}.parquet"
        inputs[f"membership_{system}"] = f"{base}/continuation/membership_{system}.csv"
    return inputs


def get_case_systems(wildcards):
    """The case's system names, in the case's order (a params entry)."""
    return list(case_systems(wildcards.case))


def get_summary_settings(wildcards):
    return asdict(SummarySettings.from_case(get_case(wildcards)))


def get_diagnostics_inputs(wildcards):
    inputs = {
        "sweep": f"results/{wildcards.case}/sweep/sweep_{wildcards.system}.parquet"
    }
    inputs.update(get_sweep_inputs(wildcards))
    return inputs


def get_diagnostics_settings(wildcards):
    case = get_case(wildcards)
    return {
        "case_file": get_case_file(wildcards),
        "resolution": get_sweep_resolution(wildcards.case).as_dict(),
        "sweep": sweep_job_settings(
            case, wildcards.system, get_sweep_resolution(wildcards.case)
        ),
        "listed": list(case.settings["diagnostics"]),
    }


def variant_systems(case):
    """The systems a case sweeps itself: all of them, except a robustness variant that changes
    only the polynomials (it shares the reference variant's other systems)."""
    systems = case_systems(case)
    if case in VARIANTS and case not in _VARIANTS_SWEEPING_A:
        return tuple(
            s
            for s in systems
            if s in get_case(SimpleNamespace(case=case)).fit_domain_systems
        )
    return systems


_VARIANTS_SWEEPING_A = {
    name
    for name, (_, variant) in VARIANTS.items()
    if variant.changes_system_a or variant.name == robustness_design.REFERENCE
}


def _alternation(names):
    """A wildcard pattern matching exactly ``names`` (none: a pattern matching nothing)."""
    return "|".join(re.escape(name) for name in sorted(names)) or "(?!)"


#: The variant case names of each of the two variant rules (robustness.smk).
VARIANTS_AB_PATTERN = _alternation(_VARIANTS_SWEEPING_A)
VARIANTS_B_PATTERN = _alternation(set(VARIANTS) - _VARIANTS_SWEEPING_A)

#: Null variants whose mesh results are their reference's (robustness.Variant.reuses_mesh, on
#: the mesh path): their jobs take the reference's mesh outcomes and traced branches and
#: compute only the axial coordinates. With `robustness.null_check`, the last of each case (an
#: `e_0` variant by default: the one whose branches once differed through the continuation's
#: seed) is run from scratch instead, and rule robustness_null_check verifies it.
_MESH_PATH = _sweep_resolution(variant=True).equations == "mesh"
NULL_CHECKED = {}
REUSING_VARIANTS = {}
for _name, (_base, _variant) in VARIANTS.items():
    if _MESH_PATH and _variant.reuses_mesh:
        REUSING_VARIANTS[_name] = robustness_design.variant_case_name(
            _base, robustness_design.REFERENCE
        )
        if ROBUSTNESS["null_check"]:
            NULL_CHECKED[_base] = _name
for _name in NULL_CHECKED.values():
    del REUSING_VARIANTS[_name]


# One job per robustness variant (robustness_variant in robustness.smk) runs the steps the
# per-step rules run for a case (sweep chunks, continuation sweeps, gather, bifurcation analysis
# per system, then the summary and the claims report) in one process, each writing the file and
# the log its rule would write for a case. A job per step paid ~2 s of start-up (Python, pandas,
# numba's cache) for ~1 s of work at the robustness resolutions.


def _with_system(wildcards, system):
    """The wildcards of the per-step rule of ``system`` (for the get_* functions above)."""
    return SimpleNamespace(case=wildcards.case, system=system)


def variant_job_files(systems):
    """``(outputs, logs)`` of a variant's job sweeping ``systems``, named by step, at the paths
    the per-step rules use for a case (``{case}`` is the variant's case name). A sweep part's
    name is its file's stem and system (``chunk_0_A``, ``continuation_up_B``); its log is the
    part's path under logs/."""
    outputs, logs = {}, {}
    for system in systems:
        for path in sweep_part_paths("{case}", system, _sweep_resolution(variant=True)):
            name = f"{Path(path).stem}_{system}"
            outputs[name] = path
            logs[name] = (
                "logs/"
                + path.removeprefix("results/").removesuffix(".parquet")
                + ".log"
            )
        outputs |= {
            f"sweep_{system}": f"results/{{case}}/sweep/sweep_{system}.parquet",
            f"branches_{system}": f"results/{{case}}/continuation/branches_{system}.parquet",
            f"points_{system}": f"results/{{case}}/tables/bifurcation_points_{system}.csv",
            f"membership_{system}": f"results/{{case}}/continuation/membership_{system}.csv",
            f"validation_{system}": f"results/{{case}}/continuation/validation_{system}.json",
            f"jumps_{system}": f"results/{{case}}/continuation/sweep_jumps_{system}.csv",
        }
        logs[f"sweep_{system}"] = f"logs/{{case}}/sweep/sweep_{system}.log"
        logs[f"continuation_{system}"] = f"logs/{{case}}/continuation/{system}.log"
        outputs |= variant_mesh_files("{case}", system)
    outputs |= {
        "summary_csv": "results/{case}/tables/comparison_summary.csv",
        "summary_md": "results/{case}/tables/comparison_summary.md",
        "summary_json": "results/{case}/tables/comparison_summary.json",
        # as for claims_report (claims.smk), the previous report is kept until the new one is whole
        "report_md": update("results/{case}/claims_report.md"),
        "report_json": update("results/{case}/claims_report.json"),
    }
    logs["summary"] = "logs/{case}/tables/comparison_summary.log"
    logs["report"] = "logs/{case}/claims_report.log"
    return outputs, logs


def variant_mesh_files(case, system):
    """A variant job's mesh outcomes per sweep part (``mesh_<part>_<system>``) and traced
    branches (``traced_<system>``), which a null variant reusing them reads (on the mesh path;
    none otherwise)."""
    if not _MESH_PATH:
        return {}
    files = {
        f"mesh_{Path(path).stem}_{system}": path.removesuffix(".parquet") + "_mesh.json"
        for path in sweep_part_paths(case, system, _sweep_resolution(variant=True))
    }
    files[f"traced_{system}"] = f"results/{case}/continuation/traced_{system}.pickle"
    return files


def get_variant_reference(wildcards):
    """The reference variant whose mesh results the variant takes ("": none, it integrates)."""
    return REUSING_VARIANTS.get(wildcards.case, "")


def get_variant_job_inputs(wildcards):
    """What a variant's job reads: its case file (ancient, as for the per-step rules), what its
    systems' functions are built from and the fit set-up, the claims, and the reference's
    tables of the systems it shares (named as the job's own outputs would be)."""
    inputs = {
        "claims": "data/published/claims.yaml",
        "schema": "workflow/schemas/claims.schema.yaml",
    }
    own = variant_systems(wildcards.case)
    for system in own:
        inputs.update(get_sweep_inputs(_with_system(wildcards, system)))
        inputs.update(_fit_setup_input(_with_system(wildcards, system)))
    summary = get_summary_inputs(wildcards)
    for system in set(case_systems(wildcards.case)) - set(own):
        for key in ("sweep", "points", "branches", "membership"):
            inputs[f"{key}_{system}"] = summary[f"{key}_{system}"]
    reference = get_variant_reference(wildcards)
    for system in own if reference else ():
        for key, path in variant_mesh_files(reference, system).items():
            inputs[f"reference_{key}"] = path
    return inputs


def _null_checked(wildcards):
    """The wildcards of the null variant rule robustness_null_check verifies for a case."""
    return SimpleNamespace(case=NULL_CHECKED[wildcards.case])


def get_null_check_inputs(wildcards):
    """The checked null variant's tables (``checked_<name>``) and what its job read, and the
    reference variant's tables and mesh results (``reference_<name>``)."""
    checked = _null_checked(wildcards)
    reference = robustness_design.variant_case_name(
        wildcards.case, robustness_design.REFERENCE
    )
    systems = variant_systems(checked.case)
    outputs = variant_job_files(systems)[0]
    inputs = get_variant_job_inputs(checked)
    for key, path in outputs.items():
        if any(key.endswith(f"_{system}") for system in systems):
            inputs[f"checked_{key}"] = str(path).format(case=checked.case)
            inputs[f"reference_{key}"] = str(path).format(case=reference)
    return inputs


def get_null_check_jobs(wildcards):
    """Per system the checked variant sweeps, what its job passes to run_variant_system."""
    checked = _null_checked(wildcards)
    return {
        system: {
            "settings": get_sweep_settings(_with_system(checked, system)),
            "case_file": get_case_file(checked),
            "orbit_case": get_orbit_case(_with_system(checked, system)),
            "continuation": get_continuation_settings(checked),
            "sweep_resolution": get_sweep_resolution_dict(checked),
        }
        for system in variant_systems(checked.case)
    }


def get_variant_sweep_settings(wildcards):
    """Per system the variant sweeps, its sweep jobs' params (get_sweep_settings)."""
    return {
        system: get_sweep_settings(_with_system(wildcards, system))
        for system in variant_systems(wildcards.case)
    }


def get_variant_orbit_cases(wildcards):
    """Per system the variant sweeps, its continuation job's case params (get_orbit_case)."""
    return {
        system: get_orbit_case(_with_system(wildcards, system))
        for system in variant_systems(wildcards.case)
    }


def get_variant_settings(wildcards):
    name = robustness_design.variant_case_name(wildcards.case, wildcards.variant)
    if name not in VARIANTS:
        raise WorkflowError(
            f"case {wildcards.case!r} has no robustness variant {wildcards.variant!r}"
        )
    base, variant = VARIANTS[name]
    return {
        "subset": ROBUSTNESS_SUBSET,
        "data": robustness_design.variant_case_data(CASES[base], variant),
    }


def _variant_names(case):
    return [name for name, (base, _) in VARIANTS.items() if base == case]


def get_robustness_reports(wildcards):
    return {
        "case": f"data/cases/{wildcards.case}.yaml",
        "extended": get_extended_case_files(wildcards),
        "reports": [f"results/{wildcards.case}/claims_report.json"]
        + [
            f"results/{name}/claims_report.json"
            for name in _variant_names(wildcards.case)
        ],
    }


def get_robustness_settings(wildcards):
    labels = [robustness_design.CASE_RUN] + [
        VARIANTS[name][1].name for name in _variant_names(wildcards.case)
    ]
    return {"labels": labels, "subset": ROBUSTNESS_SUBSET, "resolution": RESOLUTION}


def get_claims_targets(case):
    return [
        f"results/{case}/tables/comparison_summary.csv",
        f"results/{case}/tables/comparison_summary.md",
        f"results/{case}/tables/comparison_summary.json",
        f"results/{case}/claims_report.md",
        f"results/{case}/claims_report.json",
        f"results/{case}/readme_results.md",
        f"results/{case}/claims_doc_results.md",
    ]


def get_diagnostics_targets(case):
    keys = diagnostics_figure_keys(CASES[case].settings["diagnostics"])
    return [
        f"results/{case}/figures/diagnostics_{system}_{key}.{ext}"
        for system in case_systems(case)
        for key in keys
        for ext in ("png", "pdf")
    ]


def get_robustness_targets(case):
    if not _variant_names(case):
        return []
    checks = (
        [f"results/{case}/robustness/null_check.json"] if case in NULL_CHECKED else []
    )
    return checks + [
        f"results/{case}/tables/claims_robustness.csv",
        f"results/{case}/tables/claims_robustness.md",
        f"results/{case}/figures/claims_robustness.png",
        f"results/{case}/figures/claims_robustness.pdf",
    ]


def get_sweep_targets(case):
    systems = case_systems(case)
    figures = [f"{kind}_{s}" for kind in ("bifurcation", "lle") for s in systems]
    if {"A", "B"} <= set(systems):
        figures.append("comparison_AB")
    return [f"results/{case}/sweep/sweep_{s}.parquet" for s in systems] + [
        f"results/{case}/figures/{name}.{ext}"
        for name in figures
        for ext in ("png", "pdf")
    ]


def get_decomposition_targets(case):
    return [
        f"results/{case}/tables/decomposition.csv",
        f"results/{case}/tables/decomposition_claims.csv",
        f"results/{case}/tables/decomposition.md",
        f"results/{case}/readme_decomposition.md",
        f"results/{case}/figures/decomposition.png",
        f"results/{case}/figures/decomposition.pdf",
    ]


def get_decomposition_inputs(wildcards):
    """The case's summary, every system's sweep and bifurcation tables (for the verdicts with
    each system in B's place), the claims, and what each system's function is built from.
    """
    inputs = {
        "summary": f"results/{wildcards.case}/tables/comparison_summary.csv",
        "claims": "data/published/claims.yaml",
        **get_summary_inputs(wildcards),
    }
    for system in case_systems(wildcards.case):
        inputs.update(get_sweep_inputs(_with_system(wildcards, system)))
    return inputs


def get_decomposition_params(wildcards):
    """What the decomposition job reads of the case: its block, the systems' entries, b."""
    case = get_case(wildcards)
    return {
        "decomposition": case.as_dict()["decomposition"],
        "systems": [dict(entry) for entry in case.systems],
        "b": float(case.parameters["b"]),
    }


def get_case_targets(case):
    """Every tracked target of one case (extended as later stages add rules)."""
    return [
        f"results/{case}/fit/fit_setup.json",
        f"results/{case}/tables/table1_fit_coefficients.csv",
        f"results/{case}/tables/table1_fit_coefficients.md",
        f"results/{case}/tables/table1_fit_quality.csv",
        f"results/{case}/tables/table1_fit_quality.md",
        f"results/{case}/tables/table1_check.ok",
        f"results/{case}/tables/table2_parameters.csv",
        f"results/{case}/tables/table2_parameters.md",
        # the fit and System B's polynomial (a case without a system B has no such figure)
        *(
            [
                f"results/{case}/figures/backlash_functions.png",
                f"results/{case}/figures/backlash_functions.pdf",
            ]
            if "B" in CASES[case].fit_domain_systems
            else []
        ),
        *get_sweep_targets(case),
        *get_continuation_targets(case),
        *(
            get_claims_targets(case)
            if CASES[case].settings["studies"]["claims"]
            else []
        ),
        *get_diagnostics_targets(case),
        *get_robustness_targets(case),
        # the two-parameter maps, defined in workflow/rules/maps.smk (included after this file)
        *(get_maps_targets(case) if MAPS.enabled and case in MAP_CASES else []),
        # the decomposition of a case that has one (workflow/rules/decomposition.smk)
        *(
            get_decomposition_targets(case)
            if "decomposition" in CASES[case].settings
            else []
        ),
    ]


def basin_figures_of(case, system):
    """An input function: the basin figures of one case and system, one per frequency of its
    basin table, known only once the ``basins`` checkpoint has run (the frequencies come from
    the continuation). One function per checkpoint job, so that Snakemake schedules them all at
    once rather than one after the other."""

    def get_basin_figures(wildcards):
        table = checkpoints.basins.get(case=case, system=system).output.table
        return basin_figure_paths(case, system, read_csv(table))

    return get_basin_figures


def get_basin_figure_functions():
    return [
        basin_figures_of(case, system)
        for case in CASES
        for system in case_systems(case)
    ]


def get_all_targets():
    return [t for case in CASES for t in get_case_targets(case)]


def _check_sweeps():
    """Sweep settings the schemas cannot check (e.g. omega.stop > omega.start), before any job
    (the resolutions themselves were checked with the settings)."""
    problems = []
    resolution = get_sweep_resolution()
    for name, case in CASES.items():
        try:
            check_sweep_settings(case, resolution)
        except ValueError as exc:
            problems.append(f"{case.path}: {exc}")
    if problems:
        raise WorkflowError("\n".join(problems) + "\nNothing was run.")


_check_sweeps()
