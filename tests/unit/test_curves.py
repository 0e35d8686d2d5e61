"""The pieces of the bifurcation curves that need no integration (replicate.results.maps.curves,
replicate.analysis.orbits.gear_curves, replicate.analysis.orbits.two_parameter)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from replicate.analysis.orbits.gear_curves import flank_level
from replicate.analysis.orbits.two_parameter import CurveSettings, null_vector
from replicate.results.maps.curves import departure


def _table(rows):
    return pd.DataFrame(rows, columns=["kind", "omega", "period", "branch", "located",
                                       "stable_before"])


def test_departure_is_the_lowest_stability_loss_of_the_low_omega_period1_branch():
    table = _table([
        ("grazing", 0.40, 1, 0, True, True),           # not a loss of period 1
        ("fold", 0.45, 1, 0, True, False),             # an unstable orbit's fold
        ("period_doubling", 0.50, 2, 1, True, True),   # another period
        ("period_doubling", 0.55, 1, 3, True, True),   # another branch
        ("period_doubling", 0.70, 1, 0, True, True),
        ("fold", 0.60, 1, 0, True, True),
    ])
    assert departure(table)["omega"] == 0.60


def test_no_departure_when_the_branch_never_loses_stability():
    assert departure(_table([("grazing", 0.4, 1, 0, True, True)])) is None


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


def _curve_validation(off_fd=0, nearer=2, unexplained=0):
    return {"match_tolerance": 1e-6, "located_points": 10, "located_on_curve": 8 - off_fd,
            "curve_crossings": 11, "crossings_located": 8, "off_curve_by_kind": {"grazing": 2},
            "off_curve_grazings_nearer_tangency_on_curve": nearer,
            "off_curve_grazings_tangency_gap_curve_max": 1e-10,
            "off_curve_grazings_tangency_gap_located_min": 1e-7,
            "off_curve_folds_doublings": off_fd, "crossings_not_located_grazing_partner": 2,
            "crossings_not_located_untraced": 1 - unexplained,
            "crossings_not_located_unexplained": unexplained}


@pytest.mark.parametrize("given, missed", [({}, []), ({"off_fd": 1}, [0]), ({"nearer": 1}, [1]),
                                           ({"unexplained": 1}, [2])])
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
