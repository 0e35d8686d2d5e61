"""The README's results block of a case: verdict counts and the A-vs-B numbers."""

from replicate.io import setup_logging
from replicate.readme_results import write_block

log = setup_logging(snakemake.log[0])
write_block(
    snakemake.input.summary,
    snakemake.input.report,
    snakemake.output[0],
    snakemake.wildcards.case,
)
log.info("wrote %s", snakemake.output[0])
