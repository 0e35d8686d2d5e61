"""Bifurcation curves in (Omega, e_a) of both systems, their checks and the claims' thresholds."""

from replicate.study.jobs import bifurcation_curves

bifurcation_curves(snakemake)
