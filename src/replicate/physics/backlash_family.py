"""The family of backlash functions the gear model can run (issue 15): specs, compiled kernels.

Four kinds, each a frozen, validated spec with its value and slope compiled for the engine and
its kinks (the points where the slope jumps) declared for event location:

``piecewise_linear`` (:class:`PiecewiseLinear`, half backlash ``b``, contact stiffness ratio
``k`` > 0, default 1)::

    f(x) = k (x - b)   for x > b,     0   for |x| <= b,     k (x + b)   for x < -b

  kinks at ``x = +/- b``. With ``k = 1`` it is :func:`replicate.physics.backlash.piecewise_linear`
  exactly (the kernel multiplies that function by ``k``, and ``1.0 * v == v`` in floating point),
  so the model's System A is reproduced bitwise.

``polynomial`` (:class:`Polynomial`): the odd polynomial ``sum_i c[i] x**(2 i + 1)`` of
:func:`replicate.physics.backlash.odd_polynomial` (System B's function); no kinks. With
``linear_beyond = L > 0`` it is continued linearly beyond ``|x| = L``,
``f(x) = p(L) + p'(L) (x - L)`` for ``x > L`` (and the odd mirror image): the polynomial without
its hardening outside a fit domain (issue 15's system E). Value and slope are continuous at
``+/- L``; only the curvature jumps there, so no kink is declared.

``smoothed_dead_zone`` (:class:`SmoothedDeadZone`, ``b``, corner width ``epsilon``,
``0 < epsilon <= 2 b``): f_PL with each corner rounded over ``[b - epsilon/2, b + epsilon/2]``
(and its mirror image). Its slope is a C-infinity smooth step,

    f'(x) = S((|x| - b + epsilon / 2) / epsilon),
    S(u)  = psi(u) / (psi(u) + psi(1 - u)),   psi(t) = exp(-1/t) for t > 0, 0 otherwise,

the standard smooth step built from the flat function exp(-1/t) (J. M. Lee, *Introduction to
Smooth Manifolds*, 2nd ed. 2013, Lemma 2.20 and Lemma 2.21; L. W. Tu, *An Introduction to
Manifolds*, 2nd ed. 2011, section 1.3). ``S`` is 0 for ``u <= 0``, 1 for ``u >= 1``, C-infinity
everywhere, and ``S(u) + S(1 - u) = 1``. ``f(x) = sign(x) epsilon R(u)`` in the corner band,
``R(u) = int_0^u S``; ``R(1) = 1/2`` by the symmetry, so outside the band ``f = x - b`` exactly
(the same floating-point expression as f_PL) and inside ``|x| <= b - epsilon/2`` exactly 0.

  Why this regularisation and not softplus or log-cosh (f_PL = x - (|x + b| - |x - b|) / 2 with
  ``|u|`` replaced by ``(eps/2) logcosh(2 u / eps)``, analytic, closed form): log-cosh is never
  exactly 0 inside nor exactly of slope 1 outside; its slope beyond the kink is
  ``1 - (tanh(2 (x + b) / eps) - tanh(2 (x - b) / eps)) / 2`` -- at the paper's loaded operating
  point ``D* - b = f_m = 0.1`` with ``eps = 0.2`` that is 0.88, a change of the operating-point
  stiffness. The compactly supported step changes
  f_PL only inside the two bands: separated teeth carry exactly no force, teeth in contact beyond
  the band have exactly the contact stiffness 1, so a comparison with System A isolates
  smoothness alone (issue 15's decomposition). The price: ``R`` has no closed form. Its
  reference is a fixed 48-node Gauss-Legendre rule on ``[0, u]`` for ``u <= 1/2`` and the
  symmetry ``R(u) = u - 1/2 + R(1 - u)`` above (:func:`smooth_ramp_quadrature`), accurate to
  3e-16 against an adaptive quadrature (tests/unit/test_backlash_family.py). The field
  evaluates its piecewise Chebyshev interpolant instead (:func:`smooth_ramp`: 16 pieces of
  degree 12 on ``[0, 1/2]``, within 1.5e-16 of the quadrature; the first piece, where
  ``R < 3.3e-17`` is flat to all orders, keeps the quadrature, whose sum of monotone terms is
  monotone and non-negative where an interpolant would oscillate about 0), which made C's
  field about as cheap as A's inside a band (issue 24, lever 5; benchmarks/README.md).

  **Distance to f_PL.** ``f`` is convex on ``x >= 0`` (``f' = S`` non-decreasing), ``f >= 0``
  and ``f >= x - b`` (``f(b + eps/2) = eps/2`` and ``f' <= 1``), hence ``f >= f_PL``; ``f - f_PL``
  increases on the inner half of the band (slope ``S >= 0``) and decreases on the outer half
  (slope ``S - 1 <= 0``), so its maximum is at ``x = b``:
  ``sup |f - f_PL| = epsilon R(1/2) = SUP_ERROR_CONSTANT epsilon`` with
  ``R(1/2) = 0.0688874741344636...`` (``<= 1/4``, since ``S <= 1/2`` on ``[0, 1/2]``). The
  slope differs from f_PL's only inside the bands. So ``f -> f_PL`` uniformly, linearly in
  epsilon.

``tabulated`` (:class:`Tabulated`): a monotone table of points ``(D_i, f_i)`` (a CSV file with
columns ``D`` and ``f``, at least 4 rows, ``D`` strictly increasing, ``f`` non-decreasing, all
finite), interpolated by the monotone piecewise cubic Hermite interpolant (PCHIP: F. N. Fritsch
and R. E. Carlson, SIAM J. Numer. Anal. 17, 238-246, 1980; slopes by the weighted harmonic mean
of F. N. Fritsch and J. Butland, SIAM J. Sci. Stat. Comput. 5, 300-304, 1984, and the
shape-preserving three-point end slopes, the rule of ``scipy.interpolate.PchipInterpolator``,
against which it is tested). The interpolant is C1 and monotone, keeps flat runs of the table
flat (a measured dead zone stays exactly 0) and passes through every point; beyond the table it
continues linearly with the end slopes, so the derivative is continuous everywhere. No kinks
are declared: the slope is continuous, only the second derivative jumps at the table points.

The compiled kernels read a **block** of floats: ``[kind code, n, data_0 .. data_(n-1)]``
(offsets ``BLOCK_KIND``, ``BLOCK_SIZE``, ``BLOCK_DATA``); :meth:`BacklashFunction.block` builds
it. Each kind has its value and slope kernels reading the block from any float64 array at an
offset (``piecewise_linear_value(x, p, start)``, ``..._slope``, and so on; the model appends the
block to its parameter vector and has one compiled field per kind,
:func:`replicate.physics.model.backlash_model`); :func:`family_value`, :func:`family_derivative` and
:func:`family_events` dispatch on the code (vectorised evaluation, tests). The data of each kind:
piecewise_linear ``(b, k)``; polynomial ``linear_beyond`` (0: none), then the coefficients;
smoothed_dead_zone ``(b, epsilon)``;
tabulated the knots, values and PCHIP slopes (``3 n_points`` numbers).
"""

from __future__ import annotations

import csv
import io
import math
import stat
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import ClassVar

import numpy as np

from replicate._numba import jit
from replicate.physics.backlash import (
    check_coefficients,
    odd_polynomial,
    odd_polynomial_derivative,
    piecewise_linear,
    piecewise_linear_derivative,
    polynomial_coefficients,
)

KIND_PIECEWISE_LINEAR = 1
KIND_POLYNOMIAL = 2
KIND_SMOOTHED_DEAD_ZONE = 3
KIND_TABULATED = 4

#: Offsets inside a block: the kind code, the number of data entries, the first data entry.
BLOCK_KIND = 0
BLOCK_SIZE = 1
BLOCK_DATA = 2

#: Fewest points of a table (a cubic needs four to be more than its end slopes).
MIN_TABLE_POINTS = 4
#: Most points of a table, and the largest file read: a table is read at every parse of the
#: workflow, and a measured mesh force needs hundreds of points, not millions.
MAX_TABLE_POINTS = 10_000
MAX_TABLE_BYTES = 1_000_000
#: Largest |D| and |f| of a table: the mesh moves over a few half backlashes with forces of order
#: one; a larger value is a unit error, and every point would fail.
MAX_TABLE_MAGNITUDE = 1e6
#: Characters of a file's content an error message quotes: enough to recognise a value, never
#: a whole row (a table may be a file that was never meant to be shown).
QUOTE_CHARS = 12
#: sup |f - f_PL| / epsilon of the smoothed dead zone, R(1/2) = int_0^(1/2) S(u) du; the tests
#: check it against an adaptive quadrature of S.
SUP_ERROR_CONSTANT = 0.06888747413446361

# Gauss-Legendre rule on [0, 1] for R(u) = u int_0^1 S(u s) ds, u <= 1/2. 48 nodes: the
# integrand is C-infinity but flat (not analytic) at s = 0, so the rule converges slower than
# geometrically; measured against scipy.integrate.quad: 32 nodes 3e-15, 48 nodes 2e-16.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(48)
_RAMP_NODES = 0.5 * (_GL_X + 1.0)
_RAMP_WEIGHTS = 0.5 * _GL_W


# --------------------------------------------------------------------------------------------
# compiled scalar kernels (no validation: they run inside the integrator's step loop)


@jit
def smooth_step(u):
    """S(u): 0 for u <= 0, 1 for u >= 1, ``1 / (1 + exp(1/u - 1/(1 - u)))`` between (that is
    ``psi(u) / (psi(u) + psi(1 - u))`` with ``psi(t) = exp(-1/t)``, divided through by psi(u);
    the exponential overflows to inf near u = 0, giving exactly 0)."""
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return 1.0 / (1.0 + math.exp(1.0 / u - 1.0 / (1.0 - u)))


@jit
def smooth_ramp_quadrature(u):
    """R(u) by the 48-node Gauss-Legendre rule on ``[0, u]`` for ``u <= 1/2`` and the symmetry
    above (what :func:`smooth_ramp` evaluated at every call before it was tabulated; now the
    slow reference its Chebyshev pieces are built from and tested against)."""
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return u - 0.5
    if u > 0.5:
        return u - 0.5 + smooth_ramp_quadrature(1.0 - u)
    acc = 0.0
    for j in range(_RAMP_NODES.shape[0]):
        acc += _RAMP_WEIGHTS[j] * smooth_step(u * _RAMP_NODES[j])
    return u * acc


def _python_smooth_step(u: float) -> float:
    """:func:`smooth_step` run by Python; its ``math.exp`` raises where the compiled one
    overflows to inf, which gives S = 0 there (module docstring)."""
    try:
        return smooth_step.py_func(float(u))
    except OverflowError:
        return 0.0


def _ramp_chebyshev_table(pieces: int, degree: int) -> np.ndarray:
    """Chebyshev coefficients of R on each of ``pieces`` equal pieces of ``[0, 1/2]``: the
    interpolant at the ``degree + 1`` Chebyshev points of the first kind (the discrete cosine
    transform of its values, ``c_0`` halved for Clenshaw's sum; L. N. Trefethen,
    *Approximation Theory and Approximation Practice* 2013, ch. 3), the values by the
    quadrature of :func:`smooth_ramp_quadrature`, with ``smooth_step``'s own source run by
    Python (``py_func``): calling a compiled kernel at import would cost every process that
    imports this module numba's start-up (0.7 s), a few thousand Python calls cost ms."""
    n = degree + 1
    k = np.arange(n)
    x = np.cos(np.pi * (k + 0.5) / n)
    u = (0.5 / pieces) * (np.arange(pieces)[:, None] + 0.5 * (x[None, :] + 1.0))
    step = np.vectorize(_python_smooth_step, otypes=[np.float64])
    with np.errstate(over="ignore"):  # the FPU flag of the overflow math.exp raised on
        values = u * (step(u[..., None] * _RAMP_NODES) @ _RAMP_WEIGHTS)
    table = (2.0 / n) * values @ np.cos(np.pi * np.outer(k + 0.5, k) / n)
    table[:, 0] *= 0.5
    return table


#: R on [0, 1/2] in equal pieces of this degree: 16 x 12 is within 4e-17 of the quadrature
#: (8 x 12: 1e-14; 16 x 10: 2e-16), the rounding level of R <= 0.069. Built once per process
#: at import (about 10 ms); the kernels that read it freeze it as a constant when they compile.
RAMP_PIECES = 16
RAMP_DEGREE = 12
_RAMP_CHEBYSHEV = _ramp_chebyshev_table(RAMP_PIECES, RAMP_DEGREE)


@jit
def smooth_ramp(u):
    """R(u) = int_0^u S(s) ds: 0 for u <= 0, u - 1/2 for u >= 1 (R(1) = 1/2 by the symmetry
    S(s) + S(1 - s) = 1, which also gives R(u) = u - 1/2 + R(1 - u)).

    On ``[0, 1/2]`` the piecewise Chebyshev interpolant of :func:`smooth_ramp_quadrature`
    (:data:`RAMP_PIECES` pieces of degree :data:`RAMP_DEGREE`, Clenshaw's recurrence): about
    40 flops instead of the quadrature's 48 exponentials, within 1e-16 of it over the band
    (tests/unit/test_backlash_family.py)."""
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return u - 0.5
    if u > 0.5:
        return u - 0.5 + smooth_ramp(1.0 - u)
    piece = min(int(u * (2.0 * RAMP_PIECES)), RAMP_PIECES - 1)
    if piece == 0:
        # R < 3.3e-17 and flat to all orders at 0: an interpolant would oscillate about it
        # (by 4e-20: negative and not monotone), the quadrature is neither (module docstring)
        return smooth_ramp_quadrature(u)
    # the piece [piece, piece + 1] / (2 RAMP_PIECES) mapped onto [-1, 1]
    x = 4.0 * RAMP_PIECES * u - (2 * piece + 1)
    b1 = 0.0
    b2 = 0.0
    for j in range(RAMP_DEGREE, 0, -1):
        b0 = 2.0 * x * b1 - b2 + _RAMP_CHEBYSHEV[piece, j]
        b2 = b1
        b1 = b0
    return x * b1 - b2 + _RAMP_CHEBYSHEV[piece, 0]


@jit
def smoothed_dead_zone(x, b, epsilon):
    """The smoothed dead zone (module docstring): 0 for |x| <= b - epsilon/2, f_PL(x; b) for
    |x| >= b + epsilon/2, ``sign(x) epsilon R((|x| - b + epsilon/2) / epsilon)`` between."""
    a = abs(x)
    if a >= b + 0.5 * epsilon:
        return piecewise_linear(x, b)
    if a <= b - 0.5 * epsilon:
        return 0.0
    v = epsilon * smooth_ramp((a - b + 0.5 * epsilon) / epsilon)
    return v if x > 0.0 else -v


@jit
def smoothed_dead_zone_derivative(x, b, epsilon):
    """Slope of :func:`smoothed_dead_zone`: ``S((|x| - b + epsilon/2) / epsilon)``."""
    return smooth_step((abs(x) - b + 0.5 * epsilon) / epsilon)


@jit
def _table_interval(x, knots):
    """Index i of the table interval [knots[i], knots[i + 1]] holding x (bisection; x inside)."""
    lo = 0
    hi = knots.shape[0] - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if x >= knots[mid]:
            lo = mid
        else:
            hi = mid
    return lo


@jit
def tabulated(x, table):
    """PCHIP value at x of the flat ``table = [knots, values, slopes]`` (3 n entries); linear
    with the end slope beyond either end."""
    n = table.shape[0] // 3
    knots = table[:n]
    values = table[n:2 * n]
    slopes = table[2 * n:]
    if x <= knots[0]:
        return values[0] + slopes[0] * (x - knots[0])
    if x >= knots[n - 1]:
        return values[n - 1] + slopes[n - 1] * (x - knots[n - 1])
    i = _table_interval(x, knots)
    h = knots[i + 1] - knots[i]
    t = (x - knots[i]) / h
    s = 1.0 - t
    # cubic Hermite basis (1 + 2t)(1 - t)^2, t^2(3 - 2t), t(1 - t)^2, t^2(t - 1), written with
    # the first two summed to 1 so that a flat run (equal values, zero slopes) is exactly flat
    return (values[i] + (values[i + 1] - values[i]) * t * t * (3.0 - 2.0 * t)
            + h * t * s * (s * slopes[i] - t * slopes[i + 1]))


@jit
def tabulated_derivative(x, table):
    """Derivative of :func:`tabulated` (the end slopes beyond the table)."""
    n = table.shape[0] // 3
    knots = table[:n]
    values = table[n:2 * n]
    slopes = table[2 * n:]
    if x <= knots[0]:
        return slopes[0]
    if x >= knots[n - 1]:
        return slopes[n - 1]
    i = _table_interval(x, knots)
    h = knots[i + 1] - knots[i]
    t = (x - knots[i]) / h
    return (6.0 * t * (1.0 - t) * (values[i + 1] - values[i]) / h
            + (1.0 - t) * (1.0 - 3.0 * t) * slopes[i] + t * (3.0 * t - 2.0) * slopes[i + 1])


# Each kind's value and slope read from a block at ``p[start:]``: what the model's compiled
# fields of that kind call (replicate.physics.model: one field per kind, see the module docstring of
# replicate.physics.model for why not one field that dispatches), and what family_value dispatches
# to.


@jit
def piecewise_linear_value(x, p, start):
    i = start + BLOCK_DATA
    return p[i + 1] * piecewise_linear(x, p[i])


@jit
def piecewise_linear_slope(x, p, start):
    i = start + BLOCK_DATA
    return p[i + 1] * piecewise_linear_derivative(x, p[i])


@jit
def polynomial_value(x, p, start):
    i = start + BLOCK_DATA
    coeffs = p[i + 1:i + int(p[start + BLOCK_SIZE])]
    edge = p[i]
    if edge > 0.0 and abs(x) > edge:
        # continued with the value and slope at the edge (odd, as the polynomial)
        e = edge if x > 0.0 else -edge
        return odd_polynomial(e, coeffs) + odd_polynomial_derivative(e, coeffs) * (x - e)
    return odd_polynomial(x, coeffs)


@jit
def polynomial_slope(x, p, start):
    i = start + BLOCK_DATA
    coeffs = p[i + 1:i + int(p[start + BLOCK_SIZE])]
    edge = p[i]
    if edge > 0.0 and abs(x) > edge:
        return odd_polynomial_derivative(edge, coeffs)
    return odd_polynomial_derivative(x, coeffs)


@jit
def smoothed_dead_zone_value(x, p, start):
    i = start + BLOCK_DATA
    return smoothed_dead_zone(x, p[i], p[i + 1])


@jit
def smoothed_dead_zone_slope(x, p, start):
    i = start + BLOCK_DATA
    return smoothed_dead_zone_derivative(x, p[i], p[i + 1])


@jit
def tabulated_value(x, p, start):
    i = start + BLOCK_DATA
    return tabulated(x, p[i:i + int(p[start + BLOCK_SIZE])])


@jit
def tabulated_slope(x, p, start):
    i = start + BLOCK_DATA
    return tabulated_derivative(x, p[i:i + int(p[start + BLOCK_SIZE])])


@jit
def family_value(x, p, start):
    """f(x) of the backlash block at ``p[start:]``, whatever its kind; NaN for an unknown kind
    code (kernels must not raise)."""
    kind = p[start + BLOCK_KIND]
    if kind == KIND_PIECEWISE_LINEAR:
        return piecewise_linear_value(x, p, start)
    if kind == KIND_POLYNOMIAL:
        return polynomial_value(x, p, start)
    if kind == KIND_SMOOTHED_DEAD_ZONE:
        return smoothed_dead_zone_value(x, p, start)
    if kind == KIND_TABULATED:
        return tabulated_value(x, p, start)
    return math.nan


@jit
def family_derivative(x, p, start):
    """f'(x) of the backlash block at ``p[start:]`` (NaN for an unknown kind code). On a kink
    of piecewise_linear, the dead-zone slope 0 (as ``piecewise_linear_derivative``)."""
    kind = p[start + BLOCK_KIND]
    if kind == KIND_PIECEWISE_LINEAR:
        return piecewise_linear_slope(x, p, start)
    if kind == KIND_POLYNOMIAL:
        return polynomial_slope(x, p, start)
    if kind == KIND_SMOOTHED_DEAD_ZONE:
        return smoothed_dead_zone_slope(x, p, start)
    if kind == KIND_TABULATED:
        return tabulated_slope(x, p, start)
    return math.nan


@jit
def family_events(x, p, start, g):
    """The kink functions of the block at ``p[start:]`` at argument x: ``g[j] = x - kink_j`` in
    the order of :attr:`BacklashFunction.kinks` (piecewise_linear: ``x - b``, ``x + b``, as
    ``model.contact_events``); nothing for the kinds without kinks."""
    if p[start + BLOCK_KIND] == KIND_PIECEWISE_LINEAR:
        b = p[start + BLOCK_DATA]
        g[0] = x - b
        g[1] = x + b


@jit
def _evaluate(x, block, derivative, out):
    for j in range(x.shape[0]):
        out[j] = (family_derivative(x[j], block, 0) if derivative
                  else family_value(x[j], block, 0))


# --------------------------------------------------------------------------------------------
# validated specs


def _positive(name: str, value, what: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"`{name}` ({what}) must be a finite number > 0, got {value!r}")
    return number


@dataclass(frozen=True)
class BacklashFunction:
    """Common interface of the specs: ``kind`` (the case-file name), ``code`` (the compiled
    kernels' kind code), :attr:`kinks`, :meth:`data`, :meth:`block`, and vectorised
    :meth:`evaluate` / :meth:`slope` through the compiled kernels."""

    kind: ClassVar[str] = ""
    code: ClassVar[int] = 0
    #: The slope turns at the contact boundaries ``x = -/+ b``: a kink, or a corner smoothed
    #: over a band that a step can straddle. An integration then ends its steps on the
    #: crossings of ``D = -/+ b`` (``event_mode = "land"``) instead of only marking them. Measured
    #: with ``test_smoothed_dead_zone_converges_to_system_a`` (tests/reference/
    #: test_backlash_family_model.py) run with the smoothed dead zone marked: ``epsilon = 1e-3``
    #: moved a period-5 orbit's max |D| by 3.1e-4 from System A's, against the 7.9e-5 the test
    #: allows (its own distance from System A plus 1e-5); landed, it passes.
    corner_at_contact: ClassVar[bool] = False

    @property
    def kinks(self) -> tuple[float, ...]:
        """Arguments where the slope jumps (event surfaces of the model); none by default."""
        return ()

    def data(self) -> np.ndarray:
        raise NotImplementedError

    def block(self) -> np.ndarray:
        """``[code, n, data...]``: what the compiled kernels read (module docstring)."""
        data = np.asarray(self.data(), dtype=np.float64)
        return np.concatenate(([float(self.code), float(data.size)], data))

    def _evaluate(self, x, derivative: bool) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        flat = np.ascontiguousarray(x.ravel())
        out = np.empty_like(flat)
        _evaluate(flat, self.block(), derivative, out)
        return out.reshape(x.shape)

    def evaluate(self, x) -> np.ndarray:
        """f(x), vectorised over ``x`` (the compiled kernel, point by point)."""
        return self._evaluate(x, False)

    def slope(self, x) -> np.ndarray:
        """f'(x), vectorised over ``x``."""
        return self._evaluate(x, True)


@dataclass(frozen=True)
class PiecewiseLinear(BacklashFunction):
    """Dead zone of half width ``b`` with contact stiffness ratio ``k`` (module docstring)."""

    b: float = 1.0
    k: float = 1.0
    kind: ClassVar[str] = "piecewise_linear"
    code: ClassVar[int] = KIND_PIECEWISE_LINEAR
    corner_at_contact: ClassVar[bool] = True

    def __post_init__(self):
        object.__setattr__(self, "b", _positive("b", self.b, "half backlash"))
        object.__setattr__(self, "k", _positive("k", self.k, "contact stiffness ratio"))

    @property
    def kinks(self) -> tuple[float, ...]:
        # the order of model.contact_events: g = (D - b, D + b)
        return (self.b, -self.b)

    def data(self) -> np.ndarray:
        return np.array([self.b, self.k])


@dataclass(frozen=True)
class Polynomial(BacklashFunction):
    """Odd polynomial with ``coefficients`` of the powers 1, 3, 5, ... (System B's kind);
    ``linear_beyond`` > 0: continued linearly beyond ``|x| = linear_beyond`` with the value and
    slope there (0: the polynomial everywhere)."""

    coefficients: tuple
    linear_beyond: float = 0.0
    kind: ClassVar[str] = "polynomial"
    code: ClassVar[int] = KIND_POLYNOMIAL

    def __post_init__(self):
        coeffs = check_coefficients(self.coefficients)
        object.__setattr__(self, "coefficients", tuple(float(c) for c in coeffs))
        edge = self.linear_beyond
        if edge != 0.0:
            edge = _positive("linear_beyond", edge, "where the linear continuation starts")
        object.__setattr__(self, "linear_beyond", float(edge))

    def data(self) -> np.ndarray:
        # the edge first (0: none), then the coefficients
        return np.array((self.linear_beyond, *self.coefficients))


@dataclass(frozen=True)
class SmoothedDeadZone(BacklashFunction):
    """f_PL of half backlash ``b`` with C-infinity corners of width ``epsilon`` (module
    docstring); ``0 < epsilon <= 2 b`` so the two corner bands do not overlap."""

    epsilon: float
    b: float = 1.0
    kind: ClassVar[str] = "smoothed_dead_zone"
    code: ClassVar[int] = KIND_SMOOTHED_DEAD_ZONE
    corner_at_contact: ClassVar[bool] = True

    def __post_init__(self):
        b = _positive("b", self.b, "half backlash")
        eps = _positive("epsilon", self.epsilon, "corner width")
        if eps > 2.0 * b:
            raise ValueError(
                f"`epsilon` (corner width) must be <= 2 b = {2.0 * b!r} so the two corners do "
                f"not overlap, got {self.epsilon!r}"
            )
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "epsilon", eps)

    @property
    def sup_error(self) -> float:
        """sup_x |f(x) - f_PL(x)| = R(1/2) epsilon, attained at x = +/- b (module docstring)."""
        return SUP_ERROR_CONSTANT * self.epsilon

    def data(self) -> np.ndarray:
        return np.array([self.b, self.epsilon])


@dataclass(frozen=True)
class Tabulated(BacklashFunction):
    """Monotone table ``(knots[i], values[i])`` interpolated by PCHIP (module docstring).

    ``knots`` and ``values`` are any sequences of numbers (stored as tuples); ``source`` names
    where the table came from (the CSV file), for error messages and records. A table given as
    arrays is checked like a file, its rows numbered from 1.
    """

    knots: tuple
    values: tuple
    source: str = "<table>"
    kind: ClassVar[str] = "tabulated"
    code: ClassVar[int] = KIND_TABULATED

    def __post_init__(self):
        knots, values = _check_table(self.knots, self.values, self.source, first_row=1)
        object.__setattr__(self, "knots", tuple(knots.tolist()))
        object.__setattr__(self, "values", tuple(values.tolist()))

    @classmethod
    def from_csv(cls, path) -> "Tabulated":
        """The table of a CSV file with the header ``D,f`` (one point per row)."""
        knots, values = read_table(path)
        return cls(knots=tuple(knots.tolist()), values=tuple(values.tolist()), source=str(path))

    def hermite_slopes(self) -> np.ndarray:
        """The PCHIP slopes at the knots (:func:`pchip_slopes`)."""
        return pchip_slopes(np.array(self.knots), np.array(self.values))

    def data(self) -> np.ndarray:
        return np.concatenate((self.knots, self.values, self.hermite_slopes()))


#: kind name -> spec class
KINDS: dict[str, type[BacklashFunction]] = {
    cls.kind: cls for cls in (PiecewiseLinear, Polynomial, SmoothedDeadZone, Tabulated)
}
#: kind code -> spec class
CODES: dict[int, type[BacklashFunction]] = {cls.code: cls for cls in KINDS.values()}


# --------------------------------------------------------------------------------------------
# tables


def pchip_slopes(knots: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Fritsch-Butland slopes of the monotone cubic Hermite interpolant (the rule of
    ``scipy.interpolate.PchipInterpolator``): at an interior knot 0 where the secants on either
    side differ in sign or one is 0, else their weighted harmonic mean
    ``(w1 + w2) / (w1 / d_(k-1) + w2 / d_k)``, ``w1 = 2 h_k + h_(k-1)``, ``w2 = h_k + 2 h_(k-1)``;
    at the ends the three-point estimate, set to 0 if its sign differs from the end secant's and
    limited to 3 times that secant where the secants change sign."""
    h = np.diff(knots)
    delta = np.diff(values) / h
    m = np.zeros_like(values)
    for k in range(1, knots.size - 1):
        d0, d1 = delta[k - 1], delta[k]
        if d0 * d1 <= 0.0:
            continue
        w1 = 2.0 * h[k] + h[k - 1]
        w2 = h[k] + 2.0 * h[k - 1]
        m[k] = (w1 + w2) / (w1 / d0 + w2 / d1)
    m[0] = _end_slope(h[0], h[1], delta[0], delta[1])
    m[-1] = _end_slope(h[-1], h[-2], delta[-1], delta[-2])
    return m


def _end_slope(h0, h1, d0, d1) -> float:
    m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    if np.sign(m) != np.sign(d0):
        return 0.0
    if np.sign(d0) != np.sign(d1) and abs(m) > abs(3.0 * d0):
        return 3.0 * d0
    return float(m)


def _check_table(knots, values, source: str, first_row: int):
    """The table as float arrays, or ValueError naming ``source``, the row, the value and what is
    allowed. ``first_row``: the number of the first point's row (2 in a CSV file with a
    header line)."""
    knots = np.asarray(knots, dtype=np.float64).ravel()
    values = np.asarray(values, dtype=np.float64).ravel()
    if knots.size != values.size:
        raise ValueError(f"{source}: the table needs as many f values as D values, got "
                         f"{knots.size} D and {values.size} f")
    if knots.size < MIN_TABLE_POINTS:
        raise ValueError(f"{source}: a backlash table needs at least {MIN_TABLE_POINTS} points "
                         f"(rows), got {knots.size}")
    if knots.size > MAX_TABLE_POINTS:
        raise ValueError(f"{source}: a backlash table may have at most {MAX_TABLE_POINTS} points "
                         f"(rows), got {knots.size}")
    for i, (d, f) in enumerate(zip(knots.tolist(), values.tolist())):
        for name, v in (("D", d), ("f", f)):
            if not math.isfinite(v):
                raise ValueError(f"{source}: row {first_row + i}: {name} must be a finite "
                                 f"number, got {v!r}")
            if abs(v) > MAX_TABLE_MAGNITUDE:
                raise ValueError(f"{source}: row {first_row + i}: {name} must lie in "
                                 f"[-{MAX_TABLE_MAGNITUDE:g}, {MAX_TABLE_MAGNITUDE:g}], got {v!r}")
        if i and not d > knots[i - 1]:
            raise ValueError(f"{source}: row {first_row + i}: D must be strictly increasing, "
                             f"got {d!r} after {float(knots[i - 1])!r}")
        if i and f < values[i - 1]:
            raise ValueError(f"{source}: row {first_row + i}: f must be non-decreasing "
                             f"(a monotone backlash function), got {f!r} after "
                             f"{float(values[i - 1])!r}")
    return knots, values


TABLE_COLUMNS = ("D", "f")


def read_table(path) -> tuple[np.ndarray, np.ndarray]:
    """``(D, f)`` of a backlash table: a CSV file with exactly the header ``D,f`` and one point
    per row, checked by the rules of :class:`Tabulated` (errors name the file, the row -- its line
    number, the header being line 1 --, the value and what is allowed)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"`table` must be an existing CSV file with columns D,f, got {path}")
    size = path.stat().st_size
    if size > MAX_TABLE_BYTES:
        raise ValueError(f"{path}: a backlash table may be at most {MAX_TABLE_BYTES} bytes "
                         f"(at most {MAX_TABLE_POINTS} rows), got {size}")
    raw = path.read_bytes()
    if raw.startswith(b"\xef\xbb\xbf"):
        raise ValueError(f"{path}: starts with a UTF-8 byte-order mark; save it as plain UTF-8 "
                         "(without BOM), header line 'D,f'")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is None or "\x00" in text:
        raise ValueError(f"{path}: is not a text CSV file (binary content); a table is a UTF-8 "
                         "CSV file with the header line 'D,f'")
    reader = csv.reader(io.StringIO(text, newline=""))
    header = next(reader, None)
    if header is None or [c.strip() for c in header] != list(TABLE_COLUMNS):
        found = "an empty file" if header is None else f"a line starting {_quote(','.join(header))}"
        raise ValueError(f"{path}: row 1: the header must be 'D,f', got {found}")
    knots, values = [], []
    for line, row in enumerate(reader, start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != 2:
            raise ValueError(f"{path}: row {line}: expected 2 values (D, f), got {len(row)}")
        for name, cell in zip(TABLE_COLUMNS, row):
            try:
                float(cell)
            except ValueError:
                raise ValueError(f"{path}: row {line}: {name} must be a number, got "
                                 f"{_quote(cell)}") from None
        knots.append(float(row[0]))
        values.append(float(row[1]))
    return _check_table(knots, values, str(path), first_row=2)


def _quote(text: str) -> str:
    """``text`` quoted for an error message, cut to :data:`QUOTE_CHARS` characters."""
    cut = text[:QUOTE_CHARS]
    return repr(cut) + ("..." if len(text) > QUOTE_CHARS else "")


def case_table_path(table: str, root) -> Path:
    """The file a case's ``table:`` names, checked before anything of it is read: a path relative
    to the workflow directory ``root`` (default the working directory) that, links resolved, is a
    regular file inside it. ValueError otherwise, quoting nothing of the file."""
    base = Path(root if root is not None else ".").resolve()
    given = Path(table)
    if given.is_absolute():
        raise ValueError(f"`table` must be a path relative to the workflow directory {base}, got "
                         f"the absolute path {table}")
    resolved = (base / given).resolve()
    if not resolved.is_relative_to(base):
        raise ValueError(f"`table` must name a file inside the workflow directory {base} (links "
                         f"resolved), got {table}, which leads outside it")
    if not resolved.exists():
        raise ValueError(f"`table` must be an existing CSV file with columns D,f, got {table} "
                         f"(no such file in {base})")
    if not stat.S_ISREG(resolved.stat().st_mode):
        raise ValueError(f"`table` must be a regular file (a CSV file with columns D,f), got "
                         f"{table}, which is a directory or a special file")
    return resolved


# --------------------------------------------------------------------------------------------
# construction from a mapping (a case file's system entry)


def backlash_function(kind: str, **params) -> BacklashFunction:
    """The spec of ``kind`` with ``params`` (the fields of its class); ValueError naming an
    unknown kind or parameter and what is allowed."""
    if kind not in KINDS:
        raise ValueError(f"`kind` must be one of {sorted(KINDS)}, got {kind!r}")
    cls = KINDS[kind]
    allowed = _parameter_names(cls)
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(f"backlash kind {kind!r} takes the parameter(s) {allowed}, got "
                         f"unknown {unknown}")
    return cls(**params)


def _parameter_names(cls) -> list[str]:
    return [f.name for f in fields(cls)]


def from_mapping(mapping: Mapping, *, b: float, root=None, fit_results=None) -> BacklashFunction:
    """The spec of a case file's backlash entry, ``{kind: ..., <parameters>}``.

    ``b`` is the case's half backlash: the default of ``b`` for the kinds that take one, and the
    scale of a published or fitted polynomial. Per kind: ``piecewise_linear`` ``k`` (and ``b``);
    ``smoothed_dead_zone`` ``epsilon`` (and ``b``); ``polynomial`` ``coefficients``: a list
    (powers 1, 3, 5, ...; used as given), ``published`` or ``fitted`` (then ``order``, and
    ``fit_results`` as for :func:`replicate.physics.backlash.polynomial_coefficients`);
    ``tabulated`` ``table``: a CSV path relative to ``root`` (default the working directory), a
    regular file inside it (:func:`case_table_path`).
    """
    if not isinstance(mapping, Mapping) or "kind" not in mapping:
        raise ValueError(f"a backlash entry must be a mapping with a `kind`, got {mapping!r}")
    params = dict(mapping)
    kind = params.pop("kind")
    if kind == "tabulated":
        if set(params) != {"table"}:
            raise ValueError(f"backlash kind 'tabulated' takes exactly the parameter 'table' "
                             f"(a CSV file with columns D,f), got {sorted(params)}")
        return Tabulated.from_csv(case_table_path(params["table"], root))
    if kind == "polynomial" and isinstance(params.get("coefficients"), str):
        source = params.pop("coefficients")
        order = params.pop("order", None)
        edge = params.pop("linear_beyond", 0.0)
        if params:
            raise ValueError(f"backlash kind 'polynomial' with coefficients {source!r} takes only "
                             f"'order' and 'linear_beyond', got {sorted(params)}")
        coeffs = polynomial_coefficients(source, b=b, order=order, fit_results=fit_results,
                                         root=root)
        return Polynomial(coefficients=tuple(coeffs), linear_beyond=edge)
    if kind == "polynomial":
        params.pop("order", None)  # the schema's default; only a fitted polynomial reads it
    if kind in ("piecewise_linear", "smoothed_dead_zone"):
        params.setdefault("b", b)
    return backlash_function(kind, **params)


def from_block(block) -> BacklashFunction:
    """The spec whose :meth:`~BacklashFunction.block` is ``block`` (records, the rest state)."""
    block = np.asarray(block, dtype=np.float64)
    code = int(block[BLOCK_KIND])
    if code not in CODES:
        raise ValueError(f"unknown backlash kind code {float(block[BLOCK_KIND])!r}; allowed "
                         f"{sorted(CODES)}")
    data = block[BLOCK_DATA:BLOCK_DATA + int(block[BLOCK_SIZE])]
    cls = CODES[code]
    if cls is Polynomial:
        return Polynomial(coefficients=tuple(data[1:]), linear_beyond=float(data[0]))
    if cls is Tabulated:
        n = data.size // 3
        return Tabulated(knots=data[:n], values=data[n:2 * n])
    if cls is PiecewiseLinear:
        return PiecewiseLinear(b=data[0], k=data[1])
    return SmoothedDeadZone(b=data[0], epsilon=data[1])
