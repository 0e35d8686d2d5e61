# Two-parameter maps (docs/maps.md): per case, motion class and largest Lyapunov exponent over
# Omega x each axis of the resolution's `maps` settings, and the claim verdicts along it. One job
# per row (one parameter value: a derived case run through the ordinary sweep, orbit, summary
# and claims functions, replicate.results.maps.row), each cached under results/<case>/maps/<p>=<v>/;
# then per axis the map table, the verdict table with the answer, and the figures.
rule maps:
    input:
        PLAN.all_map_targets(),


rule map_row:
    input:
        unpack(get_map_row_inputs),
    output:
        case=layout.result("map_row_case"),
        sweep_a=layout.map_row_file("sweep", system="A"),
        sweep_b=layout.map_row_file("sweep", system="B"),
        summary=layout.map_row_file("summary_csv"),
        report=layout.map_row_file("report_json"),
        row=layout.result("map_row"),
    log:
        layout.log("map_row"),
    benchmark:
        layout.benchmark("map_row")
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
        value=r"-?[0-9.]+",
    resources:
        runtime=lambda wildcards, attempt: 60 * attempt,
        mem_mb=2000,
    params:
        provenance=get_map_row_provenance,
        settings=get_map_row_params,
    script:
        "../scripts/maps_row.py"


rule map_table:
    input:
        unpack(get_map_rows),
    output:
        table=report(
            layout.result("map_table"),
            caption="../report/maps_table.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        csv=report(
            layout.result("map_claims_csv"),
            caption="../report/maps_claims_table.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        md=report(
            layout.result("map_claims_md"),
            caption="../report/maps_claims_answer.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        json=layout.result("map_claims_json"),
    log:
        layout.log("map_table"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
    params:
        provenance=get_provenance,
        case_value=get_map_case_value,
    script:
        "../scripts/maps_table.py"


rule map_figure:
    input:
        layout.result("map_table"),
    output:
        png=report(
            layout.figure("map_{system}_omega_{parameter}", ext="png"),
            caption="../report/maps_figure.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        pdf=layout.figure("map_{system}_omega_{parameter}", ext="pdf"),
    log:
        layout.figure_log("map_{system}_omega_{parameter}"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
        system=SYSTEM_PATTERN,
    params:
        provenance=get_provenance,
        case_value=get_map_case_value,
        axial_level=get_axial_level,
    script:
        "../scripts/maps_figure.py"


rule map_claims_figure:
    input:
        layout.result("map_claims_csv"),
    output:
        png=report(
            layout.figure("claims_vs_{parameter}", ext="png"),
            caption="../report/maps_claims_figure.rst",
            category="Maps",
            subcategory="{parameter}",
        ),
        pdf=layout.figure("claims_vs_{parameter}", ext="pdf"),
    log:
        layout.figure_log("claims_vs_{parameter}"),
    wildcard_constraints:
        case=BASE_CASE_PATTERN,
        parameter=MAP_PARAMETERS,
    params:
        provenance=get_provenance,
        case_value=get_map_case_value,
    script:
        "../scripts/maps_claims_figure.py"
