"""Figure: the basins of attraction of one system at one coexistence frequency."""

from replicate.figures.basins import plot_basins
from replicate.io import read_csv, read_parquet, save_figure, setup_logging
from replicate.orbits.analysis import basin_figure_stem, basin_panel

setup_logging(snakemake.log[0])
system = snakemake.wildcards.system
table = read_csv(snakemake.input.table)
grids = read_parquet(snakemake.input.grids)
# the frequency whose figure name is this job's (the name rounds it to 4 decimals)
omega = next(o for o in grids["omega"] if basin_figure_stem(system, o).endswith(snakemake.wildcards.omega))
save_figure(plot_basins([basin_panel(grids, omega)], system, table), snakemake.output.png,
            snakemake.output.pdf)
