"""Figure: Systems A and B on shared axes."""

from replicate.study.jobs import figure_comparison

figure_comparison(snakemake)
