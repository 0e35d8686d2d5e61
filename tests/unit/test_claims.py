"""The claims file and the verdict logic, on constructed summary tables."""

import re

import pandas as pd
import pytest
import yaml

from replicate.results import claims as C
from replicate.results.summary import METRICS
from replicate.settings.errors import ConfigError
from replicate.settings.paths import REPO_ROOT

from helpers import claims_with, first_comparison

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


@pytest.mark.parametrize(
    "op, below, equal, above",
    [
        ("<", C.HOLDS, C.FAILS, C.FAILS),
        ("<=", C.HOLDS, C.HOLDS, C.FAILS),
        (">", C.FAILS, C.FAILS, C.HOLDS),
        (">=", C.FAILS, C.HOLDS, C.HOLDS),
    ],
)
def test_each_operator_below_at_and_above_the_bound(op, below, equal, above):
    # the bound is factor * right + offset = 2 * 0.25 + 0.1 = 0.6; the left side below, at, above it
    pred = {
        "left": {"system": "B", "metric": "fraction_chaotic"},
        "op": op,
        "right": {"system": "A", "metric": "fraction_chaotic"},
        "factor": 2.0,
        "offset": 0.1,
    }
    verdicts = []
    for left in (0.5, 0.6, 0.7):
        t = table([("A", "independent", "fraction_chaotic", 0.25), ("B", "independent", "fraction_chaotic", left)])
        r = C.evaluate_claim(claim(pred), t, 0.25)
        assert f"{op} 2 * (A.fraction_chaotic[independent] = 0.25) + 0.1 = 0.6" in r.branches[0].checks[0]
        verdicts.append(r.verdict)
    assert verdicts == [below, equal, above]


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


FEWER = {
    "left": {"system": "B", "metric": "chaotic_intervals"},
    "op": "<",
    "right": {"system": "A", "metric": "chaotic_intervals"},
    "margin": {"absolute": 1, "relative": 0.1, "reason": "measured noise of the count"},
}


@pytest.mark.parametrize(
    "a, b, expected",
    [
        # the band is max(1, 0.1 * max(|a|, |b|)): |a - b| within it is undecided, either side of it
        (4, 3, C.UNDECIDED), (3, 3, C.UNDECIDED), (2, 3, C.UNDECIDED),
        (5, 3, C.HOLDS), (1, 3, C.FAILS),
        (30, 28, C.UNDECIDED), (30, 27, C.UNDECIDED), (31, 27, C.HOLDS), (25, 28, C.FAILS),
    ],
)
def test_margin_makes_a_comparison_within_the_noise_undecided(a, b, expected):
    t = table([("A", "independent", "chaotic_intervals", a), ("B", "independent", "chaotic_intervals", b)])
    r = C.evaluate_claim(claim(FEWER), t, 0.25)
    assert r.verdict == expected
    # the numbers the verdict rests on: B's count against A's, the band max(1, 0.1 max(a, b)),
    # and the comparison's own truth (b < a), which the margin must not hide
    (comparison,) = r.branches[0].comparisons
    assert (comparison.left, comparison.op, comparison.bound) == (b, "<", a)
    assert comparison.margin == max(1.0, 0.1 * max(a, b))
    assert comparison.holds is (b < a)
    assert comparison.within_margin is (expected == C.UNDECIDED)
    if expected == C.UNDECIDED:
        assert "within the margin" in r.branches[0].checks[0] and "margin" in r.reason
    else:
        assert "beyond the margin" in r.branches[0].checks[0]


#: the truth of ``left op 3`` for left = 2.5, 3, 3.5, written out
TRUTH = {"<": (True, False, False), "<=": (True, True, False),
         ">": (False, False, True), ">=": (False, True, True)}


@pytest.mark.parametrize("op", sorted(TRUTH))
def test_a_comparison_within_its_margin_is_undecided_but_keeps_its_truth(op):
    """Inside the margin every operator gives UNDECIDED, so the verdict cannot tell ``<`` from
    ``>``: the comparison record and the check's text must (an operator turned around there
    would otherwise pass every verdict test)."""
    pred = {"left": {"system": "B", "metric": "chaotic_intervals"}, "op": op,
            "right": {"value": 3}, "margin": {"absolute": 1, "reason": "measured noise"}}
    for left, truth in zip((2.5, 3.0, 3.5), TRUTH[op]):
        t = table([("B", "independent", "chaotic_intervals", left)])
        r = C.evaluate_claim(claim(pred), t, 0.25)
        assert r.verdict == C.UNDECIDED
        (comparison,) = r.branches[0].comparisons
        assert (comparison.left, comparison.op, comparison.bound, comparison.margin) == \
            (left, op, 3.0, 1.0)
        assert comparison.holds is truth and comparison.within_margin, (left, comparison)
        assert f"{op} 3: {'true' if truth else 'false'}, but within the margin 1" in \
            r.branches[0].checks[0], r.branches[0].checks[0]
    # outside the margin the same truth decides
    for left, truth in zip((1.5, 3.0, 4.5), TRUTH[op]):
        if left == 3.0:
            continue
        t = table([("B", "independent", "chaotic_intervals", left)])
        assert C.evaluate_claim(claim(pred), t, 0.25).verdict == (C.HOLDS if truth else C.FAILS)


def test_a_comparison_without_margin_is_decided_at_any_distance():
    plain = {k: v for k, v in FEWER.items() if k != "margin"}
    t = table([("A", "independent", "chaotic_intervals", 4), ("B", "independent", "chaotic_intervals", 3)])
    assert C.evaluate_claim(claim(plain), t, 0.25).verdict == C.HOLDS


def test_undecided_parts_under_all_and_any():
    t = table([("A", "independent", "chaotic_intervals", 4), ("B", "independent", "chaotic_intervals", 3),
               ("A", "independent", "jumps", 3)])
    true = {"left": {"system": "A", "metric": "jumps"}, "op": ">=", "right": {"value": 1}}
    false = {"left": {"system": "A", "metric": "jumps"}, "op": ">=", "right": {"value": 5}}
    missing = {"left": {"system": "B", "metric": "jumps"}, "op": ">=", "right": {"value": 1}}
    verdict = lambda p: C.evaluate_claim(claim(p), t, 0.25).verdict  # noqa: E731
    assert verdict({"all": [true, FEWER]}) == C.UNDECIDED
    assert verdict({"all": [false, FEWER]}) == C.FAILS  # a false part decides `all`
    assert verdict({"all": [missing, FEWER]}) == C.NOT_EVALUABLE
    assert verdict({"any": [true, FEWER]}) == C.HOLDS  # a true part decides `any`
    assert verdict({"any": [false, FEWER]}) == C.UNDECIDED
    assert verdict({"any": [missing, FEWER]}) == C.NOT_EVALUABLE


@pytest.mark.parametrize(
    "quantifier, verdicts, expected",
    [
        ("all", [C.HOLDS, C.UNDECIDED], C.UNDECIDED),
        ("all", [C.FAILS, C.UNDECIDED], C.FAILS),
        ("all", [C.NOT_EVALUABLE, C.UNDECIDED], C.NOT_EVALUABLE),
        ("all", [C.HOLDS, C.HOLDS], C.HOLDS),
        ("any", [C.FAILS, C.UNDECIDED], C.UNDECIDED),
        ("any", [C.HOLDS, C.UNDECIDED], C.HOLDS),
        ("any", [C.FAILS, C.NOT_EVALUABLE], C.FAILS),
        ("any", [], C.NOT_EVALUABLE),
    ],
)
def test_branch_verdicts_combine_with_undecided_between_decided_and_missing(quantifier, verdicts, expected):
    assert C.combine_verdicts(verdicts, quantifier) == expected


@pytest.mark.parametrize("margin, named", [({"absolute": 1}, "reason"),
                                            ({"reason": "measured noise of the count"}, "absolute")])
def test_a_margin_needs_a_reason_and_a_width(tmp_path, margin, named):
    def change(claims):
        raw, pred = first_comparison(claims)
        pred["margin"] = margin
        return raw["id"]

    path, _ = claims_with(tmp_path, change)
    with pytest.raises(ConfigError, match=named):
        C.load_claims(path)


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


def test_claims_are_paraphrased_and_sections_exist(paper_text):
    paper = paper_text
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


def test_predicate_without_right_names_the_claim_and_the_key(tmp_path):
    def change(claims):
        raw, pred = first_comparison(claims)
        del pred["right"]
        return raw["id"]

    path, claim_id = claims_with(tmp_path, change)
    with pytest.raises(ConfigError) as info:
        C.load_claims(path)
    message = str(info.value)
    assert f"{path}: claim `{claim_id}`" in message
    assert "comparison `predicate` is missing key(s) `right`" in message
    assert " or " not in message.split("missing key(s)")[1].split("\n")[0].split("(or combine")[0]


@pytest.mark.parametrize(
    "system, metric, branch",
    [
        ("AB", "fraction_period1", None),  # a per-system metric asked of the A-vs-B pseudo-system
        ("A", "fit_domain_points", None),  # System B only
        ("A", "coexistence_points", "independent"),  # continuation only
        ("A", "class_disagreement_fraction", None),  # A vs B only
    ],
)
def test_metric_the_summary_cannot_produce_there_is_rejected(tmp_path, system, metric, branch):
    def change(claims):
        raw, pred = first_comparison(claims, quantifier="any")
        pred["left"] = {"system": system, "metric": metric, **({"branch": branch} if branch else {})}
        return raw["id"]

    path, claim_id = claims_with(tmp_path, change)
    with pytest.raises(ConfigError) as info:
        C.load_claims(path)
    message = str(info.value)
    assert f"claim `{claim_id}`" in message
    assert f"asks for metric {metric!r} of system {system!r}" in message
    assert "which the summary does not produce" in message


def test_every_claim_problem_is_listed_at_once(tmp_path):
    def change(claims):
        ids = []
        for raw in claims:
            pred = raw.get("predicate") or {}
            if "left" in pred and len(ids) < 2:
                del pred["op"]
                ids.append(raw["id"])
        return ids

    path, ids = claims_with(tmp_path, change)
    with pytest.raises(ConfigError, match="2 problems") as info:
        C.load_claims(path)
    for claim_id in ids:
        assert f"claim `{claim_id}`" in str(info.value)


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


# ------------------------------------------------------------------ robustness variants and table


def _case_with_robustness(tmp_path, robustness, nulls=False):
    """The paper case with these robustness settings; without the default null variants unless
    ``nulls`` (tests/unit/test_null_variants.py covers those)."""
    from replicate.physics.case_loading import load_case

    data = yaml.safe_load((REPO_ROOT / "data" / "cases" / "paper.yaml").read_text())
    if not nulls:
        robustness = {"null_parameters": {}, "null_tolerance_factor": 0.0, **robustness}
    data["robustness"] = robustness
    path = tmp_path / "data" / "cases" / "paper.yaml"
    path.parent.mkdir(parents=True)
    path.write_text(yaml.safe_dump(data))
    return load_case(path, root=REPO_ROOT)


def test_variants_one_at_a_time_and_full(tmp_path):
    from replicate.results import robustness as R

    own = yaml.safe_load((REPO_ROOT / "data" / "cases" / "paper.yaml").read_text())["unstated"]["e_a"]["value"]
    low, high = own / 2, own * 2
    case = _case_with_robustness(
        tmp_path, {"parameters": {"e_a": [low, own, high], "phi": [1.0]}, "orders": [5, 7]}
    )
    # the case's own value is the reference, not a variant
    names = [v.name for v in R.variants(case)]
    assert names == ["reference", f"e_a={low:g}", f"e_a={high:g}", "phi=1", "order=5", "order=7"]
    assert [v.name for v in R.variants(case, "first")] == ["reference", f"e_a={low:g}", "phi=1", "order=5"]
    full = _case_with_robustness(tmp_path / "f", {"design": "full", "parameters": {"e_a": [low, own], "phi": [0.0, 1.0]}})
    # e_a in {low, own} x phi in {0, 1}, minus the all-reference combination (own, 0)
    assert [v.name for v in R.variants(full)] == ["reference", f"e_a={low:g}", f"e_a={low:g},phi=1", "phi=1"]
    with pytest.raises(ValueError, match="`subset` must be 'all' or 'first', got 'some'"):
        R.variants(case, "some")


def test_variant_case_is_a_valid_case_with_one_change(tmp_path):
    from replicate.results import robustness as R

    case = _case_with_robustness(tmp_path, {"parameters": {"e_a": [0.3]}, "orders": [3]})
    path = tmp_path / "results" / "paper" / "robustness" / "variants" / "e_a=0.3.yaml"
    R.write_variant_case(case, "e_a=0.3", path)
    from replicate.physics.case_loading import load_case

    derived = load_case(path, root=REPO_ROOT)
    changed = {k for k in case.parameters if case.parameters[k] != derived.parameters[k]}
    assert changed == {"e_a"} and derived.parameters["e_a"] == 0.3
    assert "robustness variant" in derived.reason("e_a")
    assert derived.settings["robustness"]["parameters"] == {}
    in_memory = R.variant_case(case, R.find_variant(case, "e_a=0.3"), path, root=REPO_ROOT)
    assert in_memory.name == "paper/robustness/e_a=0.3"
    assert dict(in_memory.parameters) == dict(derived.parameters)
    order = R.variant_case(case, R.find_variant(case, "order=3"), path, root=REPO_ROOT)
    assert dict(order.settings["backlash"]["system_b"]) == {"coefficients": "fitted", "order": 3}
    assert dict(order.parameters) == dict(case.parameters)
    assert R.split_case_name("paper/robustness/order=3") == ("paper", "order=3")
    assert R.split_case_name("paper") == ("paper", None)
    with pytest.raises(ValueError, match="`variant` must be one of reference, e_a=0.3, order=3, got 'x'"):
        R.find_variant(case, "x")


def test_robustness_classes():
    from replicate.results import robustness as R

    def report(verdicts):
        return {"claims": [{"id": k, "verdict": v, "branches": [], "reason": ""} for k, v in verdicts.items()]}

    reports = {
        "reference": report({"a": C.HOLDS, "b": C.HOLDS, "c": C.NOT_EVALUABLE}),
        "e_a=0.2": report({"a": C.HOLDS, "b": C.FAILS, "c": C.NOT_EVALUABLE}),
        "order=3": report({"a": C.NOT_EVALUABLE, "b": C.HOLDS, "c": C.NOT_EVALUABLE}),
    }
    table = R.verdict_table(reports)
    classes = R.robustness_classes(table).set_index("claim")
    assert classes.loc["a", "status"] == "robust (HOLDS)"
    assert classes.loc["b", "status"] == "fragile"
    assert classes.loc["c", "status"] == "not evaluable"
    assert classes.loc["b", C.FAILS] == 1 and classes.loc["b", C.HOLDS] == 2
    from replicate.figures.claims_robustness import plot_claims_robustness

    fig = plot_claims_robustness(table, "t")
    image = fig.axes[0].images[0].get_array()
    assert image.shape == (3, 3)
    # row b, column e_a=0.2 is DOES NOT HOLD: index 1 of (HOLDS, DOES NOT HOLD, UNDECIDED,
    # NOT EVALUABLE)
    assert image[1, 1] == 1 and image[0, 0] == 0 and image[2, 2] == 3
