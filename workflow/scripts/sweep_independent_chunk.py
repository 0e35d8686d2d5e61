"""One chunk of the independent-mode frequency sweep of one system."""

from replicate.io import setup_logging
from replicate.sweep import run_independent_chunk

setup_logging(snakemake.log[0])
run_independent_chunk(
    # the case as the rule's params declare it (the case file is not read)
    {**snakemake.params.settings, "case_file": snakemake.params.case_file},
    snakemake.wildcards.system,
    int(snakemake.wildcards.chunk),
    snakemake.params.settings["resolution"],
    snakemake.output[0],
    root=".",
    fit_results=snakemake.input.get("fit_results"),
)
