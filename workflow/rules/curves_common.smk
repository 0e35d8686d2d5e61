# Input and params functions of the bifurcation curves (rules in curves.smk,
# docs/bifurcations.md, "Bifurcation curves in (Omega, e_a)"): calls into the run's plan.
#: The cases whose e_a map traces orbits.
CURVE_CASES = PLAN.curve_cases


def get_curves_inputs(wildcards):
    return _ancient_case(PLAN.curves_inputs(wildcards.case))


def get_curves_params(wildcards):
    return PLAN.curves_params(wildcards.case)


def get_curves_case_value(wildcards):
    return CASES[wildcards.case].parameters[PLAN.CURVE_PARAMETER]


def get_curves_axial_level(wildcards):
    return PLAN.axial_level(wildcards.case)
