"""Basins of attraction of one system at its coexistence frequencies."""

from replicate.io import setup_logging
from replicate.orbits.analysis import run_case_basins

setup_logging(snakemake.log[0])
run_case_basins(
    snakemake.params.case_file,
    snakemake.wildcards.system,
    snakemake.input.branches,
    snakemake.input.sweep,
    snakemake.params.settings,
    snakemake.output.table,
    snakemake.output.grids,
    fit_results=snakemake.input.get("fit_results"),
    root=".",
)
