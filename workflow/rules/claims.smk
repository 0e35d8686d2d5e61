# The comparative summary of the sweeps of a case's systems, and the paper's claims judged on it.


rule comparison_summary:
    input:
        unpack(get_summary_inputs),
    output:
        csv=report(
            layout.result("summary_csv"),
            caption="../report/comparison_summary.rst",
            category="Claims",
            subcategory="Comparative summary: {case}",
        ),
        md=layout.result("summary_md"),
        json=layout.result("summary_json"),
    log:
        layout.log("summary"),
    # the study cases; a robustness variant's summary and report are steps of its job
    # (robustness_variant)
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        provenance=get_provenance,
        settings=get_summary_settings,
        systems=get_case_systems,
    script:
        "../scripts/comparison_summary.py"


rule claims_report:
    input:
        summary=layout.result("summary_csv"),
        claims="data/published/claims.yaml",
        schema="workflow/schemas/claims.schema.yaml",
    # update(): Snakemake keeps the previous report while the job runs (it is replaced by the
    # atomic rename of a whole new one) and restores it if the job fails; claims.yaml itself is
    # validated when the workflow is parsed, before any job.
    output:
        md=update(
            report(
                layout.result("report_md"),
                caption="../report/claims_report.rst",
                category="Claims",
                subcategory="Verdicts: {case}",
            )
        ),
        json=update(layout.result("report_json")),
    log:
        layout.log("report"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        provenance=get_provenance,
    script:
        "../scripts/claims_report.py"


rule readme_results:
    input:
        summary=layout.result("summary_csv"),
        report=layout.result("report_json"),
    output:
        readme=report(
            layout.result("readme_results"),
            caption="../report/readme_results.rst",
            category="Claims",
            subcategory="Verdicts: {case}",
        ),
        doc=report(
            layout.result("claims_doc_results"),
            caption="../report/claims_doc_results.rst",
            category="Claims",
            subcategory="Verdicts: {case}",
        ),
    log:
        layout.log("readme_results"),
    params:
        provenance=get_provenance,
    script:
        "../scripts/readme_results.py"
