"""Continue the periodic orbits of one system and locate their bifurcations."""

from replicate.io import setup_logging, take_reused_outputs
from replicate.orbits.analysis import run_case_study

setup_logging(snakemake.log[0])
# a system whose jobs compute what an earlier case's compute takes its outputs (common.smk)
if not take_reused_outputs(snakemake):
    run_case_study(
        # the case as the rule's params declare it (the case file is not read)
        snakemake.params.case,
        snakemake.wildcards.system,
        snakemake.input.sweep,
        snakemake.params.settings,
        snakemake.output.branches,
        snakemake.output.points,
        snakemake.output.membership,
        snakemake.output.validation,
        snakemake.output.jumps,
        fit_setup=snakemake.input.get("setup"),
        fit_results=snakemake.input.get("fit_results"),
        root=".",
        sweep_resolution=snakemake.params.sweep_resolution,
    )
