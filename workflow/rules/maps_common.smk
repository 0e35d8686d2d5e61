# Settings and input functions of the two-parameter maps (rules in maps.smk, docs/maps.md):
# the resolution's `maps` settings checked against every case before any job, and the `get_*`
# functions of the map rules.
from replicate.maps.grid import MapSettings, MapSettingsError, axis_values, value_name
from replicate.settings.workflow import value_source

MAPS_KEY = f"resolutions.{RESOLUTION}.maps"


def _load_map_settings():
    """The resolution's map settings, checked against every case, before any job; a problem is
    blamed on where its key was given (a --configfile, --config, else workflow/config.yaml).
    """
    try:
        settings = MapSettings.from_mapping(SETTINGS.get("maps", {}), MAPS_KEY)
        for _case in CASES.values():
            if _case.settings["studies"]["maps"]:
                settings.check_case(_case, MAPS_KEY)
    except MapSettingsError as exc:
        named = re.search(r"key `([^`]+)`", str(exc))
        where = value_source(
            _SOURCES, named.group(1) if named else MAPS_KEY, "workflow/config.yaml"
        )
        raise WorkflowError(f"{where}: {exc}\nNothing was run.") from None
    return settings


MAPS = _load_map_settings()
#: The cases whose maps are built (`studies.maps` of the case file).
MAP_CASES = [name for name, case in CASES.items() if case.settings["studies"]["maps"]]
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
    the Omega points and the orbit settings (a change of any reruns it; nothing else does).
    """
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
        "orbit_settings": (
            asdict(OrbitStudySettings.from_mapping(orbits)) if axis.orbits else None
        ),
    }


def get_map_row_inputs(wildcards):
    """The case file, System B's fit setup (its fit domain) and, for a fitted polynomial, the
    fit table."""
    inputs = {
        "case": f"data/cases/{wildcards.case}.yaml",
        "extended": get_extended_case_files(wildcards),
        "setup": f"results/{wildcards.case}/fit/fit_setup.json",
    }
    # what each system's function is built from, as for its sweeps (a case with maps has the
    # paper's systems A and B; replicate.case_loading checks it)
    for system in CASES[wildcards.case].system_names:
        inputs.update(get_sweep_inputs(_with_system(wildcards, system)))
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
