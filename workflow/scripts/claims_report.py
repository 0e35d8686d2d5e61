"""The paper's claims judged on the comparative summary."""

from replicate.claims import write_report
from replicate.io import setup_logging

setup_logging(snakemake.log[0])
write_report(
    snakemake.input.summary,
    snakemake.output.md,
    snakemake.output.json,
    f"The paper's claims, case `{snakemake.wildcards.case}`",
    claims_path=snakemake.input.claims,
)
