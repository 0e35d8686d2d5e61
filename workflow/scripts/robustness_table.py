"""Gather the claims reports of the case and its robustness variants into one table."""

from replicate.case_loading import load_case
from replicate.io import setup_logging
from replicate.robustness import write_robustness_table

setup_logging(snakemake.log[0])
settings = snakemake.params.settings
write_robustness_table(
    list(snakemake.input.reports),
    settings["labels"],
    load_case(snakemake.input.case),
    snakemake.output.csv,
    snakemake.output.md,
    subset=settings["subset"],
    resolution=settings["resolution"],
)
