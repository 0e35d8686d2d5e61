"""Backlash functions: the piecewise-linear dead zone f_PL and odd polynomial approximations f_h.

Piecewise-linear backlash (paper, eq. for f_PL; the Kahraman-Singh dead zone)::

    f_PL(x; b) = x - b   for x > b
               = 0       for -b <= x <= b
               = x + b   for x < -b

Odd polynomial backlash (paper, "Developing a Continuous Backlash Function")::

    f_h(x) = sum_i c[i] x**(2 i + 1),   i = 0 .. len(c) - 1

Coefficient arrays are indexed by power: ``c[0]`` multiplies x, ``c[1]`` x**3, ``c[2]`` x**5, ...
The 7th-order function therefore has four coefficients (powers 1, 3, 5, 7).

The paper's polynomials are fitted for the normalised backlash b = 1. f_PL is homogeneous of
degree one in (x, b): f_PL(x; b) = b f_PL(x / b; 1). Hence the least-squares fit to f_PL(.; b)
over [-B b, B b] (continuous, or on a uniform grid scaled by b) is exactly b p(x / b), where p is
the b = 1 fit over [-B, B]. :func:`scale_to_backlash` applies that map to a coefficient array
(c_p -> c_p b**(1 - p)), so a case with b != 1 gets the same shape of backlash function.

The scalar kernels :func:`piecewise_linear`, :func:`piecewise_linear_derivative`,
:func:`odd_polynomial` and :func:`odd_polynomial_derivative` are numba-compiled for use inside the
model's vector field and Jacobian; :func:`f_pl` and :func:`odd_polynomial_values` are the
validating, vectorised numpy counterparts.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path

import numpy as np

from replicate._numba import jit
from replicate.settings.paths import workflow_root

ORDERS = (3, 5, 7, 9)


# --------------------------------------------------------------------------------------------
# Compiled scalar kernels (no validation: they sit in the integrator's inner loop)
# --------------------------------------------------------------------------------------------


@jit
def piecewise_linear(x, b):
    """f_PL(x; b) for a float scalar ``x`` and half backlash ``b`` > 0.

    x - b for x > b, 0 for -b <= x <= b, x + b for x < -b.
    """
    if x > b:
        return x - b
    if x < -b:
        return x + b
    return 0.0


@jit
def piecewise_linear_derivative(x, b):
    """d f_PL / dx: 1.0 for |x| > b, 0.0 for |x| <= b.

    The derivative does not exist at the kinks x = +/- b; the value there is taken from the dead
    zone (0.0), matching :func:`piecewise_linear`, which treats |x| = b as inside the dead zone.
    """
    if x > b or x < -b:
        return 1.0
    return 0.0


@jit
def odd_polynomial(x, coeffs):
    """Odd polynomial sum_i coeffs[i] x**(2 i + 1) for a float scalar ``x``.

    ``coeffs`` is a float64 1-D array indexed by power (powers 1, 3, 5, ...). Horner's scheme in
    x**2: x (c0 + x2 (c1 + x2 (c2 + ...))).
    """
    x2 = x * x
    acc = 0.0
    for i in range(coeffs.shape[0] - 1, -1, -1):
        acc = acc * x2 + coeffs[i]
    return x * acc


@jit
def odd_polynomial_derivative(x, coeffs):
    """Derivative sum_i (2 i + 1) coeffs[i] x**(2 i) of :func:`odd_polynomial` at scalar ``x``.

    Same coefficient layout as :func:`odd_polynomial`; Horner's scheme in x**2.
    """
    x2 = x * x
    acc = 0.0
    for i in range(coeffs.shape[0] - 1, -1, -1):
        acc = acc * x2 + (2 * i + 1) * coeffs[i]
    return acc


# --------------------------------------------------------------------------------------------
# Vectorised, validating functions
# --------------------------------------------------------------------------------------------


def _check_half_backlash(b) -> float:
    b = float(b)
    if not np.isfinite(b) or b <= 0:
        raise ValueError(f"`b` must be a finite number > 0, got {b!r}")
    return b


def check_coefficients(coeffs) -> np.ndarray:
    """``coeffs`` as a contiguous float64 1-D array of finite values (else ValueError)."""
    arr = np.ascontiguousarray(coeffs, dtype=np.float64)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(
            f"`coeffs` must be a non-empty 1-D array (powers 1, 3, 5, ...), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"`coeffs` must be finite, got {arr.tolist()}")
    return arr


def f_pl(x, b: float = 1.0) -> np.ndarray:
    """Piecewise-linear backlash f_PL(x; b), vectorised (see the module docstring)."""
    b = _check_half_backlash(b)
    x = np.asarray(x, dtype=np.float64)
    # x - clip(x, -b, b) is x - b above the dead zone, x + b below it and exactly 0 inside.
    return x - np.clip(x, -b, b)


def odd_powers(order: int) -> np.ndarray:
    """The powers 1, 3, ..., ``order`` of an odd polynomial of odd ``order`` >= 1."""
    if isinstance(order, bool) or int(order) != order or order < 1 or order % 2 == 0:
        raise ValueError(f"`order` must be an odd integer >= 1, got {order!r}")
    return np.arange(1, int(order) + 1, 2)


def order_of(coeffs) -> int:
    """Order (highest power) of an odd polynomial given by its coefficient array."""
    return 2 * len(coeffs) - 1


def odd_polynomial_values(x, coeffs) -> np.ndarray:
    """sum_i coeffs[i] x**(2 i + 1), vectorised over ``x`` (Horner's scheme in x**2)."""
    coeffs = check_coefficients(coeffs)
    x = np.asarray(x, dtype=np.float64)
    x2 = x * x
    acc = np.zeros_like(x)
    for c in coeffs[::-1]:
        acc = acc * x2 + c
    return x * acc


def odd_polynomial_derivative_values(x, coeffs) -> np.ndarray:
    """Derivative of :func:`odd_polynomial_values`, vectorised over ``x``."""
    coeffs = check_coefficients(coeffs)
    x = np.asarray(x, dtype=np.float64)
    x2 = x * x
    acc = np.zeros_like(x)
    for i in range(coeffs.size - 1, -1, -1):
        acc = acc * x2 + (2 * i + 1) * coeffs[i]
    return acc


def scale_to_backlash(coeffs, b: float) -> np.ndarray:
    """Coefficients of b p(x / b) given those of p: c_p -> c_p b**(1 - p).

    Maps a polynomial fitted for the normalised backlash b = 1 to half backlash ``b`` (see the
    module docstring for why this is the fit for backlash ``b``).
    """
    coeffs = check_coefficients(coeffs)
    b = _check_half_backlash(b)
    powers = np.arange(1, 2 * coeffs.size, 2)
    return coeffs * b ** (1.0 - powers)


# --------------------------------------------------------------------------------------------
# Published polynomials (data/published/)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PrintedNumber:
    """A number as printed in the paper: its text and the unit of its last printed digit."""

    text: str

    @property
    def value(self) -> float:
        return float(self.text)

    @property
    def unit(self) -> Decimal:
        """10**e where e is the exponent of the last printed digit ('0.28330' -> 1E-5,
        '8.38e-6' -> 1E-8)."""
        return Decimal(1).scaleb(Decimal(self.text.strip()).as_tuple().exponent)

    def rounds_to(self, value: float) -> bool:
        """Whether ``value`` rounded (half away from zero) to the printed precision equals it."""
        return round_to_unit(value, self.unit) == Decimal(self.text.strip())

    def format_like(self, value: float) -> str:
        """``value`` rounded to the printed precision, in the printed notation ('8.38e-6')."""
        rounded = round_to_unit(value, self.unit)
        text = self.text.strip()
        if "e" in text.lower():
            mantissa_digits = max(0, -Decimal(text.lower().split("e")[0]).as_tuple().exponent)
            return f"{rounded:.{mantissa_digits}e}".replace("e-0", "e-").replace("e+0", "e+")
        return f"{rounded:f}"


def round_to_unit(value: float, unit: Decimal) -> Decimal:
    """``value`` rounded half away from zero to a multiple of ``unit`` (exact decimal maths)."""
    return Decimal(repr(float(value))).quantize(unit, rounding="ROUND_HALF_UP")


def _published_dir(root) -> Path:
    return workflow_root(root) / "data" / "published"


def _read_rows(path: Path) -> list[dict[str, str]]:
    # csv, not pandas: the printed text of each number ('0.28330', '8.38e-6') must survive.
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def read_table1(root=None) -> dict[int, dict[int, PrintedNumber]]:
    """The published fit coefficients (Table 1) as {order: {power: PrintedNumber}}."""
    rows = _read_rows(_published_dir(root) / "table1_coefficients.csv")
    table: dict[int, dict[int, PrintedNumber]] = {}
    for row in rows:
        table.setdefault(int(row["order"]), {})[int(row["power"])] = PrintedNumber(
            row["coefficient"]
        )
    for order, terms in table.items():
        if sorted(terms) != odd_powers(order).tolist():
            raise ValueError(
                f"table1_coefficients.csv: order {order} must list powers "
                f"{odd_powers(order).tolist()}, got {sorted(terms)}"
            )
    return dict(sorted(table.items()))


def read_adopted_polynomial(root=None) -> dict[int, PrintedNumber]:
    """The adopted System B polynomial (four decimals as printed) as {power: PrintedNumber}."""
    rows = _read_rows(_published_dir(root) / "adopted_polynomial.csv")
    terms = {int(row["power"]): PrintedNumber(row["coefficient"]) for row in rows}
    if sorted(terms) != odd_powers(max(terms)).tolist():
        raise ValueError(
            f"adopted_polynomial.csv: powers must be 1, 3, 5, ..., got {sorted(terms)}"
        )
    return dict(sorted(terms.items()))


def coefficient_array(terms: Mapping[int, object]) -> np.ndarray:
    """{power: number or PrintedNumber} -> float64 array indexed by power (1, 3, 5, ...)."""
    powers = sorted(terms)
    if powers != odd_powers(powers[-1]).tolist():
        raise ValueError(f"`terms` must have the powers 1, 3, 5, ..., got {powers}")
    return np.array(
        [t.value if isinstance(t, PrintedNumber) else float(t) for t in (terms[p] for p in powers)]
    )


def read_fitted_coefficients(path) -> dict[int, np.ndarray]:
    """Fitted coefficients per order from ``table1_fit_coefficients.csv`` (this workflow's fit)."""
    from replicate.io import read_csv

    columns = ("source", "order", "power", "fitted")
    rows = read_csv(path, columns=columns, dtype=str, keep_default_na=False).to_dict("records")
    terms: dict[int, dict[int, float]] = {}
    for row in rows:
        if row.get("source", "table") != "table":
            continue
        terms.setdefault(int(row["order"]), {})[int(row["power"])] = float(row["fitted"])
    return {order: coefficient_array(t) for order, t in sorted(terms.items())}


def system_coefficients(case, system: str = "B", fit_results=None, root=None) -> np.ndarray:
    """Coefficient array (powers 1, 3, 5, ...) of the polynomial backlash function of ``system``
    of ``case`` (System B by default).

    The system's ``backlash.coefficients`` selects the source (``published``, ``fitted`` with
    ``order``: :func:`polynomial_coefficients`, scaled to the case's half backlash
    ``case.parameters['b']``; or the coefficients themselves). ``root`` is the workflow directory
    holding ``data/published`` (default: the one containing the case file's ``data/cases/``
    directory, else this checkout).
    """
    function = case.system(system)["backlash"]
    if function["kind"] != "polynomial":
        raise ValueError(f"`system` {system!r} of case {case.name!r} has a {function['kind']} "
                         "backlash function, not a polynomial")
    source = function.get("coefficients", "published")
    if not isinstance(source, str):
        return check_coefficients(source)
    if source == "published" and root is None:
        root = _root_of_case(case)
    return polynomial_coefficients(
        source, b=case.parameters["b"], order=function.get("order"), fit_results=fit_results,
        root=root, case_name=case.name,
    )


def polynomial_coefficients(source, *, b: float, order=None, fit_results=None, root=None,
                            case_name: str = "") -> np.ndarray:
    """Coefficient array (powers 1, 3, 5, ...) of a published or fitted odd polynomial.

    ``source``:

    * ``published`` — the paper's adopted four-decimal 7th-order polynomial
      (``data/published/adopted_polynomial.csv`` under ``root``, default this checkout);
    * ``fitted`` — this workflow's least-squares fit of ``order``; ``fit_results`` must then be
      the path of ``results/<case>/tables/table1_fit_coefficients.csv`` or a mapping
      {order: coefficients}.

    Both are polynomials for b = 1; the result is scaled to half backlash ``b`` by
    :func:`scale_to_backlash` (f_h(x) = b p(x / b)). ``case_name`` only names the case in errors.
    """
    if source == "published":
        coeffs = coefficient_array(read_adopted_polynomial(root))
    elif source == "fitted":
        order = int(order)
        if fit_results is None:
            raise ValueError(
                f"`fit_results` is required when case {case_name!r} selects fitted System B "
                f"coefficients (order {order}); pass the path of table1_fit_coefficients.csv "
                "or a mapping {order: coefficients}"
            )
        fitted = (
            fit_results
            if isinstance(fit_results, Mapping)
            else read_fitted_coefficients(fit_results)
        )
        if order not in fitted:
            raise ValueError(
                f"`fit_results` has no order {order} fit; it has orders {sorted(fitted)}"
            )
        coeffs = check_coefficients(fitted[order])
        if order_of(coeffs) != order:
            raise ValueError(
                f"`fit_results[{order}]` must have {(order + 1) // 2} coefficients, "
                f"got {coeffs.size}"
            )
    else:  # the schema allows only the two; guard against unvalidated settings
        raise ValueError(
            f"`backlash.system_b.coefficients` must be 'published' or 'fitted', got {source!r}"
        )
    return scale_to_backlash(coeffs, b)


def _root_of_case(case) -> Path:
    """The workflow directory of a case file ``<root>/data/cases/<case>.yaml``, if it is one."""
    path = Path(case.path).resolve()
    if path.parent.name == "cases" and path.parent.parent.name == "data":
        candidate = path.parents[2]
        if (candidate / "data" / "published").is_dir():
            return candidate
    return workflow_root(None)
