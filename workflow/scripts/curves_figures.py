"""Figures: the bifurcation curves over each system's map, A's and B's side by side, and the
verdict strip with the claims' thresholds."""

from replicate.figures.curves import (
    plot_curves_side_by_side,
    plot_map_with_curves,
    plot_strip_with_thresholds,
)
from replicate.io import read_csv, read_parquet, save_figure, setup_logging

setup_logging(snakemake.log[0])
table = read_parquet(snakemake.input.map)
curves = {"A": read_parquet(snakemake.input.curves_a), "B": read_parquet(snakemake.input.curves_b)}
codim2 = read_csv(snakemake.input.codim2)
case_value = snakemake.params.case_value
out = snakemake.output
for system, png, pdf in (("A", out.map_a_png, out.map_a_pdf), ("B", out.map_b_png, out.map_b_pdf)):
    fig = plot_map_with_curves(table, curves[system], codim2[codim2["system"] == system],
                               system, case_value, axial_level=snakemake.params.axial_level)
    save_figure(fig, png, pdf)
omega = table["omega"]
values = table["value"]
box = (float(omega.min()), float(omega.max()), float(values.min()), float(values.max()))
save_figure(plot_curves_side_by_side(curves, codim2, case_value, box), out.ab_png, out.ab_pdf)
save_figure(
    plot_strip_with_thresholds(read_csv(snakemake.input.verdicts),
                               read_csv(snakemake.input.thresholds), case_value),
    out.strip_png,
    out.strip_pdf,
)
