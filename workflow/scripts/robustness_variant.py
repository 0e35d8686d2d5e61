"""Every step of one robustness variant in one process (rule robustness_variant): per system it
sweeps (independent chunks, continuation up and down), gathers and analyses, then summarises and
judges, calling what the per-step rules' scripts call for a case, with the same arguments. Each
step writes the outputs and the log its own rule would (named by step: variant_job_files in
workflow/rules/common.smk)."""

from replicate.claims import write_report
from replicate.io import setup_logging
from replicate.orbits.analysis import run_case_study
from replicate.summary import SummarySettings, write_summary
from replicate.sweep import gather_sweep, run_continuation, run_independent_chunk

output, log, params = snakemake.output, snakemake.log, snakemake.params
case_name = snakemake.wildcards.case


def own_or_input(name):
    """A table of the variant's own steps, else the one it shares (the reference's, of a system
    the variant does not change)."""
    return output.get(name) or snakemake.input[name]


for system, settings in params.sweeps.items():
    # the case as the rule's params declare it (the case file is not read)
    case = {**settings, "case_file": params.case_file}
    resolution = settings["resolution"]
    # read only for a system whose function needs them (a fitted polynomial; the fit domain)
    fit_results = snakemake.input.get("fit_results")
    fit_setup = snakemake.input.get("setup")
    parts = []
    if "independent" in resolution["modes"]:
        for chunk in range(resolution["chunks"]):
            name = f"chunk_{chunk}_{system}"
            setup_logging(log[name])
            run_independent_chunk(case, system, chunk, resolution, output[name], root=".",
                                  fit_results=fit_results)
            parts.append(output[name])
    if "continuation" in resolution["modes"]:
        for direction in ("up", "down"):
            name = f"continuation_{direction}_{system}"
            setup_logging(log[name])
            run_continuation(case, system, direction, resolution, output[name], root=".",
                             fit_results=fit_results)
            parts.append(output[name])
    setup_logging(log[f"sweep_{system}"])
    gather_sweep(case, system, parts, resolution, output[f"sweep_{system}"], root=".",
                 fit_setup=fit_setup)
    setup_logging(log[f"continuation_{system}"])
    run_case_study(
        params.orbit_cases[system],
        system,
        output[f"sweep_{system}"],
        params.continuation,
        output[f"branches_{system}"],
        output[f"points_{system}"],
        output[f"membership_{system}"],
        output[f"validation_{system}"],
        output[f"jumps_{system}"],
        fit_setup=fit_setup,
        fit_results=fit_results,
        root=".",
        sweep_resolution=params.sweep_resolution,
    )

setup_logging(log.summary)
write_summary(
    [own_or_input(f"sweep_{system}") for system in params.systems],
    output.summary_csv,
    output.summary_md,
    output.summary_json,
    SummarySettings(**params.summary),
    f"Comparative summary, case `{case_name}`",
    orbit_paths={
        system: {
            key: own_or_input(f"{key}_{system}") for key in ("points", "branches", "membership")
        }
        for system in params.systems
    },
)
setup_logging(log.report)
write_report(
    output.summary_csv,
    output.report_md,
    output.report_json,
    f"The paper's claims, case `{case_name}`",
    claims_path=snakemake.input.claims,
)
