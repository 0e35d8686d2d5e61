"""The motion classifier on constructed sequences whose class is known by construction."""

import numpy as np
import pytest

from replicate.analysis.classify import (
    ClassificationThresholds,
    classify_lyapunov,
    classify_motion,
    detect_period,
)

RNG = np.random.default_rng(12345)


def periodic_sequence(n, n_samples=128, amplitude=2.0, noise=0.0):
    """A sequence of exact period n (distinct values within a period) plus uniform noise."""
    cycle = amplitude * np.cos(2 * np.pi * np.arange(n) / n + 0.3) + 0.1 * np.arange(n) / n
    seq = np.tile(cycle, n_samples // n + 1)[:n_samples]
    return seq + noise * RNG.uniform(-1, 1, n_samples)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 7, 16, 64])
def test_exact_periods_are_found_as_the_smallest_period(n):
    seq = periodic_sequence(n)
    assert detect_period(seq, amplitude=2.0) == n


def test_noise_below_tolerance_is_periodic_above_is_not():
    # tolerance = 1e-3 * amplitude = 2e-3; pair differences of noise +/-a are at most 2a
    assert detect_period(periodic_sequence(5, noise=0.5e-3), amplitude=2.0) == 5
    assert detect_period(periodic_sequence(5, noise=5e-3), amplitude=2.0) == 0


def test_tolerance_is_relative_to_the_amplitude():
    seq = periodic_sequence(3, noise=0.5e-3)
    for scale in (1e-6, 1.0, 1e6):
        assert detect_period(scale * seq, amplitude=2.0 * scale) == 3


def test_period_needs_two_repeats_in_the_record():
    seq = periodic_sequence(40, n_samples=70)  # fewer than 2 * 40 samples
    assert detect_period(seq, amplitude=2.0) == 0
    assert detect_period(periodic_sequence(40, n_samples=80), amplitude=2.0) == 40


def test_period_above_the_maximum_is_not_periodic():
    seq = periodic_sequence(65, n_samples=260)
    assert detect_period(seq, amplitude=2.0, max_period=64) == 0
    assert detect_period(seq, amplitude=2.0, max_period=80) == 65


def test_all_coordinates_must_repeat():
    x = periodic_sequence(2)
    d = periodic_sequence(4)
    assert detect_period(np.column_stack([x, d]), amplitude=2.0) == 4


def test_quasi_periodic_and_chaotic_sequences_have_no_period():
    golden = (np.sqrt(5) - 1) / 2
    i = np.arange(256)
    circle = np.cos(2 * np.pi * golden * i)
    assert detect_period(circle, amplitude=1.0) == 0
    logistic = np.empty(256)
    logistic[0] = 0.2
    for k in range(255):
        logistic[k + 1] = 4.0 * logistic[k] * (1 - logistic[k])
    assert detect_period(logistic, amplitude=1.0) == 0


def test_lyapunov_classes():
    t = ClassificationThresholds.from_mapping({})
    assert classify_lyapunov(0.05, 0.005, t) == "chaotic"
    assert classify_lyapunov(0.008, 0.005, t) == "unresolved"  # positive but within 2 sigma
    assert classify_lyapunov(0.001, 0.001, t) == "quasi-periodic"
    assert classify_lyapunov(-0.004, 0.001, t) == "quasi-periodic"
    assert classify_lyapunov(0.001, 0.02, t) == "unresolved"  # too uncertain
    assert classify_lyapunov(-0.02, 0.001, t) == "unresolved"  # periodic level but no period
    assert classify_lyapunov(np.nan, 0.001, t) == "unresolved"


def test_classify_motion_combines_period_exponent_and_failure():
    seq = periodic_sequence(5)
    assert classify_motion(seq, 2.0, lle=-0.02, lle_err=1e-4) == ("periodic", 5)
    # the period wins over the exponent: close to a bifurcation the exponent approaches zero
    assert classify_motion(seq, 2.0, lle=0.0, lle_err=1e-4) == ("periodic", 5)
    golden = (np.sqrt(5) - 1) / 2
    circle = np.cos(2 * np.pi * golden * np.arange(200))
    assert classify_motion(circle, 1.0, lle=0.0005, lle_err=1e-3) == ("quasi-periodic", 0)
    assert classify_motion(circle, 1.0, lle=0.08, lle_err=1e-3) == ("chaotic", 0)
    assert classify_motion(seq, 2.0, lle=-0.02, lle_err=1e-4, failed=True) == ("failed", 0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(poincare=[1.0, np.nan, 1.0], amplitude=1.0), "`poincare` must contain only finite"),
        (dict(poincare=np.ones((2, 2, 2)), amplitude=1.0), "`poincare` must be a 1-D sequence"),
        (dict(poincare=[1.0, 1.0], amplitude=-1.0), "`amplitude` must be a finite number >= 0"),
        (dict(poincare=[1.0, 1.0], amplitude=1.0, max_period=0), "`max_period` must be an integer"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    with pytest.raises(ValueError, match=message):
        detect_period(**kwargs)


def test_thresholds_validate_and_load_from_mapping():
    t = ClassificationThresholds.from_mapping({"max_period": 32, "zero_band": 0.004})
    assert t.max_period == 32 and t.zero_band == 0.004
    with pytest.raises(ValueError, match="unknown key"):
        ClassificationThresholds.from_mapping({"maxperiod": 3})
    with pytest.raises(ValueError, match="`period_rtol` must be a finite number > 0, got -1"):
        ClassificationThresholds.from_mapping({"period_rtol": -1})


# --- reference cases of the engine: the class is known independently of the classifier ------


def _engine_point(repo_root, system, omega, e_a):
    from replicate.analysis import sweep
    from replicate.physics.case_loading import load_case

    data = load_case(repo_root / "data/cases/paper.yaml").as_dict()
    data["unstated"]["e_a"]["value"] = e_a
    case = load_case(repo_root / "data/cases/paper.yaml", data=data, name="reference")
    res = sweep.SweepResolution.from_mapping(dict(points=2, record_periods=64, record_min_periods=64,
                                record_time=1.0, lyapunov_periods=20, lyapunov_min_time=1200.0,
                                lyapunov_periodic_time=300.0, rtol=1e-8, atol=1e-10))
    field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
    y0 = sweep.initial_state(case, field, system)
    n_tr = sweep.transient_periods(omega, 20, 2000.0)
    return field, y0, n_tr, sweep.simulate_point(field, y0, n_tr, res, ClassificationThresholds.from_mapping({}))


def test_engine_linear_regime_is_period_one(repo_root):
    """Small excitation, teeth never separate: the model is linear and its steady state is the
    harmonic response, period 1 by linear theory; the exponent is the axial level -xi."""
    _, _, _, rec = _engine_point(repo_root, "A", 0.3, e_a=0.05)
    assert rec["contact_loss_fraction"] == 0.0
    assert (rec["motion_class"], rec["period"]) == ("periodic", 1)
    assert rec["largest_lyapunov"] == pytest.approx(-0.02, abs=0.002)


def test_engine_period_two_agrees_with_scipy(repo_root):
    """System B at Omega = 1.4 (inside its period-2 band): an independent DOP853 solution
    (rtol 1e-12) shows D repeating after 2 periods and not after 1; the classifier says period 2."""
    from scipy.integrate import solve_ivp

    from replicate.physics.model import relative_displacement

    field, y0, n_tr, rec = _engine_point(repo_root, "B", 1.4, e_a=0.28)
    p, dydt = field.params, np.empty(6)

    def f(t, y):
        field.rhs(t, np.ascontiguousarray(y), p, dydt)
        return dydt.copy()

    times = field.period * np.arange(n_tr + 1, n_tr + 9)
    sol = solve_ivp(f, (0, times[-1]), y0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=times)
    d = relative_displacement(times, sol.y.T, p)
    assert np.max(np.abs(d[2:] - d[:-2])) < 1e-4 < np.max(np.abs(d[1:] - d[:-1]))
    assert (rec["motion_class"], rec["period"]) == ("periodic", 2)


def test_engine_chaotic_point_agrees_with_two_trajectory_estimate(repo_root):
    """System A at Omega = 1.4 (its chaotic band): the two-trajectory estimate of the largest
    exponent, which uses no Jacobian, is clearly positive; the classifier says chaotic."""
    from replicate.analysis.lyapunov import largest_lyapunov_two_trajectory

    field, _, _, rec = _engine_point(repo_root, "A", 1.4, e_a=0.28)
    two = largest_lyapunov_two_trajectory(field, rec["final_state"], n_intervals=150, n_blocks=5)
    assert two.ok and two.value > 0.03
    assert rec["motion_class"] == "chaotic" and rec["period"] == 0
    assert rec["largest_lyapunov"] == pytest.approx(two.value, abs=4 * (two.stderr + rec["largest_lyapunov_err"]))
