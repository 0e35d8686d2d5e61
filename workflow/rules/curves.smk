# Bifurcation curves in (Omega, e_a) (docs/bifurcations.md, "Bifurcation curves in (Omega,
# e_a)"): per case with an e_a map, the fold, doubling and grazing curves of the period-1 and
# period-2 orbits of both systems, started from the located points of the case's analysis and of
# every map row (replicate.maps.curves), their checks against the rows, the claims' thresholds,
# and the figures over the maps.
rule curves:
    input:
        [t for case in CURVE_CASES for t in get_curves_targets(case)],


rule bifurcation_curves:
    input:
        unpack(get_curves_inputs),
    output:
        curves_a="results/{case}/curves/curves_A.parquet",
        curves_b="results/{case}/curves/curves_B.parquet",
        summary=report(
            "results/{case}/tables/bifurcation_curves.csv",
            caption="../report/curves_table.rst",
            category="Bifurcation curves",
        ),
        codim2=report(
            "results/{case}/tables/codim2_points.csv",
            caption="../report/curves_codim2.rst",
            category="Bifurcation curves",
        ),
        thresholds=report(
            "results/{case}/tables/claim_thresholds.csv",
            caption="../report/curves_thresholds.rst",
            category="Bifurcation curves",
        ),
        validation="results/{case}/curves/validation.json",
    log:
        "logs/{case}/curves/bifurcation_curves.log",
    benchmark:
        "benchmarks/results/rules/{case}/curves/bifurcation_curves.tsv"
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        settings=get_curves_params,
    script:
        "../scripts/bifurcation_curves.py"


rule curves_figures:
    input:
        curves_a="results/{case}/curves/curves_A.parquet",
        curves_b="results/{case}/curves/curves_B.parquet",
        codim2="results/{case}/tables/codim2_points.csv",
        thresholds="results/{case}/tables/claim_thresholds.csv",
        map="results/{case}/maps/map_e_a.parquet",
        verdicts="results/{case}/tables/claims_vs_e_a.csv",
    output:
        map_a_png=report(
            "results/{case}/figures/map_A_omega_e_a_curves.png",
            caption="../report/curves_map_figure.rst",
            category="Bifurcation curves",
        ),
        map_a_pdf="results/{case}/figures/map_A_omega_e_a_curves.pdf",
        map_b_png=report(
            "results/{case}/figures/map_B_omega_e_a_curves.png",
            caption="../report/curves_map_figure.rst",
            category="Bifurcation curves",
        ),
        map_b_pdf="results/{case}/figures/map_B_omega_e_a_curves.pdf",
        ab_png=report(
            "results/{case}/figures/curves_A_B.png",
            caption="../report/curves_ab_figure.rst",
            category="Bifurcation curves",
        ),
        ab_pdf="results/{case}/figures/curves_A_B.pdf",
        strip_png=report(
            "results/{case}/figures/claims_vs_e_a_thresholds.png",
            caption="../report/curves_strip_figure.rst",
            category="Bifurcation curves",
        ),
        strip_pdf="results/{case}/figures/claims_vs_e_a_thresholds.pdf",
    log:
        "logs/{case}/figures/curves.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        case_value=lambda wildcards: CASES[wildcards.case].parameters[CURVE_PARAMETER],
        axial_level=lambda wildcards: sweep_axial_level(CASES[wildcards.case]),
    script:
        "../scripts/curves_figures.py"
