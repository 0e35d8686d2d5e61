"""Figures: the bifurcation curves over each system's map, A's and B's side by side, and the
verdict strip with the claims' thresholds."""

from replicate.study.jobs import curves_figures

curves_figures(snakemake)
