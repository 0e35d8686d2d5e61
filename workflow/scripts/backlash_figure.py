"""Figure: f_PL, the four fits, their deviations and the case's System B function."""

from replicate.case_loading import load_case
from replicate.figures.backlash_functions import make_backlash_figure
from replicate.io import setup_logging

log = setup_logging(snakemake.log[0])
case = load_case(snakemake.input.case, root=".")
make_backlash_figure(
    case, snakemake.input.setup, snakemake.input.table1, snakemake.output.png, snakemake.output.pdf
)
log.info("wrote %s and %s", snakemake.output.png, snakemake.output.pdf)
