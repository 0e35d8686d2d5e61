# The decomposition of a case that has a `decomposition:` block (data/cases/decomposition.yaml):
# the change of each summary metric from its reference to its target system, split into factors
# (replicate.results.decomposition), and the paper's claims with each system in the place of B.


rule decomposition:
    input:
        unpack(get_decomposition_inputs),
    output:
        csv=report(
            layout.result("decomposition_csv"),
            caption="../report/decomposition_table.rst",
            category="Decomposition",
        ),
        claims=report(
            layout.result("decomposition_claims"),
            caption="../report/decomposition_claims.rst",
            category="Decomposition",
        ),
        md=layout.result("decomposition_md"),
        readme=report(
            layout.result("readme_decomposition"),
            caption="../report/readme_decomposition.rst",
            category="Decomposition",
        ),
        png=report(
            layout.figure("decomposition", ext="png"),
            caption="../report/decomposition.rst",
            category="Decomposition",
        ),
        pdf=layout.figure("decomposition", ext="pdf"),
    log:
        layout.log("decomposition"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        provenance=get_provenance,
        case=get_decomposition_params,
        summary=get_summary_settings,
        systems=get_case_systems,
    script:
        "../scripts/decomposition.py"
