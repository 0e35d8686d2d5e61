"""Write the case file of one robustness variant."""

from replicate.study.jobs import robustness_variant_case

robustness_variant_case(snakemake)
