"""Figure: f_PL, the four fits, their deviations and the case's System B function."""

from replicate.study.jobs import backlash_figure

backlash_figure(snakemake)
