"""Figure: class map and largest-Lyapunov-exponent map of one system over Omega x a parameter."""

from replicate.study.jobs import map_figure

map_figure(snakemake)
