"""Figure: claims against robustness parameter sets, coloured by verdict."""

from replicate.figures.claims_robustness import make
from replicate.io import setup_logging

setup_logging(snakemake.log[0])
make(snakemake.input[0], snakemake.output.png, snakemake.output.pdf, snakemake.wildcards.case)
