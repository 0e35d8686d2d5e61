"""Figure: bifurcation diagram of one system."""

from replicate.study.jobs import figure_bifurcation

figure_bifurcation(snakemake)
