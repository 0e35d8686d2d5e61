"""Fail the workflow if any fitted coefficient does not round to the digits printed in the paper,
or if a system of the case built from the fit has no loaded static equilibrium (which the case's
loading cannot check: it has no fit yet); the fitted systems' sweeps wait for this check."""

from replicate.study.jobs import table1_check

table1_check(snakemake)
