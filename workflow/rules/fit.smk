# Recovery of the paper's polynomial-fit set-up and the figure of the backlash functions.


rule fit_setup:
    input:
        table1="data/published/table1_coefficients.csv",
    output:
        setup=report(
            "results/{case}/fit/fit_setup.json",
            caption="../report/fit_setup.rst",
            category="Table 1: polynomial fits",
        ),
    log:
        "logs/{case}/fit_setup.log",
    benchmark:
        "benchmarks/results/rules/{case}/fit_setup.tsv"
    resources:
        runtime=lambda wildcards, attempt: 15 * attempt,
    params:
        fit=get_fit_settings,
    script:
        "../scripts/fit_setup.py"


rule backlash_figure:
    input:
        case=get_case_file,
        extended=get_extended_case_files,
        parameters="data/published/parameters.yaml",
        adopted="data/published/adopted_polynomial.csv",
        setup="results/{case}/fit/fit_setup.json",
        table1="results/{case}/tables/table1_fit_coefficients.csv",
    output:
        png=report(
            "results/{case}/figures/backlash_functions.png",
            caption="../report/backlash_functions.rst",
            category="Backlash functions",
        ),
        pdf="results/{case}/figures/backlash_functions.pdf",
    log:
        "logs/{case}/backlash_figure.log",
    script:
        "../scripts/backlash_figure.py"
