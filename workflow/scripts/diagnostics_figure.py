"""Diagnostics figure of one system at one chosen point."""

from replicate.figures.diagnostics import make
from replicate.io import setup_logging

setup_logging(snakemake.log[0])
settings = snakemake.params.settings
make(
    # the case as the rule's params declare it (the case file is not read)
    {**settings["sweep"], "case_file": settings["case_file"]},
    snakemake.input.sweep,
    snakemake.wildcards.system,
    snakemake.wildcards.key,
    settings["resolution"],
    snakemake.output.png,
    snakemake.output.pdf,
    listed=settings["listed"],
    fit_results=snakemake.input.get("fit_results"),
    case_name=snakemake.wildcards.case,
)
