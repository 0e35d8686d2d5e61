# Bifurcation analysis (src/replicate/orbits/): periodic orbits continued in Omega with their
# Floquet multipliers, seeded from the low-Omega period-1 orbit and from every periodic
# attractor of the sweeps; bifurcation points located; the figure over the sweeps.


rule continuation:
    input:
        unpack(get_continuation_inputs),
    output:
        branches=report(
            "results/{case}/continuation/branches_{system}.parquet",
            caption="../report/continuation_branches.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        points=report(
            "results/{case}/tables/bifurcation_points_{system}.csv",
            caption="../report/bifurcation_points.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        membership="results/{case}/continuation/membership_{system}.csv",
        validation=report(
            "results/{case}/continuation/validation_{system}.json",
            caption="../report/continuation_validation.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        jumps="results/{case}/continuation/sweep_jumps_{system}.csv",
    log:
        "logs/{case}/continuation/{system}.log",
    benchmark:
        "benchmarks/results/rules/{case}/continuation_{system}.tsv"
    # the study cases; a robustness variant's analysis is a step of its job (robustness_variant)
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        system=SYSTEM_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        case=get_orbit_case,
        settings=get_continuation_settings,
        sweep_resolution=get_sweep_resolution_dict,
        reused_from=reused_from,
    script:
        "../scripts/continuation.py"


rule figure_continuation:
    input:
        sweep="results/{case}/sweep/sweep_{system}.parquet",
        branches="results/{case}/continuation/branches_{system}.parquet",
        points="results/{case}/tables/bifurcation_points_{system}.csv",
    output:
        png=report(
            "results/{case}/figures/continuation_{system}.png",
            caption="../report/continuation.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        pdf="results/{case}/figures/continuation_{system}.pdf",
    log:
        "logs/{case}/figures/continuation_{system}.log",
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    script:
        "../scripts/figure_continuation.py"


# The frequencies of the basins come from the continuation (where stable orbits coexist): a
# checkpoint, so that the figures, one per frequency, are known once it has run.
checkpoint basins:
    input:
        unpack(get_basin_inputs),
    output:
        # the grids first: the checkpoint's first output is what Snakemake checks for it
        grids="results/{case}/continuation/basins_{system}.parquet",
        table="results/{case}/tables/basins_{system}.csv",
    log:
        "logs/{case}/continuation/basins_{system}.log",
    benchmark:
        "benchmarks/results/rules/{case}/basins_{system}.tsv"
    wildcard_constraints:
        system=SYSTEM_PATTERN,
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        case=get_orbit_case,
        settings=get_continuation_settings,
        reused_from=reused_from,
    script:
        "../scripts/basins.py"


rule figure_basins:
    input:
        table="results/{case}/tables/basins_{system}.csv",
        grids="results/{case}/continuation/basins_{system}.parquet",
    output:
        png=report(
            "results/{case}/figures/basins_{system}_omega{omega}.png",
            caption="../report/basins.rst",
            category="Bifurcation analysis",
            subcategory="System {system}",
        ),
        pdf="results/{case}/figures/basins_{system}_omega{omega}.pdf",
    log:
        "logs/{case}/figures/basins_{system}_omega{omega}.log",
    wildcard_constraints:
        system=SYSTEM_PATTERN,
        omega=r"\d+\.\d{4}",
    script:
        "../scripts/figure_basins.py"


rule basins_table:
    input:
        lambda wildcards: expand(
            "results/{case}/tables/basins_{system}.csv",
            case=wildcards.case,
            system=case_systems(wildcards.case),
        ),
    output:
        report(
            "results/{case}/tables/basins.csv",
            caption="../report/basins_table.rst",
            category="Bifurcation analysis",
        ),
    log:
        "logs/{case}/tables/basins.log",
    script:
        "../scripts/basins_table.py"
