"""Search the fit set-ups (method, B, h) for the one that reproduces the published Table 1."""

from replicate.study.jobs import fit_setup

fit_setup(snakemake)
