"""The gear model's kernels against references written from the paper's dimensional equations.

The reference (``DimensionalGear``) knows nothing of the first-order non-dimensional form: it
builds dimensional masses, stiffnesses and forces from the non-dimensional groups of
``docs/model.md`` section 2, evaluates the paper's three second-order equations of motion as
printed (mesh damping and backlash force inside each), and solves the 3x3 mass-matrix system with
``numpy.linalg.solve``. Agreement checks the derivation (the hand inversion of the mass matrix
and every scaling) as well as the compiled code.
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

import re

import numpy as np
import pytest

from replicate.physics import backlash_family as bf
from replicate.physics import model
from replicate.physics.backlash import read_adopted_polynomial
from replicate.physics.case_loading import load_case

CASE_FILE = "data/cases/paper.yaml"


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / CASE_FILE)


def variant(case, **changes):
    """The case with some non-dimensional parameters replaced (all terms switched on)."""
    params = dict(case.parameters)
    params.update(changes)
    return dataclasses.replace(case, parameters=MappingProxyType(params))


#: Every term of the equations active, non-round values, k33 != 1 (general reference frequency).
ALL_TERMS = dict(
    beta_deg=21.0, mu_p=0.37, mu_g=0.19, e_0=0.13, e_a=0.27, f_a=0.08, omega_a_ratio=0.6,
    phi=0.7, f_z=0.05, k33=1.3, k=0.25, f_m=0.4, xi11=0.03, xi22=0.045, xi33=0.06,
    k11=1.2, k22=0.9, b=1.0,
)


class DimensionalGear:
    """The paper's three equations of motion in SI-like units, from non-dimensional groups.

    Arbitrary scales: equivalent mass ``m_e``, reference frequency ``omega_n`` and length
    ``b_c``; everything else follows from the definitions in docs/model.md.
    """

    def __init__(self, params, omega, backlash, m_e=1.7, omega_n=137.0, b_c=3.0e-4):
        pr = params
        self.m_e, self.omega_n, self.b_c = m_e, omega_n, b_c
        self.m_p = m_e / pr["mu_p"]
        self.m_g = m_e / pr["mu_g"]
        self.c_pz = 2 * pr["xi11"] * self.m_p * omega_n
        self.c_gz = 2 * pr["xi22"] * self.m_g * omega_n
        self.k_pz = pr["k11"] * self.m_p * omega_n**2
        self.k_gz = pr["k22"] * self.m_g * omega_n**2
        self.c_m = 2 * pr["xi33"] * m_e * omega_n
        self.k_avg = pr["k33"] * m_e * omega_n**2
        self.k_amp = pr["k"] * self.k_avg
        self.phi = pr["phi"]
        self.omega_m = omega * omega_n
        self.omega_a = pr["omega_a_ratio"] * self.omega_m
        force_scale = m_e * omega_n**2 * b_c
        self.F_m = pr["f_m"] * force_scale
        self.F_a = pr["f_a"] * force_scale
        self.F_z = pr["f_z"] * force_scale
        self.e0 = pr["e_0"] * b_c
        self.ea = pr["e_a"] * b_c
        self.tan_b = math.tan(math.radians(pr["beta_deg"]))
        self.b_half = pr["b"] * b_c
        self.backlash = backlash  # non-dimensional f(D); dimensional f_h(d) = b_c f(d / b_c)

    def f_h(self, delta):
        return self.b_c * self.backlash(delta / self.b_c)

    def mesh_deflection(self, t, q, qd):
        """delta and its rate, from x - z_p/tan(beta) + z_g/tan(beta) - e(t)."""
        e = self.e0 + self.ea * math.cos(self.omega_m * t)
        e_dot = -self.ea * self.omega_m * math.sin(self.omega_m * t)
        zp, zg, x = q
        zpd, zgd, xd = qd
        return (x - zp / self.tan_b + zg / self.tan_b - e,
                xd - zpd / self.tan_b + zgd / self.tan_b - e_dot)

    def accelerations(self, t, q, qd):
        """(z_p'', z_g'', x'') from the paper's three equations, mass matrix solved numerically."""
        delta, delta_dot = self.mesh_deflection(t, q, qd)
        k_m = self.k_avg + self.k_amp * math.cos(self.omega_m * t + self.phi)
        damping = self.c_m * delta_dot
        spring = k_m * self.f_h(delta)
        zp, zg, _ = q
        zpd, zgd, _ = qd
        mass = np.array([
            [self.m_p, 0.0, 0.0],
            [0.0, self.m_g, 0.0],
            [-self.m_e / self.tan_b, self.m_e / self.tan_b, self.m_e],
        ])
        rhs = np.array([
            -self.F_z - self.c_pz * zpd - damping - self.k_pz * zp - spring,
            self.F_z - self.c_gz * zgd + damping - self.k_gz * zg + spring,
            self.F_m + self.F_a * math.cos(self.omega_a * t) - damping - spring,
        ])
        return np.linalg.solve(mass, rhs)

    def nondimensional_rhs(self, tau, y):
        """dX/dtau from the dimensional accelerations: X'' = z''/(b_c omega_n^2)."""
        t = tau / self.omega_n
        q = np.array([y[0], y[2], y[4]]) * self.b_c
        qd = np.array([y[1], y[3], y[5]]) * self.b_c * self.omega_n
        acc = self.accelerations(t, q, qd) / (self.b_c * self.omega_n**2)
        return np.array([y[1], acc[0], y[3], acc[1], y[5], acc[2]])

    def relative_displacement(self, tau, y):
        t = tau / self.omega_n
        q = np.array([y[0], y[2], y[4]]) * self.b_c
        return self.mesh_deflection(t, q, np.zeros(3))[0] / self.b_c

    def mesh_state(self, tau, y):
        """(D, dD/dtau) of the non-dimensional state ``y``: the initial state of the 1-DOF mesh
        equation (``test_model_validation.mesh_oscillator_trajectory``)."""
        t = tau / self.omega_n
        q = np.array([y[0], y[2], y[4]]) * self.b_c
        qd = np.array([y[1], y[3], y[5]]) * self.b_c * self.omega_n
        delta, delta_dot = self.mesh_deflection(t, q, qd)
        return np.array([delta / self.b_c, delta_dot / (self.b_c * self.omega_n)])


def pl_reference(b):
    return lambda d: d - b if d > b else (d + b if d < -b else 0.0)


def poly_reference(coefficients):
    """Odd polynomial by explicit powers (not Horner), coefficients for powers 1, 3, 5, ..."""
    return lambda d: sum(c * d ** (2 * j + 1) for j, c in enumerate(coefficients))


def adopted_coefficients(root):
    return [t.value for t in read_adopted_polynomial(root).values()]


def random_states(rng, n, scale=2.0):
    return rng.normal(scale=scale, size=(n, 6))


# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("system", ["A", "B"])
@pytest.mark.parametrize("omega", [0.37, 1.0, 2.9])
def test_rhs_matches_dimensional_equations(case, repo_root, system, omega):
    vcase = variant(case, **ALL_TERMS)
    field = model.gear_model(vcase, system, omega)
    backlash = (pl_reference(ALL_TERMS["b"]) if system == "A"
                else poly_reference(adopted_coefficients(repo_root)))
    ref = DimensionalGear(vcase.parameters, omega, backlash)
    rng = np.random.default_rng(3)
    out = np.empty(6)
    for y in random_states(rng, 40):
        tau = rng.uniform(0, 50)
        field.rhs(tau, y, field.params, out)
        expected = ref.nondimensional_rhs(tau, y)
        np.testing.assert_allclose(out, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())
        assert model.relative_displacement(tau, y, field.params) == pytest.approx(
            ref.relative_displacement(tau, y), rel=1e-12, abs=1e-12)


def test_rhs_paper_case_matches_dimensional_equations(case, repo_root):
    """The case as loaded (published + unstated values), not only the all-terms variant."""
    for system, backlash in (("A", pl_reference(1.0)),
                             ("B", poly_reference(adopted_coefficients(repo_root)))):
        field = model.gear_model(case, system, 1.4)
        ref = DimensionalGear(case.parameters, 1.4, backlash)
        rng = np.random.default_rng(11)
        out = np.empty(6)
        for y in random_states(rng, 20):
            field.rhs(0.9, y, field.params, out)
            np.testing.assert_allclose(out, ref.nondimensional_rhs(0.9, y), rtol=1e-11,
                                       atol=1e-12)


def finite_difference_jacobian(field, tau, y, h=1e-6):
    jac = np.empty((6, 6))
    plus, minus = np.empty(6), np.empty(6)
    for j in range(6):
        step = np.zeros(6)
        step[j] = h
        field.rhs(tau, y + step, field.params, plus)
        field.rhs(tau, y - step, field.params, minus)
        jac[:, j] = (plus - minus) / (2 * h)
    return jac


@pytest.mark.parametrize("system", ["A", "B"])
def test_jacobian_matches_finite_differences(case, system):
    field = model.gear_model(variant(case, **ALL_TERMS), system, 1.7)
    rng = np.random.default_rng(5)
    jac = np.empty((6, 6))
    checked, in_contact = 0, 0
    # scale 0.6 keeps |D| mostly within System B's fit domain, where the polynomial is O(1)
    for y in random_states(rng, 60, scale=0.6):
        tau = rng.uniform(0, 30)
        d = model.relative_displacement(tau, y, field.params)
        if system == "A" and min(abs(d - 1.0), abs(d + 1.0)) < 1e-3:
            continue  # the slope of f_PL jumps on the kink; differences straddling it are wrong
        field.jac(tau, y, field.params, jac)
        fd = finite_difference_jacobian(field, tau, y)
        # central differences: truncation ~ h^2 |f'''| ~ 1e-12 |J|, rounding ~ eps |f| / h
        np.testing.assert_allclose(jac, fd, rtol=1e-6, atol=1e-7 * np.abs(jac).max())
        checked += 1
        in_contact += abs(d) > 1.0
    assert checked >= 50
    assert 10 <= in_contact <= checked - 10  # both branches of f_PL exercised


def test_jacobian_system_a_branches(case):
    """Slope 1 of f_PL in contact, 0 inside the backlash: the D-column of row 6 tells which."""
    field = model.gear_model(case, "A", 1.0)
    p = field.params
    jac = np.empty((6, 6))
    cot = 1.0 / math.tan(math.radians(case.parameters["beta_deg"]))
    mu = case.parameters["mu_p"] + case.parameters["mu_g"]
    for d, slope in ((1.5, 1.0), (-2.0, 1.0), (0.3, 0.0), (-0.9, 0.0)):
        y = np.zeros(6)
        y[4] = d + case.parameters["e_0"] + case.parameters["e_a"]  # D = X5 - E at tau = 0
        field.jac(0.0, y, p, jac)
        # x'' = (F - P)/m_e + (z_p'' - z_g'')/tan(beta) with z_p'' ~ -P/m_p, z_g'' ~ +P/m_g, and
        # dP/dX5 = k33 (1 + k) f'(D) at tau = 0: dX6'/dX5 = -(1 + (mu_p + mu_g)/tan(beta)) dP/dX5
        expected = -case.parameters["k33"] * (1 + case.parameters["k"]) * slope * (1 + cot * mu)
        assert jac[5, 4] == pytest.approx(expected, rel=1e-13, abs=1e-15)


@pytest.mark.parametrize("system", ["A", "B"])
def test_trace_is_constant_divergence(case, system):
    vcase = variant(case, **ALL_TERMS)
    field = model.gear_model(vcase, system, 0.8)
    expected = -2 * (ALL_TERMS["xi11"] + ALL_TERMS["xi22"] + ALL_TERMS["xi33"])
    assert model.divergence(field.params) == pytest.approx(expected, rel=1e-15)
    rng = np.random.default_rng(9)
    jac = np.empty((6, 6))
    for y in random_states(rng, 20):
        field.jac(rng.uniform(0, 10), y, field.params, jac)
        assert np.trace(jac) == pytest.approx(expected, rel=1e-12)


def test_events_change_sign_on_the_kinks(case):
    field = model.gear_model(case, "A", 1.2)
    assert field.n_events == 2
    g = np.empty(2)
    tau = 0.37
    base = np.array([0.2, -0.1, 0.05, 0.3, 0.0, 0.1])
    d0 = model.relative_displacement(tau, base, field.params)
    for target, index in ((1.0, 0), (-1.0, 1)):
        signs = []
        for offset in (-1e-9, 1e-9):
            y = base.copy()
            y[4] += target + offset - d0
            field.events(tau, y, field.params, g)
            signs.append(np.sign(g[index]))
            assert g[index] == pytest.approx(offset, abs=1e-12)
            # the other surface is far away
            assert abs(g[1 - index]) == pytest.approx(2.0, abs=1e-8)
        assert signs == [-1.0, 1.0]


def test_system_b_has_no_events(case):
    field = model.gear_model(case, "B", 1.2)
    assert field.n_events == 0


def _block(p) -> list[float]:
    """The backlash block of a parameter vector, read from its layout."""
    return p[model.I_BACKLASH:].tolist()


def _coefficients(p) -> list[float]:
    """A polynomial's coefficients, read from its block (after the kind, size and edge)."""
    block = _block(p)
    assert block[0] == bf.KIND_POLYNOMIAL and block[2] == 0.0
    return block[3:]


def test_parameter_vector_layout(case, repo_root):
    p = model.gear_model(case, "B", 2.5).params
    named = {name: float(p[i]) for i, name in enumerate(model.PARAMETER_NAMES)}
    assert named["omega"] == 2.5
    for name in ("xi11", "xi22", "xi33", "k11", "k22", "k33", "k", "f_m", "b", "mu_p", "mu_g",
                 "e_0", "e_a", "f_a", "omega_a_ratio", "phi", "f_z"):
        assert named[name] == case.parameters[name], name
    assert named["cot_beta"] == pytest.approx(1 / math.tan(math.radians(15.0)), rel=1e-15)
    assert model.I_BACKLASH == len(model.PARAMETER_NAMES)
    # [kind code, n, data]: a polynomial's data are its edge (0: none), then its coefficients
    assert _block(p) == [bf.KIND_POLYNOMIAL, 5.0, 0.0, *adopted_coefficients(repo_root)]
    pa = model.gear_model(case, "A", 2.5).params
    # piecewise_linear: b, then the contact stiffness ratio (System A: 1)
    assert _block(pa) == [bf.KIND_PIECEWISE_LINEAR, 2.0, case.parameters["b"], 1.0]


def test_any_polynomial_order(case, repo_root):
    """Order 3 and 9 polynomials through the same kernels, against explicit powers."""
    rng = np.random.default_rng(2)
    out = np.empty(6)
    for coefficients in ([0.17386, 0.06375], [-0.15405, 0.28096, -0.03562, 0.00155, 8.38e-6]):
        field = model.gear_model(case, "B", 0.9, coefficients=np.array(coefficients))
        ref = DimensionalGear(case.parameters, 0.9, poly_reference(coefficients))
        for y in random_states(rng, 10):
            field.rhs(1.1, y, field.params, out)
            np.testing.assert_allclose(out, ref.nondimensional_rhs(1.1, y), rtol=1e-11,
                                       atol=1e-12)


@pytest.mark.parametrize("omega", [0.0, -1.0, float("nan"), float("inf"), "fast", None])
def test_bad_omega(case, omega):
    with pytest.raises(ValueError, match=r"`omega` must be .*> 0, got"):
        model.gear_model(case, "A", omega)


@pytest.mark.parametrize("system", ["C", "a", 1, None])
def test_bad_system(case, system):
    with pytest.raises(ValueError, match=r"`system` must be one of the systems of case 'paper' \(A, B\), got " + re.escape(repr(system))):
        model.gear_model(case, system, 1.0)


def test_bad_coefficients(case):
    with pytest.raises(ValueError, match=r"`coefficients` must be None for system 'A' \(piecewise_linear\)"):
        model.gear_model(case, "A", 1.0, coefficients=np.array([1.0]))
    with pytest.raises(ValueError, match="`coefficients` must be a non-empty 1-D array of finite"):
        model.gear_model(case, "B", 1.0, coefficients=np.array([1.0, np.nan]))


def test_fitted_coefficients_need_fit_results(case):
    settings = dict(case.settings)
    settings["backlash"] = {"system_b": {"coefficients": "fitted", "order": 5}}
    fitted_case = dataclasses.replace(case, settings=MappingProxyType(settings))
    with pytest.raises(ValueError, match="`fit_results` is required"):
        model.gear_model(fitted_case, "B", 1.0)
    field = model.gear_model(fitted_case, "B", 1.0, fit_results={5: np.array([1.0, 2.0, 3.0])})
    assert _coefficients(field.params) == [1.0, 2.0, 3.0]


def test_mesh_period_and_with_omega(case):
    assert model.mesh_period(0.5) == pytest.approx(4 * math.pi, rel=1e-15)
    p = model.gear_model(case, "A", 1.0).params
    q = model.with_omega(p, 2.0)
    assert q[model.I_OMEGA] == 2.0 and p[model.I_OMEGA] == 1.0
    assert np.array_equal(np.delete(p, model.I_OMEGA), np.delete(q, model.I_OMEGA))
    with pytest.raises(ValueError, match="`omega` must be"):
        model.mesh_period(-2)


def test_contact_loss(case):
    p = model.gear_model(case, "A", 1.0).params
    e = case.parameters["e_0"] + case.parameters["e_a"]
    ys = np.zeros((4, 6))
    ys[:, 4] = np.array([0.5, 1.5, -0.99, 3.2]) + e  # D at tau = 0
    assert model.contact_loss(0.0, ys, p).tolist() == [True, False, True, False]


@pytest.mark.parametrize("system", ["A", "B"])
def test_rest_state_is_an_equilibrium(case, system):
    """With the excitation switched off, the rest state is a fixed point of the reference."""
    quiet = variant(case, **{**ALL_TERMS, "e_a": 0.0, "k": 0.0, "f_a": 0.0})
    field = model.gear_model(quiet, system, 1.0)
    y = model.rest_state(field.params, system)
    backlash = pl_reference(1.0) if system == "A" else poly_reference(
        _coefficients(field.params))
    ref = DimensionalGear(quiet.parameters, 1.0, backlash)
    np.testing.assert_allclose(ref.nondimensional_rhs(0.3, y), 0.0, atol=1e-13)
    d = model.relative_displacement(0.0, y, field.params)
    assert d > 1.0  # in contact on the drive side


def test_axial_exponents(case):
    p = model.gear_model(variant(case, **ALL_TERMS), "A", 1.0).params
    expected = sorted([-ALL_TERMS["xi11"]] * 2 + [-ALL_TERMS["xi22"]] * 2, reverse=True)
    # real parts of the eigenvalues of the axial blocks [[0, 1], [-k, -2 xi]]
    eig = []
    for xi, kk in ((ALL_TERMS["xi11"], ALL_TERMS["k11"]), (ALL_TERMS["xi22"], ALL_TERMS["k22"])):
        eig += list(np.linalg.eigvals(np.array([[0, 1], [-kk, -2 * xi]])).real)
    np.testing.assert_allclose(model.axial_exponents(p), sorted(eig, reverse=True), rtol=1e-12)
    np.testing.assert_allclose(model.axial_exponents(p), expected, rtol=1e-12)


@pytest.mark.parametrize("xi_scale", [1.0, 30.0, "critical"])
def test_axial_transition_equals_the_matrix_exponential(case, xi_scale):
    """The closed-form ``expm(A t)`` per axial mode against scipy's ``expm`` of the 4x4 matrix:
    the paper's underdamped modes, overdamped ones (damping x30) and a critically damped one
    (the fallback)."""
    from scipy.linalg import expm

    p = model.gear_model(case, "A", 1.0).params.copy()
    if xi_scale == "critical":
        p[model.I_XI11] = math.sqrt(p[model.I_K11])
    else:
        p[model.I_XI11] *= xi_scale
        p[model.I_XI22] *= xi_scale
    for t in (0.01, 2 * math.pi, 40.0, 300.0):
        expected = expm(model.axial_matrix(p) * t)
        assert np.allclose(model.axial_transition(p, t), expected, rtol=1e-10, atol=1e-13)
