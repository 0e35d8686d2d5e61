"""Decomposition table and figure of a case (rule decomposition): replicate.decomposition."""

from replicate.study.jobs import decomposition

decomposition(snakemake)
