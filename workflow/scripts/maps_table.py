"""The rows of one map gathered: the map table, the verdicts along the parameter, the answer."""

from replicate.study.jobs import map_table

map_table(snakemake)
