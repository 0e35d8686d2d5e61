"""Every step of one robustness variant in one process (rule robustness_variant): per system it
sweeps (independent chunks, continuation up and down), gathers and analyses, then summarises and
judges, calling what the per-step rules' scripts call for a case, with the same arguments. Each
step writes the outputs and the log its own rule would (named by step: variant_job_files in
workflow/rules/common.smk). A null variant takes its reference's mesh results
(replicate.variant_job)."""

from replicate.claims import write_report
from replicate.io import setup_logging
from replicate.summary import SummarySettings, write_summary
from replicate.variant_job import run_variant_system

output, log, params = snakemake.output, snakemake.log, snakemake.params
case_name = snakemake.wildcards.case


def own_or_input(name):
    """A table of the variant's own steps, else the one it shares (the reference's, of a system
    the variant does not change)."""
    return output.get(name) or snakemake.input[name]


for system, settings in params.sweeps.items():
    # the case as the rule's params declare it (the case file is not read); a null variant
    # reusing its reference's mesh results reads them as reference_<name> inputs
    run_variant_system(
        system,
        settings,
        case_file=params.case_file,
        orbit_case=params.orbit_cases[system],
        continuation=params.continuation,
        sweep_resolution=params.sweep_resolution,
        outputs=dict(output.items()),
        logs=dict(log.items()),
        # read only for a system whose function needs them (a fitted polynomial; the fit domain)
        fit_results=snakemake.input.get("fit_results"),
        fit_setup=snakemake.input.get("setup"),
        reference={k.removeprefix("reference_"): v for k, v in snakemake.input.items()
                   if k.startswith("reference_")},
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
