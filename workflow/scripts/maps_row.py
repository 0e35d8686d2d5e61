"""One row of a two-parameter map: the case at one parameter value, swept, analysed and judged."""

from replicate.study.jobs import map_row

map_row(snakemake)
