# Figures of the frequency sweeps: bifurcation diagrams, largest Lyapunov exponents, A vs B.


rule figure_bifurcation:
    input:
        "results/{case}/sweep/sweep_{system}.parquet",
    output:
        png=report(
            "results/{case}/figures/bifurcation_{system}.png",
            caption="../report/bifurcation.rst",
            category="Frequency sweeps",
            subcategory="System {system}",
        ),
        pdf="results/{case}/figures/bifurcation_{system}.pdf",
    log:
        "logs/{case}/figures/bifurcation_{system}.log",
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    params:
        resolution=get_sweep_resolution_text,
    script:
        "../scripts/figure_bifurcation.py"


rule figure_lle:
    input:
        "results/{case}/sweep/sweep_{system}.parquet",
    output:
        png=report(
            "results/{case}/figures/lle_{system}.png",
            caption="../report/lle.rst",
            category="Frequency sweeps",
            subcategory="System {system}",
        ),
        pdf="results/{case}/figures/lle_{system}.pdf",
    log:
        "logs/{case}/figures/lle_{system}.log",
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    params:
        resolution=get_sweep_resolution_text,
        axial_level=get_axial_level,
    script:
        "../scripts/figure_lle.py"


rule figure_comparison:
    input:
        a="results/{case}/sweep/sweep_A.parquet",
        b="results/{case}/sweep/sweep_B.parquet",
    output:
        png=report(
            "results/{case}/figures/comparison_AB.png",
            caption="../report/comparison_AB.rst",
            category="Frequency sweeps",
            subcategory="Systems A and B",
        ),
        pdf="results/{case}/figures/comparison_AB.pdf",
    log:
        "logs/{case}/figures/comparison_AB.log",
    params:
        resolution=get_sweep_resolution_text,
        axial_level=get_axial_level,
    script:
        "../scripts/figure_comparison.py"
