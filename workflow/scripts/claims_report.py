"""The paper's claims judged on the comparative summary."""

from replicate.study.jobs import claims_report

claims_report(snakemake)
