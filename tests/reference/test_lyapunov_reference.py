"""Lyapunov exponents from the generic code against numbers obtained independently of it:
published largest exponents (Lorenz, Rossler, Ueda; data/published), exact results (Liouville's
formula, the zero exponent of an autonomous flow, a damped linear oscillator's -zeta, the
closed-form tangent map across a kink of the dead-zone oscillator, a forced linear system with
two distinct exponents known exactly), numpy's QR, and the two-trajectory estimate
as a cross-check of the variational one on smooth and kinked systems.

Tolerances. A finite-time exponent fluctuates around its limit; the code's own standard error
``s`` from 10 block averages measures that. Each comparison with a published value allows 4 s
(for Gaussian block means, a false failure once in ~15000 runs; the runs are deterministic, so a
pass is reproducible) and also requires ``s`` below a stated bound, so that a long enough average
has been taken and the test can fail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from replicate._numba import jit
from replicate.analysis.lyapunov import (
    largest_lyapunov_two_trajectory,
    lyapunov_spectrum,
    orthonormalise,
    tangent_map,
)
from replicate.ode import STATUS_STATE_BOUND, IntegratorOptions, VectorField
from replicate.physics.reference_systems import (
    floquet_normal_form,
    floquet_normal_form_exponents,
    forced_linear_oscillator,
    gear_oscillator,
    published_reference,
    reference_system,
)

OPTIONS = IntegratorOptions(rtol=1e-8, atol=1e-10)

# (initial state, renormalisation interval or None = the forcing period, transient intervals,
#  averaging intervals, bound on the standard error of the largest exponent)
RUNS = {
    "lorenz": ([1.0, 1.0, 20.0], 0.5, 100, 2000, 0.01),  # T = 1000
    "rossler": ([1.0, 1.0, 0.0], 1.0, 200, 20000, 0.002),  # T = 20000 (slow mixing)
    "ueda": ([2.5, 0.0], None, 50, 3000, 0.004),  # 3000 forcing periods
}


@pytest.fixture(scope="module")
def estimates():
    """Variational spectrum and two-trajectory estimate of each reference system, computed once."""
    out = {}
    for name, (y0, interval, n_transient, n_intervals, _) in RUNS.items():
        field = reference_system(name)
        kwargs = dict(interval=interval, n_transient=n_transient, n_intervals=n_intervals,
                      options=OPTIONS)
        out[name] = (lyapunov_spectrum(field, y0, **kwargs),
                     largest_lyapunov_two_trajectory(field, y0, **kwargs))
    return out


@pytest.mark.parametrize("name", ["lorenz", "rossler"])
def test_largest_exponent_matches_published_value(estimates, name):
    spectrum, _ = estimates[name]
    assert spectrum.ok, spectrum.message
    published = published_reference(name)["largest"]
    assert spectrum.largest_stderr < RUNS[name][4]
    assert abs(spectrum.largest - published) < 4 * spectrum.largest_stderr, (
        spectrum.largest, spectrum.largest_stderr, published)


#: Forcing periods averaged for the comparison with the published Ueda range (see the test).
UEDA_PERIODS = 12000


def test_ueda_largest_exponent_lies_in_the_published_range():
    """The published range [0.0999, 0.1034], widened only by the statistical error of our average.

    A finite-time exponent averaged over a time T scatters around its limit with a standard
    deviation sigma(T) = sqrt(2 D / T) (D: the diffusion coefficient of the log-stretching, a
    property of the attractor); the spread of the 10 block means measures it at the T used.
    Averaging 12000 forcing periods (T = 12000 * 2 pi = 75 400 time units; measured sigma
    8.6e-4, and 2.1e-3 over 3000 periods, as 1/sqrt(T) predicts) makes the tolerance 4 sigma
    = 0.0034: the estimate must lie in [0.0965, 0.1068]. sigma itself must be below 0.0012
    (the 3000-period value scaled by sqrt(3000 / 12000), with 15 % margin), so that a shorter or
    noisier average cannot pass by widening the band. The project's own long-run estimate
    (``long_run_range``) is not used: it would test the code against itself.
    """
    ref = published_reference("ueda")
    low, high = ref["largest_range"]
    spectrum = lyapunov_spectrum(reference_system("ueda"), RUNS["ueda"][0], n_transient=RUNS["ueda"][2],
                                 n_intervals=UEDA_PERIODS, options=OPTIONS)
    assert spectrum.ok, spectrum.message
    s = spectrum.largest_stderr
    assert s < 0.0012, s
    assert low - 4 * s <= spectrum.largest <= high + 4 * s, (spectrum.largest, s, low, high)


@pytest.mark.parametrize("name", ["lorenz", "rossler"])
def test_autonomous_flow_has_a_zero_exponent(estimates, name):
    spectrum, _ = estimates[name]
    assert abs(spectrum.exponents[1]) < 4 * spectrum.stderr[1] + 1e-4, spectrum.exponents


def test_lorenz_spectrum_sum_is_minus_sigma_plus_one_plus_beta(estimates):
    spectrum, _ = estimates["lorenz"]
    p = published_reference("lorenz")["parameters"]
    exact = -(p["sigma"] + 1.0 + p["beta"])
    # both sides are exact up to integration error (~rtol per unit time)
    assert abs(spectrum.exponents.sum() - exact) < 1e-6 * abs(exact)
    assert abs(spectrum.mean_divergence - exact) < 1e-9 * abs(exact)


@pytest.mark.parametrize("name", ["rossler", "ueda"])
def test_spectrum_sum_equals_time_averaged_divergence(estimates, name):
    # Rossler's divergence a + x - c varies along the orbit; its time average is integrated as a
    # separate quadrature (trace J), the spectrum sum comes from the QR factors.
    spectrum, _ = estimates[name]
    assert abs(spectrum.exponents.sum() - spectrum.mean_divergence) < 1e-6 * abs(
        spectrum.mean_divergence)
    if name == "ueda":
        assert spectrum.mean_divergence == pytest.approx(
            -published_reference("ueda")["parameters"]["damping"], rel=1e-12)


@pytest.mark.parametrize("name", ["lorenz", "rossler", "ueda"])
def test_two_trajectory_estimate_agrees_with_variational(estimates, name):
    spectrum, pair = estimates[name]
    assert pair.ok, pair.message
    combined = math.hypot(spectrum.largest_stderr, pair.stderr)
    assert abs(spectrum.largest - pair.value) < 3 * combined, (spectrum.largest, pair.value,
                                                                 combined)


def test_damped_linear_oscillator_exponents_are_minus_zeta():
    zeta = 0.05
    field = forced_linear_oscillator(zeta, 1.0, 1.3)
    spectrum = lyapunov_spectrum(field, [0.0, 0.0], n_intervals=200, options=OPTIONS)
    pair = largest_lyapunov_two_trajectory(field, [0.0, 0.0], n_intervals=200, options=OPTIONS)
    # exact: the eigenvalues -zeta +/- i sqrt(1 - zeta^2); over ~1000 time units the QR
    # estimates carry an O(1/T) bounded-oscillation error
    np.testing.assert_allclose(spectrum.exponents, [-zeta, -zeta], atol=1e-4)
    assert abs(pair.value + zeta) < 1e-4
    assert spectrum.exponents.sum() == pytest.approx(-2 * zeta, abs=1e-8)


#: the forced linear system whose exponents are l1 = growth (Omega - omega_c) = -0.08 and
#: l2 = l1 + detuning = -0.78 exactly (reference_systems.floquet_normal_form)
EXACT = dict(growth=0.2, omega_c=1.5, detuning=-0.7, rotation=0.0, half_turns=1)


@pytest.mark.parametrize("interval", [None, 0.77], ids=["period", "other"])
def test_exponents_of_a_system_with_exact_exponents(interval):
    """Two distinct exponents known exactly, in a frame that turns half a circle per forcing
    period: each QR interval from t0 = 0 multiplies the columns by exp(l_i Delta), so the
    estimates equal l_i to the integration error, at any averaging length and any interval. A
    renormalisation time off by a fraction ``f`` moves each by ``f |l_i|`` (0.1 %: 8e-5 and
    8e-4), far outside the 1e-7 allowed; unlike the spectrum's sum against the mean divergence
    (Liouville), which such an error leaves intact, this sees it."""
    omega = 1.1
    field = floquet_normal_form(**EXACT, forcing=0.3, omega=omega)
    exact = floquet_normal_form_exponents(EXACT["growth"], EXACT["omega_c"], EXACT["detuning"],
                                          omega)
    kwargs = dict(interval=interval, n_intervals=60, n_blocks=6, options=OPTIONS)
    spectrum = lyapunov_spectrum(field, [0.1, 0.2], **kwargs)
    pair = largest_lyapunov_two_trajectory(field, [0.1, 0.2], n_align=40, **kwargs)
    assert spectrum.ok and pair.ok
    np.testing.assert_allclose(spectrum.exponents, exact, rtol=1e-7, atol=0)
    np.testing.assert_allclose(spectrum.block_exponents, np.tile(exact, (6, 1)), rtol=1e-7, atol=0)
    assert spectrum.time == pytest.approx(60 * (interval or field.period), rel=1e-15)
    # the separation has turned into the most expanding direction within the 40 alignment
    # intervals (the other component shrinks by exp(-0.7 Delta) per interval: 1e-9 at least)
    assert pair.value == pytest.approx(exact[0], rel=1e-7, abs=0)


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
def test_tangent_map_across_a_kink_matches_closed_form(method):
    # Dead-zone oscillator, undamped: free flight from (x0, v0) to x = b at t1 = (b - x0)/v0,
    # then harmonic contact x = b + v0 sin(t - t1). Differentiating the closed-form flow gives
    # Phi = [[cos tau, sin tau + t1 cos tau], [-sin tau, cos tau - t1 sin tau]], tau = T - t1,
    # i.e. Phi_contact(tau) Phi_free(t1): the saltation matrix at the kink is the identity.
    b, x0, v0 = 1.0, 0.3, 0.7
    t1 = (b - x0) / v0
    duration = t1 + 2.0
    tau = duration - t1
    field = gear_oscillator(0.0, 0.0, 0.0, 0.0, b)
    result = tangent_map(field, [x0, v0], duration=duration,
                         options=IntegratorOptions(rtol=1e-12, atol=1e-14, method=method))
    assert result.ok, result.message
    exact = np.array([[math.cos(tau), math.sin(tau) + t1 * math.cos(tau)],
                      [-math.sin(tau), math.cos(tau) - t1 * math.sin(tau)]])
    np.testing.assert_allclose(result.matrix, exact, atol=1e-10)
    np.testing.assert_allclose(result.final_state, [b + v0 * math.sin(tau), v0 * math.cos(tau)],
                               atol=1e-11)


# Points of the kinked, forced dead-zone oscillator x'' + 0.1 x' + f_PL(x) = 0.1 + 0.3 cos(W t)
# (found by a scan of W): chaotic at W = 1.2, periodic with impacts at W = 0.6.
@pytest.mark.parametrize("method", ["dopri5", "dop853"])
@pytest.mark.parametrize("omega, chaotic", [(1.2, True), (0.6, False)])
def test_kinked_system_variational_and_two_trajectory_agree(omega, chaotic, method):
    zeta = 0.05
    field = gear_oscillator(zeta, 0.1, 0.3, omega, 1.0)
    options = IntegratorOptions(rtol=OPTIONS.rtol, atol=OPTIONS.atol, method=method)
    kwargs = dict(n_transient=200, n_intervals=1000 if chaotic else 300, options=options)
    spectrum = lyapunov_spectrum(field, [1.1, 0.0], **kwargs)
    pair = largest_lyapunov_two_trajectory(field, [1.1, 0.0], **kwargs)
    assert spectrum.ok and pair.ok
    assert spectrum.n_events > 100  # the trajectory does cross the kinks
    combined = math.hypot(spectrum.largest_stderr, pair.stderr)
    assert abs(spectrum.largest - pair.value) < 3 * combined
    if chaotic:
        assert spectrum.largest > 10 * spectrum.largest_stderr
    else:
        assert spectrum.largest < -10 * spectrum.largest_stderr
    # Liouville with a constant divergence -2 zeta
    assert spectrum.exponents.sum() == pytest.approx(-2 * zeta, abs=1e-7)


def test_dop853_lorenz_exponent_and_spectrum_sum():
    """The variational and paired-trajectory modes with the 8th-order pair: Lorenz's published
    largest exponent (same criterion as above), its exact spectrum sum, and the two-trajectory
    estimate."""
    y0, interval, n_transient, n_intervals, bound = RUNS["lorenz"]
    options = IntegratorOptions(rtol=OPTIONS.rtol, atol=OPTIONS.atol, method="dop853")
    kwargs = dict(interval=interval, n_transient=n_transient, n_intervals=n_intervals,
                  options=options)
    field = reference_system("lorenz")
    spectrum = lyapunov_spectrum(field, y0, **kwargs)
    pair = largest_lyapunov_two_trajectory(field, y0, **kwargs)
    assert spectrum.ok and pair.ok
    published = published_reference("lorenz")["largest"]
    assert spectrum.largest_stderr < bound
    assert abs(spectrum.largest - published) < 4 * spectrum.largest_stderr
    p = published_reference("lorenz")["parameters"]
    exact = -(p["sigma"] + 1.0 + p["beta"])
    assert abs(spectrum.exponents.sum() - exact) < 1e-6 * abs(exact)
    assert abs(spectrum.mean_divergence - exact) < 1e-9 * abs(exact)
    combined = math.hypot(spectrum.largest_stderr, pair.stderr)
    assert abs(spectrum.largest - pair.value) < 3 * combined


def test_orthonormalise_matches_numpy_qr():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(5, 5)) @ np.diag([1e3, 1.0, 1e-2, 1e-4, 1e-6])  # badly conditioned
    phi = np.ascontiguousarray(a).reshape(-1).copy()
    log_r = np.zeros(5)
    r = np.zeros((5, 5))
    assert orthonormalise(phi, 5, log_r, r)
    q = phi.reshape(5, 5)
    _, r_np = np.linalg.qr(a)
    np.testing.assert_allclose(log_r, np.log(np.abs(np.diag(r_np))), rtol=0, atol=1e-10)
    np.testing.assert_allclose(q.T @ q, np.eye(5), atol=1e-13)
    np.testing.assert_allclose(q @ r, a, atol=1e-12 * np.abs(a).max())


@jit
def _blow_up(t, y, p, dydt):
    dydt[0] = y[0] * y[0]  # y = 1 / (1 - t)


@jit
def _blow_up_jac(t, y, p, jac):
    jac[0, 0] = 2.0 * y[0]


def test_failure_is_a_status_not_an_exception():
    field = VectorField(rhs=_blow_up, jac=_blow_up_jac, n_state=1, params=np.zeros(1))
    options = IntegratorOptions(state_bound=1e6)
    spectrum = lyapunov_spectrum(field, [1.0], interval=0.1, n_intervals=20, n_blocks=2,
                                 options=options)
    assert spectrum.status == STATUS_STATE_BOUND and not spectrum.ok
    assert "state bound" in spectrum.message
    assert spectrum.n_intervals == 9  # the blow-up at t = 1 ends the 10th interval
    pair = largest_lyapunov_two_trajectory(field, [1.0], interval=0.1, n_intervals=20,
                                           n_blocks=2, n_align=0, options=options)
    assert pair.status == STATUS_STATE_BOUND


def test_bad_arguments_are_rejected():
    field = reference_system("ueda")
    with pytest.raises(ValueError, match="`n_blocks`"):
        lyapunov_spectrum(field, [1.0, 0.0], n_intervals=5, n_blocks=10)
    with pytest.raises(ValueError, match="`n_intervals`"):
        lyapunov_spectrum(field, [1.0, 0.0], n_intervals=0)
    with pytest.raises(ValueError, match="`interval`"):
        lyapunov_spectrum(reference_system("lorenz"), [1.0, 1.0, 1.0], n_intervals=10)
    with pytest.raises(ValueError, match="`separation`"):
        largest_lyapunov_two_trajectory(field, [1.0, 0.0], n_intervals=10, separation=0.0)
    with pytest.raises(ValueError, match="`direction`"):
        largest_lyapunov_two_trajectory(field, [1.0, 0.0], n_intervals=10, direction=[0, 0])
