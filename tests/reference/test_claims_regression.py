"""The paper case's claim verdicts, pinned.

``tests/data/claims/paper_sweep_slim.parquet`` is a slim copy (``replicate.summary.slim_points``:
the columns the summary reads, the maxima cut to their envelope) of the paper case's
``paper``-resolution sweep tables, and ``paper_bifurcation_points_<system>.csv``,
``paper_membership_<system>.csv`` and ``paper_branches_slim_<system>.parquet`` the tables of its
bifurcation analysis (the branches cut to the columns the orbit metrics read); ``paper_verdicts.yaml`` holds the verdicts, recorded after the
numbers and figures behind each were read and checked by hand (see its ``checked`` notes), with
the provenance of the run. A change to the summary, the predicates or ``claims.yaml`` that flips
a verdict fails the pinned-verdict test (the one test comparing with the pin; the other tests of
this fixture compare with its verdicts as judged, ``conftest.paper_claims``). To re-pin after an
intended change: rebuild the fixture from the new sweep tables, read the new numbers and figures,
and edit the YAML by hand (record the commit of the run under ``provenance.commit``).

A new ``paper``-resolution run is compared with the pin where it exists, after its build:
``replicate claims paper`` (exit status 1 naming every changed verdict; ``test_cli``). A test
doing that here skipped in every CI run (CI's pytest has no ``results/``, and its workflow stage
is at the ``ci`` resolution); the verdicts of that ``ci`` run are pinned on their own
(``ci_verdicts.yaml``) and compared by ``.ci/run`` after its workflow stage
(``python -m replicate.pinned``, tests in ``test_pinned.py``).
"""

from __future__ import annotations

from conftest import paper_orbit_tables
from replicate.summary import lookup


def test_pinned_verdicts_of_the_paper_case(paper_pin, paper_summary, paper_claims):
    assert {c["id"]: c["verdict"] for c in paper_claims} == paper_pin["verdicts"]
    # the fixture is the run the pin describes
    points = lookup(paper_summary.table, "A", "independent", "n_points")
    assert points == paper_pin["provenance"]["points"]


def test_the_summary_counts_each_regime_as_the_sweep_tables_do(paper_points, paper_summary):
    """``points_period1``, ``points_chaotic`` and ``points_quasi_periodic`` (what ``A_all_regimes``
    rests on) recounted here from the fixture's sweep tables: per system and sweep, the rows of
    that class (period-1: periodic with period 1)."""
    branch_of = {("independent", "none"): "independent", ("continuation", "up"): "up",
                 ("continuation", "down"): "down"}
    expected = {}
    for (system, mode, direction), rows in paper_points.groupby(["system", "mode", "direction"]):
        branch = branch_of[(mode, direction)]
        periodic = rows["motion_class"] == "periodic"
        expected[(system, branch, "points_period1")] = int((periodic & (rows["period"] == 1)).sum())
        expected[(system, branch, "points_chaotic")] = int(
            (rows["motion_class"] == "chaotic").sum())
        expected[(system, branch, "points_quasi_periodic")] = int(
            (rows["motion_class"] == "quasi-periodic").sum())
    assert len(expected) == 2 * 3 * 3
    summarized = {key: lookup(paper_summary.table, *key) for key in expected}
    assert summarized == expected
    # not a recount of zeros: A has chaotic points, and quasi-periodic ones on its up sweep
    assert expected[("A", "up", "points_quasi_periodic")] > 0
    assert expected[("A", "independent", "points_chaotic")] > 0


def test_every_fold_a_sweep_rides_in_the_paper_run_is_where_the_sweep_leaves_it(paper_points):
    """The located folds against the brute-force sweeps, which know nothing of them: in the
    pinned paper run, each up or down sweep that rode a stable sheet into its fold left the
    sheet within two grid steps of the fold (none earlier, none beyond). Folds no sweep rode
    are where the sweeps sat on another attractor."""
    from replicate.orbits.metrics import NOT_RIDDEN, RIDE_AT_FOLD, fold_rides

    grid = sorted(set(paper_points["omega"]))
    step = (grid[-1] - grid[0]) / (len(grid) - 1)
    for system, tables in paper_orbit_tables().items():
        rides = fold_rides(tables["points"], tables["branches"], tables["membership"], step)
        ridden = rides[rides["ride"] != NOT_RIDDEN]
        assert len(ridden) >= 4, (system, rides)
        assert (ridden["ride"] == RIDE_AT_FOLD).all(), ridden
