"""Fit all orders with the recovered set-up; write Table 1 and the fit quality per order."""

from replicate.io import setup_logging
from replicate.fit import recovered_setup
from replicate.tables import write_fit_quality, write_table1

log = setup_logging(snakemake.log[0])
setup = recovered_setup(snakemake.input.setup)
b = snakemake.params.fit["b"]
out = snakemake.output
table = write_table1(setup, b, out.csv, out.md, root=".")
quality = write_fit_quality(setup, b, out.quality_csv, out.quality_md, root=".")
log.info("%s: %d of %d coefficients round to the printed digits", setup.describe(),
         table["rounds_to_published"].sum(), len(table))
log.info("fit quality:\n%s", quality.to_string())
