"""Summary metrics of the bifurcation analysis (replicate.orbits.metrics) on constructed tables
with known answers."""

from __future__ import annotations

import numpy as np
import pandas as pd

from replicate.orbits.metrics import hysteresis_loops, orbit_metrics, stable_sheets
from replicate.summary import cell_widths


def _branch(branch, omegas, stable, period=1):
    return pd.DataFrame({"branch": branch, "point": range(len(omegas)), "omega": omegas,
                         "stable": stable, "period": period,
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
    from replicate.orbits.analysis import MEMBERSHIP_COLUMNS

    membership = pd.DataFrame(columns=MEMBERSHIP_COLUMNS)
    m = orbit_metrics(_fold_points(), _s_curve(), membership, sweep, omega, cell_widths(omega))
    # two stable sheets on [0.9, 1.2): grid points 0.9, 1.0, 1.1; plus chaos with the stable
    # upper orbit at 1.9
    assert m["orbit_coexistence_intervals"] == 2
    assert np.isclose(m["orbit_coexistence_width"], 0.4)
    assert m["orbit_stable_folds"] == 2 and m["orbit_hysteresis_loops"] == 1
    assert m["orbit_neimark_sacker"] == 0
