# Bifurcation analysis (src/replicate/analysis/orbits/): periodic orbits continued in Omega with
# their Floquet multipliers, seeded from the low-Omega period-1 orbit and from every periodic
# attractor of the sweeps; bifurcation points located; the figure over the sweeps.


rule continuation:
    input:
        unpack(get_continuation_inputs),
    output:
        branches=report(
            layout.result("branches"),
            caption="../report/continuation_branches.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        points=report(
            layout.result("points"),
            caption="../report/bifurcation_points.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        membership=layout.result("membership"),
        validation=report(
            layout.result("validation"),
            caption="../report/continuation_validation.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        jumps=layout.result("jumps"),
    log:
        layout.log("continuation"),
    benchmark:
        layout.benchmark("continuation")
    # the study cases; a robustness variant's analysis is a step of its job (robustness_variant)
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        system=SYSTEM_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        provenance=get_provenance,
        case=get_orbit_case,
        settings=get_continuation_settings,
        sweep_resolution=get_sweep_resolution_dict,
        reused_from=reused_from,
    script:
        "../scripts/continuation.py"


rule figure_continuation:
    input:
        sweep=layout.result("sweep"),
        branches=layout.result("branches"),
        points=layout.result("points"),
    output:
        png=report(
            layout.figure("continuation_{system}", ext="png"),
            caption="../report/continuation.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        pdf=layout.figure("continuation_{system}", ext="pdf"),
    log:
        layout.figure_log("continuation_{system}"),
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    params:
        provenance=get_provenance,
    script:
        "../scripts/figure_continuation.py"


# The frequencies of the basins come from the continuation (where stable orbits coexist): a
# checkpoint, so that the figures, one per frequency, are known once it has run.
checkpoint basins:
    input:
        unpack(get_basin_inputs),
    output:
        # the grids first: the checkpoint's first output is what Snakemake checks for it
        grids=layout.result("basin_grids"),
        table=layout.result("basin_table"),
    log:
        layout.log("basins"),
    benchmark:
        layout.benchmark("basins")
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        provenance=get_provenance,
        case=get_orbit_case,
        settings=get_continuation_settings,
        integrator=get_basin_integrator,
        reused_from=reused_from,
    script:
        "../scripts/basins.py"


rule figure_basins:
    input:
        table=layout.result("basin_table"),
        grids=layout.result("basin_grids"),
    output:
        png=report(
            layout.figure("basins_{system}_omega{omega}", ext="png"),
            caption="../report/basins.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        pdf=layout.figure("basins_{system}_omega{omega}", ext="pdf"),
    log:
        layout.figure_log("basins_{system}_omega{omega}"),
    wildcard_constraints:
        system=SYSTEM_PATTERN,
        omega=r"\d+\.\d{4}",
    params:
        provenance=get_provenance,
    script:
        "../scripts/figure_basins.py"


rule basins_table:
    input:
        get_basin_tables,
    output:
        report(
            layout.result("basins"),
            caption="../report/basins_table.rst",
            category="Bifurcation analysis",
        ),
    log:
        layout.log("basins_table"),
    params:
        provenance=get_provenance,
    script:
        "../scripts/basins_table.py"
