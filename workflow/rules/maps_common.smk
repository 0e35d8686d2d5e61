# Input and params functions of the two-parameter maps (rules in maps.smk, docs/maps.md): calls
# into the run's plan (replicate.study.plan.RunPlan, whose `maps` settings were checked against
# every case before any job).
MAPS = PLAN.maps
#: The cases whose maps are built (`studies.maps` of the case file).
MAP_CASES = PLAN.map_cases


def get_map_row_params(wildcards):
    return PLAN.map_row_params(wildcards.case, wildcards.parameter, wildcards.value)


def get_map_row_inputs(wildcards):
    return _ancient_case(PLAN.map_row_inputs(wildcards.case))


def get_map_rows(wildcards):
    return PLAN.map_rows(wildcards.case, wildcards.parameter)


def get_map_case_value(wildcards):
    return CASES[wildcards.case].parameters[wildcards.parameter]


def get_maps_targets(case):
    return PLAN.maps_targets(case)


def get_map_row_provenance(wildcards):
    return PLAN.provenance(wildcards.case, map_row=True)
