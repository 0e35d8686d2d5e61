"""The decomposition of a metric's change into factors (replicate.results.decomposition): its
arithmetic on a table whose numbers are chosen here, nulls where a system lacks a number, and the
claims judged with a system in B's place, which for B itself must be the pinned paper run's
verdicts."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from conftest import PAPER_RUN_DATA, paper_orbit_tables
from replicate.results.claims import load_claims
from replicate.results.decomposition import RESIDUAL, TOTAL, DecompositionSpec, decompose, markdown
from replicate.results.decomposition import substitute_verdicts
from replicate.results.summary import SummarySettings

SPEC = DecompositionSpec.from_mapping({
    "reference": "A", "target": "B",
    "factors": [{"name": "smoothness", "label": "s", "from": "A", "to": "C"},
                {"name": "stiffness", "label": "k", "from": "A", "to": "D"},
                {"name": "hardening", "label": "h", "from": "E", "to": "B"}],
    "metrics": [{"metric": "fraction_period1", "branch": "independent"},
                {"metric": "orbit_stable_folds", "branch": "orbits"}],
})


def _table(values: dict) -> pd.DataFrame:
    rows = [(system, branch, metric, value) for (system, branch, metric), value in values.items()]
    return pd.DataFrame(rows, columns=["system", "branch", "metric", "value"])


def test_total_factors_and_residual_are_the_differences():
    values = {("A", "independent", "fraction_period1"): 0.50,
              ("B", "independent", "fraction_period1"): 0.90,
              ("C", "independent", "fraction_period1"): 0.55,
              ("D", "independent", "fraction_period1"): 0.75,
              ("E", "independent", "fraction_period1"): 0.80}
    for system, folds in zip("ABCDE", (12, 2, 10, 6, 4)):
        values[(system, "orbits", "orbit_stable_folds")] = folds
    frame = decompose(_table(values), SPEC).set_index("metric")
    row = frame.loc["fraction_period1"]
    assert row[TOTAL] == pytest.approx(0.40)
    assert (row["smoothness"], row["stiffness"], row["hardening"]) == pytest.approx((0.05, 0.25, 0.10))
    assert row[RESIDUAL] == pytest.approx(0.0, abs=1e-15)
    folds = frame.loc["orbit_stable_folds"]
    assert (folds[TOTAL], folds["smoothness"], folds["stiffness"], folds["hardening"],
            folds[RESIDUAL]) == (-10, -2, -6, -2, 0)
    assert [folds[s] for s in "ABCDE"] == [12, 2, 10, 6, 4]


def test_a_missing_number_is_a_null_not_a_change():
    values = {(s, "independent", "fraction_period1"): v
              for s, v in zip("ABCD", (0.5, 0.9, 0.55, 0.75))}  # E is missing
    frame = decompose(_table(values), SPEC).set_index("metric")
    row = frame.loc["fraction_period1"]
    assert row[TOTAL] == pytest.approx(0.40) and row["smoothness"] == pytest.approx(0.05)
    assert math.isnan(row["hardening"]) and math.isnan(row[RESIDUAL])
    assert all(math.isnan(v) for v in frame.loc["orbit_stable_folds", [TOTAL, RESIDUAL]])
    text = markdown(frame.reset_index(), SPEC, pd.DataFrame({"claim": []}), {}, "t")
    assert "n/a" in text


def test_an_unknown_metric_is_refused_by_name():
    with pytest.raises(ValueError, match=r"unknown metric\(s\) \['period_one'\]"):
        DecompositionSpec.from_mapping({"reference": "A", "target": "B", "factors": [],
                                        "metrics": [{"metric": "period_one", "branch": "independent"}]})


def test_b_in_its_own_place_gives_the_paper_runs_verdicts(paper_pin, paper_points, paper_claims):
    """Substituting B for itself judges the paper run's own two systems: the verdicts of the
    claims judged directly on its summary (which are the pinned ones: test_claims_regression)."""
    settings = SummarySettings(**paper_pin["summary_settings"])
    orbits = paper_orbit_tables()
    frame = substitute_verdicts(paper_points, orbits, settings, "A", ["B"], load_claims())
    judged = {c["id"]: c["verdict"] for c in paper_claims}
    assert dict(zip(frame["claim"], frame["B"])) == judged
    # and A in B's place (a control): the claims "B has fewer ... than A" are judged on two
    # equal systems, so they do not hold, while A's own claims keep their verdicts
    same = substitute_verdicts(paper_points, orbits, settings, "A", ["A"], load_claims())
    verdicts = dict(zip(same["claim"], same["A"]))
    assert verdicts["B_fewer_jumps"] == "DOES NOT HOLD"
    assert verdicts["B_fewer_narrower_chaos"] == "DOES NOT HOLD"
    assert verdicts["A_numerous_jumps"] == judged["A_numerous_jumps"]


# --- the pinned paper-resolution run (tests/data/decomposition/README.md) ----------------------

PINNED = PAPER_RUN_DATA.parent / "decomposition"


def _pinned():
    from replicate.physics.case_loading import load_case
    from replicate.results.summary import read_summary
    from conftest import REPO

    case = load_case(REPO / "data" / "cases" / "decomposition.yaml")
    spec = DecompositionSpec.from_mapping(case.settings["decomposition"])
    return spec, read_summary(PINNED / "comparison_summary.csv")


def test_the_pinned_run_reproduces_the_pinned_paper_run_in_a_and_b(paper_summary):
    """The decomposition case's A and B are the paper's systems: the two pinned runs agree on
    every number of A, B and A-vs-B. (Both fixtures now come from one run, whose decomposition
    took A and B from the paper case by the reuse of identical systems; the earlier fixture was
    a separate run, tests/data/decomposition/README.md.)"""
    _, table = _pinned()
    paper = paper_summary.table
    merged = paper.merge(table, on=["system", "branch", "metric"], suffixes=("_paper", "_case"))
    merged = merged[merged["system"].isin(["A", "B", "AB"])]
    assert len(merged) > 300
    same = (merged["value_paper"] == merged["value_case"]) | (
        merged["value_paper"].isna() & merged["value_case"].isna())
    assert same.all(), merged[~same]


def test_the_pinned_verdicts_with_b_in_its_place_are_the_pinned_paper_runs(paper_claims):
    """The substitute verdicts' B column is a judgement of the paper's own two systems: the
    decomposition fixture's run gave the paper fixture's verdicts."""
    from replicate.io import read_csv

    claims = read_csv(PINNED / "decomposition_claims.csv")
    assert dict(zip(claims["claim"], claims["B"])) == {c["id"]: c["verdict"] for c in paper_claims}


def test_the_pinned_tables_are_what_the_code_makes_of_the_pinned_summary():
    """A regression guard (the same code wrote the pinned table; the checks above and the
    arithmetic test are the independent ones)."""
    from replicate.io import read_csv

    spec, table = _pinned()
    pinned = read_csv(PINNED / "decomposition.csv")
    made = decompose(table, spec)
    pd.testing.assert_frame_equal(made.reset_index(drop=True), pinned, check_dtype=False)


def test_the_readme_holds_the_block_of_the_pinned_run(tmp_path):
    from conftest import REPO
    from replicate.io import read_csv
    from replicate.results import readme_results as R
    from replicate.results.decomposition import README_BLOCK, readme_block

    spec, table = _pinned()
    block = readme_block(decompose(table, spec), read_csv(PINNED / "decomposition_claims.csv"),
                         spec, table, "decomposition",
                         {"markdown": "results/decomposition/tables/decomposition.md",
                          "claims": "results/decomposition/tables/decomposition_claims.csv"})
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    if R.extract(readme, "README.md", README_BLOCK) != block:
        begin, end = R.markers(README_BLOCK)
        out = tmp_path / "readme_decomposition.md"
        out.write_text(f"{begin}\n{block}{end}\n", encoding="utf-8")
        pytest.fail("README.md's decomposition block is not what the pinned run gives; the block "
                    f"is in {out}: python -m replicate.results.readme_results update README.md "
                    f"{out}")
