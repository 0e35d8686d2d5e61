"""Fit all orders with the recovered set-up; write Table 1 and the fit quality per order."""

from replicate.study.jobs import table1

table1(snakemake)
