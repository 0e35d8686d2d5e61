"""Figure: largest Lyapunov exponent of one system against Omega."""

from replicate.study.jobs import figure_lle

figure_lle(snakemake)
