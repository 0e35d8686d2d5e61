"""Figure: class map and largest-Lyapunov-exponent map of one system over Omega x a parameter."""

from replicate.figures.maps import plot_map
from replicate.io import read_parquet, save_figure, setup_logging

setup_logging(snakemake.log[0])
fig = plot_map(
    read_parquet(snakemake.input[0]),
    snakemake.wildcards.system,
    snakemake.params.case_value,
    axial_level=snakemake.params.axial_level,
)
save_figure(fig, snakemake.output.png, snakemake.output.pdf)
