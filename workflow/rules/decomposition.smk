# The decomposition of a case that has a `decomposition:` block (data/cases/decomposition.yaml):
# the change of each summary metric from its reference to its target system, split into factors
# (replicate.decomposition), and the paper's claims with each system in the place of B.


rule decomposition:
    input:
        unpack(get_decomposition_inputs),
    output:
        csv=report(
            "results/{case}/tables/decomposition.csv",
            caption="../report/decomposition_table.rst",
            category="Decomposition",
        ),
        claims=report(
            "results/{case}/tables/decomposition_claims.csv",
            caption="../report/decomposition_claims.rst",
            category="Decomposition",
        ),
        md="results/{case}/tables/decomposition.md",
        readme=report(
            "results/{case}/readme_decomposition.md",
            caption="../report/readme_decomposition.rst",
            category="Decomposition",
        ),
        png=report(
            "results/{case}/figures/decomposition.png",
            caption="../report/decomposition.rst",
            category="Decomposition",
        ),
        pdf="results/{case}/figures/decomposition.pdf",
    log:
        "logs/{case}/decomposition.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        case=get_decomposition_params,
        summary=get_summary_settings,
        systems=get_case_systems,
    script:
        "../scripts/decomposition.py"
