"""The README's results block of a case (verdict counts and the A-vs-B numbers) and the
generated blocks of docs/claims.md (every verdict with its numbers)."""

from replicate.io import setup_logging
from replicate.readme_results import write_block

log = setup_logging(snakemake.log[0])
write_block(
    snakemake.input.summary,
    snakemake.input.report,
    snakemake.output.readme,
    snakemake.wildcards.case,
    claims_doc=snakemake.output.doc,
)
log.info("wrote %s and %s", snakemake.output.readme, snakemake.output.doc)
