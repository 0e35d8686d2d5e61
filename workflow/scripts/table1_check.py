"""Fail the workflow if any fitted coefficient does not round to the digits printed in the paper,
or if a system of the case built from the fit has no loaded static equilibrium (which the case's
loading cannot check: it has no fit yet); the fitted systems' sweeps wait for this check."""

from replicate.case_loading import fitted_system_problems
from replicate.io import setup_logging
from replicate.settings.errors import raise_problems
from replicate.tables import check_table1

log = setup_logging(snakemake.log[0])
try:
    raise_problems("study case", fitted_system_problems(snakemake.params.fitted,
                                                        snakemake.input.table))
    check_table1(snakemake.input.table, snakemake.output.ok)
except Exception:
    log.exception("Table 1 check failed")
    raise
log.info("Table 1 check passed")
