# Diagnostics at chosen frequencies: time history, phase portrait, Poincare section, spectrum.
# The points picked by class (period1, period_n, quasi_periodic, chaotic) are one job per
# system: the four figures read the same sweep table and kernels, and a job's start-up (imports,
# kernels loaded from numba's cache) is most of what one figure costs. The frequencies a case
# lists are one job each.


rule diagnostics_class_figures:
    input:
        unpack(get_diagnostics_inputs),
    output:
        png_period1=diagnostics_class_figure("period1", "png"),
        pdf_period1=diagnostics_class_figure("period1", "pdf"),
        png_period_n=diagnostics_class_figure("period_n", "png"),
        pdf_period_n=diagnostics_class_figure("period_n", "pdf"),
        png_quasi_periodic=diagnostics_class_figure("quasi_periodic", "png"),
        pdf_quasi_periodic=diagnostics_class_figure("quasi_periodic", "pdf"),
        png_chaotic=diagnostics_class_figure("chaotic", "png"),
        pdf_chaotic=diagnostics_class_figure("chaotic", "pdf"),
    log:
        layout.figure_log("diagnostics_{system}_classes"),
    benchmark:
        layout.benchmark("diagnostics_classes")
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 30 * attempt,
    params:
        provenance=get_provenance,
        settings=get_diagnostics_settings,
    script:
        "../scripts/diagnostics_class_figures.py"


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
        key=r"omega[0-9.e+-]+",
    resources:
        runtime=lambda wildcards, attempt: 15 * attempt,
    params:
        provenance=get_provenance,
        settings=get_diagnostics_settings,
    script:
        "../scripts/diagnostics_figure.py"
