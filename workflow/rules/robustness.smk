# Robustness of the claim verdicts to the unstated parameters. Each variant of a case is a derived
# case named `<case>/robustness/<variant>`: its case file is written here, and it is swept,
# summarised and judged by the ordinary sweep and claims rules (their outputs land under
# results/<case>/robustness/<variant>/), at the resolution's robustness settings.


rule robustness_variant_case:
    input:
        case="data/cases/{case}.yaml",
    output:
        "results/{case}/robustness/variants/{variant}.yaml",
    log:
        "logs/{case}/robustness/variants/{variant}.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        variant=r"[^/]+",
    params:
        settings=get_variant_settings,
    script:
        "../scripts/robustness_variant_case.py"


rule robustness_table:
    input:
        unpack(get_robustness_reports),
    output:
        csv=report(
            "results/{case}/tables/claims_robustness.csv",
            caption="../report/claims_robustness_table.rst",
            category="Claims",
            subcategory="Robustness",
        ),
        md="results/{case}/tables/claims_robustness.md",
    log:
        "logs/{case}/tables/claims_robustness.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        settings=get_robustness_settings,
    script:
        "../scripts/robustness_table.py"


rule claims_robustness_figure:
    input:
        "results/{case}/tables/claims_robustness.csv",
    output:
        png=report(
            "results/{case}/figures/claims_robustness.png",
            caption="../report/claims_robustness.rst",
            category="Claims",
            subcategory="Robustness",
        ),
        pdf="results/{case}/figures/claims_robustness.pdf",
    log:
        "logs/{case}/figures/claims_robustness.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    script:
        "../scripts/claims_robustness_figure.py"
