"""Least-squares odd-polynomial fits to f_PL and the recovery of the paper's fit set-up.

The paper fits odd polynomials p(x) = sum_p c_p x**p (p = 1, 3, ..., n) to the piecewise-linear
backlash f_PL(x; b = 1) "over the domain [-B, B] where B > b", but states neither B nor how f_PL
was sampled. Two kinds of least squares are considered:

* ``discrete``: minimise sum_k (p(x_k) - f_PL(x_k))**2 on the symmetric uniform grid
  x_k = B k / n, k = -n .. n, of spacing h = B / n (2 n + 1 points, what ``-B:h:B`` or
  ``linspace(-B, B, 2B/h + 1)`` gives). The basis is evaluated in t = x / B, where it is well
  conditioned, and mapped back by c_p = a_p / B**p.
* ``continuous``: the exact L2 projection on [-B, B], i.e. the normal equations G c = r with the
  closed forms (p, q odd, B >= b)

      G_pq = int_{-B}^{B} x**(p+q) dx = 2 B**(p+q+1) / (p+q+1)
      r_p  = int_{-B}^{B} x**p f_PL(x) dx
           = 2 [ (B**(p+2) - b**(p+2)) / (p+2) - b (B**(p+1) - b**(p+1)) / (p+1) ],

  solved in exact rational arithmetic (``fractions.Fraction``) and rounded once to float64.

Both problems are odd-symmetric: f_PL and the basis are odd and the grid is symmetric, so the
even powers decouple exactly and fitting odd powers only is the same as fitting the full
polynomial and dropping its (zero) even coefficients. The sample at x = 0 has zero residual for
every odd polynomial, so it neither helps nor biases the fit.

:func:`search_fit_setup` scores every candidate (method, B, h) against all printed coefficients
of the published table, in units of the last printed digit of each coefficient (see
:func:`score_candidate`), and ranks them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction

import numpy as np

from replicate.io import damaged, read_json
from replicate.physics.backlash import (
    PrintedNumber,
    f_pl,
    odd_polynomial_derivative_values,
    odd_polynomial_values,
    odd_powers,
    read_table1,
)

METHODS = ("discrete", "continuous")


# --------------------------------------------------------------------------------------------
# The fits
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FitSetup:
    """How the polynomials are fitted: ``method``, half-width ``half_width`` = B (in units of b)
    and, for ``discrete``, the number of grid intervals ``n_intervals`` = 2 B / h."""

    method: str
    half_width: float
    n_intervals: int | None = None

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"`method` must be one of {', '.join(METHODS)}, got {self.method!r}")
        if not np.isfinite(self.half_width) or self.half_width <= 0:
            raise ValueError(f"`half_width` must be a finite number > 0, got {self.half_width!r}")
        if self.method == "discrete":
            n = self.n_intervals
            if n is None or isinstance(n, bool) or int(n) != n or n < 1:
                raise ValueError(
                    f"`n_intervals` must be an integer >= 1 for discrete least squares, got {n!r}"
                )
        elif self.n_intervals is not None:
            raise ValueError(
                f"`n_intervals` must be None for continuous least squares, got {self.n_intervals!r}"
            )

    @property
    def spacing(self) -> float | None:
        return None if self.n_intervals is None else 2 * self.half_width / self.n_intervals

    @property
    def n_points(self) -> int | None:
        return None if self.n_intervals is None else self.n_intervals + 1

    def as_dict(self) -> dict:
        return {
            "method": self.method,
            "half_width": self.half_width,
            "spacing": self.spacing,
            "n_intervals": self.n_intervals,
            "n_points": self.n_points,
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> "FitSetup":
        return cls(data["method"], float(data["half_width"]), data.get("n_intervals"))

    def describe(self) -> str:
        if self.method == "continuous":
            return f"continuous least squares on [-{self.half_width:g}, {self.half_width:g}]"
        return (
            f"discrete least squares on {self.n_points} uniform points "
            f"(spacing {self.spacing:g}) in [-{self.half_width:g}, {self.half_width:g}]"
        )


def recovered_setup(fit_setup_path) -> FitSetup:
    """The best set-up recorded by the fit set-up search (``fit_setup.json``)."""
    record = read_json(fit_setup_path)
    if not isinstance(record, dict) or "best" not in record:
        raise damaged(fit_setup_path, "fit set-up", "it has no `best` record")
    return FitSetup.from_dict(record["best"])


def symmetric_grid(half_width: float, n_intervals: int) -> np.ndarray:
    """x_j = -B + j h, j = 0 .. n, h = 2B / n, computed as B (2j - n) / n.

    The integer form makes the grid exactly antisymmetric (x_{n-j} = -x_j bit for bit); for odd
    n it does not contain x = 0, as -B:h:B would not either.
    """
    m = np.arange(-n_intervals, n_intervals + 1, 2)
    return half_width * (m / n_intervals)


def fit_discrete(half_width: float, n_intervals: int, order: int, b: float = 1.0) -> np.ndarray:
    """Discrete least-squares odd fit of ``order`` to f_PL(.; b) on :func:`symmetric_grid`."""
    setup = FitSetup("discrete", float(half_width), n_intervals)
    powers = odd_powers(order)
    x = symmetric_grid(setup.half_width, n_intervals)
    t = x / setup.half_width
    basis = t[:, None] ** powers
    scaled, *_ = np.linalg.lstsq(basis, f_pl(x, b), rcond=None)
    return scaled / setup.half_width**powers


def continuous_gram(half_width, powers: Sequence[int]) -> list[list]:
    """G_pq = int_{-B}^{B} x**(p+q) dx = 2 B**(p+q+1) / (p+q+1) for odd p, q (closed form).

    Works for float or ``Fraction`` ``half_width`` (the type is kept).
    """
    two = 2 * half_width**0  # 2 of the same numeric type as half_width
    return [[two * half_width ** (p + q + 1) / (p + q + 1) for q in powers] for p in powers]


def continuous_moments(half_width, b, powers: Sequence[int]) -> list:
    """r_p = int_{-B}^{B} x**p f_PL(x; b) dx for odd p (closed form; 0 if B <= b).

    For odd p the integrand is even, so r_p = 2 int_b^B x**p (x - b) dx.
    """
    if half_width <= b:
        return [0 * half_width for _ in powers]
    B = half_width
    return [
        2 * ((B ** (p + 2) - b ** (p + 2)) / (p + 2) - b * (B ** (p + 1) - b ** (p + 1)) / (p + 1))
        for p in powers
    ]


def _solve_exact(matrix: list[list[Fraction]], rhs: list[Fraction]) -> list[Fraction]:
    """Gauss-Jordan elimination in exact rational arithmetic (matrix is SPD: pivots nonzero)."""
    n = len(rhs)
    rows = [list(row) + [rhs[i]] for i, row in enumerate(matrix)]
    for col in range(n):
        pivot = next(i for i in range(col, n) if rows[i][col] != 0)
        rows[col], rows[pivot] = rows[pivot], rows[col]
        for i in range(n):
            if i != col and rows[i][col] != 0:
                factor = rows[i][col] / rows[col][col]
                rows[i] = [a - factor * c for a, c in zip(rows[i], rows[col])]
    return [rows[i][n] / rows[i][i] for i in range(n)]


def _exact(value) -> Fraction:
    # Decimal(repr(.)) so that 3.0 and 2.55 are the decimal numbers the user wrote
    return Fraction(Decimal(repr(float(value))))


def fit_continuous(half_width: float, order: int, b: float = 1.0) -> np.ndarray:
    """Exact L2 projection of f_PL(.; b) onto the odd polynomials of ``order`` on [-B, B]."""
    FitSetup("continuous", float(half_width))
    powers = odd_powers(order).tolist()
    B, bb = _exact(half_width), _exact(b)
    coeffs = _solve_exact(continuous_gram(B, powers), continuous_moments(B, bb, powers))
    return np.array([float(c) for c in coeffs])


def fit_polynomial(setup: FitSetup, order: int, b: float = 1.0) -> np.ndarray:
    """Coefficients (powers 1, 3, ..., ``order``) of the fit of f_PL(.; b) with ``setup``."""
    if setup.method == "continuous":
        return fit_continuous(setup.half_width, order, b)
    return fit_discrete(setup.half_width, setup.n_intervals, order, b)


# --------------------------------------------------------------------------------------------
# Deviation from f_PL over the fit domain
# --------------------------------------------------------------------------------------------


def max_deviation(coeffs, half_width: float, b: float = 1.0) -> tuple[float, float]:
    """max_{|x| <= B} |p(x) - f_PL(x)| and the x >= 0 where it occurs, exactly.

    By oddness only [0, B] matters. On [0, b] the deviation is p(x), on [b, B] it is
    p(x) - (x - b); both are polynomials, so the maximum is at an end point (0, b, B) or at a
    real root of p'(x) (resp. p'(x) - 1) inside the piece.
    """
    coeffs = np.asarray(coeffs, dtype=np.float64)
    powers = odd_powers(2 * coeffs.size - 1)
    derivative = np.zeros(powers[-1])  # ascending powers 0 .. n-1
    derivative[powers - 1] = powers * coeffs
    candidates = [0.0, b, half_width]
    for lo, hi, shift in ((0.0, b, 0.0), (b, half_width, 1.0)):
        d = derivative.copy()
        d[0] -= shift
        roots = np.polynomial.polynomial.polyroots(d)
        real = roots[np.abs(roots.imag) <= 1e-12 * max(1.0, half_width)].real
        candidates.extend(r for r in real if lo < r < hi)
    x = np.array(sorted(candidates))
    dev = np.abs(odd_polynomial_values(x, coeffs) - f_pl(x, b))
    i = int(np.argmax(dev))
    return float(dev[i]), float(x[i])


def rms_deviation(coeffs, half_width: float, b: float = 1.0) -> float:
    """sqrt( (1 / 2B) int_{-B}^{B} (p - f_PL)**2 dx ), exactly from the closed forms:

    int (p - f)**2 = c^T G c - 2 c^T r + int f**2, with int_{-B}^{B} f_PL**2 = 2 (B - b)**3 / 3.
    Evaluated in exact rational arithmetic from the float64 coefficients.
    """
    coeffs = [Fraction(float(c)) for c in coeffs]
    powers = odd_powers(2 * len(coeffs) - 1).tolist()
    B, bb = _exact(half_width), _exact(b)
    gram = continuous_gram(B, powers)
    moments = continuous_moments(B, bb, powers)
    f_sq = 2 * (B - bb) ** 3 / 3 if B > bb else Fraction(0)
    quad = sum(ci * gij * cj for ci, row in zip(coeffs, gram) for gij, cj in zip(row, coeffs))
    lin = sum(ci * ri for ci, ri in zip(coeffs, moments))
    integral = quad - 2 * lin + f_sq
    return float(np.sqrt(float(integral / (2 * B))))


def slope_at_origin(coeffs) -> float:
    """p'(0) = c_1."""
    return float(odd_polynomial_derivative_values(0.0, coeffs))


# --------------------------------------------------------------------------------------------
# Set-up search
# --------------------------------------------------------------------------------------------


def _decimal(value) -> Decimal:
    return Decimal(repr(float(value)))


def half_width_grid(start: float, stop: float, step: float) -> list[Decimal]:
    """start, start + step, ... <= stop, built from integer multiples of the decimal step.

    Decimal arithmetic on the numbers as written (1.5 + 30 * 0.05 is exactly 3.0), so no grid
    value drifts by float round-off and none is lost at the end of the range.
    """
    start_d, stop_d, step_d = _decimal(start), _decimal(stop), _decimal(step)
    if step_d <= 0:
        raise ValueError(f"`step` must be > 0, got {step!r}")
    if stop_d < start_d:
        raise ValueError(f"`stop` must be >= start ({start!r}), got {stop!r}")
    count = int((stop_d - start_d) // step_d)
    return [start_d + k * step_d for k in range(count + 1)]


def candidate_setups(
    half_widths: Iterable[Decimal], spacings: Iterable[float], methods: Iterable[str]
) -> tuple[list[FitSetup], list[dict]]:
    """All (method, B, h) candidates, and those skipped because 2B/h is not an integer (a grid
    -B..B of spacing h would then not be symmetric or would miss an end point)."""
    setups, skipped = [], []
    half_widths = list(half_widths)
    for method in methods:
        if method not in METHODS:
            raise ValueError(f"`methods` must contain only {', '.join(METHODS)}, got {method!r}")
        for B in half_widths:
            if method == "continuous":
                setups.append(FitSetup("continuous", float(B)))
                continue
            for h in spacings:
                intervals = 2 * B / _decimal(h)
                if intervals != intervals.to_integral_value():
                    skipped.append({"half_width": float(B), "spacing": float(h)})
                    continue
                setups.append(FitSetup("discrete", float(B), int(intervals)))
    return setups, skipped


def score_candidate(
    fits: Mapping[int, np.ndarray], published: Mapping[int, Mapping[int, PrintedNumber]]
) -> dict:
    """Compare fitted coefficients with every printed one.

    For each printed coefficient with last-digit unit u, the deviation in units is
    d = (fitted - printed) / u. The score is sum d**2 over all printed coefficients; the
    candidate reproduces the table iff every fitted value rounds (half away from zero) to the
    printed text, which implies |d| <= 0.5 for each.
    """
    deviations: dict[int, dict[int, float]] = {}
    matched = total = 0
    for order, terms in published.items():
        deviations[order] = {}
        for i, power in enumerate(sorted(terms)):
            printed = terms[power]
            value = float(fits[order][i])
            deviations[order][power] = (value - printed.value) / float(printed.unit)
            matched += printed.rounds_to(value)
            total += 1
    units = [abs(d) for terms in deviations.values() for d in terms.values()]
    return {
        "score": float(sum(d * d for d in units)),
        "max_abs_deviation_units": float(max(units)),
        "digits_matched": matched,
        "coefficients": total,
        "reproduces_all_digits": matched == total,
        "deviation_units": deviations,
    }


def search_fit_setup(
    published: Mapping[int, Mapping[int, PrintedNumber]],
    half_widths: Mapping[str, float],
    spacings: Sequence[float],
    methods: Sequence[str],
    b: float = 1.0,
    n_runner_ups: int = 10,
) -> dict:
    """Fit every candidate set-up, score it against ``published`` and rank (lowest score first).

    Returns a JSON-serialisable record: the search space, the scoring rule, the best candidate
    (with its coefficients), the ``n_runner_ups`` next ones, the best of each method and every
    candidate that reproduces all printed digits. Ties are broken by (method, B, h) so the ranking
    is deterministic.
    """
    grid = half_width_grid(half_widths["start"], half_widths["stop"], half_widths["step"])
    setups, skipped = candidate_setups(grid, spacings, methods)
    if not setups:
        raise ValueError("the fit set-up search space is empty: no (B, h) with 2B/h an integer")
    orders = sorted(published)
    ranked = []
    for setup in setups:
        fits = {order: fit_polynomial(setup, order, b) for order in orders}
        record = {**setup.as_dict(), **score_candidate(fits, published)}
        record["fitted"] = {order: fits[order].tolist() for order in orders}
        ranked.append(record)
    ranked.sort(key=lambda r: (r["score"], r["method"], r["half_width"], r["spacing"] or 0.0))

    def brief(record: dict) -> dict:
        keep = ("method", "half_width", "spacing", "n_points", "score", "max_abs_deviation_units")
        return {k: record[k] for k in keep} | {
            "digits_matched": record["digits_matched"],
            "reproduces_all_digits": record["reproduces_all_digits"],
        }

    neighbourhood = (
        probe_neighbourhood(FitSetup.from_dict(ranked[0]), published, b)
        if ranked[0]["method"] == "discrete"
        else None
    )
    best_per_method = {}
    for record in ranked:
        best_per_method.setdefault(record["method"], record)
    reproducing = [brief(r) for r in ranked if r["reproduces_all_digits"]]
    return {
        "scoring": (
            "score = sum over all printed Table 1 coefficients of ((fitted - printed) / u)**2, "
            "u = unit of the last printed digit ('0.28330' -> 1e-5, '8.38e-6' -> 1e-8); a "
            "candidate reproduces the table iff every fitted value rounded half away from zero "
            "to u equals the printed value"
        ),
        "b": b,
        "search_space": {
            "half_widths": dict(half_widths),
            "half_width_values": len(grid),
            "spacings": list(spacings),
            "methods": list(methods),
            "candidates": len(ranked),
            "skipped_non_integer_intervals": len(skipped),
        },
        "published": {
            order: {power: p.text for power, p in terms.items()}
            for order, terms in published.items()
        },
        "best": ranked[0],
        "runner_ups": ranked[1 : 1 + n_runner_ups],
        "best_per_method": {m: brief(r) for m, r in best_per_method.items()},
        "reproducing_candidates": reproducing,
        "neighbourhood_of_best": neighbourhood,
        "unique": len(reproducing) == 1,
    }


def probe_neighbourhood(
    setup: FitSetup, published: Mapping[int, Mapping[int, PrintedNumber]], b: float = 1.0,
    steps: int = 5, extra_intervals: int = 10,
) -> dict:
    """How sharply a discrete set-up is pinned down, beyond the search grid's resolution.

    ``half_width``: B +/- k h / 2 (k = 1 .. ``steps``) at the same spacing h (2B/h stays an
    integer); ``n_intervals``: the same B with n +/- j intervals (j = 1 .. ``extra_intervals``),
    i.e. spacings that are not round numbers. Each entry gives the score and digits matched.
    """
    orders = sorted(published)

    def entry(candidate: FitSetup) -> dict:
        fits = {order: fit_polynomial(candidate, order, b) for order in orders}
        scored = score_candidate(fits, published)
        return {
            **candidate.as_dict(),
            "score": scored["score"],
            "digits_matched": scored["digits_matched"],
            "reproduces_all_digits": scored["reproduces_all_digits"],
        }

    n, B = setup.n_intervals, _decimal(setup.half_width)
    h = B * 2 / n
    by_half_width = []
    for k in [*range(-steps, 0), *range(1, steps + 1)]:
        candidate_B = B + k * h / 2
        by_half_width.append(entry(FitSetup("discrete", float(candidate_B), n + k)))
    by_intervals = [
        entry(FitSetup("discrete", setup.half_width, n + j))
        for j in [*range(-extra_intervals, 0), *range(1, extra_intervals + 1)]
        if n + j >= 1
    ]
    others = by_half_width + by_intervals
    return {
        "half_width": by_half_width,
        "n_intervals": by_intervals,
        "any_other_reproduces_all_digits": any(e["reproduces_all_digits"] for e in others),
        "lowest_other_score": min(e["score"] for e in others),
    }


def search_fit_settings(fit: Mapping, b: float, name: str, root=None,
                        n_runner_ups: int = 10) -> dict:
    """:func:`search_fit_setup` over the search space ``fit`` (a case's ``fit:`` settings),
    against the published Table 1 (of the workflow directory ``root``), for half backlash ``b``;
    the record names the case ``name``. The workflow's fit_setup job runs it on its params."""
    record = search_fit_setup(
        read_table1(root),
        half_widths=dict(fit["half_widths"]),
        spacings=list(fit["spacings"]),
        methods=list(fit["methods"]),
        b=b,
        n_runner_ups=n_runner_ups,
    )
    record["case"] = name
    return record
