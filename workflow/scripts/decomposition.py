"""Decomposition table and figure of a case (rule decomposition):
replicate.results.decomposition."""

from replicate.study.jobs import decomposition

decomposition(snakemake)
