# Diagnostics at chosen frequencies: time history, phase portrait, Poincare section, spectrum.


rule diagnostics_figure:
    input:
        unpack(get_diagnostics_inputs),
    output:
        png=report(
            layout.figure("diagnostics_{system}_{key}", ext="png"),
            caption="../report/diagnostics.rst",
            category="Diagnostics",
            subcategory="System {system}",
        ),
        pdf=layout.figure("diagnostics_{system}_{key}", ext="pdf"),
    log:
        layout.figure_log("diagnostics_{system}_{key}"),
    benchmark:
        layout.benchmark("diagnostics")
    wildcard_constraints:
        system=SYSTEM_PATTERN,
        key=r"period1|period_n|quasi_periodic|chaotic|omega[0-9.e+-]+",
    resources:
        runtime=lambda wildcards, attempt: 15 * attempt,
    params:
        provenance=get_provenance,
        settings=get_diagnostics_settings,
    script:
        "../scripts/diagnostics_figure.py"
