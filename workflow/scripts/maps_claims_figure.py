"""Figure: the claims' verdicts along a map's parameter."""

from replicate.study.jobs import map_claims_figure

map_claims_figure(snakemake)
