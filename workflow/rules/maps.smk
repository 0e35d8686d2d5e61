# Two-parameter maps (docs/maps.md): per case, motion class and largest Lyapunov exponent over
# Omega x each axis of the resolution's `maps` settings, and the claim verdicts along it. One job
# per row (one parameter value: a derived case run through the ordinary sweep, orbit, summary
# and claims functions, replicate.maps.row), each cached under results/<case>/maps/<p>=<v>/;
# then per axis the map table, the verdict table with the answer, and the figures.
from replicate.maps.grid import MapSettings, MapSettingsError, axis_values, value_name

MAPS_KEY = f"resolutions.{RESOLUTION}.maps"


def _source(key):
    """Where the setting at dotted ``key`` came from (the longest prefix given on the command
    line, else the workflow's config file)."""
    parts = key.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in _SOURCES:
            return _SOURCES[".".join(parts[:n])]
    return "workflow/config.yaml"


def _load_map_settings():
    """The resolution's map settings, checked against every case, before any job."""
    try:
        settings = MapSettings.from_mapping(SETTINGS.get("maps", {}), MAPS_KEY)
        for _case in CASES.values():
            settings.check_case(_case, MAPS_KEY)
    except MapSettingsError as exc:
        raise WorkflowError(f"{_source(MAPS_KEY)}: {exc}\nNothing was run.") from None
    return settings


MAPS = _load_map_settings()
MAP_PARAMETERS = "|".join(re.escape(axis.parameter) for axis in MAPS.axes)


def map_values(case, parameter):
    """{file-name form: value} of the rows of one map of ``case``."""
    values = axis_values(MAPS.axis(parameter), CASES[case].parameters[parameter])
    return {value_name(v): v for v in values}


def map_row_dirs(case, parameter):
    return {
        v: f"results/{case}/maps/{parameter}={name}"
        for name, v in map_values(case, parameter).items()
    }


def get_map_row_params(wildcards):
    """Everything a row depends on: the case's data, the row's value, the sweep resolution,
    the Omega points and the orbit settings (a change of any reruns it; nothing else does)."""
    values = map_values(wildcards.case, wildcards.parameter)
    if wildcards.value not in values:
        raise WorkflowError(
            f"case {wildcards.case!r} has no map row {wildcards.parameter}={wildcards.value}; "
            f"the rows are {', '.join(values)}"
        )
    axis = MAPS.axis(wildcards.parameter)
    orbits = dict(SETTINGS.get("continuation", {}))
    orbits.update(MAPS.continuation)
    return {
        "case": CASES[wildcards.case].as_dict(),
        "value": values[wildcards.value],
        "axis": {
            "parameter": axis.parameter,
            "start": axis.start,
            "stop": axis.stop,
            "step": axis.step,
            "modes": list(axis.modes),
            "orbits": axis.orbits,
        },
        "omega_points": MAPS.omega_points,
        "resolution": get_sweep_resolution().as_dict(),
        "orbit_settings": asdict(OrbitStudySettings.from_mapping(orbits)) if axis.orbits else None,
    }


def get_map_row_inputs(wildcards):
    """The case file, System B's fit setup (its fit domain) and, for a fitted polynomial, the
    fit table."""
    inputs = {
        "case": f"data/cases/{wildcards.case}.yaml",
        "setup": f"results/{wildcards.case}/fit/fit_setup.json",
    }
    system_b = CASES[wildcards.case].settings["backlash"]["system_b"]
    if system_b["coefficients"] == "fitted":
        inputs["fit_results"] = f"results/{wildcards.case}/tables/table1_fit_coefficients.csv"
    return inputs


def get_map_rows(wildcards):
    dirs = map_row_dirs(wildcards.case, wildcards.parameter).values()
    return {
        "rows": [f"{d}/row.json" for d in dirs],
        "sweeps": [f"{d}/sweep/sweep_{s}.parquet" for d in dirs for s in ("A", "B")],
        "reports": [f"{d}/claims_report.json" for d in dirs],
        "claims": "data/published/claims.yaml",
    }


def get_maps_targets(case):
    """The maps of one case: per axis, the two systems' map figures, the map table, the
    verdict table and figure, and the claims report along the axis."""
    out = []
    for axis in MAPS.axes:
        p = axis.parameter
        out += [f"results/{case}/maps/map_{p}.parquet"]
        out += [
            f"results/{case}/figures/map_{s}_omega_{p}.{ext}"
            for s in ("A", "B")
            for ext in ("png", "pdf")
        ]
        out += [
            f"results/{case}/tables/claims_vs_{p}.csv",
            f"results/{case}/figures/claims_vs_{p}.png",
            f"results/{case}/figures/claims_vs_{p}.pdf",
            f"results/{case}/claims_vs_{p}.md",
            f"results/{case}/claims_vs_{p}.json",
        ]
    return out


rule maps:
    input:
        [t for case in CASES for t in get_maps_targets(case)],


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
        case_value=lambda wildcards: CASES[wildcards.case].parameters[wildcards.parameter],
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
        system="A|B",
    params:
        case_value=lambda wildcards: CASES[wildcards.case].parameters[wildcards.parameter],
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
        case_value=lambda wildcards: CASES[wildcards.case].parameters[wildcards.parameter],
    script:
        "../scripts/maps_claims_figure.py"
