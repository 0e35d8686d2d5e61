"""The rows of one map gathered: the map table, the verdicts along the parameter, the answer."""

from replicate.io import setup_logging
from replicate.maps.output import write_map_tables

setup_logging(snakemake.log[0])
write_map_tables(
    snakemake.wildcards.parameter,
    list(snakemake.input.rows),
    list(snakemake.input.reports),
    snakemake.input.claims,
    snakemake.params.case_value,
    snakemake.output.table,
    snakemake.output.csv,
    snakemake.output.md,
    snakemake.output.json,
    case_name=snakemake.wildcards.case,
)
