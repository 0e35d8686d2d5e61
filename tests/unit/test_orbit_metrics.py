"""Summary metrics of the bifurcation analysis (replicate.analysis.orbits.metrics) on constructed
tables with known answers."""

from __future__ import annotations

import numpy as np
import pytest
import pandas as pd

from replicate import io
from replicate.analysis.orbits.metrics import (NOT_RIDDEN, RIDE_AT_FOLD, RIDE_LEFT_EARLY,
                                               RIDE_PAST_FOLD, fold_rides, hysteresis_loops,
                                               orbit_metrics, stable_sheets)
from replicate.results.summary import cell_widths


def _branch(branch, omegas, stable, period=1, origin="low-Omega period-1 orbit",
            message="left [0.1, 3] at Omega = 0.1; left [0.1, 3] at Omega = 3"):
    return pd.DataFrame({"branch": branch, "point": range(len(omegas)), "omega": omegas,
                         "stable": stable, "period": period, "origin": origin,
                         "branch_message": message,
                         "mesh_multipliers_re": [[0.5, 0.1]] * len(omegas),
                         "mesh_multipliers_im": [[0.0, 0.0]] * len(omegas)})


def _s_curve():
    """An S-shaped branch: stable up to 1.2, unstable back to 0.9, stable again up to 2."""
    om = [0.5, 0.8, 1.0, 1.2, 1.1, 1.0, 0.9, 1.0, 1.5, 2.0]
    st = [True, True, True, True, False, False, False, True, True, True]
    return _branch(0, om, st)


def _fold_points():
    return pd.DataFrame({
        "kind": ["fold", "fold"], "omega": [1.2, 0.9], "period": [1, 1], "branch": [0, 0],
        "flank": ["", ""], "stable_before": [True, False], "stable_after": [False, True],
    })


def _sweep_on(direction, omegas, segments, branch=0, step=0.1):
    """Membership rows of a continuation sweep on a grid of step ``step`` from 0.5."""
    from replicate.analysis.orbits.tracing import MEMBERSHIP_COLUMNS

    rows = pd.DataFrame(columns=MEMBERSHIP_COLUMNS)
    rows["omega"] = omegas
    rows["point_index"] = [int(round((o - 0.5) / step)) for o in omegas]
    rows["segment"] = segments
    rows["mode"], rows["direction"], rows["branch"], rows["period"] = "continuation", direction, branch, 1
    rows["stable"] = rows["on_stable_branch"] = True
    return rows


@pytest.mark.parametrize("last, ride", [(1.15, RIDE_AT_FOLD), (0.9, RIDE_LEFT_EARLY),
                                        (1.5, RIDE_PAST_FOLD)])
def test_a_ridden_fold_is_where_the_sweep_leaves_its_sheet(last, ride):
    """The S-curve's lower sheet (branch points 0-3, below the fold at 1.2) is the up sweep's;
    the up sweep's last point on it decides: within two grid steps of the fold, earlier, or
    beyond it (which a located fold forbids)."""
    omegas = [o for o in (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.15, 1.3, 1.4, 1.5) if o <= last]
    segments = [min(2, int(o > 0.8) + int(o > 1.0)) for o in omegas]
    rides = fold_rides(_fold_points(), _s_curve(), _sweep_on("up", omegas, segments), 0.1)
    lower = rides[rides["omega"] == 1.2].iloc[0]
    assert lower["approach"] == "up" and lower["ride"] == ride
    assert lower["gap_steps"] == pytest.approx((1.2 - last) / 0.1)
    # the upper sheet (points 7-9, above the fold at 0.9) belongs to the down sweep: none here
    upper = rides[rides["omega"] == 0.9].iloc[0]
    assert upper["approach"] == "down" and upper["ride"] == NOT_RIDDEN


def test_a_sweep_on_another_branch_does_not_ride_the_fold():
    rides = fold_rides(_fold_points(), _s_curve(),
                       _sweep_on("up", [1.0, 1.1], [1, 2], branch=3), 0.1)
    assert (rides["ride"] == NOT_RIDDEN).all()


def test_stable_sheets_count_both_stable_parts_of_an_s_curve():
    omega = np.array([0.6, 0.95, 1.05, 1.15, 1.3])
    # the upper sheet is stable from its fold at 0.9 on, not only from the next branch point
    assert stable_sheets(_s_curve(), omega, _fold_points()).tolist() == [1, 2, 2, 2, 1]
    # without the located folds, only segments with two stable ends count
    assert stable_sheets(_s_curve(), omega).tolist() == [1, 1, 2, 2, 1]


def test_one_hysteresis_loop_between_two_stable_folds():
    assert hysteresis_loops(_fold_points()) == 1
    unstable_outer = _fold_points().assign(stable_before=[False, False], stable_after=[False, False])
    assert hysteresis_loops(unstable_outer) == 0


def test_coexistence_width_is_the_bistable_interval_plus_chaos_over_a_stable_orbit():
    omega = np.linspace(0.5, 2.0, 16)  # cells 0.1 wide
    sweep = pd.DataFrame({"omega": omega, "status": 0, "motion_class": "periodic"})
    sweep.loc[sweep["omega"].round(6) == 1.9, "motion_class"] = "chaotic"
    from replicate.analysis.orbits.tracing import MEMBERSHIP_COLUMNS

    membership = pd.DataFrame(columns=MEMBERSHIP_COLUMNS)
    m = orbit_metrics(_fold_points(), _s_curve(), membership, sweep, omega, cell_widths(omega))
    # two stable sheets on [0.9, 1.2): grid points 0.9, 1.0, 1.1; plus chaos with the stable
    # upper orbit at 1.9
    assert m["orbit_coexistence_intervals"] == 2
    assert np.isclose(m["orbit_coexistence_width"], 0.4)
    assert m["orbit_stable_folds"] == 2 and m["orbit_hysteresis_loops"] == 1
    assert m["orbit_neimark_sacker"] == 0


def test_liouville_check_allows_only_what_the_conditioning_of_the_monodromy_explains():
    """1e-8 outright; beyond it only up to cond(M) times the shooting's rtol."""
    from replicate.analysis.orbits.tracing import liouville_check

    table = pd.DataFrame({"liouville_error": [1e-10, 5e-6, 5e-6],
                          "liouville_condition": [10.0, 1e5, 1e3]})
    # 5e-6 <= 1e5 * 1e-10 = 1e-5 passes; 5e-6 > max(1e-8, 1e3 * 1e-10 = 1e-7) does not
    assert liouville_check(table, 1e-10) == {"liouville_points": 3, "liouville_within_1e-8": 1,
                                             "liouville_within_bound": 2}


def test_validation_report_fails_on_each_unmet_check(tmp_path):
    """`python -m replicate.results.orbit_validation`: ok lines for a passing system, FAIL lines
    naming the membership fraction, an unexplained jump, the Liouville count and a complex pair on
    the unit circle."""
    import json

    from replicate.results.orbit_validation import check

    good = {"fraction_on_stable_branch": 0.995, "on_stable_branch": 199,
            "periodic_sweep_points": 200, "on_stable_branch_within_rtol": 190,
            "membership_rtol": 1e-5, "on_stable_branch_sweep_integrator": 0,
            "on_stable_branch_slow_transient": 9,
            "on_stable_branch_within_1e-6": 180, "misread_period": 0, "liouville_points": 50,
            "liouville_within_1e-8": 50, "liouville_within_bound": 50,
            "liouville_error_max": 1e-9, "complex_pair_modulus_max": 0.9,
            "complex_pair_modulus_bound": 0.9}
    bad = {**good, "fraction_on_stable_branch": 0.98, "liouville_within_bound": 49,
           "complex_pair_modulus_max": 1.0}
    cont, tables = tmp_path / "continuation", tmp_path / "tables"
    cont.mkdir()
    tables.mkdir()
    from replicate.analysis.orbits.metrics import JUMP_COLUMNS

    columns = ",".join(JUMP_COLUMNS) + "\n"
    explained = "up,1.0,1.01,0,0,P1 b0 lower,1,P1 b1,fold,1.005,fold at Omega = 1.005\n"
    unexplained = "up,1.0,1.03,1,0,P1 b0 lower,1,P1 b1,,,no end between the points\n"
    # A's up sweep leaves the lower sheet at its fold (1.2), B's two grid steps too early; A's
    # 19 jumps of 20 explained pass (95 %), B's 1 of 2 does not
    for system, val, jumps, last in (("A", good, 19 * explained + unexplained, 1.15),
                                     ("B", bad, explained + unexplained, 0.9)):
        (cont / f"validation_{system}.json").write_text(json.dumps(val))
        (cont / f"sweep_jumps_{system}.csv").write_text(columns + jumps)
        io.write_parquet(cont / f"branches_{system}.parquet", _s_curve())
        _fold_points().to_csv(tables / f"bifurcation_points_{system}.csv", index=False)
        omegas = [o for o in (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.15) if o <= last]
        _sweep_on("up", omegas, [min(2, int(o > 0.8) + int(o > 1.0)) for o in omegas]).to_csv(
            cont / f"membership_{system}.csv", index=False)
    lines = check(tmp_path)
    assert not [line for line in lines if line.startswith("FAIL A")], lines
    assert any(line.startswith("ok A: 1 of the 1 stable folds a sweep rode") for line in lines)
    failed = [line for line in lines if line.startswith("FAIL B")]
    assert len(failed) == 5, lines
    assert any("98.0 %" in line for line in failed)
    assert any(line.startswith("FAIL B: 1 of 2 sweep jumps") and "1 across unresolved" in line
               for line in failed)
    assert any(line.startswith("ok A: 19 of 20 sweep jumps") for line in lines)
    assert ("    unexplained: up sweep, Omega 1.000000 -> 1.030000 (1 bridged), P1 b0 lower -> "
            "P1 b1: no end between the points") in lines
    assert any("Liouville on 49 of 50" in line for line in failed)
    assert any("complex-pair modulus 1.0" in line for line in failed)
    assert any("0 of the 1 stable folds a sweep rode" in line for line in failed)
    assert any("left early: up sweep, fold at Omega 1.200000" in line for line in lines)


def test_basin_figure_shows_the_stored_grid_and_names_it_by_its_frequency():
    """The basin grids round-trip through their table (one row per Omega), the figure's image
    is that grid (codes shifted by 2: failed, other, then the attractors) and its legend names
    each attractor by its stable sheet with its largest |D| and the table's fraction; the file
    name carries Omega to 4 decimals."""
    import json

    from replicate.analysis.orbits.tracing import GRID_COLUMNS, basin_panel
    from replicate.figures.basins import plot_basins
    from replicate.study.layout import basin_figures

    labels = np.array([[0, 0, 1], [1, -1, -2]])
    grids = pd.DataFrame([{"omega": 1.23456, "rows": 2, "cols": 3,
                           "labels": labels.ravel().tolist(), "d": [0.0, 1.0, 2.0],
                           "rate": [-1.0, 1.0],
                           "attractors": json.dumps([
                               {"branch": 0, "period": 1, "sheet": "P1 b0 upper",
                                "abs_d_max": 2.094, "points": [[0.5, 0.1]]},
                               {"branch": 0, "period": 1, "sheet": "P1 b0 lower",
                                "abs_d_max": 1.316, "points": [[1.5, -0.5]]}])}],
                         columns=GRID_COLUMNS)
    table = pd.DataFrame({"omega": 1.23456, "attractor": [0, 1, -1, -2],
                          "fraction": [2 / 6, 2 / 6, 1 / 6, 1 / 6]})
    panel = basin_panel(grids, 1.2346)
    assert panel["labels"].tolist() == labels.tolist()
    fig = plot_basins([panel], "A", table)
    ax = fig.axes[0]
    assert np.asarray(ax.images[0].get_array()).tolist() == (labels + 2).tolist()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    # two stable sheets of one branch, told apart by their names and their largest |D|
    assert legend == ["P1 b0 upper, max|D| 2.09: 33%", "P1 b0 lower, max|D| 1.32: 33%",
                      "chaotic/other: 17%"]
    assert "1.2346" in ax.get_title()
    assert basin_figures("paper", "A", table) == [
        "results/paper/figures/basins_A_omega1.2346.png", "results/paper/figures/basins_A_omega1.2346.pdf"]


def _doubling_case():
    """Branch 0 (period 1) stable up to its doubling at 1.005 (located in its segment 1), branch 1
    (period 2) born there and ending at 1.505 on a failed corrector, branch 2 (period 3) from
    1.505 on."""
    branches = pd.concat([
        _branch(0, [0.5, 1.0, 1.01, 2.0], [True, True, False, False]),
        _branch(1, [1.005, 1.2, 1.505], [True] * 3, period=2, origin="doubling at 1.005000",
                message="corrector failed with ds < 1e-05 after Omega = 1.505"),
        _branch(2, [1.505, 1.8], [True] * 2, period=3, origin="sweep point up #30"),
    ])
    points = pd.DataFrame({"kind": ["period_doubling"], "omega": [1.005], "period": [1],
                           "branch": [0], "flank": [""], "stable_before": [True],
                           "stable_after": [False], "segment": [1]})
    return branches, points


def _steps(direction, omegas, branches, segments, **extra):
    index = [int(round((o - 0.5) / 0.01)) for o in omegas]
    return pd.DataFrame({"mode": "continuation", "direction": direction, "point_index": index,
                         "omega": omegas, "branch": branches, "segment": segments, **extra})


def test_a_jump_is_explained_by_the_end_of_the_sheet_it_leaves():
    """Up: P1 -> P2 across branch 0's doubling (the left sheet ends there: explained), P2 -> P3
    where branch 1 ends on a failed corrector (no bifurcation: listed unexplained, with that
    end). Down: P3 -> P2 (branch 2's first end is the Omega range: unexplained) and P2 -> P1,
    where the left sheet is born at the doubling (explained); branch 0's sheet does not end
    between 1.00 and 1.01 on the way down, so the landed sheet's doubling is not what explains
    the up jump."""
    from replicate.analysis.orbits.metrics import sweep_jumps

    branches, points = _doubling_case()
    up = _steps("up", [1.0, 1.01, 1.50, 1.51], [0, 1, 1, 2], [0, 0, 1, 0])
    down = _steps("down", [1.51, 1.50, 1.01, 1.0], [2, 1, 1, 0], [0, 1, 0, 0])
    n, explained, listed = sweep_jumps(pd.concat([up, down]), points, branches, grid_step=0.01)
    assert (n, explained) == (4, 2)
    table = pd.DataFrame(listed)
    assert table[["direction", "sheet_from", "sheet_to", "explained_by"]].values.tolist() == [
        ["up", "P1 b0", "P2 b1", "period_doubling"], ["up", "P2 b1", "P3 b2", ""],
        ["down", "P3 b2", "P2 b1", ""], ["down", "P2 b1", "P1 b0", "branch end"]]
    assert table["end_omega"].tolist()[0] == 1.005 and table["bridged"].eq(0).all()
    assert "corrector failed" in table["left_sheet_end"].iloc[1]
    assert "born at the doubling at 1.005000" in table["left_sheet_end"].iloc[3]


def test_a_jump_across_unresolved_points_is_listed_with_how_many_it_bridged():
    """The up sweep is on branch 0 at 1.00, then off every branch (1.01: not periodic, absent
    from the membership; 1.02: on no branch; 1.025: misread, its orbit of a shorter period than
    the sweep read), and on branch 1 at 1.03: one jump, bridging three points, explained by the
    doubling that ends branch 0's sheet. Steps that only leave a sheet for an unresolved point
    and return to it are no jump."""
    from replicate.analysis.orbits.metrics import sweep_jumps

    branches, points = _doubling_case()
    up = _steps("up", [1.0, 1.02, 1.025, 1.03, 1.2, 1.3], [0, -1, 0, 1, -1, 1],
                [0, -1, 1, 0, -1, 1], misread_period=[0, 0, 1, 0, 0, 0])
    up["point_index"] = [50, 52, 53, 54, 70, 80]
    n, explained, listed = sweep_jumps(up, points, branches, grid_step=0.01)
    assert (n, explained) == (1, 1)
    assert (listed[0]["omega_from"], listed[0]["omega_to"], listed[0]["bridged"]) == (1.0, 1.03, 3)
    assert listed[0]["explained_by"] == "period_doubling"


def test_a_step_across_a_join_is_no_jump_and_the_joined_piece_is_one_attractor():
    """Branch 1 was traced down from a sweep point where branch 0 (the same orbit family) had
    ended early at 1.30, and ended on branch 0's orbit at 1.295 (``joined branch 0``), the first
    point of its joined half. Their stable sheets are one attractor: a sweep stepping from one
    to the other follows one orbit, and where both branches cover it (1.295-1.30) it is one
    stable orbit, not two."""
    from replicate.analysis.orbits.metrics import branch_joins, sweep_jumps

    branches = pd.concat([
        _branch(0, [0.5, 1.0, 1.30], [True] * 3),
        _branch(1, [1.295, 1.5, 2.0], [True] * 3, origin="sweep point up #80",
                message="joined branch 0 at Omega = 1.295 (the same period-1 orbit); "
                        "left [0.1, 3] at Omega = 3"),
    ])
    assert branch_joins(branches) == {1: [(0, 0)]}
    points = pd.DataFrame(columns=["kind", "omega", "branch"])
    across = pd.DataFrame({
        "mode": "continuation", "direction": "up", "point_index": [0, 1],
        "omega": [1.30, 1.31], "branch": [0, 1], "segment": [1, 0]})
    assert sweep_jumps(across, points, branches, grid_step=0.01)[:2] == (0, 0)
    grid = np.array([0.9, 1.297, 1.4, 2.5])
    assert stable_sheets(branches, grid).tolist() == [1, 1, 1, 0]


def test_a_join_beyond_a_branch_that_stopped_short_is_one_attractor():
    """The paper run's System D, period 4: branch 0 is stable up to 1.0815, where its corrector
    failed (a grazing: the crossings of D = +b go from 4 to 6 there); branch 1, traced down from
    1.2, ended at 1.0821 on branch 0's orbit (``joined branch 0``), beyond branch 0's last
    point. The two sheets are one attractor: the sweep steps from one to the other without a
    jump, in both directions. A join whose nearest end of the joined branch is a bifurcation
    is not bridged this way."""
    from replicate.analysis.orbits.metrics import sweep_jumps

    points = pd.DataFrame(columns=["kind", "omega", "branch"])
    failed = "corrector failed with ds < 1e-05 after Omega = 1.0815"

    def case(message0, stable0=(True, True, True)):
        return pd.concat([
            _branch(0, [1.05, 1.07, 1.0815], list(stable0), period=4,
                    message=f"left [0.1, 3] at Omega = 0.1; {message0}"),
            _branch(1, [1.0821, 1.1, 1.2], [True] * 3, period=4, origin="sweep point up #60",
                    message="joined branch 0 at Omega = 1.0821 (the same period-4 orbit); "
                            "left [0.1, 3] at Omega = 3"),
        ])

    up = _steps("up", [1.08, 1.09], [0, 1], [1, 0])
    down = _steps("down", [1.09, 1.08], [1, 0], [0, 1])
    steps = pd.concat([up, down])
    assert sweep_jumps(steps, points, case(failed), grid_step=0.01)[:2] == (0, 0)
    # branch 0's stable sheet ending at a located fold (1.08) is not a branch that stopped
    # short: two attractors, and the up sweep's step from one to the other is a jump at the fold
    fold = pd.DataFrame({"kind": ["fold"], "omega": [1.08], "period": [4], "branch": [0],
                         "flank": [""], "stable_before": [True], "stable_after": [False],
                         "segment": [1]})
    steps = pd.concat([_steps("up", [1.075, 1.09], [0, 1], [1, 0]),
                       _steps("down", [1.09, 1.075], [1, 0], [0, 1])])
    n, _, listed = sweep_jumps(steps, fold, case(failed, (True, True, False)), grid_step=0.01)
    assert n == 2 and [j["explained_by"] for j in listed] == ["fold", ""]


def test_a_join_segment_is_clipped_by_the_joined_piece_of_the_other_branch_only():
    """Branch 0 rises to a fold at 1.25, turns back to 1.1 and rises again to 1.8 (a second,
    distinct orbit over 1.1-1.8); branch 1 joined it at 1.25 coming down from 1.5. Its join
    segment 1.25-1.5 repeats only the orbit of branch 0's first rise (up to 1.25), so it counts
    over 1.25-1.5 beside the second rise: two stable orbits at 1.4. Clipped by branch 0's whole
    span (0.5-1.8) it counted nowhere."""
    branches = pd.concat([
        _branch(0, [0.5, 1.0, 1.25, 1.1, 1.8], [True] * 5),
        _branch(1, [1.25, 1.5, 2.0], [True] * 3, origin="sweep point up #80",
                message="joined branch 0 at Omega = 1.25 (the same period-1 orbit); "
                        "left [0.1, 3] at Omega = 3"),
    ])
    grid = np.array([0.9, 1.4, 1.9])
    assert stable_sheets(branches, grid).tolist() == [1, 2, 1]


@pytest.mark.parametrize("misread, explained, bridged", [
    (6, 1, 1),  # misread on the parent: unresolved, bridged; the sweep went P6 -> P12
    # placed on the parent as an orbit of its own: the sweep left the parent's sheet 2.4 grid
    # steps past the end of its stable part, beyond the two the explanation allows
    (0, 0, 0),
])
def test_a_misread_point_next_to_a_doubling_is_bridged(misread, explained, bridged):
    """System B's up sweep at the paper resolution: on the period-6 parent (branch 0) at 1.1866,
    the sample at 1.1880 reads period 12 and Newton from it falls onto the parent past its
    doubling at 1.184416 (misread, period 6), the next at 1.1895 is on the child born there
    (branch 1). The misread point is no resolved point: the one jump P6 -> P12 bridges it and
    is explained by the doubling that ends the parent's stable sheet."""
    from replicate.analysis.orbits.metrics import sweep_jumps

    branches = pd.concat([
        _branch(0, [1.09, 1.2, 1.30], [True, False, True], period=6),
        _branch(1, [1.184417, 1.2, 1.227], [True] * 3, period=12, origin="doubling at 1.184416",
                message="period fell to 6 at Omega = 1.227 (rejoined the period-6 orbit at its "
                        "doubling, located at Omega = 1.2271 +- 1e-07)"),
    ])
    points = pd.DataFrame({"kind": ["period_doubling", "period_doubling"],
                           "omega": [1.1844161, 1.2271], "branch": [0, 0], "period": [6, 6],
                           "stable_before": [True, False], "stable_after": [False, True],
                           "segment": [0, 1]})
    membership = pd.DataFrame({
        "mode": "continuation", "direction": "up", "point_index": [0, 1, 2],
        "omega": [1.1866, 1.1880, 1.1895], "period": [6, 12, 12], "branch": [0, 0, 1],
        "segment": [0, 0, 0], "misread_period": [0, misread, 0]})
    n, _, listed = sweep_jumps(membership, points, branches, grid_step=0.00145)
    assert (n, sum(bool(j["explained_by"]) for j in listed)) == (1, explained)
    assert listed[-1]["bridged"] == bridged and listed[-1]["sheet_to"] == "P12 b1"


def test_join_segments_at_either_end_of_a_branch_and_of_a_branch_born_at_a_doubling():
    """``branch_joins`` reads each end's message from the halves' order: the downward half's end
    is the first point (segment 0), the upward half's the last (segment ``len - 2``); a branch born
    at a doubling has only the upward half. Branch 1 joined branch 0 at both ends (traced from a
    sweep point between two pieces of one curve): it is one stable orbit with them, counted once,
    and only over the gaps its join segments fill."""
    from replicate.analysis.orbits.metrics import branch_joins

    branches = pd.concat([
        _branch(0, [0.5, 0.8, 1.0], [True] * 3),
        _branch(1, [0.99, 1.05, 1.1, 1.15, 1.21], [True] * 5, origin="sweep point up #60",
                message="joined branch 0 at Omega = 0.99 (the same period-1 orbit); "
                        "joined branch 2 at Omega = 1.21 (the same period-1 orbit)"),
        _branch(2, [1.2, 1.5, 2.0], [True] * 3),
        _branch(3, [1.6, 1.8, 1.95], [True] * 3, period=2, origin="doubling at 1.600000",
                message="joined branch 4 at Omega = 1.95 (the same period-2 orbit)"),
        _branch(4, [1.9, 2.0, 2.5], [True] * 3, period=2, origin="sweep point up #90",
                message="left [0.1, 3] at Omega = 0.1; left [0.1, 3] at Omega = 3"),
    ])
    assert branch_joins(branches) == {1: [(0, 0), (3, 2)], 3: [(1, 4)]}
    grid = np.array([0.7, 0.995, 1.02, 1.205, 1.3, 1.7, 1.93, 1.97])
    #   0.995: branch 0 only (branch 1's join segment 0.99-1.05 counts from 1.0 on); 1.205:
    #   branch 2 only; from 1.7 on the period-1 orbit of branch 2 and one period-2 orbit
    #   (branch 3 up to 1.9, branch 4 from there: branch 3's join segment counts below 1.9)
    assert stable_sheets(branches, grid).tolist() == [1, 1, 1, 1, 1, 2, 2, 2]


def test_a_step_near_a_join_onto_another_sheet_of_the_joining_branch_is_a_jump():
    """Branch 1 joined branch 0 at 1.295 (its segment 0), and folds back near there (its points
    2-3 return to 1.29): a sweep step from branch 0 to branch 1's folded-back segment 2 lies
    within reach of the join in Omega but not along it."""
    from replicate.analysis.orbits.metrics import sweep_jumps

    branches = pd.concat([
        _branch(0, [0.5, 1.0, 1.30], [True] * 3),
        _branch(1, [1.295, 1.5, 1.6, 1.29, 1.2], [True, True, False, True, True],
                origin="sweep point up #80",
                message="joined branch 0 at Omega = 1.295 (the same period-1 orbit); "
                        "left [0.1, 3] at Omega = 0.1"),
    ])
    points = pd.DataFrame(columns=["kind", "omega", "branch"])
    step = pd.DataFrame({
        "mode": "continuation", "direction": "up", "point_index": [0, 1],
        "omega": [1.28, 1.29], "branch": [0, 1], "segment": [1, 3]})
    assert sweep_jumps(step, points, branches, grid_step=0.01)[0] == 1
    along = step.assign(omega=[1.30, 1.31], segment=[1, 0])
    assert sweep_jumps(along, points, branches, grid_step=0.01)[0] == 0
