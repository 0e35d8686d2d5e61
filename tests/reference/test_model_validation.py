"""The gear model through the project's integrator and Lyapunov code, against independent means.

References, none of them built from ``replicate.physics.model``'s kernels:

* ``scipy.integrate.solve_ivp`` (DOP853, rtol = atol = 1e-12) on the paper's dimensional
  equations (``DimensionalGear`` of ``test_model.py``: mass matrix solved with numpy); for
  System A the reference is integrated branch by branch (in contact on either flank, or free),
  each branch a smooth linear field, switching at terminal events ``D = +/- b`` -- so its steps
  never straddle a kink either, and its accuracy is DOP853's on smooth fields;
* the closed-form harmonic solution of System A where it never loses contact (linear with
  constant coefficients when k = 0): a complex 3x3 solve of the dimensional equations;
* the single-degree-of-freedom mesh oscillator ``D'' + 2 xi33 D' + k33 (1 + k cos) f(D) =
  F + e_a Omega^2 cos`` written on its own (docs/model.md section 5);
* Liouville's formula (sum of exponents = time-averaged divergence = -2 (xi11 + xi22 + xi33));
* the two-trajectory estimate of the largest exponent against the variational one;
* Floquet multipliers of the 1-DOF period map (central differences of the reference runs)
  against the variational exponents of a period-1 orbit of System A that crosses its kinks.

Frequencies. The paper case (e_a = 0.1) is periodic almost everywhere; with e_a = 0.6 (case
``VALIDATION``) both systems are chaotic at Omega = 1.1 (largest exponent about 0.12 for A and
0.09 for B) and period-1 at Omega = 2.0 (with contact loss, so System A crosses its kinks twice
per period). These were found by a coarse scan of the largest exponent (see the report of the
model work in issue 3).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from replicate import ode
from replicate.analysis import lyapunov
from replicate.physics import model
from replicate.physics.case_loading import load_case
from test_model import (
    DimensionalGear,
    adopted_coefficients,
    pl_reference,
    poly_reference,
    variant,
)

CASE_FILE = "data/cases/paper.yaml"
E_A_VALIDATION = 0.6
OMEGA_CHAOTIC = 1.1
OMEGA_PERIODIC = 2.0


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / CASE_FILE)


@pytest.fixture(scope="module")
def validation_case(case):
    return variant(case, e_a=E_A_VALIDATION)


def on_attractor(field, system, n_periods=300, rtol=1e-11):
    """A state on (or within ~1e-6 of) the attractor: rest state + transient periods."""
    y0 = model.rest_state(field.params, system)
    tr = ode.integrate_periods(field, y0, n_transient=n_periods, n_record=1,
                                     options=ode.IntegratorOptions(rtol=rtol, atol=rtol))
    assert tr.ok, tr.message
    return tr.final_state


# --------------------------------------------------------------------------------------------
# independent reference trajectories


def _branch_functions(b):
    """System A's three smooth branches: force, and the events (g, direction, next branch)."""
    return {
        +1: (lambda d: d - b, [(lambda d: d - b, -1, 0)]),
        0: (lambda d: 0.0, [(lambda d: d - b, +1, +1), (lambda d: d + b, -1, -1)]),
        -1: (lambda d: d + b, [(lambda d: d + b, +1, 0)]),
    }


def solve_reference(make_rhs, displacement, system, b, coefficients, y0, t_samples, tol=1e-12):
    """solve_ivp DOP853 (rtol = atol = ``tol``) of ``make_rhs(force)`` from 0; states at ``t_samples``.

    ``make_rhs(force)`` returns ``rhs(tau, y)`` for a backlash force ``force(D)``;
    ``displacement(tau, y)`` is D. System B: one smooth run. System A: branch by branch, each
    branch's force smooth (linear), switching at terminal events on D = +/- b. Returns the
    states and the number of branch switches.
    """
    opts = dict(method="DOP853", rtol=tol, atol=tol)
    if system == "B":
        sol = solve_ivp(make_rhs(poly_reference(coefficients)), (0.0, t_samples[-1]), y0,
                        t_eval=t_samples, **opts)
        assert sol.success, sol.message
        return sol.y.T, 0
    branches = _branch_functions(b)
    d0 = displacement(0.0, y0)
    branch = 1 if d0 > b else (-1 if d0 < -b else 0)
    out = np.empty((t_samples.size, len(y0)))
    t, y, filled, switches = 0.0, np.asarray(y0, float), 0, 0
    while filled < t_samples.size:
        force, exits = branches[branch]
        events = []
        for g, direction, _ in exits:
            def event(tau, state, g=g):
                return g(displacement(tau, state))
            event.terminal, event.direction = True, direction
            events.append(event)
        sol = solve_ivp(make_rhs(force), (t, t_samples[-1]), y, t_eval=t_samples[filled:],
                        events=events, **opts)
        assert sol.status >= 0, sol.message
        n_new = np.size(sol.t)  # a list, not an array, when no t_eval point was reached
        if n_new:
            out[filled:filled + n_new] = np.asarray(sol.y).T
            filled += n_new
        if sol.status == 1:
            k = next(i for i, te in enumerate(sol.t_events) if te.size)
            t, y = sol.t_events[k][0], sol.y_events[k][0]
            branch = exits[k][2]
            switches += 1
    return out, switches


def reference_trajectory(params, omega, system, y0, t_samples, coefficients=None, tol=1e-12):
    """The paper's dimensional equations (``DimensionalGear``) through ``solve_reference``."""
    gear = DimensionalGear(params, omega, pl_reference(params["b"]))

    def make_rhs(force):
        return DimensionalGear(params, omega, force).nondimensional_rhs

    return solve_reference(make_rhs, gear.relative_displacement, system, params["b"],
                           coefficients, y0, t_samples, tol)


def mesh_oscillator_trajectory(params, omega, system, d0, t_samples, coefficients=None, tol=1e-12):
    """The closed 1-DOF equation for D (docs/model.md section 5), written on its own; ``d0`` =
    (D, dD/dtau) at tau = 0. Held against the full 6-state model (and so, through
    ``test_model``, against the paper's dimensional equations) by
    ``test_relative_displacement_obeys_mesh_oscillator``."""
    pr = params

    def make_rhs(force):
        def rhs(tau, z):
            stiffness = pr["k33"] * (1 + pr["k"] * math.cos(omega * tau + pr["phi"]))
            drive = (pr["f_m"] + pr["f_a"] * math.cos(pr["omega_a_ratio"] * omega * tau)
                     + pr["e_a"] * omega**2 * math.cos(omega * tau))
            return [z[1], drive - 2 * pr["xi33"] * z[1] - stiffness * force(z[0])]
        return rhs

    return solve_reference(make_rhs, lambda tau, z: z[0], system, pr["b"], coefficients, d0,
                           t_samples, tol)


# --------------------------------------------------------------------------------------------
# 1. trajectories against solve_ivp


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
@pytest.mark.parametrize("system", ["A", "B"])
def test_periodic_trajectory_matches_solve_ivp(validation_case, repo_root, system, method):
    """50 mesh periods at a period-1 point: every Poincare sample and the end state agree."""
    field = model.gear_model(validation_case, system, OMEGA_PERIODIC)
    y0 = on_attractor(field, system)
    n_periods = 50
    T = field.period
    t_samples = T * np.arange(1, n_periods + 1)
    tr = ode.integrate_periods(field, y0, n_record=n_periods,
                                     options=ode.IntegratorOptions(rtol=1e-12, atol=1e-12,
                                                                   method=method))
    assert tr.ok, tr.message
    np.testing.assert_allclose(tr.sample_times[-1], t_samples[-1], rtol=1e-15)
    coefficients = adopted_coefficients(repo_root)
    ref = reference_trajectory(validation_case.parameters, OMEGA_PERIODIC, system, y0,
                               t_samples, coefficients)
    ref, switches = ref
    if system == "A":
        assert switches >= 2 * n_periods - 2  # loses and regains contact once per period
        assert tr.n_events >= 2 * n_periods - 2
    # both integrators at 1e-12 on a stable orbit: the difference stays at the tolerance level
    # (observed: <= 3e-12 over all 50 periods, for A and B)
    err = np.abs(tr.poincare - ref).max()
    assert err < 3e-11, err


@pytest.mark.parametrize("system", ["A", "B"])
def test_chaotic_trajectory_matches_solve_ivp(validation_case, repo_root, system):
    """Chaotic point: agreement while the expected separation tol * exp(lambda t) is small.

    With lambda ~ 0.12 (two-trajectory estimate at this point) a difference of ~1e-11 grows by
    ~e^(0.12 * 5.7) ~ 2 per period, ~1e6 after 20 periods, so the expected separation at the end
    is ~1e-5 and depends on where on the attractor the run starts (observed 3e-7 to 2e-6). The
    bound 1e-4 allows a factor ~10 of finite-time stretching fluctuations over that; an error
    of the integrator shows up as a disagreement over the first 3 periods (bound 1e-10), long
    before chaos amplifies the difference.
    """
    field = model.gear_model(validation_case, system, OMEGA_CHAOTIC)
    y0 = on_attractor(field, system, n_periods=100)
    n_periods = 20
    T = field.period
    t_samples = T * np.arange(1, n_periods + 1)
    tr = ode.integrate_periods(field, y0, n_record=n_periods,
                                     options=ode.IntegratorOptions(rtol=1e-12, atol=1e-12))
    assert tr.ok, tr.message
    ref = reference_trajectory(validation_case.parameters, OMEGA_CHAOTIC, system, y0, t_samples,
                               adopted_coefficients(repo_root))
    ref, _ = ref
    err = np.abs(tr.poincare - ref).max(axis=1)
    assert err[:3].max() < 1e-10, err
    assert err.max() < 1e-4, err
    assert err[-3:].max() > 100 * err[:3].max(), err  # sensitive dependence: it is chaotic


# --------------------------------------------------------------------------------------------
# 2. the linear regime of System A against its closed-form harmonic solution

#: Always in contact (f_m large against the excitation), no parametric term (k = 0): System A
#: is then linear with constant coefficients. A force fluctuation at half the mesh frequency and
#: an axial force are switched on so that every forcing term is checked.
LINEAR = dict(k=0.0, f_m=3.0, e_a=0.1, e_0=0.1, f_a=0.2, omega_a_ratio=0.5, f_z=0.05)


def linear_contact_matrices(gear):
    """(M, C, K) of the dimensional equations in contact with constant stiffness (f(delta) =
    delta - b, k = 0): ``M q'' + C q' + K q = forcing`` for q = (z_p, z_g, x), where
    C = diag(c_pz, c_gz, 0) + c_m s L^T and K = diag(k_pz, k_gz, 0) + k_avg s L^T, with
    L = (-1/tan b, 1/tan b, 1) mapping q to the mesh deflection and s = (1, -1, 1) the sign of
    the mesh force in each equation."""
    g = gear
    L = np.array([-1 / g.tan_b, 1 / g.tan_b, 1.0])
    s = np.array([1.0, -1.0, 1.0])
    M = np.array([[g.m_p, 0, 0], [0, g.m_g, 0], [-g.m_e / g.tan_b, g.m_e / g.tan_b, g.m_e]])
    C = np.diag([g.c_pz, g.c_gz, 0.0]) + g.c_m * np.outer(s, L)
    K = np.diag([g.k_pz, g.k_gz, 0.0]) + g.k_avg * np.outer(s, L)
    return M, C, K


def harmonic_solution(params, omega, gear):
    """Steady state of the dimensional equations with f(delta) = delta - b (in contact).

    M q'' + C q' + K q = r0 + Re(r_m e^{i w_m t}) + Re(r_a e^{i w_a t}) with q = (z_p, z_g, x)
    and (M, C, K) of :func:`linear_contact_matrices`. Returns y(tau) in the model's
    non-dimensional state.
    """
    g = gear
    s = np.array([1.0, -1.0, 1.0])
    M, C, K = linear_contact_matrices(g)
    q0 = np.linalg.solve(K, np.array([-g.F_z, g.F_z, g.F_m]) + s * g.k_avg * (g.e0 + g.b_half))
    terms = []
    for w, r in ((g.omega_m, s * (g.k_avg + 1j * g.omega_m * g.c_m) * g.ea),
                 (g.omega_a, np.array([0, 0, g.F_a], dtype=complex))):
        terms.append((w, np.linalg.solve(-w**2 * M + 1j * w * C + K, r)))

    def state(tau):
        t = tau / g.omega_n
        q = q0 + sum((Q * np.exp(1j * w * t)).real for w, Q in terms)
        qd = sum((1j * w * Q * np.exp(1j * w * t)).real for w, Q in terms)
        y = np.empty(6)
        y[0::2] = q / g.b_c
        y[1::2] = qd / (g.b_c * g.omega_n)
        return y

    return state


@pytest.mark.parametrize("omega", [0.7, 1.9])
def test_linear_regime_matches_harmonic_solution(case, omega):
    params = variant(case, **LINEAR)
    field = model.gear_model(params, "A", omega)
    gear = DimensionalGear(params.parameters, omega, pl_reference(1.0))
    exact = harmonic_solution(params.parameters, omega, gear)
    # the closed form is valid only if it never leaves contact: check D > b on a fine grid
    taus = np.linspace(0, 2 * field.period, 2001)
    d_exact = np.array([gear.relative_displacement(tau, exact(tau)) for tau in taus])
    assert d_exact.min() > 1.5
    # start from rest (off the orbit) and let the transient decay: slowest rate xi11 = 0.02,
    # so 1500 time units leave e^-30 of it
    n_transient = math.ceil(1500 / field.period / 2) * 2
    tr = ode.integrate_periods(
        field, model.rest_state(field.params, "A"), n_transient=n_transient, n_record=4,
        samples_per_period=16, inside_signs=model.CONTACT_LOSS_SIGNS,
        options=ode.IntegratorOptions(rtol=1e-12, atol=1e-12))
    assert tr.ok, tr.message
    assert tr.inside_fraction == 0.0 and tr.observable_min[model.OBS_D] > 1.5
    expected = np.array([exact(tau) for tau in tr.sample_times])
    scale = np.abs(expected).max(axis=0)
    # observed: 2e-11 (Omega = 0.7) and 7e-11 (1.9, |y| up to 13)
    np.testing.assert_allclose(tr.samples, expected, rtol=0, atol=1e-10 * scale.max())
    # the response is not trivial: the oscillating part is resolved to many digits
    assert np.ptp(expected[:, 4]) > 0.05


# --------------------------------------------------------------------------------------------
# the structural property: D obeys a closed 1-DOF equation


@pytest.mark.parametrize("system,omega", [("A", OMEGA_CHAOTIC), ("B", OMEGA_CHAOTIC),
                                          ("A", OMEGA_PERIODIC)])
def test_relative_displacement_obeys_mesh_oscillator(validation_case, repo_root, system, omega):
    """D from the full 6-state model equals D from the 1-DOF equation alone (docs/model.md 5)."""
    field = model.gear_model(validation_case, system, omega)
    y0 = on_attractor(field, system, n_periods=50)
    n_periods = 10
    tr = ode.integrate_periods(field, y0, n_record=n_periods, samples_per_period=4,
                                     options=ode.IntegratorOptions(rtol=1e-12, atol=1e-12))
    assert tr.ok, tr.message
    d_full = model.relative_displacement(tr.sample_times, tr.samples, field.params)
    p = field.params
    d0 = [model.relative_displacement(0.0, y0, p),
          y0[5] - p[model.I_COT_BETA] * (y0[1] - y0[3])]  # E'(0) = 0
    ref, _ = mesh_oscillator_trajectory(validation_case.parameters, omega, system, d0,
                                        tr.sample_times, adopted_coefficients(repo_root))
    err = np.abs(d_full - ref[:, 0])
    assert err.max() < 1e-8, err.max()  # observed <= 2e-10


# --------------------------------------------------------------------------------------------
# 4. Liouville: the spectrum sum is the (constant) divergence


LYAPUNOV_OPTIONS = ode.IntegratorOptions(rtol=1e-9, atol=1e-9)


def assert_spectrum_sum_is_divergence(validation_case, system, omega, options):
    field = model.gear_model(validation_case, system, omega)
    spectrum = lyapunov.lyapunov_spectrum(field, model.rest_state(field.params, system),
                                          n_transient=20, n_intervals=100, n_blocks=5,
                                          options=options)
    assert spectrum.ok, spectrum.message
    p = validation_case.parameters
    expected = -2 * (p["xi11"] + p["xi22"] + p["xi33"])
    assert spectrum.exponents.sum() == pytest.approx(expected, abs=1e-7)


@pytest.mark.parametrize("system", ["A", "B"])
@pytest.mark.parametrize("omega", [0.5, OMEGA_CHAOTIC, 1.6, OMEGA_PERIODIC])
def test_spectrum_sum_is_divergence(validation_case, system, omega):
    """sum(lambda) = -2 (xi11 + xi22 + xi33) from the parameters (docs/model.md, section 3).

    The QR sum telescopes to log|det Phi| / t, and det Phi obeys Liouville exactly, so the only
    difference is the integration error of det Phi: about rtol per unit time, divided by the
    averaging time. Bound 1e-7 (observed <= 1e-9 at rtol 1e-9).
    """
    assert_spectrum_sum_is_divergence(validation_case, system, omega, LYAPUNOV_OPTIONS)


@pytest.mark.parametrize("system", ["A", "B"])
@pytest.mark.parametrize("omega", [OMEGA_CHAOTIC, OMEGA_PERIODIC])
def test_spectrum_sum_is_divergence_with_dop853(validation_case, system, omega):
    """The same Liouville identity with the variational mode of the 8th-order pair."""
    options = ode.IntegratorOptions(rtol=LYAPUNOV_OPTIONS.rtol, atol=LYAPUNOV_OPTIONS.atol,
                                    method="dop853")
    assert_spectrum_sum_is_divergence(validation_case, system, omega, options)


# --------------------------------------------------------------------------------------------
# 5. variational vs two-trajectory largest exponent; the four axial exponents

#: Renormalisation intervals (mesh periods) after a transient of 100: enough for a standard
#: error of ~0.002 on the largest exponent at the chaotic points (run time ~1 s each).
N_LYAPUNOV = 1200


@pytest.mark.parametrize("system", ["A", "B"])
@pytest.mark.parametrize("omega", [OMEGA_CHAOTIC, OMEGA_PERIODIC])
def test_variational_and_two_trajectory_agree(validation_case, system, omega):
    field = model.gear_model(validation_case, system, omega)
    y0 = model.rest_state(field.params, system)
    kwargs = dict(n_transient=100, n_intervals=N_LYAPUNOV, n_blocks=10, options=LYAPUNOV_OPTIONS)
    spectrum = lyapunov.lyapunov_spectrum(field, y0, **kwargs)
    pair = lyapunov.largest_lyapunov_two_trajectory(field, y0, **kwargs)
    assert spectrum.ok and pair.ok, (spectrum.message, pair.message)
    # block standard errors plus a floor for the O(1/t) bias of finite-time exponents
    allowed = 3 * math.hypot(spectrum.largest_stderr, pair.stderr) + 2e-3
    assert abs(spectrum.largest - pair.value) < allowed, (spectrum.largest, pair.value, allowed)
    p = validation_case.parameters
    ordered = np.sort(spectrum.exponents)[::-1]
    if omega == OMEGA_CHAOTIC:
        assert spectrum.largest > 0.05 and pair.value > 0.05  # clearly chaotic
        axial = ordered[1:5]
        # the mesh oscillator's pair sums to its trace -2 xi33
        assert ordered[0] + ordered[5] == pytest.approx(-2 * p["xi33"], abs=2e-3)
    else:
        # periodic: the largest exponent is the axial one, -min(xi11, xi22), not the torsional
        assert pair.value == pytest.approx(-min(p["xi11"], p["xi22"]), abs=2e-3)
        axial = ordered[:4]
        # period-1 with complex Floquet multipliers: the mesh pair is -xi33, -xi33
        np.testing.assert_allclose(ordered[4:], -p["xi33"], atol=3e-3)
    np.testing.assert_allclose(axial, model.axial_exponents(field.params), atol=3e-3)


# --------------------------------------------------------------------------------------------
# 6. convergence of Poincare samples with the tolerance


def _poincare(field, y0, rtol, n_periods=50):
    tr = ode.integrate_periods(field, y0, n_record=n_periods,
                                     options=ode.IntegratorOptions(rtol=rtol, atol=rtol))
    assert tr.ok, tr.message
    return tr.poincare, tr.n_rhs


@pytest.mark.parametrize("system", ["A", "B"])
def test_poincare_samples_converge_with_tolerance(validation_case, system):
    """Period-1 point over 50 periods, System A crossing its kinks 100 times.

    * tightening rtol = atol from 1e-8 to 1e-9 changes every Poincare coordinate by < 1e-7
      (ten times the looser tolerance; observed ~6e-9);
    * against a 1e-13 run, the error is proportional to the tolerance (exponent q ~ 1, as for a
      5th-order pair with local extrapolation) and falls with the work as N_rhs^-p, p ~ 5-7
      (the DP5 order; System A higher than 5 because the event re-takes are a fixed cost).
      Had steps straddled the kinks, p would drop towards 2 (see the RK4 test below).
    """
    field = model.gear_model(validation_case, system, OMEGA_PERIODIC)
    y0 = on_attractor(field, system)
    loose, _ = _poincare(field, y0, 1e-8)
    tight, _ = _poincare(field, y0, 1e-9)
    assert np.abs(loose - tight).max() < 1e-7
    reference, _ = _poincare(field, y0, 1e-13)
    tols = np.array([1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11])
    errors, work = [], []
    for tol in tols:
        samples, n_rhs = _poincare(field, y0, tol)
        errors.append(np.abs(samples - reference).max())
        work.append(n_rhs)
    q = np.polyfit(np.log(tols), np.log(errors), 1)[0]
    p = -np.polyfit(np.log(work), np.log(errors), 1)[0]
    print(f"System {system}: error ~ tol^{q:.2f}, error ~ N_rhs^-{p:.2f}")
    assert 0.8 < q < 1.2, q
    assert 4.5 < p < 8.0, p


@pytest.mark.parametrize("system,low,high", [("A", 1.5, 3.0), ("B", 3.8, 4.2)])
def test_rk4_order(validation_case, system, low, high):
    """Fixed-step RK4 over 20 periods, step T/64 .. T/1024 against a 1e-13 adaptive run.

    System B (smooth): order 4. System A: RK4 has no event location, so steps straddle the
    kinks and the order drops to about 2 (observed 2.2) -- the reason the adaptive integrator
    stops on every crossing.
    """
    field = model.gear_model(validation_case, system, OMEGA_PERIODIC)
    y0 = on_attractor(field, system)
    reference, _ = _poincare(field, y0, 1e-13, n_periods=20)
    steps = np.array([64, 128, 256, 512, 1024])
    errors = []
    for m in steps:
        tr = ode.integrate_rk4(field, y0, step=field.period / m, n_steps=20 * m,
                                     steps_per_sample=m)
        assert tr.ok, tr.message
        errors.append(np.abs(tr.samples - reference).max())
    order = -np.polyfit(np.log(steps), np.log(errors), 1)[0]
    print(f"System {system}: RK4 observed order {order:.2f}")
    assert low < order < high, order


# --------------------------------------------------------------------------------------------
# the variational equations through the kinks: exponents from Floquet multipliers

#: The paper case with e_a = 0.1 (pinned here: the case file's calibrated e_a may change) at
#: Omega = 1.85: a period-1 orbit of System A that loses contact every period, near a period
#: doubling, so its Floquet multipliers are real (about -0.96 and -0.74) and its exponents depend
#: on the Jacobian on both sides of the kinks.
OMEGA_REAL_MULTIPLIERS = 1.85
E_A_REAL_MULTIPLIERS = 0.1


def test_variational_exponents_match_floquet_multipliers(case):
    """Mesh-oscillator exponents from the variational spectrum (through ~2 kink crossings per
    period, no saltation correction) against log|mu| / T of the multipliers of the period map
    of the 1-DOF equation, obtained by central differences of branch-by-branch DOP853 runs."""
    case = variant(case, e_a=E_A_REAL_MULTIPLIERS)
    field = model.gear_model(case, "A", OMEGA_REAL_MULTIPLIERS)
    y0 = on_attractor(field, "A", n_periods=600)
    tr = ode.integrate_periods(field, y0, n_record=2, inside_signs=model.CONTACT_LOSS_SIGNS,
                                     options=ode.IntegratorOptions(rtol=1e-12, atol=1e-12))
    assert np.abs(tr.poincare[1] - tr.poincare[0]).max() < 1e-8  # period-1
    assert 0.05 < tr.inside_fraction < 0.5  # it does lose contact
    p = field.params
    T = field.period
    z0 = np.array([model.relative_displacement(0.0, y0, p),
                   y0[5] - p[model.I_COT_BETA] * (y0[1] - y0[3])])

    def period_map(z):
        out, _ = mesh_oscillator_trajectory(case.parameters, OMEGA_REAL_MULTIPLIERS, "A", z,
                                            np.array([T]))
        return out[-1]

    assert np.abs(period_map(z0) - z0).max() < 1e-9  # z0 is the fixed point
    eps = 1e-6
    monodromy = np.column_stack([(period_map(z0 + e) - period_map(z0 - e)) / (2 * eps)
                                 for e in np.eye(2) * eps])
    multipliers = np.linalg.eigvals(monodromy)
    assert np.all(np.isreal(multipliers))
    floquet = np.sort(np.log(np.abs(multipliers.real)) / T)[::-1]
    assert floquet.sum() == pytest.approx(-2 * case.parameters["xi33"], abs=1e-6)
    spectrum = lyapunov.lyapunov_spectrum(field, y0, n_intervals=1500, n_blocks=10,
                                          options=LYAPUNOV_OPTIONS)
    assert spectrum.ok, spectrum.message
    order = np.argsort(spectrum.exponents)[::-1]
    values, stderr = spectrum.exponents[order], spectrum.stderr[order]
    print(f"Floquet {floquet}, variational {values[[0, 5]]} +/- {stderr[[0, 5]]}")
    # largest: the mesh exponent (~ -0.011, above the axial -0.02); smallest: its partner.
    # Tolerance: 3 block standard errors plus 1e-3 for the O(1/t) finite-time bias.
    for i, expected in ((0, floquet[0]), (5, floquet[1])):
        assert abs(values[i] - expected) < 3 * stderr[i] + 1e-3, (values, stderr, floquet)
    pair = lyapunov.largest_lyapunov_two_trajectory(field, y0, n_intervals=600, n_blocks=10,
                                                    options=LYAPUNOV_OPTIONS)
    assert pair.value == pytest.approx(floquet[0], abs=3 * pair.stderr + 1e-3)
