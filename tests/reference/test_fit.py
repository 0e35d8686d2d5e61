"""Least-squares fits of f_PL and the recovery of the paper's fit set-up.

Independent references: scipy.integrate.quad for the continuous normal equations and the RMS,
numpy.polyfit (full polynomial, numpy's own grid) for the discrete fit, a brute-force fine grid
for the maximum deviation, and the digits printed in the paper for the recovered fit.
"""

from __future__ import annotations

import csv
from decimal import ROUND_HALF_UP, Decimal
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import quad

from replicate.physics.backlash import f_pl, odd_polynomial_values, read_table1
from replicate.physics.case_loading import load_case
from replicate.physics.fit import (
    FitSetup,
    candidate_setups,
    continuous_gram,
    continuous_moments,
    fit_continuous,
    fit_discrete,
    fit_polynomial,
    half_width_grid,
    max_deviation,
    rms_deviation,
    search_fit_settings,
    symmetric_grid,
)


def _published_rows(repo_root):
    with (repo_root / "data" / "published" / "table1_coefficients.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def _rounds_like_printed(value: float, text: str) -> bool:
    """Independent of replicate.physics.backlash: round to the last printed digit of ``text``."""
    unit = Decimal(1).scaleb(Decimal(text).as_tuple().exponent)
    return Decimal(repr(value)).quantize(unit, rounding=ROUND_HALF_UP) == Decimal(text)


@pytest.fixture(scope="module")
def paper_search(repo_root):
    case = load_case(repo_root / "data" / "cases" / "paper.yaml", root=repo_root)
    return search_fit_settings(case.settings["fit"], case.published["b"].value, case.name,
                               root=repo_root)


# ---------------------------------------------------------------------------- closed forms


@pytest.mark.parametrize(("B", "b"), [(3.0, 1.0), (2.55, 1.0), (1.7, 0.6), (0.8, 1.0)])
def test_continuous_gram_and_moments_match_quadrature(B, b):
    powers = [1, 3, 5, 7, 9]
    gram = np.array(continuous_gram(B, powers), dtype=float)
    moments = np.array(continuous_moments(B, b, powers), dtype=float)
    for i, p in enumerate(powers):
        ref, _ = quad(lambda x: x**p * f_pl(x, b), -B, B, points=[-b, b] if b < B else None,
                      epsabs=1e-13, epsrel=1e-13)
        assert moments[i] == pytest.approx(ref, rel=1e-10, abs=1e-12)
        for j, q in enumerate(powers):
            ref_g, _ = quad(lambda x: x ** (p + q), -B, B, epsabs=0, epsrel=1e-13)
            assert gram[i, j] == pytest.approx(ref_g, rel=1e-11)
    exact = continuous_gram(Fraction(3), [1, 3])
    assert exact == [[Fraction(18), Fraction(486, 5)], [Fraction(486, 5), Fraction(4374, 7)]]


@pytest.mark.parametrize("order", [3, 5, 7, 9])
def test_continuous_fit_is_the_l2_projection(order):
    B, b = 3.0, 1.0
    coeffs = fit_continuous(B, order, b)
    powers = range(1, order + 1, 2)

    def residual(x):
        return odd_polynomial_values(x, coeffs) - f_pl(x, b)

    # optimality: the residual is orthogonal to every basis function (quadrature, independent)
    for p in powers:
        inner, _ = quad(lambda x: residual(x) * x**p, -B, B, points=[-b, b], epsabs=1e-10,
                        epsrel=1e-10, limit=200)
        scale, _ = quad(lambda x: x ** (2 * p), -B, B)
        assert abs(inner) <= 1e-10 * np.sqrt(scale)
    ref_rms = np.sqrt(quad(lambda x: residual(x) ** 2, -B, B, points=[-b, b], limit=200,
                           epsabs=1e-14, epsrel=1e-12)[0] / (2 * B))
    assert rms_deviation(coeffs, B, b) == pytest.approx(ref_rms, rel=1e-8)


def test_discrete_fit_matches_numpy_polyfit_of_the_full_polynomial():
    for B, h, order in [(3.0, 0.01, 7), (2.5, 0.05, 9), (1.55, 0.1, 5)]:
        n = round(2 * B / h)
        x = np.linspace(-B, B, n + 1)
        full = np.polyfit(x, f_pl(x), order)[::-1]  # ascending, all powers
        ours = fit_discrete(B, n, order)
        np.testing.assert_allclose(full[1::2], ours, rtol=1e-8, atol=1e-11)
        np.testing.assert_allclose(full[0::2], 0.0, atol=1e-9)  # even terms vanish by symmetry


def test_symmetric_grid_is_exactly_antisymmetric_with_the_right_spacing():
    for B, n in [(3.0, 600), (1.55, 31), (2.0, 4)]:
        x = symmetric_grid(B, n)
        assert x.size == n + 1 and x[0] == -B and x[-1] == B
        assert np.array_equal(x, -x[::-1])
        np.testing.assert_allclose(np.diff(x), 2 * B / n, rtol=1e-12)
        np.testing.assert_allclose(x, np.linspace(-B, B, n + 1), rtol=0, atol=4e-16 * B)


def test_half_width_grid_uses_integer_steps():
    grid = half_width_grid(1.5, 4.0, 0.05)
    assert len(grid) == 51 and float(grid[-1]) == 4.0
    assert 3.0 in [float(v) for v in grid]  # 1.5 + 30 * 0.05, exact
    setups, skipped = candidate_setups([Decimal("1.55")], [0.1, 0.2], ["discrete"])
    assert [s.n_intervals for s in setups] == [31]
    assert skipped == [{"half_width": 1.55, "spacing": 0.2}]  # 3.1 / 0.2 = 15.5


def test_max_deviation_is_exact(repo_root):
    x = np.linspace(-3.0, 3.0, 600001)
    for order in (3, 5, 7, 9):
        coeffs = fit_polynomial(FitSetup("discrete", 3.0, 600), order)
        brute = np.max(np.abs(odd_polynomial_values(x, coeffs) - f_pl(x)))
        exact, where = max_deviation(coeffs, 3.0)
        assert brute <= exact * (1 + 1e-12)
        assert exact == pytest.approx(brute, rel=1e-9, abs=1e-12)
        assert 0.0 <= where <= 3.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(method="spline", half_width=3.0), r"`method` must be one of discrete, continuous"),
        (dict(method="discrete", half_width=-1.0, n_intervals=10), r"`half_width` must be"),
        (dict(method="discrete", half_width=3.0), r"`n_intervals` must be an integer >= 1"),
        (dict(method="continuous", half_width=3.0, n_intervals=4), r"must be None"),
    ],
)
def test_fit_setup_rejects_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FitSetup(**kwargs)


# ---------------------------------------------------------------------------- the recovery


def test_search_finds_a_set_up_reproducing_every_printed_digit(paper_search, repo_root):
    best = paper_search["best"]
    assert best["reproduces_all_digits"]
    assert paper_search["unique"], "more than one set-up reproduces the table: report it"
    assert paper_search["best_per_method"]["continuous"]["reproduces_all_digits"] is False
    assert len(paper_search["runner_ups"]) >= 5
    assert all(r["score"] >= best["score"] for r in paper_search["runner_ups"])
    assert not paper_search["neighbourhood_of_best"]["any_other_reproduces_all_digits"]
    # independent re-check with numpy's own grid and polyfit, rounded like the paper prints
    B, h = best["half_width"], best["spacing"]
    x = np.linspace(-B, B, best["n_points"])
    for row in _published_rows(repo_root):
        order, power = int(row["order"]), int(row["power"])
        fitted = np.polyfit(x, f_pl(x), order)[::-1][power]
        assert _rounds_like_printed(float(fitted), row["coefficient"]), (order, power, fitted)
    assert h * (best["n_points"] - 1) == pytest.approx(2 * B)


def test_recovered_coefficients_regression(paper_search, repo_root, num_regression):
    """Baseline of the fitted coefficients; in the same test every value is checked against the
    digits printed in the paper, so the baseline cannot drift from the published table."""
    setup = FitSetup.from_dict(paper_search["best"])
    published = read_table1(repo_root)
    orders, powers, values = [], [], []
    for order, terms in published.items():
        coeffs = fit_polynomial(setup, order)
        for i, (power, printed) in enumerate(sorted(terms.items())):
            assert _rounds_like_printed(float(coeffs[i]), printed.text), (order, power)
            orders.append(order)
            powers.append(power)
            values.append(coeffs[i])
    num_regression.check(
        {"order": np.array(orders), "power": np.array(powers), "fitted": np.array(values)},
        default_tolerance=dict(atol=1e-13, rtol=1e-9),
    )
