# Two-parameter maps (docs/maps.md): per case, motion class and largest Lyapunov exponent over
# Omega x each axis of the resolution's `maps` settings, and the claim verdicts along it. One job
# per row (one parameter value: a derived case run through the ordinary sweep, orbit, summary
# and claims functions, replicate.maps.row), each cached under results/<case>/maps/<p>=<v>/;
# then per axis the map table, the verdict table with the answer, and the figures.
rule maps:
    input:
        [t for case in MAP_CASES for t in get_maps_targets(case)],


rule map_row:
    input:
        unpack(get_map_row_inputs),
    output:
        case="results/{case}/maps/{parameter}={value}/case.yaml",
        sweep_a="results/{case}/maps/{parameter}={value}/sweep/sweep_A.parquet",
        sweep_b="results/{case}/maps/{parameter}={value}/sweep/sweep_B.parquet",
        summary="results/{case}/maps/{parameter}={value}/tables/comparison_summary.csv",
        report="results/{case}/maps/{parameter}={value}/claims_report.json",
        row="results/{case}/maps/{parameter}={value}/row.json",
    log:
        "logs/{case}/maps/{parameter}={value}.log",
    benchmark:
        "benchmarks/results/rules/{case}/maps/{parameter}={value}.tsv"
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
        value=r"-?[0-9.]+",
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        settings=get_map_row_params,
    script:
        "../scripts/maps_row.py"


rule map_table:
    input:
        unpack(get_map_rows),
    output:
        table=report(
            "results/{case}/maps/map_{parameter}.parquet",
            caption="../report/maps_table.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        csv=report(
            "results/{case}/tables/claims_vs_{parameter}.csv",
            caption="../report/maps_claims_table.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        md=report(
            "results/{case}/claims_vs_{parameter}.md",
            caption="../report/maps_claims_answer.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        json="results/{case}/claims_vs_{parameter}.json",
    log:
        "logs/{case}/maps/map_{parameter}.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
    params:
        case_value=lambda wildcards: CASES[wildcards.case].parameters[
            wildcards.parameter
        ],
    script:
        "../scripts/maps_table.py"


rule map_figure:
    input:
        "results/{case}/maps/map_{parameter}.parquet",
    output:
        png=report(
            "results/{case}/figures/map_{system}_omega_{parameter}.png",
            caption="../report/maps_figure.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        pdf="results/{case}/figures/map_{system}_omega_{parameter}.pdf",
    log:
        "logs/{case}/figures/map_{system}_omega_{parameter}.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
        system=SYSTEM_PATTERN,
    params:
        case_value=lambda wildcards: CASES[wildcards.case].parameters[
            wildcards.parameter
        ],
        axial_level=lambda wildcards: sweep_axial_level(CASES[wildcards.case]),
    script:
        "../scripts/maps_figure.py"


rule map_claims_figure:
    input:
        "results/{case}/tables/claims_vs_{parameter}.csv",
    output:
        png=report(
            "results/{case}/figures/claims_vs_{parameter}.png",
            caption="../report/maps_claims_figure.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        pdf="results/{case}/figures/claims_vs_{parameter}.pdf",
    log:
        "logs/{case}/figures/claims_vs_{parameter}.log",
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
    params:
        case_value=lambda wildcards: CASES[wildcards.case].parameters[
            wildcards.parameter
        ],
    script:
        "../scripts/maps_claims_figure.py"
