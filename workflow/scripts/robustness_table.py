"""Gather the claims reports of the case and its robustness variants into one table."""

from replicate.study.jobs import robustness_table

robustness_table(snakemake)
