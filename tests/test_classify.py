"""The motion classifier on constructed sequences whose class is known by construction."""

import numpy as np
import pytest

from replicate.classify import (
    ClassificationThresholds,
    classify_lyapunov,
    classify_motion,
    detect_period,
    motion_label,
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
    t = ClassificationThresholds()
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


def test_labels():
    assert motion_label("periodic", 5) == "period-5"
    assert motion_label("chaotic", 0) == "chaotic"
    with pytest.raises(ValueError, match="`motion_class` must be one of"):
        motion_label("strange", 0)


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
        ClassificationThresholds(period_rtol=-1)
