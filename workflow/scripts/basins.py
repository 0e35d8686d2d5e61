"""Basins of attraction of one system at its coexistence frequencies."""

from replicate.io import copy_reused_outputs, setup_logging
from replicate.orbits.analysis import run_case_basins

setup_logging(snakemake.log[0])
if snakemake.params.reused_from:
    # the same system of an earlier case computes the same (workflow/rules/common.smk)
    copy_reused_outputs(snakemake.input, snakemake.output, snakemake.params.reused_from,
                        snakemake.wildcards.case)
else:
    run_case_basins(
        # the case as the rule's params declare it (the case file is not read)
        snakemake.params.case,
        snakemake.wildcards.system,
        snakemake.input.branches,
        snakemake.input.sweep,
        snakemake.params.settings,
        snakemake.output.table,
        snakemake.output.grids,
        fit_results=snakemake.input.get("fit_results"),
        root=".",
    )
