"""Write the case file of one robustness variant."""

from replicate.case_loading import load_case
from replicate.io import setup_logging
from replicate.robustness import write_variant_case

setup_logging(snakemake.log[0])
write_variant_case(
    load_case(snakemake.input.case),
    snakemake.wildcards.variant,
    snakemake.output[0],
    subset=snakemake.params.settings["subset"],
)
