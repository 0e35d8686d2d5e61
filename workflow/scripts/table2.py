"""Table 2: every non-dimensional parameter of the case, published and unstated."""

from replicate.study.jobs import table2

table2(snakemake)
