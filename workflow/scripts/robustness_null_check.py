"""Rule robustness_null_check: the null variant run from scratch against its reference variant and
against the reuse of the reference's mesh results
(replicate.results.variant_job.check_null_variant)."""

from replicate.study.jobs import robustness_null_check

robustness_null_check(snakemake)
