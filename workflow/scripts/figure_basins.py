"""Figure: the basins of attraction of one system at one coexistence frequency."""

from replicate.study.jobs import figure_basins

figure_basins(snakemake)
