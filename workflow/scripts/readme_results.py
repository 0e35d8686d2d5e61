"""The README's results block of a case (verdict counts and the A-vs-B numbers) and the
generated blocks of docs/claims.md (every verdict with its numbers)."""

from replicate.study.jobs import readme_results

readme_results(snakemake)
