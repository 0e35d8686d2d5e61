"""Comparative summary of the sweeps and bifurcation analyses of a case's systems."""

from replicate.study.jobs import comparison_summary

comparison_summary(snakemake)
