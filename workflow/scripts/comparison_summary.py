"""Comparative summary of the sweeps and bifurcation analyses of a case's systems."""

from replicate.io import setup_logging
from replicate.summary import SummarySettings, write_summary

systems = snakemake.params.systems
setup_logging(snakemake.log[0])
write_summary(
    [snakemake.input[f"sweep_{system}"] for system in systems],
    snakemake.output.csv,
    snakemake.output.md,
    snakemake.output.json,
    SummarySettings(**snakemake.params.settings),
    f"Comparative summary, case `{snakemake.wildcards.case}`",
    orbit_paths={
        system: {
            key: snakemake.input[f"{key}_{system}"]
            for key in ("points", "branches", "membership")
        }
        for system in systems
    },
)
