"""One continuation sweep (up or down) of one system, sequential."""

from replicate.io import setup_logging
from replicate.sweep import run_continuation

setup_logging(snakemake.log[0])
run_continuation(
    # the case as the rule's params declare it (the case file is not read)
    {**snakemake.params.settings, "case_file": snakemake.params.case_file},
    snakemake.wildcards.system,
    snakemake.wildcards.direction,
    snakemake.params.settings["resolution"],
    snakemake.output[0],
    root=".",
    fit_results=snakemake.input.get("fit_results"),
)
