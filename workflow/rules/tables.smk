# Table 1 (fit coefficients against the printed digits, fit quality) and Table 2 (parameters).


rule table1:
    input:
        parameters="data/published/parameters.yaml",
        table1="data/published/table1_coefficients.csv",
        adopted="data/published/adopted_polynomial.csv",
        setup="results/{case}/fit/fit_setup.json",
    output:
        csv=report(
            "results/{case}/tables/table1_fit_coefficients.csv",
            caption="../report/table1_fit_coefficients.rst",
            category="Table 1: polynomial fits",
        ),
        md="results/{case}/tables/table1_fit_coefficients.md",
        quality_csv=report(
            "results/{case}/tables/table1_fit_quality.csv",
            caption="../report/table1_fit_quality.rst",
            category="Table 1: polynomial fits",
        ),
        quality_md="results/{case}/tables/table1_fit_quality.md",
    log:
        "logs/{case}/table1.log",
    params:
        fit=get_fit_settings,
    script:
        "../scripts/table1.py"


rule table1_check:
    input:
        table="results/{case}/tables/table1_fit_coefficients.csv",
    output:
        ok=report(
            "results/{case}/tables/table1_check.ok",
            caption="../report/table1_check.rst",
            category="Table 1: polynomial fits",
        ),
    log:
        "logs/{case}/table1_check.log",
    params:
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
            "results/{case}/tables/table2_parameters.csv",
            caption="../report/table2_parameters.rst",
            category="Table 2: parameters",
        ),
        md="results/{case}/tables/table2_parameters.md",
    log:
        "logs/{case}/table2.log",
    script:
        "../scripts/table2.py"
