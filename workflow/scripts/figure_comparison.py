"""Figure: Systems A and B on shared axes."""

from replicate.figures.comparison import make
from replicate.io import setup_logging

log = setup_logging(snakemake.log[0])
make(
    snakemake.input.a,
    snakemake.input.b,
    snakemake.output.png,
    snakemake.output.pdf,
    axial_level=snakemake.params.axial_level,
)
log.info("wrote %s (%s)", snakemake.output.png, snakemake.params.resolution)
