# Recovery of the paper's polynomial-fit set-up and the figure of the backlash functions.


rule fit_setup:
    input:
        table1="data/published/table1_coefficients.csv",
    output:
        setup=report(
            layout.result("fit_setup"),
            caption="../report/fit_setup.rst",
            category="Table 1: polynomial fits",
        ),
    log:
        layout.log("fit_setup"),
    benchmark:
        layout.benchmark("fit_setup")
    resources:
        runtime=lambda wildcards, attempt: 15 * attempt,
    params:
        provenance=get_provenance,
        fit=get_fit_settings,
    script:
        "../scripts/fit_setup.py"


rule backlash_figure:
    input:
        case=get_case_file,
        extended=get_extended_case_files,
        parameters="data/published/parameters.yaml",
        adopted="data/published/adopted_polynomial.csv",
        setup=layout.result("fit_setup"),
        table1=layout.result("table1_csv"),
    output:
        png=report(
            layout.result("backlash_png"),
            caption="../report/backlash_functions.rst",
            category="Backlash functions",
        ),
        pdf=layout.result("backlash_pdf"),
    log:
        layout.log("backlash_figure"),
    params:
        provenance=get_provenance,
    script:
        "../scripts/backlash_figure.py"
