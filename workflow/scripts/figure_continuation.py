"""Figure of the continued branches of one system over its sweeps."""

from replicate.figures.continuation import make
from replicate.io import setup_logging

setup_logging(snakemake.log[0])
make(
    snakemake.input.sweep,
    snakemake.input.branches,
    snakemake.input.points,
    snakemake.output.png,
    snakemake.output.pdf,
    snakemake.wildcards.system,
)
