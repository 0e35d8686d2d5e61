# Bifurcation curves in (Omega, e_a) (docs/bifurcations.md, "Bifurcation curves in (Omega,
# e_a)"): per case with an e_a map, the fold, doubling and grazing curves of the period-1 and
# period-2 orbits of both systems, started from the located points of the case's analysis and of
# every map row (replicate.results.maps.curves), their checks against the rows, the claims'
# thresholds, and the figures over the maps.
rule curves:
    input:
        PLAN.all_curves_targets(),


rule bifurcation_curves:
    input:
        unpack(get_curves_inputs),
    output:
        curves_a=layout.result("curves", system="A"),
        curves_b=layout.result("curves", system="B"),
        summary=report(
            layout.result("curves_table"),
            caption="../report/curves_table.rst",
            category="Bifurcation curves",
        ),
        codim2=report(
            layout.result("codim2"),
            caption="../report/curves_codim2.rst",
            category="Bifurcation curves",
        ),
        thresholds=report(
            layout.result("claim_thresholds"),
            caption="../report/curves_thresholds.rst",
            category="Bifurcation curves",
        ),
        validation=report(
            layout.result("curves_validation"),
            caption="../report/curves_validation.rst",
            category="Bifurcation curves",
        ),
    log:
        layout.log("curves"),
    benchmark:
        layout.benchmark("curves")
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        provenance=get_provenance,
        settings=get_curves_params,
    script:
        "../scripts/bifurcation_curves.py"


rule curves_figures:
    input:
        curves_a=layout.result("curves", system="A"),
        curves_b=layout.result("curves", system="B"),
        codim2=layout.result("codim2"),
        thresholds=layout.result("claim_thresholds"),
        map=layout.result("map_table", parameter=PLAN.CURVE_PARAMETER),
        verdicts=layout.result("map_claims_csv", parameter=PLAN.CURVE_PARAMETER),
    output:
        map_a_png=report(
            layout.figure("map_A_omega_e_a_curves", ext="png"),
            caption="../report/curves_map_figure.rst",
            category="Bifurcation curves",
        ),
        map_a_pdf=layout.figure("map_A_omega_e_a_curves", ext="pdf"),
        map_b_png=report(
            layout.figure("map_B_omega_e_a_curves", ext="png"),
            caption="../report/curves_map_figure.rst",
            category="Bifurcation curves",
        ),
        map_b_pdf=layout.figure("map_B_omega_e_a_curves", ext="pdf"),
        ab_png=report(
            layout.figure("curves_A_B", ext="png"),
            caption="../report/curves_ab_figure.rst",
            category="Bifurcation curves",
        ),
        ab_pdf=layout.figure("curves_A_B", ext="pdf"),
        strip_png=report(
            layout.figure("claims_vs_e_a_thresholds", ext="png"),
            caption="../report/curves_strip_figure.rst",
            category="Bifurcation curves",
        ),
        strip_pdf=layout.figure("claims_vs_e_a_thresholds", ext="pdf"),
    log:
        layout.figure_log("curves"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
    params:
        provenance=get_provenance,
        case_value=get_curves_case_value,
        axial_level=get_curves_axial_level,
    script:
        "../scripts/curves_figures.py"
