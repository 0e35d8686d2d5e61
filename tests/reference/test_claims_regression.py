"""The paper case's claim verdicts, pinned.

``tests/data/claims/paper_sweep_slim.parquet`` is a slim copy
(``replicate.results.summary.slim_points``: the columns the summary reads, the maxima cut to their
envelope) of the paper case's ``paper``-resolution sweep tables, and
``paper_bifurcation_points_<system>.csv``, ``paper_membership_<system>.csv`` and
``paper_branches_slim_<system>.parquet`` the tables of its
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
(``python -m replicate.results.pinned``, tests in ``test_pinned.py``).
"""

from __future__ import annotations

from pathlib import Path

from conftest import paper_orbit_tables
from replicate.results.summary import lookup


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
    from replicate.analysis.orbits.metrics import NOT_RIDDEN, RIDE_AT_FOLD, fold_rides

    grid = sorted(set(paper_points["omega"]))
    step = (grid[-1] - grid[0]) / (len(grid) - 1)
    for system, tables in paper_orbit_tables().items():
        rides = fold_rides(tables["points"], tables["branches"], tables["membership"], step)
        ridden = rides[rides["ride"] != NOT_RIDDEN]
        assert len(ridden) >= 4, (system, rides)
        assert (ridden["ride"] == RIDE_AT_FOLD).all(), ridden


def test_every_branch_end_at_a_doubling_is_the_located_doubling_of_the_shorter_orbit():
    """The pinned paper run's doubled branches end at their vertex only: each end "period fell"
    or "ran onto its own orbit" names the doubling of the shorter orbit located there (on that
    orbit, by fixed-Omega bisection of ``det(M + I)``), within two ``max_omega_step`` (0.005) of
    the branch's last point; where a traced branch holds the shorter orbit, the doubling its own
    continuation located (bisection in arclength, another computation) is the same to 1e-6."""
    import re

    from replicate.analysis.orbits.sheets import end_messages

    reach = 2 * 0.005
    for system, tables in paper_orbit_tables().items():
        branches, points = tables["branches"], tables["points"]
        doublings = points[points["kind"] == "period_doubling"]
        checked = agreed = 0
        for b, rows in branches.groupby("branch"):
            rows = rows.sort_values("point")
            ends = zip(end_messages(rows["branch_message"].iloc[0], rows["origin"].iloc[0]),
                       (rows["omega"].iloc[0], rows["omega"].iloc[-1]))
            for message, omega in ends:
                if not (message.startswith("period fell") or message.startswith("ran onto")):
                    continue
                located = re.search(r"period-(\d+) orbit[^;]*?located at Omega = ([0-9.]+)", message)
                assert located, (system, b, message)
                m, at = int(located.group(1)), float(located.group(2))
                assert abs(at - omega) <= reach, (system, b, message)
                bracket = re.search(r"located at Omega = [0-9.]+ \+- ([0-9.e-]+)", message)
                assert bracket is None or float(bracket.group(1)) <= 1e-6, (system, b, message)
                # the same doubling located on a traced branch: equal to far better than the
                # 1e-4 that tells it from another orbit's (a shorter orbit no traced branch
                # holds has none: System A's period-3 orbit at 1.900)
                gap = (doublings.loc[doublings["period"] == m, "omega"] - at).abs()
                if (gap < 1e-4).any():
                    assert gap.min() <= 1e-6, (system, b, message, gap.min())
                    agreed += 1
                checked += 1
        assert checked >= 10 and agreed >= 0.8 * checked, (system, checked, agreed)


def test_every_branch_end_on_a_failed_corrector_or_a_stall_names_a_located_grazing():
    """The pinned paper run's branches that end on a failed corrector or a stall name the grazing
    next to that end: the first one beyond it, located by fixed-Omega Newton within two
    ``max_omega_step`` (0.005) with a bracket of at most one, or one on the last step, which the branch's own
    bifurcation points locate there (System A's kinks stop the predictor-corrector; on B they are
    only the nearest located point). Before, such ends carried only the numerical reason."""
    import re

    from replicate.analysis.orbits.sheets import end_messages

    named = 0
    for system, tables in paper_orbit_tables().items():
        branches, points = tables["branches"], tables["points"]
        grazings = points[points["kind"].isin(["grazing", "border_collision"])]
        for b, rows in branches.groupby("branch"):
            for message in end_messages(rows["branch_message"].iloc[0], rows["origin"].iloc[0]):
                if not (message.startswith("corrector failed") or message.startswith("stalled")):
                    continue
                end = float(re.search(r"(?:after|up to) Omega = ([0-9.]+)", message).group(1))
                beyond = re.search(r"first grazing beyond it: D = ([+-]b) at Omega = ([0-9.]+) "
                                   r"\+- ([0-9.e-]+)", message)
                last = re.search(r"on its last step, between Omega = ([0-9.]+) and ([0-9.]+)",
                                 message)
                assert beyond or last, (system, b, message)
                if beyond:
                    assert abs(float(beyond.group(2)) - end) <= 2 * 0.005, (system, b, message)
                    # bisected to 1e-7 where Newton's method converges next to the kink; B's
                    # period-16 branch 9 (multiplier 5e5) only to 1e-3
                    assert float(beyond.group(3)) <= 0.005, (system, b, message)
                else:
                    lo, hi = sorted(float(v) for v in last.groups())
                    on = grazings[(grazings["branch"] == b) & grazings["omega"].between(lo, hi)]
                    assert len(on), (system, b, message)
                named += 1
    assert named >= 6  # A's 3 and B's 6 in the pinned run


def test_every_sweep_jump_of_the_paper_run_is_listed_and_nearly_all_explained(paper_points):
    """Every jump of the up and down sweeps of the pinned paper run, across unresolved points
    too, is listed, and at least 95 % are explained by a located bifurcation ending the sheet
    they leave (the unexplained ones are named in docs/bifurcations.md)."""
    from replicate.analysis.orbits.metrics import sweep_jumps

    grid = sorted(set(paper_points["omega"]))
    step = (grid[-1] - grid[0]) / (len(grid) - 1)
    docs = (Path(__file__).resolve().parents[2] / "docs" / "bifurcations.md").read_text()
    for system, tables in paper_orbit_tables().items():
        n, explained, listed = sweep_jumps(tables["membership"], tables["points"],
                                           tables["branches"], step)
        assert n >= 10 and explained >= 0.95 * n, (system, n, explained)
        for jump in listed:
            if not jump["explained_by"]:
                named = (f"{system} {jump['direction']} {jump['omega_from']:.4f} -> "
                         f"{jump['omega_to']:.4f}")
                assert named in docs, named
