"""One continuation sweep (up or down) of one system, sequential."""

from replicate.study.jobs import sweep_continuation

sweep_continuation(snakemake)
