"""The basin fractions of both systems in one table."""

from replicate.study.jobs import basins_table

basins_table(snakemake)
