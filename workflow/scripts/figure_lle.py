"""Figure: largest Lyapunov exponent of one system against Omega."""

from replicate.figures.lle import make
from replicate.io import setup_logging

log = setup_logging(snakemake.log[0])
make(
    snakemake.input[0],
    snakemake.output.png,
    snakemake.output.pdf,
    snakemake.wildcards.system,
    axial_level=snakemake.params.axial_level,
)
log.info("wrote %s (%s)", snakemake.output.png, snakemake.params.resolution)
