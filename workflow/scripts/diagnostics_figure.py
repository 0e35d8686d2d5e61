"""Diagnostics figure of one system at one chosen point."""

from replicate.figures.diagnostics import make
from replicate.io import setup_logging

setup_logging(snakemake.log[0])
make(
    snakemake.params.settings["case_file"],
    snakemake.input.sweep,
    snakemake.wildcards.system,
    snakemake.wildcards.key,
    snakemake.params.settings["resolution"],
    snakemake.output.png,
    snakemake.output.pdf,
    fit_results=snakemake.input.get("fit_results"),
    case_name=snakemake.wildcards.case,
)
