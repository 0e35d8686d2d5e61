"""Bifurcation curves in (Omega, e_a) of both systems, their checks and the claims' thresholds."""

from pathlib import Path

from replicate.case_loading import load_case
from replicate.io import read_csv, setup_logging
from replicate.maps.curves import run_case_curves
from replicate.sweep import fit_half_width

setup_logging(snakemake.log[0])
settings = snakemake.params.settings
case = load_case(snakemake.input.case, root=".")
omega = case.settings["sweep"]["omega"]
verdicts = read_csv(snakemake.input.verdicts)
verdicts = verdicts[verdicts["claim"] == "B_leaves_period1_later"]
half_widths = {
    s: fit_half_width(case, snakemake.input.setup) for s in case.fit_domain_systems
}
run_case_curves(
    case,
    settings["orbit_settings"],
    (omega["start"], omega["stop"]),
    settings["e_a_range"],
    dict(zip("AB", snakemake.input.case_points)),
    {
        float(v): {s: str(Path(d) / "tables" / f"bifurcation_points_{s}.csv") for s in "AB"}
        for v, d in settings["rows"].items()
    },
    dict(zip(verdicts["value"].astype(float), verdicts["verdict"])),
    half_widths,
    {
        "curves_A": snakemake.output.curves_a,
        "curves_B": snakemake.output.curves_b,
        "summary": snakemake.output.summary,
        "codim2": snakemake.output.codim2,
        "thresholds": snakemake.output.thresholds,
        "validation": snakemake.output.validation,
    },
    row_branches={
        float(v): {s: str(Path(d) / "continuation" / f"branches_{s}.parquet") for s in "AB"}
        for v, d in settings["rows"].items()
    },
    fit_results=snakemake.input.get("fit_results"),
    root=".",
)
