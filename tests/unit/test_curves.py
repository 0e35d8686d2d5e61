"""The pieces of the bifurcation curves that need no integration (replicate.results.maps.curves,
replicate.analysis.orbits.gear_curves, replicate.analysis.orbits.two_parameter)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from replicate.analysis.orbits.gear_curves import flank_level
from replicate.analysis.orbits.two_parameter import CurveSettings, null_vector
from replicate.results.maps.curves import departure, first_period1_lost


def _table(rows):
    return pd.DataFrame(rows, columns=["kind", "omega", "period", "branch", "located",
                                       "stable_before", "stable_after", "segment"])


def _membership(points):
    """Independent sweep points ``(omega, period, branch, segment)``, each on a stable branch
    unless its branch is -1."""
    return pd.DataFrame([{"mode": "independent", "omega": w, "period": n, "branch": b,
                          "segment": k, "on_stable_branch": b >= 0} for w, n, b, k in points])


#: an S-shaped period-1 branch 0 (points in arclength order): its lower sheet folds at 0.61, the
#: middle sheet back down to a fold at 0.41, the upper sheet doubles at 0.62
BRANCHES = pd.DataFrame({"branch": 0, "period": 1, "point": range(9),
                         "omega": [0.30, 0.40, 0.58, 0.55, 0.42, 0.43, 0.50, 0.60, 0.65],
                         "stable": [True, True, True, False, False, True, True, True, False]})
TABLE = _table([
    ("fold", 0.61, 1, 0, True, True, False, 2),
    ("fold", 0.41, 1, 0, True, False, True, 4),
    ("grazing", 0.52, 1, 0, True, True, True, 6),            # no change of stability
    ("period_doubling", 0.62, 1, 0, True, True, False, 7),
])


def test_the_departure_is_the_end_of_the_sheet_the_sweep_leaves():
    """The sweep rode the fold at 0.41 onto the upper sheet and leaves period 1 at 0.64: its
    departure is that sheet's doubling at 0.62, not the lower sheet's fold at 0.61, though both
    lie between its last period-1 point (0.60) and 0.64 (an earlier rule took the lowest)."""
    sweep = _membership([(0.35, 1, 0, 0), (0.5, 1, 0, 6), (0.6, 1, 0, 7), (0.64, 2, -1, -1)])
    omega, point, why = departure(TABLE, BRANCHES, sweep, 0.64, 3.0)
    assert omega == 0.62 and point["kind"] == "period_doubling" and why == ""


def test_a_departure_before_its_sheet_ends_is_a_change_of_basin_named_not_placed():
    """The sweep lands on another orbit at 0.58 while its sheet is stable up to 0.62."""
    sweep = _membership([(0.35, 1, 0, 0), (0.5, 1, 0, 6), (0.58, 2, -1, -1)])
    omega, point, why = departure(TABLE, BRANCHES, sweep, 0.58, 3.0)
    assert point is None and omega == 0.58 and "change of basin" in why and "0.62" in why


def test_a_sweep_that_never_leaves_period1_is_censored_at_the_top_of_the_range():
    sweep = _membership([(0.35, 1, 0, 0)])
    assert departure(TABLE, BRANCHES, sweep, None, 3.0) == (3.0, None, "never leaves period 1")


def test_never_leaving_period1_is_read_from_the_flag_not_from_the_top_of_the_range():
    """A run starting at the last grid point has the metric at the top of the range too."""
    summary = pd.DataFrame({"branch": "independent",
                            "metric": ["first_omega_period1_lost", "period1_never_lost"],
                            "A": [3.0, 0], "B": [3.0, 1]})
    assert first_period1_lost(summary) == {"A": 3.0, "B": None}


def test_flank_level_names_the_boundary_and_refuses_anything_else():
    assert flank_level("+b", 2.0) == 2.0 and flank_level("-b", 2.0) == -2.0
    with pytest.raises(ValueError, match="flank"):
        flank_level("b", 1.0)


def test_null_vector_is_the_unit_kernel_oriented_like_the_previous_tangent():
    jac = np.array([[1.0, 0.0, -1.0], [0.0, 2.0, -2.0]])  # kernel along (1, 1, 1)
    t = null_vector(jac, previous=np.array([-1.0, 0.0, 0.0]))
    assert np.allclose(t, -np.ones(3) / np.sqrt(3))


@pytest.mark.parametrize("box", [(0.0, 1.0, 0.0, 1.0), (1.0, 0.5, 0.0, 1.0), (0.1, 1.0, 1.0, 1.0)])
def test_a_bad_box_is_refused_naming_it(box):
    with pytest.raises(ValueError, match="box"):
        CurveSettings(box=box)


def _curve_validation(off_fd=0, nearer=2, unexplained=0, untraced=0):
    return {"match_tolerance": 1e-6, "located_points": 10, "located_on_curve": 8 - off_fd,
            "curve_crossings": 11, "crossings_located": 8, "off_curve_by_kind": {"grazing": 2},
            "off_curve_grazings_nearer_tangency_on_curve": nearer,
            "off_curve_grazings_tangency_gap_curve_max": 1e-10,
            "off_curve_grazings_tangency_gap_located_min": 1e-7,
            "off_curve_folds_doublings": off_fd, "crossings_not_located_grazing_partner": 2,
            "crossings_located_locally": 1 - unexplained - untraced,
            "crossings_not_located_untraced": untraced,
            "crossings_not_located_unexplained": unexplained}


@pytest.mark.parametrize("given, missed", [({}, []), ({"off_fd": 1}, [0]), ({"nearer": 1}, [1]),
                                           ({"unexplained": 1}, [2]), ({"untraced": 1}, [2])])
def test_the_validation_reports_each_unmet_curve_check_as_a_miss(tmp_path, given, missed):
    import json

    from replicate.results.orbit_validation import MISS, curve_lines

    (tmp_path / "curves").mkdir()
    (tmp_path / "curves" / "validation.json").write_text(
        json.dumps({"A": _curve_validation(**given)}))
    lines = curve_lines(tmp_path)
    assert len(lines) == 3
    assert [i for i, line in enumerate(lines) if line.startswith(MISS)] == missed
    assert all(line.startswith(("ok", MISS)) for line in lines)


def test_no_curve_lines_without_curves(tmp_path):
    from replicate.results.orbit_validation import curve_lines

    assert curve_lines(tmp_path) == []


def test_a_point_its_row_did_not_locate_is_listed_not_checked():
    """A fold the row detected but did not locate (``located`` False: its bisection stopped
    short) has no located Omega to check against a curve: it is listed apart, while a located
    one off every curve is a miss."""
    import pandas as pd

    from replicate.analysis.orbits.gear_curves import GearCurveStudy

    study = object.__new__(GearCurveStudy)
    study.periods = (1, 2)
    study.row_crossings = lambda e_a: [{"curve": 0, "kind": "fold", "period": 1, "flank": "",
                                        "omega": 0.5, "state": np.zeros(2)}]
    table = pd.DataFrame({"kind": ["fold", "fold", "fold"], "period": [1, 1, 1],
                          "flank": [np.nan] * 3, "omega": [0.5 + 1e-8, 0.7, 0.9],
                          "located": [True, False, True], "d": [1.0] * 3, "d_rate": [0.0] * 3})
    check = study.check_row(table, 0.3, "e_a=0.3")
    assert check["located_points"] == 2 and check["located_on_curve"] == 1
    assert [o["omega"] for o in check["off_curve"]] == [0.9]
    assert [d["omega"] for d in check["detected_not_located"]] == [0.7]
    assert check["crossings_located"] == 1


def test_a_change_between_rows_that_no_curve_places_is_bracketed_by_the_rows():
    """Where the departures are on no stable sheet a row traced (so on no curve), the threshold
    record says so and carries the rows' bracket as its uncertainty; and a change of the map's
    verdict where the departures keep their order gets the rows' bracket too."""
    from replicate.results.maps.curves import leaves_period1_threshold

    values = (0.1, 0.2, 0.3)
    rows = {v: {"A": _table([]), "B": _table([])} for v in values}
    branches = {v: {s: BRANCHES.iloc[:0] for s in "AB"} for v in values}
    members = {v: {s: _membership([(0.3, 1, 0, 0)]) for s in "AB"} for v in values}
    lost = {0.1: {"A": 0.5, "B": 0.6}, 0.2: {"A": 0.5, "B": 0.4}, 0.3: {"A": 0.5, "B": 0.45}}
    verdicts = {0.1: "HOLDS", 0.2: "DOES NOT HOLD", 0.3: "UNDECIDED"}
    first, second = leaves_period1_threshold({}, rows, verdicts, 3.0, branches, members, lost)
    assert (first["verdict_below"], first["verdict_above"]) == ("HOLDS", "DOES NOT HOLD")
    assert first["consistent"] and first["rests_on"] == "map rows"
    assert first["e_a"] == pytest.approx(0.15) and first["uncertainty"] == pytest.approx(0.05)
    assert first["note"].startswith("bracketed by the rows only") and "no stable sheet" in first["note"]
    assert (second["e_a_below"], second["e_a_above"]) == (0.2, 0.3)
    assert (second["map_verdict_below"], second["map_verdict_above"]) == ("DOES NOT HOLD",
                                                                           "UNDECIDED")
    assert second["consistent"] is None and "keep their order" in second["note"]


def test_every_other_claim_that_changes_along_e_a_gets_the_rows_bracket():
    from replicate.results.maps.curves import row_bracketed_changes

    verdicts = pd.DataFrame({
        "claim": ["X"] * 3 + ["Y"] * 3 + ["B_leaves_period1_later"] * 3,
        "value": [0.1, 0.2, 0.4] * 3,
        "verdict": ["HOLDS", "HOLDS", "UNDECIDED", "HOLDS", "HOLDS", "HOLDS",
                    "HOLDS", "DOES NOT HOLD", "HOLDS"]})
    [record] = row_bracketed_changes(verdicts)  # Y never changes; the curves do the last one
    assert record["claim"] == "X" and record["rests_on"] == "map rows"
    assert (record["e_a_below"], record["e_a_above"]) == (0.2, 0.4)
    assert record["e_a"] == pytest.approx(0.3) and record["uncertainty"] == pytest.approx(0.1)
    assert (record["map_verdict_below"], record["map_verdict_above"]) == ("HOLDS", "UNDECIDED")
    assert record["verdict_below"] == "" and record["consistent"] is None  # no curve verdict
