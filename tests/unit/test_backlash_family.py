"""The backlash family (``replicate.physics.backlash_family``): each kind's compiled value and slope
against independent references -- central finite differences of the value, f_PL's definition,
scipy's adaptive quadrature of the smooth step, scipy's PCHIP -- and its validation messages.

Nothing here compares a kernel with a number it produced itself: the slopes are checked against
differences of the values (so a slope and a value that disagree fail), the smoothed dead zone's
integral against ``scipy.integrate.quad`` of the step, the table's interpolant against
``scipy.interpolate.PchipInterpolator``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import PchipInterpolator

from replicate.physics import backlash_family as bf
from replicate.physics.backlash import (
    odd_polynomial,
    odd_polynomial_derivative,
    piecewise_linear,
    piecewise_linear_derivative,
    system_coefficients,
)
from replicate.physics.case_loading import load_case

#: the adopted 7th-order polynomial (data/published/adopted_polynomial.csv), as a fixed example
ADOPTED = (-0.2012, 0.3695, -0.0538, 0.0027)


def central_difference(spec, x, h):
    return (spec.evaluate(x + h) - spec.evaluate(x - h)) / (2.0 * h)


def _s_reference(u):
    """S(u) written from its definition psi(u) / (psi(u) + psi(1 - u)), psi(t) = exp(-1/t)."""
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    psi_u, psi_v = math.exp(-1.0 / u), math.exp(-1.0 / (1.0 - u))
    return psi_u / (psi_u + psi_v)


# --------------------------------------------------------------------------------------------
# finite differences, every kind, including near the kinks and corners


def _grid_near(points, widths, h):
    """Points around each of ``points`` at the offsets ``widths`` (both signs), none within 3 h
    of a point itself (central differences must not straddle a kink)."""
    out = [p + s * w for p in points for w in widths for s in (-1.0, 1.0)]
    return np.array(sorted(x for x in out if min(abs(x - p) for p in points) > 3 * h))


@pytest.mark.parametrize("k", [1.0, 0.54, 2.5])
def test_piecewise_linear_slope_is_the_difference_of_its_values(k):
    spec = bf.PiecewiseLinear(b=1.0, k=k)
    h = 1e-6
    x = np.concatenate([np.linspace(-4, 4, 81) + 0.013,
                        _grid_near([-1.0, 1.0], [1e-5, 1e-4, 1e-3, 0.1], h)])
    np.testing.assert_allclose(spec.slope(x), central_difference(spec, x, h), rtol=0, atol=1e-8)


def test_polynomial_slope_is_the_difference_of_its_values():
    spec = bf.Polynomial(coefficients=ADOPTED)
    x = np.linspace(-4, 4, 161) + 0.007
    h = 1e-5
    # truncation h^2 |f'''| / 6 <= 1e-10 |f'''|, |f'''| < 300 on [-4, 4]; rounding 1e-16 |f| / h
    np.testing.assert_allclose(spec.slope(x), central_difference(spec, x, h), rtol=1e-8,
                               atol=1e-8)


@pytest.mark.parametrize("epsilon", [0.5, 0.1, 0.01])
def test_smoothed_dead_zone_slope_is_the_difference_of_its_values(epsilon):
    """The slope (S, closed form) against differences of the value (the quadrature of S), on a
    grid across both corner bands and beyond them."""
    spec = bf.SmoothedDeadZone(b=1.0, epsilon=epsilon)
    h = 1e-4 * epsilon
    band = epsilon * np.linspace(-0.6, 0.6, 61) + 0.1234 * h
    x = np.concatenate([np.linspace(-3, 3, 61) + 0.011, 1.0 + band, -1.0 - band])
    # |f'''| = |S''| / epsilon^2 <= 40 / epsilon^2: truncation h^2 40 / (6 epsilon^2) ~ 7e-8
    np.testing.assert_allclose(spec.slope(x), central_difference(spec, x, h), rtol=0, atol=1e-7)


def test_tabulated_slope_is_the_difference_of_its_values():
    knots = np.array([-3.0, -1.5, -1.0, 1.0, 1.2, 2.0, 3.5])
    values = np.array([-2.0, -0.5, 0.0, 0.0, 0.15, 1.0, 2.5])
    spec = bf.Tabulated(knots=knots, values=values)
    h = 1e-7
    x = np.concatenate([np.linspace(-5, 5, 101) + 0.0031,
                        _grid_near(knots.tolist(), [1e-5, 1e-3, 0.05], h)])
    np.testing.assert_allclose(spec.slope(x), central_difference(spec, x, h), rtol=0, atol=1e-6)
    # the slope is continuous at the knots: both sides' cubics give the same slope there
    left, right = spec.slope(knots - 1e-12), spec.slope(knots + 1e-12)
    np.testing.assert_allclose(left, right, rtol=0, atol=1e-9)


# --------------------------------------------------------------------------------------------
# piecewise_linear and polynomial: the kernels of System A and B


def test_piecewise_linear_with_unit_stiffness_is_f_pl_bitwise():
    x = np.concatenate([np.linspace(-3, 3, 601), [-1.0, 1.0, np.nextafter(1.0, 2.0)]])
    spec = bf.PiecewiseLinear(b=1.0)
    assert spec.evaluate(x).tolist() == [piecewise_linear(v, 1.0) for v in x]
    assert spec.slope(x).tolist() == [piecewise_linear_derivative(v, 1.0) for v in x]


@pytest.mark.parametrize("x, expected", [(2.5, 0.54 * 1.5), (-1.5, -0.54 * 0.5), (0.3, 0.0),
                                         (1.0, 0.0), (-1.0, 0.0)])
def test_piecewise_linear_stiffness_from_the_definition(x, expected):
    assert bf.PiecewiseLinear(b=1.0, k=0.54).evaluate(x) == pytest.approx(expected, abs=1e-15)


def test_polynomial_kind_is_the_odd_polynomial_kernel_bitwise():
    x = np.linspace(-4, 4, 81)
    c = np.array(ADOPTED)
    spec = bf.Polynomial(coefficients=ADOPTED)
    assert spec.evaluate(x).tolist() == [odd_polynomial(v, c) for v in x]
    assert spec.slope(x).tolist() == [odd_polynomial_derivative(v, c) for v in x]


# --------------------------------------------------------------------------------------------
# smoothed dead zone


def test_smooth_step_is_its_definition():
    for u in np.linspace(-0.5, 1.5, 201):
        assert bf.smooth_step(u) == pytest.approx(_s_reference(u), rel=1e-13, abs=1e-300)
    # symmetry S(u) + S(1 - u) = 1, which R(1) = 1/2 rests on
    u = np.linspace(0, 1, 101)
    np.testing.assert_allclose([bf.smooth_step(v) + bf.smooth_step(1 - v) for v in u], 1.0,
                               rtol=0, atol=5e-16)  # two roundings


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")  # quad at 1e-15
def test_smooth_ramp_is_the_integral_of_the_step():
    """R(u) against scipy's adaptive quadrature of the reference step, on [0, 1] and beyond."""
    for u in np.concatenate([np.linspace(0.0, 1.0, 41)[1:], [1e-3, 0.05, 0.49, 0.51, 0.999]]):
        ref = quad(_s_reference, 0.0, min(u, 1.0), epsabs=1e-17, epsrel=1e-15, limit=200)[0]
        assert bf.smooth_ramp(u) == pytest.approx(ref, rel=1e-14, abs=3e-16), u
    assert bf.smooth_ramp(-0.3) == 0.0
    assert bf.smooth_ramp(1.7) == pytest.approx(1.2, abs=1e-16)
    half = quad(_s_reference, 0.0, 0.5, epsabs=1e-17, epsrel=1e-15)[0]
    assert bf.SUP_ERROR_CONSTANT == pytest.approx(half, rel=1e-14)
    assert half <= 0.25  # the elementary bound: S <= 1/2 on [0, 1/2]


def test_smooth_ramp_pieces_against_the_quadrature_they_replace():
    """The piecewise Chebyshev R (what the field evaluates) against the 48-node quadrature it
    was built from (the slow reference, kept), on a dense grid of [0, 1] with every piece's
    ends, and the smoothed dead zone's value over both corner bands with either; the slope
    the Jacobian uses is S in closed form, untouched, and still the derivative of the value."""
    edges = np.arange(bf.RAMP_PIECES + 1) / (2.0 * bf.RAMP_PIECES)
    u = np.unique(np.concatenate([np.linspace(0.0, 1.0, 20001), edges, 1.0 - edges,
                                  np.nextafter(edges, -1.0), np.nextafter(edges, 2.0)]))
    pieces = np.array([bf.smooth_ramp(v) for v in u])
    reference = np.array([bf.smooth_ramp_quadrature(v) for v in u])
    assert np.max(np.abs(pieces - reference)) <= 1e-15
    assert bf.smooth_ramp(0.0) == 0.0 and bf.smooth_ramp(1.0) == 0.5
    for b, eps in ((1.0, 0.2), (0.5, 0.05), (1.0, 2.0)):
        x = np.concatenate([np.linspace(b - eps / 2, b + eps / 2, 2001)])
        x = np.concatenate([x, -x])
        value = np.array([bf.smoothed_dead_zone(v, b, eps) for v in x])
        ramp = np.sign(x) * eps * np.array(
            [bf.smooth_ramp_quadrature((abs(v) - b + eps / 2) / eps) for v in x])
        assert np.max(np.abs(value - ramp)) <= 1e-15 * eps
        inner = np.abs(np.abs(x) - b) < 0.45 * eps
        h = 1e-6 * eps
        slope = np.array([bf.smoothed_dead_zone_derivative(v, b, eps) for v in x[inner]])
        diff = np.array([(bf.smoothed_dead_zone(v + h, b, eps)
                          - bf.smoothed_dead_zone(v - h, b, eps)) / (2 * h) for v in x[inner]])
        np.testing.assert_allclose(diff, slope, rtol=0, atol=1e-8)


def test_smoothed_dead_zone_is_exactly_f_pl_outside_its_corners_and_zero_inside():
    spec = bf.SmoothedDeadZone(b=1.0, epsilon=0.2)
    outside = np.concatenate([np.linspace(1.1, 4, 30), np.linspace(-4, -1.1, 30)])
    assert spec.evaluate(outside).tolist() == [piecewise_linear(v, 1.0) for v in outside]
    assert set(spec.slope(outside).tolist()) == {1.0}
    inside = np.linspace(-0.9, 0.9, 37)
    assert set(spec.evaluate(inside).tolist()) == {0.0}
    assert set(spec.slope(inside).tolist()) == {0.0}
    # odd, monotone
    x = np.linspace(-1.2, 1.2, 2401)
    np.testing.assert_array_equal(spec.evaluate(-x), -spec.evaluate(x))
    assert np.all(np.diff(spec.evaluate(x)) >= 0.0)


@pytest.mark.parametrize("epsilon", [0.4, 0.1, 1e-2, 1e-3, 1e-4])
def test_smoothed_dead_zone_converges_to_f_pl_at_the_derived_rate(epsilon):
    """sup |f - f_PL| = R(1/2) epsilon, attained at x = +/- b (the docstring's derivation):
    measured on a grid fine enough to resolve the corner band."""
    b = 1.0
    spec = bf.SmoothedDeadZone(b=b, epsilon=epsilon)
    band = b + epsilon * np.linspace(-0.7, 0.7, 1401)
    x = np.concatenate([band, -band, np.linspace(-3, 3, 601)])
    err = np.abs(spec.evaluate(x) - (x - np.clip(x, -b, b)))
    bound = bf.SUP_ERROR_CONSTANT * epsilon
    assert err.max() <= bound * (1 + 1e-12) + 1e-16
    assert err.max() == pytest.approx(bound, rel=1e-9)  # attained (x = b is on the grid)
    assert spec.sup_error == bound
    assert abs(spec.evaluate(b) - bound) <= 1e-15


# --------------------------------------------------------------------------------------------
# tabulated


def test_tabulated_is_scipys_pchip_inside_and_linear_outside():
    rng = np.random.default_rng(7)
    knots = np.cumsum(rng.uniform(0.1, 0.6, 12)) - 3.0
    values = np.cumsum(rng.choice([0.0, 0.0, 0.3, 1.0], 12))  # with flat runs
    spec = bf.Tabulated(knots=knots, values=values)
    ref = PchipInterpolator(knots, values)
    x = np.linspace(knots[0], knots[-1], 997)
    np.testing.assert_allclose(spec.evaluate(x), ref(x), rtol=0, atol=1e-13)
    np.testing.assert_allclose(spec.slope(x), ref(x, 1), rtol=0, atol=1e-12)
    np.testing.assert_allclose(spec.hermite_slopes(), ref(knots, 1), rtol=0, atol=1e-12)
    # through every point; monotone; flat runs exactly flat
    np.testing.assert_array_equal(spec.evaluate(knots), values)
    assert np.all(np.diff(spec.evaluate(x)) >= 0.0)
    for i in np.flatnonzero(np.diff(values) == 0.0):
        inner = np.linspace(knots[i], knots[i + 1], 9)
        assert set(spec.evaluate(inner).tolist()) == {values[i]}
    # linear continuation with the end slopes
    for end, far in ((0, knots[0] - np.array([0.5, 2.0])), (-1, knots[-1] + np.array([0.5, 2.0]))):
        m = ref(knots[end], 1)
        np.testing.assert_allclose(spec.evaluate(far), values[end] + m * (far - knots[end]),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(spec.slope(far), m, rtol=0, atol=1e-12)


def test_tabulated_reads_a_csv_table(tmp_path):
    path = tmp_path / "mesh_force.csv"
    path.write_text("D,f\n-2,-1\n-1,0\n1,0\n2,1\n3,2.5\n")
    spec = bf.Tabulated.from_csv(path)
    assert spec.knots == (-2.0, -1.0, 1.0, 2.0, 3.0)
    assert spec.values == (-1.0, 0.0, 0.0, 1.0, 2.5)
    assert spec.source == str(path)
    assert spec.kinks == ()


@pytest.mark.parametrize("text, parts", [
    ("D,f\n0,0\n1,1\n2,2\n", ["at least 4 points", "got 3"]),
    ("D,f\n0,0\n1,1\n1,2\n3,3\n", ["row 4", "strictly increasing", "1.0 after 1.0"]),
    ("D,f\n0,0\n1,1\n2,0.5\n3,3\n", ["row 4", "non-decreasing", "0.5 after 1.0"]),
    ("D,f\n0,0\n1,nan\n2,2\n3,3\n", ["row 3", "f must be a finite number", "nan"]),
    ("D,f\n0,0\n1,1\n2,x\n3,3\n", ["row 4", "f must be a number", "'x'"]),
    ("D,f\n0,0\n1,1,1\n2,2\n3,3\n", ["row 3", "expected 2 values (D, f), got 3"]),
    ("x,y\n0,0\n1,1\n2,2\n3,3\n", ["row 1", "header must be 'D,f'", "starting 'x,y'"]),
    ("", ["row 1", "header must be 'D,f'", "an empty file"]),
])
def test_bad_tables_are_rejected_naming_file_row_and_value(tmp_path, text, parts):
    path = tmp_path / "table.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        bf.Tabulated.from_csv(path)
    for part in [str(path), *parts]:
        assert part in str(info.value), (part, str(info.value))


def test_missing_table_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="must be an existing CSV file"):
        bf.Tabulated.from_csv(tmp_path / "absent.csv")


# --------------------------------------------------------------------------------------------
# specs: validation, construction from a case-file mapping, blocks


@pytest.mark.parametrize("build, parts", [
    (lambda: bf.PiecewiseLinear(k=-0.5), ["`k`", "contact stiffness", "> 0", "-0.5"]),
    (lambda: bf.PiecewiseLinear(k=0.0), ["`k`", "0.0"]),
    (lambda: bf.PiecewiseLinear(b=-1.0), ["`b`", "half backlash", "-1.0"]),
    (lambda: bf.PiecewiseLinear(k=True), ["`k`", "True"]),
    (lambda: bf.PiecewiseLinear(k="stiff"), ["`k`", "'stiff'"]),
    (lambda: bf.SmoothedDeadZone(epsilon=0.0), ["`epsilon`", "corner width", "> 0", "0.0"]),
    (lambda: bf.SmoothedDeadZone(epsilon=-0.1), ["`epsilon`", "-0.1"]),
    (lambda: bf.SmoothedDeadZone(epsilon=math.inf), ["`epsilon`", "inf"]),
    (lambda: bf.SmoothedDeadZone(epsilon=2.5, b=1.0), ["`epsilon`", "<= 2 b = 2.0", "2.5"]),
    (lambda: bf.Polynomial(coefficients=()), ["`coeffs`", "non-empty"]),
    (lambda: bf.Polynomial(coefficients=(1.0, math.nan)), ["`coeffs`", "finite", "nan"]),
    (lambda: bf.Tabulated(knots=[0, 1, 2], values=[0, 1, 2]), ["<table>", "at least 4", "got 3"]),
    (lambda: bf.Tabulated(knots=[0, 1, 2, 3], values=[0, 1, 2]), ["as many f values"]),
    (lambda: bf.backlash_function("dead_zone"), ["`kind`", "'dead_zone'", "'piecewise_linear'",
                                                 "'tabulated'"]),
    (lambda: bf.backlash_function("piecewise_linear", stiffness=0.5),
     ["'piecewise_linear'", "['b', 'k']", "['stiffness']"]),
    (lambda: bf.from_mapping({"k": 1.0}, b=1.0), ["with a `kind`"]),
    (lambda: bf.from_mapping({"kind": "tabulated", "file": "x.csv"}, b=1.0),
     ["'tabulated'", "'table'", "['file']"]),
])
def test_bad_specs_are_rejected_naming_argument_and_value(build, parts):
    with pytest.raises(ValueError) as info:
        build()
    for part in parts:
        assert part in str(info.value), (part, str(info.value))


def test_from_mapping_takes_the_cases_b_and_the_published_polynomial(repo_root, tmp_path):
    pl = bf.from_mapping({"kind": "piecewise_linear", "k": 0.54}, b=1.0)
    assert pl == bf.PiecewiseLinear(b=1.0, k=0.54)
    sdz = bf.from_mapping({"kind": "smoothed_dead_zone", "epsilon": 0.05}, b=2.0)
    assert (sdz.b, sdz.epsilon) == (2.0, 0.05)
    case = load_case(repo_root / "data" / "cases" / "paper.yaml")
    poly = bf.from_mapping({"kind": "polynomial", "coefficients": "published"}, b=1.0,
                           root=repo_root)
    assert np.array_equal(poly.coefficients, system_coefficients(case, "B"))
    explicit = bf.from_mapping({"kind": "polynomial", "coefficients": list(ADOPTED)}, b=1.0)
    assert explicit.coefficients == ADOPTED
    fitted = bf.from_mapping({"kind": "polynomial", "coefficients": "fitted", "order": 3}, b=2.0,
                             fit_results={3: [0.5, 0.25]})
    assert fitted.coefficients == (0.5, 0.25 / 4.0)  # c_p b**(1 - p): b p(x / b)
    with pytest.raises(ValueError, match="has no order 5 fit"):
        bf.from_mapping({"kind": "polynomial", "coefficients": "fitted", "order": 5}, b=1.0,
                        fit_results={3: [0.5, 0.25]})
    (tmp_path / "t.csv").write_text("D,f\n-1,0\n1,0\n2,1\n3,2\n")
    tab = bf.from_mapping({"kind": "tabulated", "table": "t.csv"}, b=1.0, root=tmp_path)
    assert tab.knots == (-1.0, 1.0, 2.0, 3.0)


@pytest.mark.parametrize("spec", [
    bf.PiecewiseLinear(b=1.0, k=0.54), bf.Polynomial(coefficients=ADOPTED),
    bf.SmoothedDeadZone(b=1.0, epsilon=0.3),
    bf.Tabulated(knots=[-2, -1, 1, 2, 3], values=[-1, 0, 0, 1, 2.5]),
])
def test_a_block_gives_back_its_function(spec):
    back = bf.from_block(spec.block())
    assert (back.kind, back.data().tolist()) == (spec.kind, spec.data().tolist())
    assert spec.block()[bf.BLOCK_KIND] == spec.code
    assert spec.block()[bf.BLOCK_SIZE] == spec.data().size


def test_declared_kinks_are_the_zeros_of_the_compiled_events():
    for spec in (bf.PiecewiseLinear(b=0.7, k=2.0), bf.SmoothedDeadZone(epsilon=0.1)):
        block = spec.block()
        g = np.full(2, np.nan)
        for j, kink in enumerate(spec.kinks):
            bf.family_events(kink, block, 0, g)
            assert g[j] == 0.0
        if not spec.kinks:
            bf.family_events(0.3, block, 0, g)
            assert np.isnan(g).all()  # nothing written: no event functions


def test_an_unknown_kind_code_gives_nan_not_an_exception():
    block = np.array([99.0, 1.0, 1.0])
    assert math.isnan(bf.family_value(0.5, block, 0))
    assert math.isnan(bf.family_derivative(0.5, block, 0))
    with pytest.raises(ValueError, match="unknown backlash kind code 99.0"):
        bf.from_block(block)
