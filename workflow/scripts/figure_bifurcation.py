"""Figure: bifurcation diagram of one system."""

from replicate.figures.bifurcation import make
from replicate.io import setup_logging

log = setup_logging(snakemake.log[0])
make(snakemake.input[0], snakemake.output.png, snakemake.output.pdf, snakemake.wildcards.system)
log.info("wrote %s (%s)", snakemake.output.png, snakemake.params.resolution)
