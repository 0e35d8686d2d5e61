"""Rule robustness_null_check: the null variant run from scratch against its reference variant and
against the reuse of the reference's mesh results (replicate.variant_job.check_null_variant)."""

from replicate.io import setup_logging, write_json
from replicate.variant_job import check_null_variant

setup_logging(snakemake.log[0])
inputs = dict(snakemake.input.items())


def named(prefix):
    return {k.removeprefix(prefix): v for k, v in inputs.items() if k.startswith(prefix)}


jobs = {
    system: {
        **job,
        # read only for a system whose function needs them (a fitted polynomial; the fit domain)
        "fit_results": inputs.get("fit_results"),
        "fit_setup": inputs.get("setup"),
    }
    for system, job in snakemake.params.jobs.items()
}
reference = named("reference_")
findings = check_null_variant(
    list(jobs),
    jobs,
    named("checked_"),
    reference_tables=reference,
    reference_mesh={k: v for k, v in reference.items() if k.startswith(("mesh_", "traced_"))},
)
write_json(snakemake.output[0], findings)
