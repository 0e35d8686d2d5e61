"""Decomposition table and figure of a case (rule decomposition): replicate.decomposition."""

from replicate import backlash_family
from replicate.decomposition import DecompositionSpec, write_decomposition
from replicate.figures.decomposition import make_decomposition_figure
from replicate.io import setup_logging
from replicate.summary import SummarySettings

log = setup_logging(snakemake.log[0])
params, inputs, output = snakemake.params, snakemake.input, snakemake.output
spec = DecompositionSpec.from_mapping(params.case["decomposition"])
entries = {entry["name"]: entry for entry in params.case["systems"]}
labels = {name: entry["label"] for name, entry in entries.items()}
frame, verdicts = write_decomposition(
    spec,
    inputs.summary,
    {system: inputs[f"sweep_{system}"] for system in params.systems},
    {
        system: {key: inputs[f"{key}_{system}"] for key in ("points", "branches", "membership")}
        for system in params.systems
    },
    SummarySettings(**params.summary),
    labels,
    inputs.claims,
    output.csv,
    output.claims,
    output.md,
    output.readme,
    snakemake.wildcards.case,
)
functions = {
    name: backlash_family.from_mapping(entry["backlash"], b=params.case["b"], root=".",
                                       fit_results=inputs.get("fit_results"))
    for name, entry in entries.items()
}
make_decomposition_figure(frame, spec, functions, labels, params.case["b"], output.png, output.pdf)
log.info("wrote %s, %s and the figure", output.csv, output.claims)
