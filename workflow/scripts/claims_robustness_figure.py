"""Figure: claims against robustness parameter sets, coloured by verdict."""

from replicate.study.jobs import claims_robustness_figure

claims_robustness_figure(snakemake)
