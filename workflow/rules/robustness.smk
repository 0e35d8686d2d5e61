# Robustness of the claim verdicts to the unstated parameters. Each variant of a case is a derived
# case named `<case>/robustness/<variant>`: its case file is written here, and it is swept,
# analysed, summarised and judged, at the resolution's robustness settings, by the functions the
# per-step rules call for a case, in one job per variant (rule robustness_variant; its outputs
# and logs land where the per-step rules would put them, under results/<case>/robustness/<variant>/).


rule robustness_variant_case:
    input:
        case="data/cases/{case}.yaml",
        extended=get_extended_case_files,
    output:
        layout.result("variant_case"),
    log:
        layout.log("variant_case"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        variant=r"[^/]+",
    params:
        provenance=get_provenance,
        settings=get_variant_settings,
    script:
        "../scripts/robustness_variant_case.py"


# A variant's steps, in one process: a job per step paid ~2 s of start-up for ~1 s of work. A
# variant that changes only System B's polynomial reads the reference variant's System A tables
# (rule robustness_variant_system_b); every other variant sweeps both systems.
rule robustness_variant:
    input:
        unpack(get_variant_job_inputs),
    output:
        **variant_job_outputs(("A", "B")),
    log:
        **variant_job_logs(("A", "B")),
    benchmark:
        layout.benchmark("robustness_variant")
    wildcard_constraints:
        case=VARIANTS_AB_PATTERN,
    # the sum of its steps' rules' limits would be hours; at the paper's robustness resolution a
    # variant takes minutes
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        provenance=get_provenance,
        case_file=get_case_file,
        sweeps=get_variant_sweep_settings,
        orbit_cases=get_variant_orbit_cases,
        continuation=get_continuation_settings,
        sweep_resolution=get_sweep_resolution_dict,
        summary=get_summary_settings,
        systems=get_case_systems,
    script:
        "../scripts/robustness_variant.py"


use rule robustness_variant as robustness_variant_system_b with:
    output:
        **variant_job_outputs(("B",)),
    log:
        **variant_job_logs(("B",)),
    wildcard_constraints:
        case=VARIANTS_B_PATTERN,


# The reuse of the reference's mesh results by the null variants (replicate.results.variant_job),
# held against the general path: the last null variant of the case runs from scratch, and this job
# checks its mesh columns against the reference's and reruns it with the reference's mesh results
# (a failure stops the workflow; setting `robustness.null_check`).
rule robustness_null_check:
    input:
        unpack(get_null_check_inputs),
    output:
        report(
            layout.result("null_check"),
            caption="../report/null_check.rst",
            category="Claims",
            subcategory="Robustness",
        ),
    log:
        layout.log("null_check"),
    benchmark:
        layout.benchmark("null_check")
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    # the axial part of one variant's steps, at the robustness resolution
    resources:
        runtime=lambda wildcards, attempt: 30 * attempt,
        mem_mb=2000,
    params:
        provenance=get_null_check_provenance,
        jobs=get_null_check_jobs,
    script:
        "../scripts/robustness_null_check.py"


rule robustness_table:
    input:
        unpack(get_robustness_reports),
    output:
        csv=report(
            layout.result("robustness_csv"),
            caption="../report/claims_robustness_table.rst",
            category="Claims",
            subcategory="Robustness",
        ),
        md=layout.result("robustness_md"),
    log:
        layout.log("robustness_table"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        provenance=get_provenance,
        settings=get_robustness_settings,
    script:
        "../scripts/robustness_table.py"


rule claims_robustness_figure:
    input:
        layout.result("robustness_csv"),
    output:
        png=report(
            layout.figure("claims_robustness", ext="png"),
            caption="../report/claims_robustness.rst",
            category="Claims",
            subcategory="Robustness",
        ),
        pdf=layout.figure("claims_robustness", ext="pdf"),
    log:
        layout.figure_log("claims_robustness"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        provenance=get_provenance,
    script:
        "../scripts/claims_robustness_figure.py"
