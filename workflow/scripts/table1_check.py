"""Fail the workflow if any fitted coefficient does not round to the digits printed in the paper."""

from replicate.io import setup_logging
from replicate.tables import check_table1

log = setup_logging(snakemake.log[0])
try:
    check_table1(snakemake.input.table, snakemake.output.ok)
except Exception:
    log.exception("Table 1 check failed")
    raise
log.info("Table 1 check passed")
