"""Gather the chunks and continuation sweeps of one system into its sweep table."""

from replicate.io import setup_logging, take_reused_outputs
from replicate.sweep import gather_sweep

setup_logging(snakemake.log[0])
# a system whose jobs compute what an earlier case's compute takes its outputs (common.smk)
if not take_reused_outputs(snakemake):
    gather_sweep(
        # the case as the rule's params declare it (the case file is not read)
        {**snakemake.params.settings, "case_file": snakemake.params.case_file},
        snakemake.wildcards.system,
        list(snakemake.input.parts),
        snakemake.params.settings["resolution"],
        snakemake.output[0],
        root=".",
        fit_setup=snakemake.input.get("setup"),
    )
