# The adapter between Snakemake and the run's plan (replicate.study): the settings and the cases
# validated once, before any job, and the input and params functions of the rule files, each a
# call into the plan (replicate.study.plan) or the layout of the results (replicate.study.layout).
from pathlib import Path
from types import SimpleNamespace

from snakemake.exceptions import WorkflowError
from snakemake.logging import logger
from snakemake.utils import validate

from replicate.study import layout
from replicate.study.load import DEPRECATED_KEYS, ConfigError, command_line_sources
from replicate.study.load import load_run
from replicate.study.plan import RunPlan

WORKFLOW_ROOT = Path(workflow.basedir)


def _validated_plan():
    """Validate everything a run reads, once, before any job; stop with one readable message
    listing every problem (the settings come back resolved: every default filled in)."""
    notes = []
    try:
        sources = command_line_sources(
            workflow.config_settings.configfiles, workflow.config_settings.config
        )
        settings, cases = load_run(config, WORKFLOW_ROOT, sources, notes)
        for note in notes:
            logger.warning(f"Warning: {note}")
        return settings, RunPlan(settings, cases, WORKFLOW_ROOT, sources)
    except ConfigError as exc:
        for note in notes:
            logger.warning(f"Warning: {note}")
        raise WorkflowError(f"{exc}\nNothing was run.") from None


# Our validator reads the settings (its messages name the file, key, bad value and what is
# allowed); Snakemake's own `validate` would fill the schema's defaults into every resolution
# before its `extends` is applied, so it checks only the cases (a second, independent reading).
_settings, PLAN = _validated_plan()
for _deprecated in DEPRECATED_KEYS:
    config.pop(_deprecated, None)
config.update(_settings)
for _case in PLAN.cases.values():
    validate(_case.as_dict(), "../schemas/case.schema.yaml")
CASES = PLAN.cases
BASE_CASE_PATTERN = PLAN.base_case_pattern
SYSTEM_PATTERN = PLAN.system_pattern
VARIANTS_AB_PATTERN = PLAN.variants_ab_pattern
VARIANTS_B_PATTERN = PLAN.variants_b_pattern
MAP_PARAMETERS = PLAN.map_parameters


wildcard_constraints:
    case=PLAN.case_pattern,
    order="3|5|7|9",


def _with_system(wildcards, system):
    return SimpleNamespace(case=wildcards.case, system=system)


def case_systems(case):
    return PLAN.systems(case)


def get_case_systems(wildcards):
    return list(PLAN.systems(wildcards.case))


def get_case_file(wildcards):
    return PLAN.case_file(wildcards.case)


def get_extended_case_files(wildcards):
    return PLAN.extended_case_files(wildcards.case)


def get_fit_settings(wildcards):
    return PLAN.fit_settings(wildcards.case)


def get_fitted_systems(wildcards):
    return PLAN.fitted_systems(wildcards.case)


def _ancient_case(inputs):
    """A variant's generated case file as an input, ancient: its job's params carry what it
    depends on, so rewriting the file reruns nothing."""
    return {k: ancient(v) if k == "variant_case" else v for k, v in inputs.items()}


def get_sweep_inputs(wildcards):
    return _ancient_case(PLAN.sweep_inputs(wildcards.case, wildcards.system))


def get_sweep_settings(wildcards):
    return PLAN.sweep_settings(wildcards.case, wildcards.system)


def get_sweep_resolution_dict(wildcards):
    return PLAN.sweep_dict(wildcards.case)


def get_sweep_resolution_text(wildcards):
    return PLAN.resolution_text(wildcards.case)


def get_axial_level(wildcards):
    return PLAN.axial_level(wildcards.case)


def get_continuation_settings(wildcards):
    return PLAN.continuation_dict(wildcards.case)


def get_orbit_case(wildcards):
    return PLAN.orbit_case(wildcards.case, wildcards.system)


def get_summary_inputs(wildcards):
    return PLAN.summary_inputs(wildcards.case)


def get_summary_settings(wildcards):
    return PLAN.summary_settings(wildcards.case)


def get_diagnostics_inputs(wildcards):
    return _ancient_case(PLAN.diagnostics_inputs(wildcards.case, wildcards.system))


def get_diagnostics_settings(wildcards):
    return PLAN.diagnostics_settings(wildcards.case, wildcards.system)


def diagnostics_class_figure(key, ext):
    """An output of diagnostics_class_figures (diagnostics.smk): the figure of the point
    ``key`` in the format ``ext`` (the png in the report)."""
    path = layout.figure(f"diagnostics_{{system}}_{key}", ext=ext)
    if ext != "png":
        return path
    return report(
        path,
        caption="../report/diagnostics.rst",
        category="Diagnostics",
        subcategory="System {system}",
    )


def get_decomposition_inputs(wildcards):
    return _ancient_case(PLAN.decomposition_inputs(wildcards.case))


def get_decomposition_params(wildcards):
    return PLAN.decomposition_params(wildcards.case)


# Reuse of identical systems (replicate.study.plan.RunPlan.reused_systems): a system whose
# sweep, continuation and basin jobs would compute what an earlier case's compute takes their
# outputs; its identity is read from the params of these rules.
def reused_from(wildcards):
    return PLAN.reused_from(wildcards.case, wildcards.system, rules)


def get_reused_inputs(wildcards, rule):
    """A reused system's job reads the earlier case's outputs of the same rule."""
    source = {"case": reused_from(wildcards), "system": wildcards.system}
    return {f"reused_{k}": str(v).format(**source) for k, v in rule.output.items()}


def get_sweep_gather_inputs(wildcards):
    if reused_from(wildcards):
        return get_reused_inputs(wildcards, rules.sweep_gather)
    return _ancient_case(PLAN.sweep_gather_inputs(wildcards.case, wildcards.system))


def get_continuation_inputs(wildcards):
    if reused_from(wildcards):
        return get_reused_inputs(wildcards, rules.continuation)
    return _ancient_case(PLAN.continuation_inputs(wildcards.case, wildcards.system))


def get_basin_integrator(wildcards):
    return PLAN.basin_integrator()


def get_basin_inputs(wildcards):
    if reused_from(wildcards):
        return get_reused_inputs(wildcards, rules.basins)
    return _ancient_case(PLAN.basin_inputs(wildcards.case, wildcards.system))


def get_basin_tables(wildcards):
    return PLAN.basin_tables(wildcards.case)


def basin_figures_of(case, system):
    """An input function: the basin figures of one case and system, one per frequency of its
    basin table, known only once the ``basins`` checkpoint has run. One function per checkpoint
    job, so that Snakemake schedules them all at once rather than one after the other.
    """

    def get_basin_figures(wildcards):
        table = checkpoints.basins.get(case=case, system=system).output.table
        return PLAN.basin_figures(case, system, table)

    return get_basin_figures


def get_basin_figure_functions(cases=None):
    """The basin figures' input functions of ``cases`` (default: every case of the run)."""
    return [basin_figures_of(c, s) for c in (cases or CASES) for s in PLAN.systems(c)]


# One job per robustness variant (rule robustness_variant) runs the steps the per-step rules run
# for a case, each writing the file and the log its rule would write for a case.
def variant_job_outputs(systems):
    """As for claims_report, the previous report is kept until the new one is whole."""
    outputs = PLAN.variant_job_files(systems)[0]
    return {k: update(v) if k.startswith("report_") else v for k, v in outputs.items()}


def variant_job_logs(systems):
    return PLAN.variant_job_files(systems)[1]


def get_variant_job_inputs(wildcards):
    return _ancient_case(PLAN.variant_job_inputs(wildcards.case))


def get_variant_sweep_settings(wildcards):
    return PLAN.variant_job_params(wildcards.case)["sweeps"]


def get_variant_orbit_cases(wildcards):
    return PLAN.variant_job_params(wildcards.case)["orbit_cases"]


def get_variant_settings(wildcards):
    return PLAN.variant_settings(wildcards.case, wildcards.variant)


def get_null_check_inputs(wildcards):
    return _ancient_case(PLAN.null_check_inputs(wildcards.case))


def get_null_check_jobs(wildcards):
    return PLAN.null_check_jobs(wildcards.case)


def get_robustness_reports(wildcards):
    return PLAN.robustness_reports(wildcards.case)


def get_robustness_settings(wildcards):
    return PLAN.robustness_settings(wildcards.case)


def get_all_targets():
    return PLAN.all_targets()


def warm_kernels_if_cold():
    """The numba kernels of the run's cases compiled once, before the jobs fan out, where the
    cache holds none of this engine (replicate.study.kernels); a failure leaves it to the jobs.
    """
    import subprocess
    import sys

    from replicate.study.kernels import cold

    if not cold():
        return
    logger.info(
        "numba's cache holds no kernel of this engine: compiling them once before the "
        "jobs start (replicate.study.kernels)"
    )
    cases = [PLAN.case_file(name) for name in PLAN.cases]
    command = [
        sys.executable,
        "-m",
        "replicate.study.kernels",
        "--root",
        str(WORKFLOW_ROOT),
    ]
    done = subprocess.run(
        [*command, *cases], capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        logger.warning(
            f"the kernels' warm-up failed (exit {done.returncode}; the jobs compile what they "
            f"need): {done.stdout[-2000:]}{done.stderr[-2000:]}"
        )


# What produced a job's tables (replicate.io.set_provenance; the job adds the package version
# and the commit, so that a new commit reruns nothing).
def get_provenance(wildcards):
    return PLAN.provenance(wildcards.case)


def get_null_check_provenance(wildcards):
    return PLAN.provenance(PLAN.null_checked[wildcards.case])
