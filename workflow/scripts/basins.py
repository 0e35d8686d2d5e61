"""Basins of attraction of one system at its coexistence frequencies."""

from replicate.io import setup_logging, take_reused_outputs
from replicate.orbits.analysis import run_case_basins

setup_logging(snakemake.log[0])
# a system whose jobs compute what an earlier case's compute takes its outputs (common.smk)
if not take_reused_outputs(snakemake):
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
