"""Every step of one robustness variant in one process (rule robustness_variant): the steps of
replicate.study.pipeline, each writing the outputs and the log its own rule would."""

from replicate.study.jobs import robustness_variant

robustness_variant(snakemake)
