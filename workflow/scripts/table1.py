"""Fit all orders with the recovered set-up; write Table 1 and the fit quality per order."""

from replicate.config import load_case
from replicate.io import setup_logging
from replicate.tables import recovered_setup, write_fit_quality, write_table1

log = setup_logging(snakemake.log[0])
case = load_case(snakemake.input.case, root=".")
setup = recovered_setup(snakemake.input.setup)
b = case.published["b"].value
out = snakemake.output
table = write_table1(setup, b, out.csv, out.md, root=".")
quality = write_fit_quality(setup, b, out.quality_csv, out.quality_md, root=".")
log.info("%s: %d of %d coefficients round to the printed digits", setup.describe(),
         table["rounds_to_published"].sum(), len(table))
log.info("fit quality:\n%s", quality.to_string())
