"""The README's results numbers are generated (replicate.readme_results), and the committed README
holds what the pinned paper run (tests/data/claims/) produces.

After a re-pin of the paper fixture, or a change of the generator, regenerate the block:
``python -m replicate.readme_results update README.md results/paper/readme_results.md`` from a
paper run, or, from the fixture alone, the command the failure message prints.
"""

from __future__ import annotations

import functools

import pandas as pd
import pytest
import yaml

from conftest import PAPER_RUN_DATA, REPO, paper_orbit_tables
from replicate import readme_results as R
from replicate.claims import evaluate, load_claims
from replicate.summary import SummarySettings, lookup, summarize


@functools.lru_cache(maxsize=1)
def fixture_table() -> pd.DataFrame:
    """The pinned paper run's summary: its slim sweep tables and bifurcation analysis."""
    pin = yaml.safe_load((PAPER_RUN_DATA / "paper_verdicts.yaml").read_text())
    points = pd.read_parquet(PAPER_RUN_DATA / "paper_sweep_slim.parquet")
    return summarize(points, SummarySettings(**pin["summary_settings"]), paper_orbit_tables()).table


def fixture_block() -> str:
    """The block as the pinned paper run gives it: the claims judged on its summary (as rules
    comparison_summary, claims_report and readme_results do)."""
    pin = yaml.safe_load((PAPER_RUN_DATA / "paper_verdicts.yaml").read_text())
    table = fixture_table()
    claims = [r.as_dict() for r in evaluate(load_claims(), table)]
    assert {c["id"]: c["verdict"] for c in claims} == pin["verdicts"]  # the pinned run
    return R.render(claims, table, "paper")


def test_committed_readme_holds_the_block_of_the_pinned_paper_run(tmp_path):
    block = fixture_block()
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    if R.extract(readme) != block:
        out = tmp_path / "readme_results.md"
        out.write_text(block)
        pytest.fail(
            "README.md's generated results block differs from what the pinned paper run gives; "
            f"the block is in {out}: python -m replicate.readme_results update README.md {out}"
        )


def test_block_numbers_come_from_the_summary():
    """Spot checks of the rendering against the summary, computed here independently."""
    pin = yaml.safe_load((PAPER_RUN_DATA / "paper_verdicts.yaml").read_text())
    table = fixture_table()
    block = fixture_block()
    verdicts = list(pin["verdicts"].values())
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
    block = R.render([{"id": "x", "verdict": "NOT EVALUABLE"}], table, "c")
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
