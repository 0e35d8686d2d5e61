# The comparative summary of the sweeps of a case's systems, and the paper's claims judged on it.


rule comparison_summary:
    input:
        unpack(get_summary_inputs),
    output:
        csv=report(
            "results/{case}/tables/comparison_summary.csv",
            caption="../report/comparison_summary.rst",
            category="Claims",
            subcategory="Comparative summary: {case}",
        ),
        md="results/{case}/tables/comparison_summary.md",
        json="results/{case}/tables/comparison_summary.json",
    log:
        "logs/{case}/tables/comparison_summary.log",
    # the study cases; a robustness variant's summary and report are steps of its job
    # (robustness_variant)
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        settings=get_summary_settings,
        systems=get_case_systems,
    script:
        "../scripts/comparison_summary.py"


rule claims_report:
    input:
        summary="results/{case}/tables/comparison_summary.csv",
        claims="data/published/claims.yaml",
        schema="workflow/schemas/claims.schema.yaml",
    # update(): Snakemake keeps the previous report while the job runs (it is replaced by the
    # atomic rename of a whole new one) and restores it if the job fails; claims.yaml itself is
    # validated when the workflow is parsed, before any job.
    output:
        md=update(
            report(
                "results/{case}/claims_report.md",
                caption="../report/claims_report.rst",
                category="Claims",
                subcategory="Verdicts: {case}",
            )
        ),
        json=update("results/{case}/claims_report.json"),
    log:
        "logs/{case}/claims_report.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    script:
        "../scripts/claims_report.py"


rule readme_results:
    input:
        summary="results/{case}/tables/comparison_summary.csv",
        report="results/{case}/claims_report.json",
    output:
        readme=report(
            "results/{case}/readme_results.md",
            caption="../report/readme_results.rst",
            category="Claims",
            subcategory="Verdicts: {case}",
        ),
        doc=report(
            "results/{case}/claims_doc_results.md",
            caption="../report/claims_doc_results.rst",
            category="Claims",
            subcategory="Verdicts: {case}",
        ),
    log:
        "logs/{case}/readme_results.log",
    script:
        "../scripts/readme_results.py"
