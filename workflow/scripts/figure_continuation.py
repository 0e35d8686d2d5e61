"""Figure of the continued branches of one system over its sweeps."""

from replicate.study.jobs import figure_continuation

figure_continuation(snakemake)
