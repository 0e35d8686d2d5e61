"""A new study case is only a new file: no rule is edited.

In a temporary copy of the workflow, a case file with a different helix angle, transmission-error
amplitude and mesh damping is added to ``data/cases/``, selected with ``--config cases=[...]``,
and its Table 2 and backlash figure are built. Table 2 must carry the new values; the published
values it lists are compared with ``data/published/parameters.yaml``, read here.
"""

from __future__ import annotations

import copy
import hashlib
import json

import pandas as pd
import yaml

NEW_CASE = "steep_helix"
NEW_VALUES = {
    "beta_deg": (25.0, "Steeper helix than the paper's case, to show a case is only a file"),
    "e_a": (0.05, "Half the paper-case transmission-error amplitude, for the same reason"),
}
NEW_OVERRIDE = ("xi33", 0.08)


def tree_digest(root) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file() and "__pycache__" not in p.parts
    }


def test_new_case_is_only_a_file(workflow_copy, repo_root, paper_case_data, write_yaml, snakemake):
    rules_before = tree_digest(workflow_copy / "workflow")
    snakefile_before = (workflow_copy / "Snakefile").read_bytes()

    case = copy.deepcopy(paper_case_data)
    case["description"] = "Variant of the paper's case: steeper helix, smaller error amplitude"
    for name, (value, reason) in NEW_VALUES.items():
        case["unstated"][name] = {"value": value, "reason": reason}
    case["published_overrides"] = {NEW_OVERRIDE[0]: NEW_OVERRIDE[1]}
    write_yaml(workflow_copy / "data" / "cases" / f"{NEW_CASE}.yaml", case)

    table2 = f"results/{NEW_CASE}/tables/table2_parameters.csv"
    figure = f"results/{NEW_CASE}/figures/backlash_functions.png"
    result = snakemake(
        workflow_copy, table2, figure, config={"cases": f"[{NEW_CASE}]", "resolution": "ci"}
    )
    assert result.returncode == 0, result.stdout

    # No rule, script, schema or Snakefile was touched to get there.
    assert tree_digest(workflow_copy / "workflow") == rules_before
    assert (workflow_copy / "Snakefile").read_bytes() == snakefile_before
    # Only the new case was built.
    assert not (workflow_copy / "results" / "paper").exists()

    # The figure is the package's figure of the new case's own fit outputs, byte for byte (its
    # content is checked in test_backlash.py), and so it shows the new case's System B function.
    from replicate.figures.backlash_functions import make_backlash_figure
    from replicate.physics.case_loading import load_case

    new_case = load_case(workflow_copy / "data" / "cases" / f"{NEW_CASE}.yaml", root=workflow_copy)
    fit = workflow_copy / "results" / NEW_CASE
    remade = workflow_copy / "remade"
    # with the provenance the job declared (the figure carries a note of its resolution)
    from replicate import io

    coefficients = fit / "tables" / "table1_fit_coefficients.csv"
    io.set_provenance(json.loads(io.provenance_file(coefficients).read_text()))
    try:
        make_backlash_figure(new_case, fit / "fit" / "fit_setup.json", coefficients,
                             remade / "b.png", remade / "b.pdf")
    finally:
        io.set_provenance(None)
    assert (workflow_copy / figure).read_bytes() == (remade / "b.png").read_bytes()

    table = pd.read_csv(workflow_copy / table2).set_index("name")
    for name, (value, reason) in NEW_VALUES.items():
        assert table.loc[name, "group"] == "unstated"
        assert table.loc[name, "value_used"] == value
        assert table.loc[name, "reason"] == reason

    with (repo_root / "data" / "published" / "parameters.yaml").open() as handle:
        published = yaml.safe_load(handle)["parameters"]
    for name, entry in published.items():
        row = table.loc[name]
        assert row["group"] == "published"
        assert row["paper_value"] == entry["value"]
        expected = NEW_OVERRIDE[1] if name == NEW_OVERRIDE[0] else entry["value"]
        assert row["value_used"] == expected, name
        assert bool(row["overridden"]) == (name == NEW_OVERRIDE[0]), name
    # The unchanged unstated parameters keep the paper case's values.
    for name, entry in paper_case_data["unstated"].items():
        if name not in NEW_VALUES:
            assert table.loc[name, "value_used"] == entry["value"], name


def test_a_new_system_is_only_a_case_entry(workflow_copy, paper_case_data, write_yaml, snakemake):
    """A case with a system of its own (here a measured-looking mesh force: a table, softer
    than A's contact) builds its sweep and figures through the same rules, with no rule edited;
    the sweep's points are those of the engine on the function read from the table itself, and
    editing the table reruns the sweep."""
    import numpy as np

    from conftest import TINY_SWEEP_RESOLUTION
    from replicate.analysis.sweep import (SweepResolution, field_point, read_sweep,
                                          sweep_backlash_field)
    from replicate.physics import backlash_family
    from replicate.physics.case_loading import load_case

    snakefile_before = (workflow_copy / "Snakefile").read_bytes()
    knots = np.linspace(-6.0, 6.0, 25)
    soft = backlash_family.PiecewiseLinear(b=1.0, k=0.8).evaluate(knots)
    table = workflow_copy / "data" / "tables" / "measured.csv"
    table.parent.mkdir(parents=True)
    table.write_text("D,f\n" + "".join(f"{float(d)!r},{float(f)!r}\n" for d, f in zip(knots, soft)))
    case = copy.deepcopy(paper_case_data)
    case.pop("backlash")
    case["description"] = "The paper's gear pair with a tabulated mesh force"
    case["systems"] = [{"name": "T", "label": "tabulated mesh force",
                        "backlash": {"kind": "tabulated", "table": "data/tables/measured.csv"}}]
    case["studies"] = {"claims": False, "maps": False, "robustness": False}
    write_yaml(workflow_copy / "data" / "cases" / "measured.yaml", case)
    config = yaml.safe_load((workflow_copy / "workflow" / "config.yaml").read_text())
    config["resolutions"]["ci"]["sweep"] = {**TINY_SWEEP_RESOLUTION, "points": 4, "chunks": 1,
                                            "modes": ["independent"], "transient_min_time": 60.0}
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    rules_before = tree_digest(workflow_copy / "workflow" / "rules")

    sweep = "results/measured/sweep/sweep_T.parquet"
    figure = "results/measured/figures/bifurcation_T.png"
    result = snakemake(workflow_copy, sweep, figure,
                       config={"cases": "[measured]", "resolution": "ci"})
    assert result.returncode == 0, result.stdout
    assert tree_digest(workflow_copy / "workflow" / "rules") == rules_before
    assert (workflow_copy / "Snakefile").read_bytes() == snakefile_before

    built = load_case(workflow_copy / "data" / "cases" / "measured.yaml", root=workflow_copy)
    resolution = SweepResolution.from_mapping(config["resolutions"]["ci"]["sweep"])
    function = backlash_family.Tabulated.from_csv(table)
    frame = read_sweep(workflow_copy / sweep)
    assert len(frame) == 4 and set(frame["system"]) == {"T"} and (frame["status"] == 0).all()
    for row in frame.itertuples():
        expected = field_point(built, sweep_backlash_field(built, function, row.omega), None,
                               resolution)
        assert row.max_abs_d == expected["max_abs_d"]
        assert row.largest_lyapunov == expected["largest_lyapunov"]

    # the table is an input of the sweep jobs: editing it reruns them
    built_at = (workflow_copy / sweep).stat().st_mtime_ns
    assert "6.0,4.0\n" in table.read_text()
    table.write_text(table.read_text().replace("6.0,4.0\n", "6.0,4.5\n"))
    again = snakemake(workflow_copy, sweep, config={"cases": "[measured]", "resolution": "ci"})
    assert again.returncode == 0, again.stdout
    assert (workflow_copy / sweep).stat().st_mtime_ns > built_at
