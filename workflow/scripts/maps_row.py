"""One row of a two-parameter map: the case at one parameter value, swept, analysed and judged."""

from pathlib import Path

from replicate.case_loading import load_case
from replicate.io import setup_logging
from replicate.maps.grid import Axis
from replicate.maps.row import run_row
from replicate.sweep import SweepResolution

setup_logging(snakemake.log[0])
settings = snakemake.params.settings
axis = dict(settings["axis"])
axis["modes"] = tuple(axis["modes"])
run_row(
    load_case(snakemake.input.case, root="."),
    Axis(**axis),
    settings["value"],
    SweepResolution.from_mapping(settings["resolution"]),
    settings["omega_points"],
    settings["orbit_settings"],
    Path(snakemake.output.row).parent,
    fit_setup=snakemake.input.setup,
    fit_results=snakemake.input.get("fit_results"),
    root=".",
)
