import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from replicate.settings.strict_yaml import load_yaml

min_version("9.0")

# `snakemake --unlock` only removes Snakemake's lock (README, "After an interruption"): recovery
# must not depend on the inputs being valid, so it reads none of them and plans no job.
UNLOCK_ONLY = "--unlock" in sys.argv[1:]

if not UNLOCK_ONLY:
    # Snakemake's own message for a broken config file names neither the file nor the line.
    load_yaml(Path(workflow.basedir) / "workflow" / "config.yaml")

    configfile: "workflow/config.yaml"

    include: "workflow/rules/common.smk"
    include: "workflow/rules/fit.smk"
    include: "workflow/rules/tables.smk"
    include: "workflow/rules/sweep.smk"
    include: "workflow/rules/continuation.smk"
    include: "workflow/rules/figures_sweep.smk"
    include: "workflow/rules/claims.smk"
    include: "workflow/rules/diagnostics.smk"
    include: "workflow/rules/robustness.smk"
    include: "workflow/rules/maps_common.smk"
    include: "workflow/rules/maps.smk"
    include: "workflow/rules/curves_common.smk"
    include: "workflow/rules/curves.smk"
    include: "workflow/rules/decomposition.smk"

    # One live run per directory, even after `snakemake --unlock` (replicate.runguard): a run
    # refuses to start, naming the other's process, while another run of this directory is alive.
    # Hooks run only in the main process of a real run (not on a dry run, not in cluster jobs).
    # On a cold numba cache the kernels are compiled once here, before the jobs fan out (else
    # the first parallel jobs each compile the same ones: replicate.study.kernels).
    onstart:
        from replicate.runguard import RunAlive, claim

        try:
            claim()
        except RunAlive as exc:
            raise WorkflowError(f"{exc}\nNothing was run.") from None
        warm_kernels_if_cold()

    onsuccess:
        from replicate.runguard import release

        release()

    onerror:
        from replicate.runguard import release

        release()

    rule all:
        default_target: True
        input:
            get_all_targets(),
            *get_basin_figure_functions(),
            PLAN.all_curves_targets(),

    if "paper" in CASES:

        # `snakemake -c2 paper`: the paper case's own study (tables, figures, sweeps,
        # continuation, basins, claims, diagnostics) without the robustness study, the maps,
        # their curves and the decomposition.
        rule paper:
            input:
                PLAN.study_targets("paper"),
                *get_basin_figure_functions(["paper"]),

        localrules:
            paper,

    # Light rules (small tables, figures, generated case files) run on the submitting host; only
    # the simulations (sweep chunks, continuation sweeps, diagnostics trajectories) become cluster
    # jobs.
    localrules:
        all,
        fit_setup,
        table1,
        table1_check,
        table2,
        backlash_figure,
        sweep_gather,
        figure_bifurcation,
        figure_lle,
        figure_continuation,
        basins_table,
        figure_comparison,
        comparison_summary,
        claims_report,
        readme_results,
        robustness_variant_case,
        robustness_table,
        claims_robustness_figure,
        maps,
        map_table,
        map_figure,
        map_claims_figure,
        curves,
        curves_figures,
        decomposition,
