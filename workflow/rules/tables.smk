# Table 1 (fit coefficients against the printed digits, fit quality) and Table 2 (parameters).


rule table1:
    input:
        parameters="data/published/parameters.yaml",
        table1="data/published/table1_coefficients.csv",
        adopted="data/published/adopted_polynomial.csv",
        setup=layout.result("fit_setup"),
    output:
        csv=report(
            layout.result("table1_csv"),
            caption="../report/table1_fit_coefficients.rst",
            category="Table 1: polynomial fits",
        ),
        md=layout.result("table1_md"),
        quality_csv=report(
            layout.result("fit_quality_csv"),
            caption="../report/table1_fit_quality.rst",
            category="Table 1: polynomial fits",
        ),
        quality_md=layout.result("fit_quality_md"),
    log:
        layout.log("table1"),
    params:
        provenance=get_provenance,
        fit=get_fit_settings,
    script:
        "../scripts/table1.py"


rule table1_check:
    input:
        table=layout.result("table1_csv"),
    output:
        ok=report(
            layout.result("table1_check"),
            caption="../report/table1_check.rst",
            category="Table 1: polynomial fits",
        ),
    log:
        layout.log("table1_check"),
    params:
        provenance=get_provenance,
        fitted=get_fitted_systems,
    script:
        "../scripts/table1_check.py"


rule table2:
    input:
        case=get_case_file,
        extended=get_extended_case_files,
        parameters="data/published/parameters.yaml",
    output:
        csv=report(
            layout.result("table2_csv"),
            caption="../report/table2_parameters.rst",
            category="Table 2: parameters",
        ),
        md=layout.result("table2_md"),
    log:
        layout.log("table2"),
    params:
        provenance=get_provenance,
    script:
        "../scripts/table2.py"
