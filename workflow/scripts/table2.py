"""Table 2: every non-dimensional parameter of the case, published and unstated."""

from replicate.case_loading import load_case
from replicate.io import setup_logging
from replicate.tables import write_table2

log = setup_logging(snakemake.log[0])
case = load_case(snakemake.input.case, root=".")
table = write_table2(case, snakemake.output.csv, snakemake.output.md)
log.info("%d parameters written (%d published, %d unstated)", len(table),
         (table["group"] == "published").sum(), (table["group"] == "unstated").sum())
