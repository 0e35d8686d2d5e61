"""Figures: the diagnostics of one system at the points picked by class."""

from replicate.study.jobs import diagnostics_class_figures

diagnostics_class_figures(snakemake)
