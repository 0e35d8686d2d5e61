# Figures of the frequency sweeps: bifurcation diagrams, largest Lyapunov exponents, A vs B.


rule figure_bifurcation:
    input:
        layout.result("sweep"),
    output:
        png=report(
            layout.figure("bifurcation_{system}", ext="png"),
            caption="../report/bifurcation.rst",
            category="Frequency sweeps",
            subcategory="System {system}",
        ),
        pdf=layout.figure("bifurcation_{system}", ext="pdf"),
    log:
        layout.figure_log("bifurcation_{system}"),
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    params:
        provenance=get_provenance,
        resolution=get_sweep_resolution_text,
    script:
        "../scripts/figure_bifurcation.py"


rule figure_lle:
    input:
        layout.result("sweep"),
    output:
        png=report(
            layout.figure("lle_{system}", ext="png"),
            caption="../report/lle.rst",
            category="Frequency sweeps",
            subcategory="System {system}",
        ),
        pdf=layout.figure("lle_{system}", ext="pdf"),
    log:
        layout.figure_log("lle_{system}"),
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    params:
        provenance=get_provenance,
        resolution=get_sweep_resolution_text,
        axial_level=get_axial_level,
    script:
        "../scripts/figure_lle.py"


rule figure_comparison:
    input:
        a=layout.result("sweep", system="A"),
        b=layout.result("sweep", system="B"),
    output:
        png=report(
            layout.figure("comparison_AB", ext="png"),
            caption="../report/comparison_AB.rst",
            category="Frequency sweeps",
            subcategory="Systems A and B",
        ),
        pdf=layout.figure("comparison_AB", ext="pdf"),
    log:
        layout.figure_log("comparison_AB"),
    params:
        provenance=get_provenance,
        resolution=get_sweep_resolution_text,
        axial_level=get_axial_level,
    script:
        "../scripts/figure_comparison.py"
