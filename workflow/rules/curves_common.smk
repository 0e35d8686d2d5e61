# Settings and input functions of the bifurcation curves (rules in curves.smk,
# docs/bifurcations.md, "Bifurcation curves in (Omega, e_a)"): the cases whose e_a map carries
# orbits, and the `get_*` functions of the curve rules.
CURVE_PARAMETER = "e_a"
CURVE_CASES = [
    case
    for case in MAP_CASES
    if any(axis.parameter == CURVE_PARAMETER and axis.orbits for axis in MAPS.axes)
]


def get_curves_inputs(wildcards):
    dirs = map_row_dirs(wildcards.case, CURVE_PARAMETER)
    inputs = {
        "case_points": [
            f"results/{wildcards.case}/tables/bifurcation_points_{s}.csv" for s in "AB"
        ],
        # a row's bifurcation tables are written by its job before its row.json (map_row
        # declares only what every axis's rows write; the tables exist on axes with orbits)
        "rows": [f"{d}/row.json" for d in dirs.values()],
        "verdicts": f"results/{wildcards.case}/tables/claims_vs_{CURVE_PARAMETER}.csv",
        **get_map_row_inputs(wildcards),
    }
    return inputs


def get_curves_params(wildcards):
    """The case, the map's e_a rows and range, the orbit settings of the rows."""
    axis = MAPS.axis(CURVE_PARAMETER)
    orbits = dict(SETTINGS.get("continuation", {}))
    orbits.update(MAPS.continuation)
    return {
        "case": CASES[wildcards.case].as_dict(),
        "rows": {
            str(v): d for v, d in map_row_dirs(wildcards.case, CURVE_PARAMETER).items()
        },
        "e_a_range": [axis.start, axis.stop],
        "orbit_settings": asdict(OrbitStudySettings.from_mapping(orbits)),
    }


def get_curves_targets(case):
    out = [
        f"results/{case}/tables/claim_thresholds.csv",
        f"results/{case}/tables/bifurcation_curves.csv",
        f"results/{case}/tables/codim2_points.csv",
        f"results/{case}/curves/validation.json",
    ]
    out += [
        f"results/{case}/figures/{stem}.{ext}"
        for stem in (
            "map_A_omega_e_a_curves",
            "map_B_omega_e_a_curves",
            "curves_A_B",
            "claims_vs_e_a_thresholds",
        )
        for ext in ("png", "pdf")
    ]
    return out
