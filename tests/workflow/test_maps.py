"""Two-parameter maps (replicate.results.maps): the parameter grid and its checks, a map row against
the derived case run through the sweep functions directly, the verdicts along the parameter on
constructed summaries, the smallest conflicting claim sets on constructed verdict tables, and
the figures' drawn data against the tables."""

from __future__ import annotations

import copy
import json
import math
import re
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import yaml

from replicate.analysis.sweep import SweepResolution, run_points
from replicate.physics.case_loading import load_case
from replicate.results.claims import FAILS, HOLDS, NOT_EVALUABLE, load_claims, write_report
from replicate.results.maps import conflicts
from replicate.results.maps.grid import (Axis, MapSettings, MapSettingsError, axis_values, row_name,
                                         value_name)
from replicate.results.maps.output import write_map_tables
from replicate.results.maps.verdicts import no_orbits_reason, verdict_table, wide
from replicate.results.summary import METRICS, metric_scope, wide_table
from replicate.study.pipeline import run_map_row as run_row

from conftest import TINY_SWEEP_RESOLUTION


def _axis(parameter, start, stop, step, modes=("independent",), orbits=False) -> Axis:
    """An axis with the schema's defaults for what a test does not vary (tests only: the
    package takes them from the schema, `MapSettings.from_mapping`)."""
    return Axis(parameter, start, stop, step, tuple(modes), orbits)

H, F, N = HOLDS, FAILS, NOT_EVALUABLE


# ---------------------------------------------------------------- the grid and its checks


def test_axis_values_add_the_case_value_and_drop_the_repeated_phase():
    e_a = _axis("e_a", 0.1, 0.6, 0.05)
    values = axis_values(e_a, case_value=0.28)
    assert len(values) == 12 and 0.28 in values and values[0] == 0.1 and values[-1] == 0.6
    assert values == sorted(values)
    assert axis_values(e_a, case_value=0.3) == axis_values(e_a)  # on the grid already: once
    # 0.1 + 25 * 0.02 is 0.6000000000000001 in floats: the stop is still on the grid
    assert axis_values(_axis("e_a", 0.1, 0.6, 0.02))[-1] == 0.6
    assert len(axis_values(_axis("e_a", 0.1, 0.6, 0.02))) == 26
    phi = axis_values(_axis("phi", 0.0, 2 * math.pi, 2 * math.pi / 16), case_value=0.0)
    assert len(phi) == 16 and phi[0] == 0.0 and phi[-1] < 2 * math.pi - 0.1


@pytest.mark.parametrize(
    "axis, message",
    [
        (_axis("e_a", 0.3, 0.3, 0.02), r"`maps.axes.e_a.stop` must be > .*empty or inverted, got 0.3"),
        (_axis("e_a", 0.6, 0.1, 0.02), r"`maps.axes.e_a.stop` must be > .*empty or inverted, got 0.1"),
        (_axis("e_a", 0.1, 0.6, 0.0), r"`maps.axes.e_a.step` must be > 0, got 0.0"),
        (_axis("e_a", 0.1, 0.6, -0.1), r"`maps.axes.e_a.step` must be > 0, got -0.1"),
    ],
)
def test_bad_ranges_are_refused_naming_the_key_and_value(axis, message):
    with pytest.raises(MapSettingsError, match=message):
        replace(MapSettings.from_mapping({}), axes=(axis,)).check()


def test_map_settings_have_one_default_the_schemas(repo_root):
    """No default in the dataclasses (a second one once said 400 Omega points where the schema
    says 100); an empty block is the schema's reduced maps."""
    import dataclasses

    for cls in (MapSettings, Axis):
        assert all(f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
                   for f in dataclasses.fields(cls)), cls
    schema = yaml.safe_load((repo_root / "workflow/schemas/config.schema.yaml").read_text())["$defs"]
    settings = MapSettings.from_mapping({})
    assert settings.omega_points == schema["maps"]["properties"]["omega_points"]["default"]
    assert settings.axis("phi").modes == tuple(schema["map_axis"]["properties"]["modes"]["default"])
    assert settings.axis("phi").orbits is schema["map_axis"]["properties"]["orbits"]["default"]


def test_too_many_points_per_job_and_a_stated_parameter_are_refused(repo_root):
    raw = {"omega_points": 400, "max_points_per_job": 2000,
           "axes": {"e_a": {"start": 0.1, "stop": 0.6, "step": 0.1,
                            "modes": ["independent", "continuation"]}}}
    with pytest.raises(MapSettingsError, match=r"`maps.axes.e_a`: one row job would simulate 2400 "
                                               r"points .* more than `maps.max_points_per_job` = 2000"):
        MapSettings.from_mapping(raw)
    raw["max_points_per_job"] = 2400
    settings = MapSettings.from_mapping(raw)
    case = load_case(repo_root / "data" / "cases" / "paper.yaml", root=repo_root)
    settings.check_case(case)
    stated = MapSettings.from_mapping({"axes": {"k": {"start": 0.1, "stop": 0.2, "step": 0.1}}})
    with pytest.raises(MapSettingsError, match=r"parameter 'k', which case 'paper' does not leave "
                                               r"unstated.*one of beta_deg, e_0, e_a"):
        stated.check_case(case)


def test_value_names_are_short_and_distinct():
    assert value_name(0.1 + 2 * 0.1) == "0.3"
    assert value_name(0.28) == "0.28" and value_name(0.0) == "0" and value_name(-0.0) == "0"
    assert row_name("paper", "e_a", 0.28) == "paper/maps/e_a=0.28"


def test_bad_map_settings_stop_the_workflow_before_any_job(workflow_copy, snakemake, write_yaml,
                                                           workflow_config_data):
    config = workflow_config_data
    config["resolutions"]["ci"]["maps"]["axes"]["e_a"]["step"] = 0.0
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    result = snakemake(workflow_copy, "maps", config={"resolution": "ci"}, dry_run=True)
    assert result.returncode != 0
    assert "key `resolutions.ci.maps.axes.e_a.step` must be > 0, got 0.0" in result.stdout
    assert "Nothing was run." in result.stdout
    config["resolutions"]["ci"]["maps"]["axes"]["e_a"]["step"] = 0.1
    config["resolutions"]["ci"]["maps"]["axes"]["k"] = {"start": 0.1, "stop": 0.2, "step": 0.1}
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    result = snakemake(workflow_copy, "maps", config={"resolution": "ci"}, dry_run=True)
    assert result.returncode != 0
    assert "parameter 'k', which case 'paper' does not leave unstated" in result.stdout


# ---------------------------------------------------------------- a row is the derived case


def test_a_map_row_equals_the_derived_case_swept_directly(tmp_path, repo_root, paper_case_data):
    """The row at e_a = 0.2 against the case file changed by hand (not by the maps code) and
    swept by run_points: the same classes, periods and exponents, bitwise."""
    resolution = SweepResolution.from_mapping({**TINY_SWEEP_RESOLUTION, "points": 2})
    case = load_case(repo_root / "data" / "cases" / "paper.yaml", root=repo_root)
    setup = tmp_path / "fit_setup.json"
    setup.write_text(json.dumps({"best": {"method": "discrete", "half_width": 3.0, "n_intervals": 600}}))
    axis = _axis("e_a", 0.1, 0.6, 0.1, modes=("independent", "continuation"))
    row_dir = tmp_path / "results" / "paper" / "maps" / "e_a=0.2"
    record = run_row(case, axis, 0.2, resolution, 4, {}, row_dir, fit_setup=setup, root=repo_root)
    assert record["sweeps"] == ["none", "up", "down"] and not record["orbits"]

    data = copy.deepcopy(paper_case_data)
    data["unstated"]["e_a"]["value"] = 0.2
    direct_file = tmp_path / "direct.yaml"
    direct_file.write_text(json.dumps(data))
    direct = load_case(direct_file, root=repo_root)
    assert direct.parameters["e_a"] == 0.2
    four = SweepResolution.from_mapping({**TINY_SWEEP_RESOLUTION, "points": 4})
    columns = ["omega", "motion_class", "period", "largest_lyapunov", "largest_lyapunov_err"]
    for system in ("A", "B"):
        row = pd.read_parquet(row_dir / "sweep" / f"sweep_{system}.parquet")
        for direction, indices in (("none", [3, 1]), ("up", [0, 1, 2, 3]), ("down", [3, 2, 1, 0])):
            mode = "independent" if direction == "none" else "continuation"
            expected = run_points(direct, system, indices, four, mode=mode, direction=direction)
            got = row[row["direction"] == direction].set_index("point_index").loc[indices]
            for column in columns:
                assert list(got[column]) == list(expected[column]), (system, direction, column)
            for a, b in zip(got["final_state"], expected["final_state"]):
                assert np.array_equal(a, b), (system, direction)
    # and the map table (what the figures draw) holds the row's numbers unchanged
    out = tmp_path / "out"
    table, verdicts, _ = write_map_tables(
        "e_a", [row_dir / "row.json"], [row_dir / "claims_report.json"],
        [{s: row_dir / "sweep" / f"sweep_{s}.parquet" for s in ("A", "B")}], repo_root / "data" / "published" / "claims.yaml", 0.28, out / "map.parquet",
        out / "claims.csv", out / "answer.md", out / "answer.json", root=repo_root)
    row_a = pd.read_parquet(row_dir / "sweep" / "sweep_A.parquet")
    key = ["mode", "direction", "point_index"]
    mine = table[table["system"] == "A"].set_index(key).sort_index()
    row_a = row_a.set_index(key).sort_index()
    assert len(mine) == len(row_a) == 12
    for column in ("omega", "motion_class", "period", "largest_lyapunov", "status"):
        assert mine[column].tolist() == row_a[column].tolist(), column
    report = json.loads((row_dir / "claims_report.json").read_text())
    assert verdicts["verdict"].tolist() == [c["verdict"] for c in report["claims"]]
    # no bifurcation analysis on this row: the claims judged on it say so
    orbit_claims = [c.id for c in load_claims(root=repo_root).claims if "orbits" in c.branches]
    reasons = verdicts.set_index("claim").loc[orbit_claims, "reason"]
    assert orbit_claims and set(reasons) == {no_orbits_reason("e_a")}


# ---------------------------------------------------------------- verdicts along the parameter


def _summary(values: dict) -> pd.DataFrame:
    """A summary long table holding every metric the summary can produce, each 1.0, except
    ``values`` ({(system, branch, metric): value})."""
    rows = []
    for metric in METRICS:
        systems, branches = metric_scope(metric)
        for system in systems:
            for branch in branches:
                rows.append((system, branch, metric, values.get((system, branch, metric), 1.0)))
    table = pd.DataFrame(rows, columns=["system", "branch", "metric", "value"])
    table.loc[table["metric"] == "fraction_unclassified", "value"] = 0.0
    return table


def test_verdicts_along_the_parameter_follow_constructed_summaries(tmp_path, repo_root):
    """B keeps period-1 longer than A only at the first value, and the A-vs-B class
    disagreement reaches 0.2 only at the second: the table says exactly that."""
    first = "first_omega_period1_lost"
    summaries = {
        0.1: {("B", "independent", first): 1.3, ("A", "independent", first): 0.8,
              ("AB", "independent", "class_disagreement_fraction"): 0.1},
        0.3: {("B", "independent", first): 0.5, ("A", "independent", first): 0.7,
              ("AB", "independent", "class_disagreement_fraction"): 0.25},
    }
    rows = []
    for value, metrics in summaries.items():
        csv = tmp_path / f"{value}.csv"
        wide_table(_summary(metrics)).to_csv(csv, index=False)
        write_report(csv, tmp_path / f"{value}.md", tmp_path / f"{value}.json", "t", root=repo_root)
        rows.append((value, json.loads((tmp_path / f"{value}.json").read_text()), {"orbits": True}))
    branches = {c.id: c.branches for c in load_claims(root=repo_root).claims}
    table = verdict_table("e_a", rows, branches)
    verdicts = wide(table)
    assert verdicts.loc["B_leaves_period1_later"].tolist() == [H, F]
    assert verdicts.loc["AB_decisive_difference"].tolist() == [F, H]
    assert verdicts.loc["A_poincare_shapes"].tolist() == [N, N]  # no predicate
    assert list(verdicts.columns) == [0.1, 0.3]
    assert list(verdicts.index) == [c.id for c in load_claims(root=repo_root).claims]


# ---------------------------------------------------------------- the smallest conflicting sets


def _verdicts(rows: dict, values=(0.1, 0.2, 0.3, 0.4)) -> pd.DataFrame:
    return pd.DataFrame([list(v) for v in rows.values()], index=list(rows), columns=list(values))


def test_consistent_values_ignore_undecidable_verdicts():
    table = _verdicts({"a": [H, H, F, H], "b": [F, H, N, H], "c": [N, N, N, N]})
    result = conflicts.answer(table, "e_a", 0.2)
    assert result["consistent_values"] == [0.2, 0.4]
    assert result["undecided_at_consistent"] == {"0.2": ["c"], "0.4": ["c"]}
    assert result["decidable_claims"] == ["a", "b"]
    # a value where nothing is decidable is not an answer
    assert conflicts.consistent_values(_verdicts({"a": [N, F], "b": [N, H]}, (0.1, 0.2))) == []


def test_the_smallest_conflicting_set_is_found_and_a_never_holding_claim_is_its_own():
    # failures: a {0.3, 0.4}, b {0.1, 0.2}, c {0.1}, d {0.2}, e {0.3, 0.4}, f everywhere, g none:
    # the pairs that fail at every value are (a, b) and (b, e); f by itself
    table = _verdicts({
        "a": [H, H, F, F],
        "b": [F, F, H, H],
        "c": [F, H, H, N],
        "d": [H, F, H, H],
        "e": [H, N, F, F],
        "f": [F, F, F, F],
        "g": [N, N, N, N],
    })
    result = conflicts.answer(table, "e_a", 0.2)
    assert result["consistent_values"] == []
    assert result["never"] == ["f"]
    assert result["size"] == 2
    assert sorted(map(tuple, result["sets"])) == [("a", "b"), ("b", "e")]
    assert result["holds_at"]["a"] == [[0.1, 0.2]]
    assert result["holds_at"]["d"] == [[0.1, 0.1], [0.3, 0.4]]
    text = conflicts.markdown(result, "t")
    assert result["undecided_at"]["e"] == [[0.2, 0.2]] and result["undecided_at"]["g"] == [[0.1, 0.4]]
    assert "{`a`, `b`}" in text and "| `d` | 0.1, 0.3-0.4 | none |" in text
    assert "| `g` | nowhere on the map | 0.1-0.4 |" in text and "- `f`" in text


def test_three_claims_exclude_each_other_when_no_pair_does():
    table = _verdicts({"c": [F, H, H], "d": [H, F, H], "e": [H, H, F]}, (0.1, 0.2, 0.3))
    result = conflicts.answer(table, "e_a", 0.1)
    assert result["size"] == 3 and result["sets"] == [["c", "d", "e"]] and result["never"] == []


def test_only_never_holding_claims_conflict():
    table = _verdicts({"a": [H, H], "f": [F, F]}, (0.1, 0.2))
    result = conflicts.answer(table, "e_a", 0.1)
    assert result["never"] == ["f"] and result["sets"] == [] and result["others_share_a_value"]


# ---------------------------------------------------------------- figures draw the tables


def _map_table():
    rows = []
    classes = [("periodic", 1), ("periodic", 2), ("chaotic", 0), ("quasi-periodic", 0),
               ("periodic", 5), ("failed", 0)]
    k = 0
    for value in (0.1, 0.2, 0.28):
        for system in ("A", "B"):
            for i, omega in enumerate((0.5, 1.0, 1.5, 2.0)):
                cls, period = classes[k % len(classes)]
                k += 1
                status = 3 if cls == "failed" else 0
                lle = math.nan if status else -0.02 + 0.01 * k
                rows.append(("e_a", value, system, "independent", "none", i, omega, status, cls,
                             period, lle, 0.001))
    from replicate.results.maps.table import COLUMNS

    return pd.DataFrame(rows, columns=list(COLUMNS))


def test_map_figure_draws_the_table():
    from replicate.figures._sweep_style import CATEGORY_INDEX, category
    from replicate.figures.maps import plot_map

    table = _map_table()
    for system in ("A", "B"):
        fig = plot_map(table, system, 0.28)
        classes, lle = (ax.collections[0] for ax in fig.axes[:2])
        part = table[table["system"] == system].sort_values(["value", "omega"])
        codes = [CATEGORY_INDEX[category(c, p)] for c, p in zip(part["motion_class"], part["period"])]
        assert np.ma.filled(classes.get_array(), -1).ravel().tolist() == codes
        drawn = np.ma.filled(lle.get_array().astype(float), np.nan).ravel()
        np.testing.assert_array_equal(drawn, part["largest_lyapunov"].to_numpy())
        # one colour scale for both systems: the range of every finite exponent of the table
        finite = table["largest_lyapunov"].dropna()
        assert lle.get_clim() == (finite.min(), finite.max())
        # the case's operating line
        assert any(list(line.get_ydata()) == [0.28, 0.28] for line in fig.axes[0].lines)


def test_claims_figure_draws_the_verdict_table():
    from replicate.figures.claims_map import plot_claims_map
    from replicate.results.claims import VERDICTS as ORDER

    verdicts = _verdicts({"a": [H, F, N, H], "b": [F, F, H, N]})
    table = pd.DataFrame(
        [("e_a", v, c, "s", verdicts.loc[c, v], "") for c in verdicts.index for v in verdicts.columns],
        columns=["parameter", "value", "claim", "section", "verdict", "reason"])
    fig = plot_claims_map(table, 0.2)
    image = fig.axes[0].images[0].get_array()
    assert image.tolist() == [[ORDER.index(v) for v in verdicts.loc[c]] for c in verdicts.index]
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == ["a", "b"]
    frame = fig.axes[0].patches[0]
    assert frame.get_x() == 0.5  # the column of 0.2, the case's value


def test_all_plans_the_reduced_maps_one_job_per_row_and_they_can_be_switched_off(
        ci_plan, workflow_copy, write_yaml, workflow_config_data):
    from test_robustness_workflow import dry_run

    _, result = ci_plan  # the unmodified copy's plan
    assert result.returncode == 0, result.stdout
    rows = set(re.findall(r"results/paper/maps/([a-z_]+=[-0-9.]+)/row\.json", result.stdout))
    # the ci maps: e_a 0.1, 0.35, 0.6 and the case's 0.28; phi 0 (the case's) and pi
    assert rows == {"e_a=0.1", "e_a=0.28", "e_a=0.35", "e_a=0.6", "phi=0", "phi=3.14159265359"}
    for target in ("figures/map_A_omega_e_a.png", "figures/map_B_omega_phi.pdf",
                   "tables/claims_vs_e_a.csv", "figures/claims_vs_e_a.png", "claims_vs_e_a.md"):
        assert f"results/paper/{target}" in result.stdout
    config = workflow_config_data
    config["resolutions"]["ci"]["maps"]["enabled"] = False
    write_yaml(workflow_copy / "workflow" / "config.yaml", config)
    result = dry_run(workflow_copy, "all", config=["resolution=ci"])
    assert result.returncode == 0, result.stdout
    assert "results/paper/maps/" not in result.stdout


def test_the_row_at_the_case_value_is_the_case_own_sweep(tmp_path, repo_root):
    """At the case's own e_a the row is the case itself: its sweep equals the case's sweep on the
    same Omega grid (run_points on the case file), bitwise."""
    resolution = SweepResolution.from_mapping({**TINY_SWEEP_RESOLUTION, "points": 3})
    case = load_case(repo_root / "data" / "cases" / "paper.yaml", root=repo_root)
    setup = tmp_path / "fit_setup.json"
    setup.write_text(json.dumps({"best": {"method": "discrete", "half_width": 3.0, "n_intervals": 600}}))
    row_dir = tmp_path / "row"
    run_row(case, _axis("e_a", 0.1, 0.6, 0.1), case.parameters["e_a"], resolution, 3, {}, row_dir,
            fit_setup=setup, root=repo_root)
    for system in ("A", "B"):
        row = pd.read_parquet(row_dir / "sweep" / f"sweep_{system}.parquet")
        own = run_points(case, system, [0, 1, 2], resolution)
        for column in ("omega", "motion_class", "period", "largest_lyapunov", "max_abs_d"):
            assert row[column].tolist() == own[column].tolist(), (system, column)
