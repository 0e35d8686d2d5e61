"""Continue the periodic orbits of one system and locate their bifurcations."""

from replicate.io import copy_reused_outputs, setup_logging
from replicate.orbits.analysis import run_case_study

setup_logging(snakemake.log[0])
if snakemake.params.reused_from:
    # the same system of an earlier case computes the same (workflow/rules/common.smk)
    copy_reused_outputs(snakemake.input, snakemake.output, snakemake.params.reused_from,
                        snakemake.wildcards.case)
else:
    run_case_study(
        # the case as the rule's params declare it (the case file is not read)
        snakemake.params.case,
        snakemake.wildcards.system,
        snakemake.input.sweep,
        snakemake.params.settings,
        snakemake.output.branches,
        snakemake.output.points,
        snakemake.output.membership,
        snakemake.output.validation,
        snakemake.output.jumps,
        fit_setup=snakemake.input.get("setup"),
        fit_results=snakemake.input.get("fit_results"),
        root=".",
        sweep_resolution=snakemake.params.sweep_resolution,
    )
