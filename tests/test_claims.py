"""The claims file and the verdict logic, on constructed summary tables."""

import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from replicate import claims as C
from replicate.config import ConfigError, REPO_ROOT
from replicate.summary import METRICS

PAPER = Path("/work/shared/paper/helical-gear-backlash-paper.txt")


def table(rows):
    return pd.DataFrame(rows, columns=["system", "branch", "metric", "value"]).astype({"value": float})


def claim(predicate, branches=("independent",), quantifier="all"):
    return C.Claim(id="x", section="s", claim="c", predicate=predicate, branches=tuple(branches), quantifier=quantifier)


GREATER = {
    "left": {"system": "B", "metric": "fraction_period1"},
    "op": ">=",
    "right": {"system": "A", "metric": "fraction_period1"},
    "offset": 0.05,
}


def test_comparison_with_offset():
    t = table([("A", "independent", "fraction_period1", 0.40), ("B", "independent", "fraction_period1", 0.46)])
    r = C.evaluate_claim(claim(GREATER), t, 0.25)
    assert r.verdict == C.HOLDS
    assert r.branches[0].numbers == {"B.fraction_period1[independent]": 0.46, "A.fraction_period1[independent]": 0.40}
    assert "0.45" in r.branches[0].checks[0] and "true" in r.branches[0].checks[0]
    t.loc[1, "value"] = 0.44
    assert C.evaluate_claim(claim(GREATER), t, 0.25).verdict == C.FAILS


def test_factor():
    pred = {
        "left": {"system": "B", "metric": "jumps"},
        "op": "<=",
        "right": {"system": "A", "metric": "jumps"},
        "factor": 0.5,
    }
    t = table([("A", "continuation", "jumps", 10), ("B", "continuation", "jumps", 5)])
    assert C.evaluate_claim(claim(pred, ["continuation"]), t, 0.25).verdict == C.HOLDS
    t.loc[1, "value"] = 6
    assert C.evaluate_claim(claim(pred, ["continuation"]), t, 0.25).verdict == C.FAILS


def test_missing_number_is_not_evaluable():
    t = table([("A", "independent", "fraction_period1", 0.40)])
    r = C.evaluate_claim(claim(GREATER), t, 0.25)
    assert r.verdict == C.NOT_EVALUABLE
    assert "missing" in r.branches[0].checks[0]


def test_all_and_any_with_missing_parts():
    t = table([("A", "independent", "jumps", 3)])
    true = {"left": {"system": "A", "metric": "jumps"}, "op": ">=", "right": {"value": 1}}
    false = {"left": {"system": "A", "metric": "jumps"}, "op": ">=", "right": {"value": 5}}
    missing = {"left": {"system": "B", "metric": "jumps"}, "op": ">=", "right": {"value": 1}}
    verdict = lambda p: C.evaluate_claim(claim(p), t, 0.25).verdict  # noqa: E731
    assert verdict({"all": [true, missing]}) == C.NOT_EVALUABLE
    assert verdict({"all": [false, missing]}) == C.FAILS
    assert verdict({"any": [true, missing]}) == C.HOLDS
    assert verdict({"any": [false, missing]}) == C.NOT_EVALUABLE
    assert verdict({"any": [false, true]}) == C.HOLDS


def test_quantifier_over_branches():
    pred = {"left": {"system": "A", "metric": "period5_points"}, "op": ">=", "right": {"value": 2}}
    t = table([("A", "independent", "period5_points", 0), ("A", "up", "period5_points", 3)])
    branches = ["independent", "up", "down"]
    assert C.evaluate_claim(claim(pred, branches, "any"), t, 0.25).verdict == C.HOLDS
    assert C.evaluate_claim(claim(pred, branches, "all"), t, 0.25).verdict == C.FAILS
    t2 = table([("A", "independent", "period5_points", 2), ("A", "up", "period5_points", 3)])
    # 'all' with the down sweep missing cannot be decided
    assert C.evaluate_claim(claim(pred, branches, "all"), t2, 0.25).verdict == C.NOT_EVALUABLE
    t3 = table([("A", "independent", "period5_points", 0)])
    assert C.evaluate_claim(claim(pred, branches, "any"), t3, 0.25).verdict == C.FAILS


def test_poorly_classified_sweep_is_not_evaluable():
    t = table(
        [
            ("A", "independent", "fraction_period1", 0.40),
            ("B", "independent", "fraction_period1", 0.60),
            ("B", "independent", "fraction_unclassified", 0.30),
        ]
    )
    r = C.evaluate_claim(claim(GREATER), t, 0.25)
    assert r.verdict == C.NOT_EVALUABLE and "System B" in r.reason and "0.3" in r.reason
    assert C.evaluate_claim(claim(GREATER), t, 0.35).verdict == C.HOLDS


def test_continuation_branch_checks_both_sweeps():
    pred = {"left": {"system": "A", "metric": "jumps"}, "op": ">=", "right": {"value": 1}}
    t = table([("A", "continuation", "jumps", 4), ("A", "down", "fraction_unclassified", 0.5)])
    assert C.evaluate_claim(claim(pred, ["continuation"]), t, 0.25).verdict == C.NOT_EVALUABLE


def test_cross_system_term_checks_both_systems():
    pred = {"left": {"system": "AB", "metric": "class_disagreement_fraction"}, "op": ">=", "right": {"value": 0.2}}
    t = table([("AB", "independent", "class_disagreement_fraction", 0.5), ("A", "independent", "fraction_unclassified", 0.9)])
    assert C.evaluate_claim(claim(pred), t, 0.25).verdict == C.NOT_EVALUABLE


def test_claim_without_predicate():
    c = C.Claim(id="x", section="s", claim="c", predicate=None, not_evaluable="needs an experiment")
    r = C.evaluate_claim(c, table([]), 0.25)
    assert r.verdict == C.NOT_EVALUABLE and r.reason == "needs an experiment"


# ------------------------------------------------------------------ the published claims file


def test_claims_file_loads_and_covers_the_issue_list():
    cs = C.load_claims()
    ids = {c.id for c in cs.claims}
    required = {
        "B_larger_period1",
        "B_leaves_period1_later",
        "B_fewer_narrower_chaos",
        "B_fewer_jumps",
        "B_fewer_coexisting_attractors",
        "A_grazing_changes",
        "A_period5_intermittent_chaos",
        "B_hopf_route",
    }
    assert required <= ids
    for c in cs.claims:
        assert (c.predicate is None) == bool(c.not_evaluable), c.id
        for term in C._terms(c.predicate):
            assert "value" in term or term["metric"] in METRICS


@pytest.mark.skipif(not PAPER.is_file(), reason="paper text not available")
def test_claims_are_paraphrased_and_sections_exist():
    paper = PAPER.read_text()
    words = lambda s: re.findall(r"[a-z0-9-]+", s.lower())  # noqa: E731
    paper_words = " ".join(words(paper))
    headings = {line.strip() for line in paper.splitlines()}
    for c in C.load_claims().claims:
        assert c.section in headings, c.section
        w = words(c.claim)
        # no run of 7 consecutive words copied from the paper
        for i in range(len(w) - 6):
            assert " ".join(w[i : i + 7]) not in paper_words, (c.id, w[i : i + 7])


def test_bad_claims_files(tmp_path):
    good = yaml.safe_load((REPO_ROOT / "data" / "published" / "claims.yaml").read_text())

    def write(data):
        path = tmp_path / "claims.yaml"
        path.write_text(yaml.safe_dump(data))
        return path

    bad = dict(good, claims=[dict(good["claims"][1], predicate={**good["claims"][1]["predicate"], "op": "=="})])
    with pytest.raises(ConfigError, match="claims.0"):
        C.load_claims(write(bad))
    term = {"system": "A", "metric": "no_such_metric"}
    bad = dict(good, claims=[dict(good["claims"][1], predicate={**good["claims"][1]["predicate"], "left": term})])
    with pytest.raises(ValueError, match="names metric 'no_such_metric'"):
        C.load_claims(write(bad))
    bad = dict(good, claims=[good["claims"][1], good["claims"][1]])
    with pytest.raises(ValueError, match="is repeated"):
        C.load_claims(write(bad))
    bad = dict(good, claims=[{k: v for k, v in good["claims"][1].items() if k != "tolerance"}])
    with pytest.raises(ConfigError):
        C.load_claims(write(bad))


def test_report_files(tmp_path):
    t = table([("A", "independent", "fraction_period1", 0.40), ("B", "independent", "fraction_period1", 0.60)])
    wide = t.pivot_table(index=["branch", "metric"], columns="system", values="value").reset_index()
    wide["A_vs_B"] = float("nan")
    wide.to_csv(tmp_path / "s.csv", index=False)
    results = C.write_report(tmp_path / "s.csv", tmp_path / "r.md", tmp_path / "r.json", "t")
    verdicts = {r.claim.id: r.verdict for r in results}
    assert verdicts["B_larger_period1"] == C.HOLDS
    assert verdicts["B_physically_consistent"] == C.NOT_EVALUABLE
    text = (tmp_path / "r.md").read_text()
    assert "## `B_larger_period1`: HOLDS" in text
