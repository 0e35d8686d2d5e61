# Validation of the workflow settings and the study cases (before any job runs), and the input
# functions `get_*` shared by the rule files.
from pathlib import Path

from snakemake.utils import validate

from replicate.config import load_case, load_workflow_config

WORKFLOW_ROOT = Path(workflow.basedir)

# Our validator first: its messages name the file, key, bad value and what is allowed.
config.update(load_workflow_config(config, root=WORKFLOW_ROOT))
validate(config, "../schemas/config.schema.yaml")

CASES = {
    name: load_case(WORKFLOW_ROOT / "data" / "cases" / f"{name}.yaml", root=WORKFLOW_ROOT)
    for name in config["cases"]
}
PROFILE = config["profile"]


wildcard_constraints:
    case="|".join(CASES),
    order="3|5|7|9",


def get_case_file(wildcards):
    return f"data/cases/{wildcards.case}.yaml"


def get_case(wildcards):
    return CASES[wildcards.case]


def get_case_targets(case):
    """Every tracked target of one case (extended as later stages add rules)."""
    return [
        f"results/{case}/fit/fit_setup.json",
        f"results/{case}/tables/table1_fit_coefficients.csv",
        f"results/{case}/tables/table1_fit_coefficients.md",
        f"results/{case}/tables/table1_check.ok",
        f"results/{case}/tables/table2_parameters.csv",
        f"results/{case}/tables/table2_parameters.md",
        f"results/{case}/figures/backlash_functions.png",
        f"results/{case}/figures/backlash_functions.pdf",
    ]


def get_all_targets():
    return [t for case in CASES for t in get_case_targets(case)]
