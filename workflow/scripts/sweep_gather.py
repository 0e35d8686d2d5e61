"""Gather the chunks and continuation sweeps of one system into its sweep table."""

from replicate.study.jobs import sweep_gather

sweep_gather(snakemake)
