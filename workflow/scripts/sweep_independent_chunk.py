"""One chunk of the independent-mode frequency sweep of one system."""

from replicate.study.jobs import sweep_independent_chunk

sweep_independent_chunk(snakemake)
