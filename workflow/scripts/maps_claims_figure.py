"""Figure: the claims' verdicts along a map's parameter."""

from replicate.figures.claims_map import plot_claims_map
from replicate.io import read_csv, save_figure, setup_logging

setup_logging(snakemake.log[0])
fig = plot_claims_map(read_csv(snakemake.input[0]), snakemake.params.case_value)
save_figure(fig, snakemake.output.png, snakemake.output.pdf)
