# Validation of the workflow settings and the study cases (before any job runs), and the input
# functions `get_*` shared by the rule files.
from pathlib import Path

from snakemake.common.configfile import load_configfile
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from replicate.config import ConfigError, load_case, load_workflow_config
from replicate.sweep import SweepResolution
from replicate.sweep import axial_level as sweep_axial_level
from replicate.sweep import job_settings as sweep_job_settings
from replicate.sweep import part_paths as sweep_part_paths
from replicate.sweep import resolution_text as sweep_resolution_text

WORKFLOW_ROOT = Path(workflow.basedir)


def _command_line_sources():
    """Top-level settings given on the command line, mapped to where they came from."""
    settings = workflow.config_settings
    sources = {}
    for path in settings.configfiles:
        for key in load_configfile(path) or {}:
            sources[str(key)] = f"--configfile {path}"
    for key, value in settings.config.items():
        sources[str(key)] = f"--config {key}={value}"
    return sources


def _load_settings_and_cases():
    """Validate everything a run reads; stop with one readable message listing every problem."""
    try:
        settings = load_workflow_config(
            config, root=WORKFLOW_ROOT, sources=_command_line_sources()
        )
    except ConfigError as exc:
        raise WorkflowError(f"{exc}\nNothing was run.") from None
    cases, problems = {}, []
    for name in settings["cases"]:
        try:
            cases[name] = load_case(
                WORKFLOW_ROOT / "data" / "cases" / f"{name}.yaml", root=WORKFLOW_ROOT
            )
        except ConfigError as exc:
            problems.append(str(exc))
    if problems:
        raise WorkflowError("\n".join(problems) + "\nNothing was run.")
    return settings, cases


# Our validator first: its messages name the file, key, bad value and what is allowed; then
# Snakemake's own schema validation of the same settings (a second, independent reading).
_settings, CASES = _load_settings_and_cases()
config.update(_settings)
validate(config, "../schemas/config.schema.yaml")
for _case in CASES.values():
    validate(_case.as_dict(), "../schemas/case.schema.yaml")
PROFILE = config["profile"]


wildcard_constraints:
    case="|".join(CASES),
    order="3|5|7|9",


def get_case_file(wildcards):
    return f"data/cases/{wildcards.case}.yaml"


def get_case(wildcards):
    return CASES[wildcards.case]


def get_sweep_resolution():
    """The sweep resolution of the selected profile (``profiles.<profile>.sweep``)."""
    return SweepResolution.from_mapping(config["profiles"][PROFILE].get("sweep"))


def get_sweep_settings(wildcards):
    return sweep_job_settings(CASES[wildcards.case], wildcards.system, get_sweep_resolution())


def get_sweep_inputs(wildcards):
    """System B with fitted coefficients needs this workflow's fit table; nothing else does."""
    system_b = CASES[wildcards.case].settings["backlash"]["system_b"]
    if wildcards.system == "B" and system_b["coefficients"] == "fitted":
        return {
            "fit_results": f"results/{wildcards.case}/tables/table1_fit_coefficients.csv"
        }
    return {}


def get_sweep_gather_inputs(wildcards):
    inputs = {
        "parts": sweep_part_paths(
            wildcards.case, wildcards.system, get_sweep_resolution()
        )
    }
    if wildcards.system == "B":
        inputs["setup"] = f"results/{wildcards.case}/fit/fit_setup.json"
    return inputs


def get_sweep_resolution_text(wildcards):
    return sweep_resolution_text(PROFILE, get_sweep_resolution())


def get_axial_level(wildcards):
    return sweep_axial_level(CASES[wildcards.case])


def get_sweep_targets(case):
    figures = ["bifurcation_A", "bifurcation_B", "lle_A", "lle_B", "comparison_AB"]
    return [f"results/{case}/sweep/sweep_{s}.parquet" for s in ("A", "B")] + [
        f"results/{case}/figures/{name}.{ext}" for name in figures for ext in ("png", "pdf")
    ]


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
        f"results/{case}/figures/backlash_functions.png",
        f"results/{case}/figures/backlash_functions.pdf",
    ]


def get_all_targets():
    return [t for case in CASES for t in get_case_targets(case)]
