"""Diagnostics figure of one system at one chosen point."""

from replicate.study.jobs import diagnostics_figure

diagnostics_figure(snakemake)
