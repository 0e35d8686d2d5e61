"""The paper case's claim verdicts, pinned.

``tests/data/claims/paper_sweep_slim.parquet`` is a slim copy (``replicate.summary.slim_points``:
the columns the summary reads, the maxima cut to their envelope) of the paper case's
``paper``-resolution sweep tables, and ``paper_bifurcation_points_<system>.csv``,
``paper_membership_<system>.csv`` and ``paper_branches_slim_<system>.parquet`` the tables of its
bifurcation analysis (the branches cut to the columns the orbit metrics read); ``paper_verdicts.yaml`` holds the verdicts, recorded after the
numbers and figures behind each were read and checked by hand (see its ``checked`` notes), with
the provenance of the run. A change to the summary, the predicates or ``claims.yaml`` that flips
a verdict fails the first test; a new ``paper``-resolution run in ``results/`` whose verdicts differ
(a change of the dynamics, the sweep settings or the case) fails the second. To re-pin after an
intended change: rebuild the fixture from the new sweep tables, read the new numbers and figures,
and edit the YAML by hand (record the commit of the run under ``provenance.commit``).

The second test needs a ``paper``-resolution run in ``results/`` and so never runs in CI, whose
pytest stage comes before its workflow stage, at the ``ci`` resolution. The verdicts of that
``ci`` run are pinned on their own (``ci_verdicts.yaml``) and compared by ``.ci/run`` after its
workflow stage (``python -m replicate.pinned``, tests in ``test_pinned.py``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml

from conftest import paper_orbit_tables
from replicate.claims import evaluate, load_claims
from replicate.summary import SummarySettings, lookup, read_summary, summarize

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data" / "claims"


def pinned():
    return yaml.safe_load((DATA / "paper_verdicts.yaml").read_text())


def test_pinned_verdicts_of_the_paper_case():
    pin = pinned()
    points = pd.read_parquet(DATA / "paper_sweep_slim.parquet")
    summary = summarize(points, SummarySettings(**pin["summary_settings"]),
                        paper_orbit_tables())
    verdicts = {r.claim.id: r.verdict for r in evaluate(load_claims(), summary.table)}
    assert verdicts == pin["verdicts"]
    # the fixture is the run the pin describes
    assert lookup(summary.table, "A", "independent", "n_points") == pin["provenance"]["points"]


def test_current_paper_run_reproduces_the_pinned_verdicts():
    pin = pinned()
    summary_csv = REPO / "results" / "paper" / "tables" / "comparison_summary.csv"
    report = REPO / "results" / "paper" / "claims_report.json"
    if not (summary_csv.is_file() and report.is_file()):
        pytest.skip("no results/paper run in this checkout")
    points = lookup(read_summary(summary_csv), "A", "independent", "n_points")
    if points != pin["provenance"]["points"]:
        pytest.skip(f"results/paper is not a '{pin['provenance']['resolution']}'-resolution run ({points:g} points)")
    verdicts = {c["id"]: c["verdict"] for c in json.loads(report.read_text())["claims"]}
    assert verdicts == pin["verdicts"]


def test_every_fold_a_sweep_rides_in_the_paper_run_is_where_the_sweep_leaves_it():
    """The located folds against the brute-force sweeps, which know nothing of them: in the
    pinned paper run, each up or down sweep that rode a stable sheet into its fold left the
    sheet within two grid steps of the fold (none earlier, none beyond). Folds no sweep rode
    are where the sweeps sat on another attractor."""
    from replicate.orbits.metrics import NOT_RIDDEN, RIDE_AT_FOLD, fold_rides

    points = pd.read_parquet(DATA / "paper_sweep_slim.parquet")
    grid = sorted(set(points["omega"]))
    step = (grid[-1] - grid[0]) / (len(grid) - 1)
    for system, tables in paper_orbit_tables().items():
        rides = fold_rides(tables["points"], tables["branches"], tables["membership"], step)
        ridden = rides[rides["ride"] != NOT_RIDDEN]
        assert len(ridden) >= 4, (system, rides)
        assert (ridden["ride"] == RIDE_AT_FOLD).all(), ridden
