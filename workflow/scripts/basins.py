"""Basins of attraction of one system at its coexistence frequencies."""

from replicate.study.jobs import basins

basins(snakemake)
