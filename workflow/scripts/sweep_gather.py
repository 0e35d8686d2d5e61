"""Gather the chunks and continuation sweeps of one system into its sweep table."""

from replicate.io import copy_reused_outputs, setup_logging
from replicate.sweep import gather_sweep

setup_logging(snakemake.log[0])
if snakemake.params.reused_from:
    # the same system of an earlier case computes the same (workflow/rules/common.smk)
    copy_reused_outputs(snakemake.input, snakemake.output, snakemake.params.reused_from,
                        snakemake.wildcards.case)
else:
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
