# Diagnostics at chosen frequencies: time history, phase portrait, Poincare section, spectrum.


rule diagnostics_figure:
    input:
        unpack(get_diagnostics_inputs),
    output:
        png=report(
            "results/{case}/figures/diagnostics_{system}_{key}.png",
            caption="../report/diagnostics.rst",
            category="Diagnostics",
            subcategory="System {system}",
        ),
        pdf="results/{case}/figures/diagnostics_{system}_{key}.pdf",
    log:
        "logs/{case}/figures/diagnostics_{system}_{key}.log",
    benchmark:
        "benchmarks/results/rules/{case}/figures/diagnostics_{system}_{key}.tsv"
    wildcard_constraints:
        system=SYSTEM_PATTERN,
        key=r"period1|period_n|quasi_periodic|chaotic|omega[0-9.e+-]+",
    resources:
        runtime=lambda wildcards, attempt: 15 * attempt,
    params:
        settings=get_diagnostics_settings,
    script:
        "../scripts/diagnostics_figure.py"
