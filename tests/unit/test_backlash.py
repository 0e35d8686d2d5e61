"""Backlash functions: f_PL, odd polynomials, compiled scalar kernels, published readers and the
System B coefficients of a case."""

from __future__ import annotations

import csv
from decimal import Decimal

import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from replicate.physics.backlash import (
    PrintedNumber,
    coefficient_array,
    f_pl,
    odd_polynomial,
    odd_polynomial_derivative,
    odd_polynomial_derivative_values,
    odd_polynomial_values,
    odd_powers,
    piecewise_linear,
    piecewise_linear_derivative,
    read_adopted_polynomial,
    read_fitted_coefficients,
    read_table1,
    scale_to_backlash,
    system_coefficients,
)
from replicate.physics.case_loading import load_case

RNG = np.random.default_rng(20240611)


def _raw_rows(repo_root, name):
    with (repo_root / "data" / "published" / name).open(newline="") as handle:
        return list(csv.DictReader(handle))


def _full_coefficients(coeffs):
    """Ascending coefficients 0..n of the odd polynomial, for numpy's polyval (reference)."""
    full = np.zeros(2 * len(coeffs))
    full[1::2] = coeffs
    return full


# ---------------------------------------------------------------------------- f_PL


@pytest.mark.parametrize(
    ("x", "b", "expected"),
    [
        (2.5, 1.0, 1.5),
        (-2.5, 1.0, -1.5),
        (0.3, 1.0, 0.0),
        (-0.999, 1.0, 0.0),
        (1.0, 1.0, 0.0),
        (-1.0, 1.0, 0.0),
        (0.0, 1.0, 0.0),
        (2.0, 0.5, 1.5),
        (-0.4, 0.5, 0.0),
        (-3.0, 0.5, -2.5),
    ],
)
def test_f_pl_values_from_the_definition(x, b, expected):
    assert f_pl(x, b) == expected
    assert piecewise_linear(x, b) == expected


def test_f_pl_is_odd_continuous_and_homogeneous():
    x = RNG.uniform(-5, 5, 2001)
    assert np.array_equal(f_pl(-x, 1.3), -f_pl(x, 1.3))
    # continuity at the kinks: the jump over [b - e, b + e] is at most e (slope 1 outside)
    for b in (0.5, 1.0, 2.0):
        for eps in (1e-3, 1e-6, 1e-9):
            for kink in (b, -b):
                jump = abs(f_pl(kink + eps, b) - f_pl(kink - eps, b))
                assert jump <= eps + 4 * np.spacing(b)  # kink +/- eps is rounded
    # f_PL(x; b) = b f_PL(x / b; 1)
    np.testing.assert_allclose(f_pl(x, 2.5), 2.5 * f_pl(x / 2.5, 1.0), rtol=0, atol=1e-14)


@pytest.mark.parametrize("b", [0.0, -1.0, float("nan"), float("inf")])
def test_f_pl_rejects_bad_backlash(b):
    with pytest.raises(ValueError, match=r"`b` must be a finite number > 0, got"):
        f_pl(1.0, b)


def test_piecewise_linear_kernels_match_numpy_reference():
    x = np.concatenate([RNG.uniform(-4, 4, 500), [-1.0, 1.0, 0.0, np.nextafter(1.0, 2.0)]])
    for b in (1.0, 0.7):
        reference = np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))
        compiled = np.array([piecewise_linear(v, b) for v in x])
        np.testing.assert_array_equal(compiled, reference)
        slope = np.array([piecewise_linear_derivative(v, b) for v in x])
        np.testing.assert_array_equal(slope, (np.abs(x) > b).astype(float))


# ---------------------------------------------------------------------------- odd polynomials


@pytest.mark.parametrize("n_coeffs", [1, 2, 4, 5])
def test_odd_polynomial_matches_numpy_polyval_and_is_odd(n_coeffs):
    coeffs = RNG.normal(size=n_coeffs)
    x = RNG.uniform(-3.5, 3.5, 400)
    full = _full_coefficients(coeffs)
    reference = P.polyval(x, full)
    reference_slope = P.polyval(x, P.polyder(full))
    np.testing.assert_allclose(odd_polynomial_values(x, coeffs), reference, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        odd_polynomial_derivative_values(x, coeffs), reference_slope, rtol=1e-12, atol=1e-12
    )
    compiled = np.array([odd_polynomial(v, coeffs) for v in x])
    compiled_slope = np.array([odd_polynomial_derivative(v, coeffs) for v in x])
    np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(compiled_slope, reference_slope, rtol=1e-12, atol=1e-12)
    # odd symmetry holds bit for bit (Horner in x**2 times x)
    assert np.array_equal(odd_polynomial_values(-x, coeffs), -odd_polynomial_values(x, coeffs))
    assert all(odd_polynomial(-v, coeffs) == -odd_polynomial(v, coeffs) for v in x[:50])
    assert odd_polynomial_derivative(0.0, coeffs) == coeffs[0]


def test_odd_polynomial_rejects_bad_coefficients():
    with pytest.raises(ValueError, match=r"`coeffs` must be a non-empty 1-D array"):
        odd_polynomial_values(1.0, [])
    with pytest.raises(ValueError, match=r"`coeffs` must be a non-empty 1-D array"):
        odd_polynomial_values(1.0, [[1.0, 2.0]])
    with pytest.raises(ValueError, match=r"`coeffs` must be finite"):
        odd_polynomial_values(1.0, [1.0, np.nan])
    with pytest.raises(ValueError, match=r"`order` must be an odd integer >= 1, got 4"):
        odd_powers(4)


def test_scale_to_backlash_is_b_times_p_of_x_over_b():
    coeffs = RNG.normal(size=4)
    x = RNG.uniform(-6, 6, 300)
    for b in (0.5, 2.0):
        np.testing.assert_allclose(
            odd_polynomial_values(x, scale_to_backlash(coeffs, b)),
            b * odd_polynomial_values(x / b, coeffs),
            rtol=1e-12,
            atol=1e-12,
        )
    np.testing.assert_array_equal(scale_to_backlash(coeffs, 1.0), coeffs)


# ---------------------------------------------------------------------------- published data


def test_printed_precision_from_the_text():
    assert PrintedNumber("0.28330").unit == Decimal("1e-5")
    assert PrintedNumber("8.38e-6").unit == Decimal("1e-8")
    assert PrintedNumber("-0.1555").unit == Decimal("1e-4")
    assert PrintedNumber("0.28330").rounds_to(0.283304999)
    assert not PrintedNumber("0.28330").rounds_to(0.283305001)
    assert PrintedNumber("8.38e-6").rounds_to(8.375e-6)  # half away from zero
    assert not PrintedNumber("8.38e-6").rounds_to(8.3749e-6)
    assert PrintedNumber("-0.1555").rounds_to(-0.15549)
    assert PrintedNumber("8.38e-6").format_like(8.378e-6) == "8.38e-6"


def test_published_readers_keep_every_printed_digit(repo_root):
    table = read_table1(repo_root)
    rows = _raw_rows(repo_root, "table1_coefficients.csv")
    assert sum(len(terms) for terms in table.values()) == len(rows)
    for row in rows:
        assert table[int(row["order"])][int(row["power"])].text == row["coefficient"]
    adopted = read_adopted_polynomial(repo_root)
    adopted_rows = _raw_rows(repo_root, "adopted_polynomial.csv")
    assert [adopted[int(r["power"])].text for r in adopted_rows] == [
        r["coefficient"] for r in adopted_rows
    ]


# ---------------------------------------------------------------------------- System B


def _case(tmp_path, repo_root, write_yaml, data, name="variant"):
    return load_case(write_yaml(tmp_path / f"{name}.yaml", data), root=repo_root)


def test_system_b_published_is_the_adopted_polynomial(repo_root):
    case = load_case(repo_root / "data" / "cases" / "paper.yaml", root=repo_root)
    expected = [float(r["coefficient"]) for r in _raw_rows(repo_root, "adopted_polynomial.csv")]
    coeffs = system_coefficients(case, "B")
    assert coeffs.dtype == np.float64 and coeffs.ndim == 1
    np.testing.assert_array_equal(coeffs, expected)
    # the paper's point: the adopted function has a negative slope at the origin
    assert odd_polynomial_derivative(0.0, coeffs) == expected[0] < 0


def test_system_b_fitted_and_scaled(tmp_path, repo_root, write_yaml, paper_case_data):
    data = paper_case_data
    data["backlash"] = {"system_b": {"coefficients": "fitted", "order": 5}}
    data["published_overrides"] = {"b": 2.0}
    case = _case(tmp_path, repo_root, write_yaml, data)
    with pytest.raises(ValueError, match=r"`fit_results` is required .*\(order 5\)"):
        system_coefficients(case, "B")
    fits = {3: np.array([0.1, 0.2]), 5: np.array([-0.05, 0.18, -0.0117])}
    coeffs = system_coefficients(case, "B", fit_results=fits)
    x = np.linspace(-7, 7, 101)
    np.testing.assert_allclose(
        odd_polynomial_values(x, coeffs), 2.0 * odd_polynomial_values(x / 2.0, fits[5]), atol=1e-14
    )
    with pytest.raises(ValueError, match=r"`fit_results` has no order 5 fit; it has orders \[3\]"):
        system_coefficients(case, "B", fit_results={3: fits[3]})


def test_read_fitted_coefficients_uses_table_rows_only(tmp_path):
    path = tmp_path / "t1.csv"
    path.write_text(
        "source,order,power,fitted\n"
        "table,3,1,0.5\ntable,3,3,0.25\nadopted,3,1,9.0\nadopted,3,3,9.0\n"
    )
    fits = read_fitted_coefficients(path)
    np.testing.assert_array_equal(fits[3], [0.5, 0.25])
    np.testing.assert_array_equal(coefficient_array({3: 2.0, 1: 1.0}), [1.0, 2.0])


def test_backlash_figure_has_three_panels_and_the_slope(repo_root):
    import matplotlib.pyplot as plt

    from replicate.figures.backlash_functions import plot_backlash_functions

    adopted = coefficient_array(read_adopted_polynomial(repo_root))
    fits = {order: coefficient_array(t) for order, t in read_table1(repo_root).items()}
    fig = plot_backlash_functions(fits, 3.0, adopted, 1.0, "System B")
    legends = [ax.get_legend() for ax in fig.axes[:3]]
    assert all(legend is not None for legend in legends)
    texts = [t.get_text() for legend in legends for t in legend.get_texts()]
    assert f"tangent at 0, slope {adopted[0]:.4f}" in texts
    width, _ = fig.get_size_inches()
    assert width == 3.5  # one journal column
    plt.close(fig)
