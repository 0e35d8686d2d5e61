"""Comparative summary of the sweeps of Systems A and B."""

from replicate.io import setup_logging
from replicate.summary import SummarySettings, write_summary

setup_logging(snakemake.log[0])
write_summary(
    [snakemake.input.a, snakemake.input.b],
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
        for system in ("A", "B")
    },
)
