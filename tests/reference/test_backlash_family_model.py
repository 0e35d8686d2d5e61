"""The gear model with any backlash function (``model.backlash_model``, issue 15):

* ``smoothed_dead_zone`` with a small corner width converges to System A on a grid of Omega.
* ``tabulated`` from samples of the 7th-order polynomial reproduces System B's sweep points.
* the general field's Jacobian against central differences of its right-hand side.

Systems A and B had fields and a parameter layout of their own until issue 23; the family's
``piecewise_linear`` (k = 1) and ``polynomial`` fields, which replaced them, were shown bitwise
equal to them (trajectories of both equations, whole sweep points, the rest states) before the
change, and the workflow's result trees byte for byte equal across it
(``benchmarks/results/compare_result_trees_one_layout_ci.txt``); the paper's values of A and B
are held by the regression baselines since.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from helpers import CI_SWEEP_SETTINGS

from replicate.analysis import sweep
from replicate.physics import backlash_family as bf
from replicate.physics import model
from replicate.physics.backlash import system_coefficients
from replicate.physics.case_loading import load_case

CASE_FILE = "data/cases/paper.yaml"
#: the ci profile's lengths and tolerances, written out (tests/helpers.py)
RESOLUTION = sweep.SweepResolution.from_mapping(CI_SWEEP_SETTINGS)


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / CASE_FILE)


@pytest.fixture(scope="module")
def polynomial(case):
    return bf.Polynomial(coefficients=tuple(system_coefficients(case, "B")))


def general_point(case, backlash, omega, resolution):
    return sweep.field_point(case, sweep.sweep_backlash_field(case, backlash, omega), None,
                             resolution)


def test_kink_events_decide_event_failures_by_kind(case, polynomial):
    """An event landing that gives up fails a point only where the events are kinks."""
    p = {kind: model.backlash_model(case, spec, 1.0).params for kind, spec in (
        ("pl", bf.PiecewiseLinear(k=0.54)), ("poly", polynomial),
        ("sdz", bf.SmoothedDeadZone(epsilon=0.1)))}
    assert model.events_are_kinks(p["pl"])
    assert not model.events_are_kinks(p["poly"]) and not model.events_are_kinks(p["sdz"])
    assert model.events_are_kinks(model.gear_model(case, "A", 1.0).params)
    assert not model.events_are_kinks(model.gear_model(case, "B", 1.0).params)


def test_a_function_with_another_half_backlash_than_the_case_is_rejected(case):
    with pytest.raises(ValueError) as info:
        model.backlash_model(case, bf.PiecewiseLinear(b=0.5), 1.0)
    for part in ("piecewise_linear", "`b` = 0.5", "parameters.b = 1.0"):
        assert part in str(info.value)
    with pytest.raises(ValueError, match="replicate.physics.backlash_family spec"):
        model.backlash_model(case, "piecewise_linear", 1.0)


# --------------------------------------------------------------------------------------------
# smoothed dead zone -> System A


@pytest.mark.parametrize("omega", [0.5, 1.0, 1.11, 1.5, 2.0])
def test_smoothed_dead_zone_converges_to_system_a(case, omega):
    """epsilon = 1e-3 (sup |f - f_PL| = 6.9e-5): the class and period of System A's point,
    period-1, period-5 and chaotic; the largest exponent within 4 combined standard errors (plus
    1e-3 as in tests/unit/test_sweep_mesh.py: a periodic point's exponent has error 0); a periodic
    point's max |D| within sup |f - f_PL| + 1e-5 (the orbit's shift under a force perturbation,
    measured at most 0.03 times it at these points, plus the integration error at rtol 1e-6)."""
    res = replace(RESOLUTION, equations="mesh")
    spec = bf.SmoothedDeadZone(b=1.0, epsilon=1e-3)
    a = sweep.independent_point(case, "A", omega, res)
    g = general_point(case, spec, omega, res)
    assert a["status"] == g["status"] == 0
    assert (g["motion_class"], g["period"]) == (a["motion_class"], a["period"])
    err = math.hypot(a["largest_lyapunov_err"], g["largest_lyapunov_err"])
    assert abs(g["largest_lyapunov"] - a["largest_lyapunov"]) <= 4 * err + 1e-3
    if a["motion_class"] == "periodic":
        assert abs(g["max_abs_d"] - a["max_abs_d"]) <= spec.sup_error + 1e-5


# --------------------------------------------------------------------------------------------
# tabulated samples of the polynomial -> System B


@pytest.mark.parametrize("omega, period", [(2.0, 1), (1.5, 2)])
def test_tabulated_polynomial_reproduces_system_b(case, polynomial, omega, period):
    """A table of the 7th-order polynomial at 306 points (h = 0.01) on [0.45, 3.5].

    The polynomial is not monotone (its slope is negative for |D| < 0.437), so no admissible
    table covers it all; these points stay in 0.58 <= D <= 1.47, inside the monotone part the
    table samples. There the PCHIP interpolant is within 1.2e-6 of the polynomial (measured
    below). Tolerances: the class, period and largest exponent (the axial -0.02 of a periodic
    point) equal; D's extremes and the contact-loss fraction within 10 times the table's
    interpolation error plus 1e-5 for the integration error at rtol 1e-6 (measured
    differences: 6e-9 at Omega = 2.0, 1.5e-7 at 1.5)."""
    knots = np.linspace(0.45, 3.5, 306)
    table = bf.Tabulated(knots=knots, values=polynomial.evaluate(knots))
    x = np.linspace(0.45, 3.5, 30001)
    interpolation_error = float(np.max(np.abs(table.evaluate(x) - polynomial.evaluate(x))))
    assert interpolation_error < 2e-6
    res = replace(RESOLUTION, equations="mesh")
    b = sweep.independent_point(case, "B", omega, res)
    t = general_point(case, table, omega, res)
    assert b["status"] == t["status"] == 0
    assert (t["motion_class"], t["period"]) == (b["motion_class"], b["period"]) == ("periodic",
                                                                                  period)
    assert t["largest_lyapunov"] == b["largest_lyapunov"]
    assert 0.45 < b["min_d"] and b["max_abs_d"] < 3.5  # inside the table
    tol = 10 * interpolation_error + 1e-5
    for name in ("max_abs_d", "min_d", "contact_loss_fraction"):
        assert abs(t[name] - b[name]) <= tol, name
    np.testing.assert_allclose(t["lyapunov_spectrum"], b["lyapunov_spectrum"], rtol=0, atol=1e-4)


# --------------------------------------------------------------------------------------------
# the general field's Jacobian


@pytest.mark.parametrize("spec, d", [
    (bf.PiecewiseLinear(k=0.54), 1.3),
    (bf.SmoothedDeadZone(epsilon=0.2), 1.04),  # inside the corner band
    (bf.Tabulated(knots=[-2, -1, 1, 1.5, 3], values=[-1, 0, 0, 0.4, 2]), 1.2),
])
def test_general_jacobian_is_the_difference_of_the_field(case, spec, d):
    full = model.backlash_model(case, spec, 1.3)
    p = full.params
    t = 0.7
    y = model.rest_state(p, None) + np.array([0.01, -0.02, 0.015, 0.01, 0.0, 0.05])
    y[4] += d - model.relative_displacement(t, y, p)  # put D where the function is curved
    assert model.relative_displacement(t, y, p) == pytest.approx(d, abs=1e-12)
    for field_, state in ((full, y), (model.mesh_field_from(full), model.mesh_state(t, y, p))):
        n = state.size
        jac = np.zeros((n, n))
        field_.jac(t, state, p, jac)
        fd = np.zeros((n, n))
        h = 1e-6
        for j in range(n):
            up, down, e = np.zeros(n), np.zeros(n), np.zeros(n)
            e[j] = h
            field_.rhs(t, state + e, p, up)
            field_.rhs(t, state - e, p, down)
            fd[:, j] = (up - down) / (2 * h)
        np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-7)
