"""The README's results numbers are generated (replicate.results.readme_results), and the committed
README holds what the pinned paper run (tests/data/claims/) produces.

After a re-pin of the paper fixture, or a change of the generator, regenerate the block:
``python -m replicate.results.readme_results update README.md results/paper/readme_results.md`` from
a paper run, or, from the fixture alone, the command the failure message prints.
"""

from __future__ import annotations

import pandas as pd
import pytest

from conftest import REPO
from replicate.results import readme_results as R
from replicate.results.claims import VERDICTS
from replicate.results.summary import lookup


@pytest.fixture(scope="module")
def fixture_table(paper_summary) -> pd.DataFrame:
    """The pinned paper run's summary: its slim sweep tables and bifurcation analysis."""
    return paper_summary.table


@pytest.fixture(scope="module")
def fixture_block(paper_claims, fixture_table) -> str:
    """The block as the pinned paper run gives it: the claims judged on its summary (as rules
    comparison_summary, claims_report and readme_results do; that these are the pinned verdicts
    is test_claims_regression's)."""
    return R.render(paper_claims, fixture_table, "results/paper/claims_report.md")


def test_committed_readme_holds_the_block_of_the_pinned_paper_run(tmp_path, fixture_block):
    block = fixture_block
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    if R.extract(readme) != block:
        out = tmp_path / "readme_results.md"
        out.write_text(block)
        pytest.fail(
            "README.md's generated results block differs from what the pinned paper run gives; "
            f"the block is in {out}: python -m replicate.results.readme_results update "
            f"README.md {out}"
        )


def test_block_numbers_come_from_the_summary(paper_claims, fixture_table, fixture_block):
    """Spot checks of the rendering against the summary, computed here independently."""
    table, block = fixture_table, fixture_block
    verdicts = [c["verdict"] for c in paper_claims]
    assert block.startswith(f"{verdicts.count('HOLDS')} of the {len(verdicts)} claims we extracted hold, "
                            f"{verdicts.count('DOES NOT HOLD')} do not, "
                            f"{verdicts.count('UNDECIDED')} are undecided (within the numerical "
                            f"noise the null variants measure) and "
                            f"{verdicts.count('NOT EVALUABLE')} cannot be judged")
    share = 100 * lookup(table, "B", "independent", "fraction_period1")
    row = next(line for line in block.splitlines() if line.startswith("| period-1 share"))
    assert row.split("|")[3].strip() == f"{share:.3g} %"
    branches = int(lookup(table, "A", "orbits", "orbit_branches"))
    row = next(line for line in block.splitlines() if line.startswith("| periodic branches"))
    assert row.split("|")[2].strip() == str(branches)


def test_a_missing_number_is_shown_missing_not_as_a_number():
    table = pd.DataFrame({"system": ["A"], "branch": ["independent"], "metric": ["n_points"],
                          "value": [10.0]})
    block = R.render([{"id": "x", "verdict": "NOT EVALUABLE"}], table, "results/c/claims_report.md")
    row = next(line for line in block.splitlines() if line.startswith("| period-1 share"))
    assert row == "| period-1 share of the Omega range | n/a | n/a |"


def test_splice_and_extract_need_the_markers_once():
    text = f"intro\n{R.BEGIN}\nold\n{R.END}\nrest\n"
    assert R.extract(text) == "old\n"
    assert R.splice(text, "new\nlines\n") == f"intro\n{R.BEGIN}\nnew\nlines\n{R.END}\nrest\n"
    with pytest.raises(ValueError, match="marker lines once each"):
        R.extract("no markers here\n", "X.md")
    with pytest.raises(ValueError, match="marker lines once each"):
        R.extract(text + text)


def test_check_command_fails_on_a_stale_readme(tmp_path, capsys):
    readme = tmp_path / "README.md"
    block = tmp_path / "block.md"
    readme.write_text(f"{R.BEGIN}\nold\n{R.END}\n")
    block.write_text("new\n")
    assert R.main(["check", str(readme), str(block)]) == 1
    assert R.main(["update", str(readme), str(block)]) == 0
    assert R.main(["check", str(readme), str(block)]) == 0
    assert readme.read_text() == f"{R.BEGIN}\nnew\n{R.END}\n"


# -- docs/claims.md: the named blocks of the same generator -------------------------------------


def test_committed_claims_doc_holds_the_blocks_of_the_pinned_paper_run(tmp_path, paper_claims,
                                                                       fixture_table):
    """docs/claims.md quoted verdicts and fold/grazing counts by hand (29 folds, 31 against 29
    grazing points) after the fixture had moved to 31, 33 and 19, 13: now they are generated."""
    generated = R.render_claims_doc(paper_claims, fixture_table, "paper",
                                    "results/paper/claims_report.md")
    doc = (REPO / "docs" / "claims.md").read_text(encoding="utf-8")
    stale = [name for name, block in R.named_blocks(generated).items()
             if R.extract(doc, "docs/claims.md", name) != block]
    if stale:
        out = tmp_path / "claims_doc_results.md"
        out.write_text(generated)
        pytest.fail(
            f"docs/claims.md's generated block(s) {stale} differ from what the pinned paper run "
            f"gives; the blocks are in {out}: python -m replicate.results.readme_results update "
            f"docs/claims.md {out}"
        )


def test_claims_doc_numbers_come_from_the_summary(paper_claims, fixture_table):
    table = fixture_table
    doc = R.render_claims_doc(paper_claims, table, "paper", "results/paper/claims_report.md")
    block = R.named_blocks(doc)["claims-verdicts"]
    judged = {c["id"]: c["verdict"] for c in paper_claims}
    verdicts = list(judged.values())
    assert block.startswith(f"{len(verdicts)} claims, `paper` case, 2000 Omega points")
    # every verdict counted, in the order of the verdict list (a count of 0 too)
    assert ", ".join(f"{v}: {verdicts.count(v)}" for v in VERDICTS) in block
    rows = {line.split("|")[2].strip(): line for line in block.splitlines() if line.startswith("| ")}
    # every claim once, with its verdict
    assert {k.strip("`"): v.split("|")[1].strip() for k, v in rows.items()
            if k.startswith("`")} == judged
    folds = {s: int(lookup(table, s, "orbits", "orbit_stable_folds")) for s in ("A", "B")}
    assert (f"B.orbit_stable_folds[orbits] = {folds['B']} <= 0.5 * "
            f"(A.orbit_stable_folds[orbits] = {folds['A']})") in rows["`B_fewer_jumps`"]


def test_update_replaces_each_named_block_and_leaves_the_rest(tmp_path, capsys):
    begin, end = R.markers("claims-verdicts")
    doc = tmp_path / "claims.md"
    doc.write_text(f"# Claims\n\nprose 29 folds\n\n{begin}\nold\n{end}\n\nmore prose\n")
    generated = tmp_path / "claims_doc_results.md"
    generated.write_text(f"{begin}\nnew | table\n{end}\n")
    assert R.main(["check", str(doc), str(generated)]) == 1
    assert "update" in capsys.readouterr().out
    assert R.main(["update", str(doc), str(generated)]) == 0
    assert doc.read_text() == f"# Claims\n\nprose 29 folds\n\n{begin}\nnew | table\n{end}\n\nmore prose\n"
    assert R.main(["check", str(doc), str(generated)]) == 0
    # the README's unnamed block is not a claims.md block: the markers differ
    with pytest.raises(ValueError, match="marker lines once each"):
        R.extract(doc.read_text())


def test_an_unknown_verdict_is_refused_not_dropped():
    table = pd.DataFrame({"system": ["A"], "branch": ["independent"], "metric": ["n_points"],
                          "value": [10.0]})
    with pytest.raises(ValueError, match="MAYBE"):
        R.render_claims_verdicts([{"id": "x", "verdict": "MAYBE"}], table, "c", "r.md")
