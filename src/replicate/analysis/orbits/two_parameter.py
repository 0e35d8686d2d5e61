"""Codimension-one bifurcation curves of periodic orbits in two parameters, by pseudo-arclength
continuation of augmented shooting systems, and the codimension-two points on them.

A period-``n`` orbit of a field forced with period ``T = 2 pi / Omega`` and a second parameter
``alpha`` is a zero of ``G(u, Omega, alpha) = P^n(u) - u`` (:mod:`.shooting`). A codimension-one
bifurcation adds one scalar condition, so its solutions form a curve in ``(u, Omega, alpha)``
(Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed. 2004, ch. 10.2; Govaerts,
*Numerical Methods for Bifurcations of Dynamical Equilibria*, SIAM 2000, ch. 4):

* **fold** (a multiplier at +1) and **period doubling** (a multiplier at -1): the minimally
  augmented system ``G = 0``, ``g = 0``, where ``g`` is the last component of the solution of
  the bordered system ``[[M - s I, b], [c^T, 0]] (v, g) = (0, 1)`` (``s = +1`` or ``-1``; ``b``,
  ``c`` the left and right singular vectors of ``M - s I`` of its smallest singular value at the
  last curve point, fixed during one step). ``g`` vanishes exactly where ``M - s I`` is singular,
  i.e. where ``det(M - s I) = 0``, and is well scaled however large the other multipliers are;
* **grazing** (a local extremum of a component ``D`` of the orbit touching a level ``D = L``):
  the unknowns gain the time ``t_g`` of the extremum, and the conditions ``D(t_g) = L``,
  ``D'(t_g) = 0`` on the orbit (the orbit condition plus the tangency condition; di Bernardo,
  Budd, Champneys & Kowalczyk, *Piecewise-smooth Dynamical Systems*, Springer 2008, ch. 7.3).

Each system ``F(x) = 0`` has one unknown more than equations; its curve is followed by the
pseudo-arclength method of :mod:`.continuation` on ``x`` (predictor along the null vector of
``DF``, Newton corrector on ``F = 0``, ``t . (x - x_p) = 0``, step control by the corrector's
success and the tangent's turn, and a cap on each parameter's step). ``DF`` is the exact
``M - I`` in its ``(G, u)`` block and forward differences elsewhere (the second derivatives of
the flow that ``dg/dx`` needs are not integrated); the corrector starts from the Jacobian of the
last curve point and updates it by Broyden's rule, and the forward differences are recomputed
at least every :data:`MAX_JACOBIAN_AGE` points.

Codimension-two points are sign changes of test functions between consecutive curve points,
located by bisection in arclength on corrected curve points (as :mod:`.bifurcations` does on a
branch): a **cusp** of a fold curve is where the curve's direction in the parameter plane
reverses (the projection of a smooth curve in ``(u, Omega, alpha)`` onto the plane has a cusp
where its parameter velocity vanishes: the fold's quadratic coefficient vanishes there, Kuznetsov
2004, section 8.2); a **curve meeting a grazing** is where the orbit's number of crossings of a
level changes along a fold or doubling curve, or where ``det(M -/+ I)`` changes sign along a
grazing curve; a **fit-domain end** is where ``max |D|`` of the orbit reaches a bound.

Numerical failure (an integration status, a singular system, a corrector that does not converge)
ends a curve with a status and a message, never an exception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from replicate.analysis.orbits.shooting import check_period, stroboscopic_map
from replicate.ode import IntegratorOptions, VectorField, integrate_periods

FOLD_CURVE = "fold"
DOUBLING_CURVE = "period_doubling"
GRAZING_CURVE = "grazing"
CURVE_KINDS = (FOLD_CURVE, DOUBLING_CURVE, GRAZING_CURVE)

CURVE_OK = "ok"
#: a curve point's Jacobian is recomputed by forward differences at least every this many points
MAX_JACOBIAN_AGE = 4
#: a curve ends (``stalled``) after this many consecutive steps shorter than ``10 ds_min``: the
#: corrector converges only on such steps, typically at a kink of System A's curve where it meets
#: a grazing
STALL_STEPS = 15
#: what a ``stop`` callback returns to end a curve before the point it was given
REJECT_POINT = "reject"


@dataclass(frozen=True)
class TwoParameterFamily:
    """Period-``n`` orbits of ``make_field(omega, alpha)`` (its ``period`` sets the map) on the
    section ``t = t0``; ``component``/``rate``: the indices of ``D`` and ``D'`` in the state
    (for grazing), ``options`` of the integrator."""

    make_field: Callable[[float, float], VectorField]
    n: int
    options: IntegratorOptions
    t0: float = 0.0
    component: int = 0
    rate: int = 1

    def __post_init__(self):
        check_period(self.n)


@dataclass(frozen=True)
class CurveSettings:
    """Step control of a curve. ``ds``/``ds_min``/``ds_max``: arclength step and its bounds;
    ``max_parameter_step``: caps on ``|Delta Omega|`` and ``|Delta alpha|`` per step; ``box``:
    ``(omega_min, omega_max, alpha_min, alpha_max)``, the curve ends on leaving it;
    ``max_points`` per direction; ``tol``: corrector convergence (max norm relative to
    ``1 + |x|``); ``max_corrector`` Newton steps; ``max_turn``: largest angle (rad) between
    consecutive tangents; ``fd_step``: relative step of the forward differences."""

    box: tuple[float, float, float, float]
    ds: float = 0.02
    ds_min: float = 1e-5
    ds_max: float = 0.1
    max_parameter_step: tuple[float, float] = (0.01, 0.005)
    max_points: int = 400
    tol: float = 1e-8
    max_corrector: int = 8
    max_turn: float = 0.3
    fd_step: float = 1e-5

    def __post_init__(self):
        w0, w1, a0, a1 = self.box
        if not (0.0 < w0 < w1 and a0 < a1 and all(map(math.isfinite, self.box))):
            raise ValueError(f"`box` must be (omega_min < omega_max, alpha_min < alpha_max) with "
                             f"omega_min > 0, got {self.box!r}")
        if not (0.0 < self.ds_min <= self.ds <= self.ds_max):
            raise ValueError(f"`ds` must satisfy 0 < ds_min <= ds <= ds_max, got "
                             f"{self.ds_min!r}, {self.ds!r}, {self.ds_max!r}")
        for name in ("tol", "max_turn", "fd_step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"`{name}` must be a finite number > 0, got {value!r}")
        if not all(s > 0 for s in self.max_parameter_step):
            raise ValueError(f"`max_parameter_step` must be positive, got {self.max_parameter_step!r}")


@dataclass
class CurvePoint:
    """A converged point ``x = (u, Omega, alpha[, t_g])`` with the orbit's monodromy ``M``, the
    unit tangent of the curve and the Jacobian ``DF`` there."""

    x: np.ndarray
    monodromy: np.ndarray
    tangent: np.ndarray
    jacobian: np.ndarray
    #: points since the Jacobian was last computed by forward differences (:meth:`_point`)
    jacobian_age: int = 0

    @property
    def omega(self) -> float:
        return float(self.x[self.m])

    @property
    def alpha(self) -> float:
        return float(self.x[self.m + 1])

    @property
    def m(self) -> int:
        return self.monodromy.shape[0]

    @property
    def state(self) -> np.ndarray:
        return self.x[: self.m]


@dataclass
class Curve:
    """A curve in arclength order; ``status`` ``"ok"`` or why a direction ended early."""

    kind: str
    n: int
    level: float = math.nan
    points: list = field(default_factory=list)
    status: str = CURVE_OK
    message: str = ""


class AugmentedSystem:
    """``F(x) = 0`` on ``x = (u, Omega, alpha, extra...)``: the orbit condition ``G = 0`` plus
    the bifurcation's conditions (:meth:`conditions`). Subclasses set ``kind``, ``n_extra``."""

    kind = ""
    n_extra = 0

    def __init__(self, family: TwoParameterFamily, m: int):
        self.family = family
        self.m = m

    def split(self, x):
        return x[: self.m], float(x[self.m]), float(x[self.m + 1]), x[self.m + 2:]

    def orbit(self, x):
        """``(P^n(u), M)`` at ``x``; ``None`` if the integration failed."""
        u, omega, alpha, _ = self.split(x)
        if not omega > 0:
            return None
        ev = stroboscopic_map(self.family.make_field(omega, alpha), u, self.family.n,
                              t0=self.family.t0, options=self.family.options)
        if ev.status != 0 or not np.all(np.isfinite(ev.monodromy)):
            return None
        return ev.image, ev.monodromy

    def conditions(self, x, monodromy) -> np.ndarray | None:
        raise NotImplementedError

    def residual(self, x):
        """``(F(x), M)``; ``None`` on a numerical failure."""
        orbit = self.orbit(x)
        if orbit is None:
            return None
        image, mono = orbit
        extra = self.conditions(x, mono)
        if extra is None:
            return None
        return np.concatenate([image - x[: self.m], extra]), mono

    def jacobian(self, x, fx, monodromy, fd_step: float, columns=None) -> np.ndarray | None:
        """``DF(x)`` by forward differences, with its exact ``(G, u)`` block ``M - I``; only the
        ``columns`` given (default all; the others are NaN)."""
        jac = np.full((fx.size, x.size), np.nan)
        for j in (range(x.size) if columns is None else columns):
            h = fd_step * max(1.0, abs(x[j]))
            xp = x.copy()
            xp[j] += h
            res = self.residual(xp)
            if res is None:
                return None
            jac[:, j] = (res[0] - fx) / h
        jac[: self.m, : self.m] = monodromy - np.eye(self.m)
        return jac

    def accept(self, point: CurvePoint) -> None:
        """Update what the conditions hold fixed during a step (the bordering vectors)."""

    def solve_at_fixed_alpha(self, x, *, tol: float, max_newton: int, fd_step: float,
                             max_omega_shift: float):
        """Newton's method on ``F = 0`` in every unknown but alpha (held at ``x``'s): the
        codimension-one point on the line of fixed alpha through which its curve passes.
        ``(x, last Omega step, M)`` once the max norm of ``F`` is below ``tol``; ``None`` if it
        is not within ``max_newton`` steps, or Omega moves by more than ``max_omega_shift``."""
        x = np.array(x, dtype=np.float64)
        omega0 = float(x[self.m])
        free = [j for j in range(x.size) if j != self.m + 1]
        step = 0.0  # (converged before any step: the start was the point)
        for _ in range(max_newton):
            res = self.residual(x)
            if res is None:
                return None
            fx, mono = res
            if np.max(np.abs(fx)) < tol:
                return x, abs(step), mono
            jac = self.jacobian(x, fx, mono, fd_step, columns=free)
            if jac is None:
                return None
            try:
                dx = np.linalg.solve(jac[:, free], -fx)
            except np.linalg.LinAlgError:
                return None
            x[free] += dx
            step = float(dx[self.m])
            if not (abs(x[self.m] - omega0) <= max_omega_shift and np.all(np.isfinite(x))):
                return None
        return None


class MultiplierCurve(AugmentedSystem):
    """Fold (``sign = +1``) or period doubling (``sign = -1``): ``G = 0`` and the bordered test
    function ``g(M - sign I) = 0`` (module docstring)."""

    def __init__(self, family: TwoParameterFamily, m: int, sign: float, monodromy):
        super().__init__(family, m)
        self.sign = float(sign)
        self.kind = FOLD_CURVE if sign > 0 else DOUBLING_CURVE
        self.b = self.c = None
        self._border(monodromy)

    def _border(self, monodromy):
        a = monodromy - self.sign * np.eye(self.m)
        left, _, right = np.linalg.svd(a)
        b, c = left[:, -1].copy(), right[-1].copy()
        # oriented like the previous vectors: a flipped sign would flip g, and with it the g
        # row of the Jacobian the next step's chord corrector uses
        if getattr(self, "b", None) is not None:
            b = b if float(b @ self.b) >= 0 else -b
            c = c if float(c @ self.c) >= 0 else -c
        self.b, self.c = b, c

    def test(self, monodromy) -> float | None:
        """The bordered test function ``g`` of ``M - sign I``; ``None`` if singular."""
        bordered = np.zeros((self.m + 1, self.m + 1))
        bordered[: self.m, : self.m] = monodromy - self.sign * np.eye(self.m)
        bordered[: self.m, self.m] = self.b
        bordered[self.m, : self.m] = self.c
        rhs = np.zeros(self.m + 1)
        rhs[-1] = 1.0
        try:
            return float(np.linalg.solve(bordered, rhs)[-1])
        except np.linalg.LinAlgError:
            return None

    def conditions(self, x, monodromy):
        g = self.test(monodromy)
        return None if g is None else np.array([g])

    def accept(self, point: CurvePoint) -> None:
        self._border(point.monodromy)


@dataclass
class LocatedMultiplierPoint:
    """A fold or doubling solved at fixed alpha (:func:`locate_multiplier_point`): the orbit's
    ``state`` on the section at ``omega``, its ``monodromy``, and the last Newton step in
    Omega."""

    omega: float
    state: np.ndarray
    monodromy: np.ndarray
    omega_step: float


def locate_multiplier_point(make_field: Callable[[float], VectorField], n: int, sign: float,
                            state, omega: float, monodromy, options: IntegratorOptions, *,
                            t0: float = 0.0, tol: float = 1e-10, max_newton: int = 12,
                            fd_step: float = 1e-6, max_omega_shift: float = 1e-4
                            ) -> LocatedMultiplierPoint | None:
    """The fold (``sign = +1``) or doubling (``-1``) of the period-``n`` orbit of
    ``make_field(Omega)`` near ``(state, omega)``: Newton's method on the orbit condition and
    the bordered test of ``M - sign I`` (:class:`MultiplierCurve`, bordered at ``monodromy``)
    in ``(u, Omega)``, the curves' system with alpha held. ``None`` if it does not converge."""
    u = np.asarray(state, dtype=np.float64)
    family = TwoParameterFamily(lambda w, _alpha: make_field(w), n, options, t0=t0)
    system = MultiplierCurve(family, u.size, sign, np.asarray(monodromy, dtype=np.float64))
    solved = system.solve_at_fixed_alpha(np.append(u, [omega, 0.0]), tol=tol,
                                         max_newton=max_newton, fd_step=fd_step,
                                         max_omega_shift=max_omega_shift)
    if solved is None:
        return None
    x, step, mono = solved
    return LocatedMultiplierPoint(omega=float(x[u.size]), state=x[: u.size].copy(),
                                  monodromy=mono, omega_step=step)


class GrazingCurve(AugmentedSystem):
    """A local extremum of ``D`` at ``t_g`` on the orbit touching ``D = level``: ``G = 0``,
    ``D(t_g) - level = 0``, ``D'(t_g) = 0``, with ``x = (u, Omega, alpha, t_g)``."""

    kind = GRAZING_CURVE
    n_extra = 1

    def __init__(self, family: TwoParameterFamily, m: int, level: float):
        super().__init__(family, m)
        self.level = float(level)

    def state_at(self, x) -> np.ndarray | None:
        u, omega, alpha, extra = self.split(x)
        t_g = float(extra[0])
        field_ = self.family.make_field(omega, alpha)
        span = t_g - self.family.t0
        if not (0.0 < span <= 2.0 * self.family.n * field_.period):
            return None
        traj = integrate_periods(field_, u, n_record=1, period=span, t0=self.family.t0,
                                 options=self.family.options)
        return traj.final_state if traj.status == 0 else None

    def conditions(self, x, monodromy):
        z = self.state_at(x)
        if z is None:
            return None
        return np.array([z[self.family.component] - self.level, z[self.family.rate]])

    def accept(self, point: CurvePoint) -> None:
        # keep t_g inside the first n periods: the orbit is periodic, its extremum recurs
        u, omega, alpha, extra = self.split(point.x)
        period = self.family.n * 2.0 * math.pi / omega
        t_g = float(extra[0])
        shifted = self.family.t0 + (t_g - self.family.t0) % period
        if shifted != t_g:
            point.x[self.m + 2] = shifted


def null_vector(jacobian, previous=None) -> np.ndarray:
    """Unit null vector of the ``k x (k + 1)`` ``jacobian``, oriented along ``previous``."""
    t = np.linalg.svd(jacobian)[2][-1]
    if previous is not None and float(t @ previous) < 0:
        t = -t
    return t


class CurveContinuation:
    """Pseudo-arclength continuation of the curve ``system.residual(x) = 0`` (module
    docstring). ``stop(point)`` may return a message that ends the curve at that point, or
    :data:`REJECT_POINT` to end it before the point."""

    def __init__(self, system: AugmentedSystem, settings: CurveSettings,
                 stop: Callable[[CurvePoint], str | None] | None = None):
        self.system = system
        self.settings = settings
        self.stop = stop

    def _point(self, x, fx, mono, previous_tangent, chord=None, age: int = 0):
        """The curve point at the converged ``x`` (``fx``, ``mono``: its residual and monodromy,
        from the corrector's last iteration). Its Jacobian is the chord's with the exact block
        ``M - I`` of this point when the corrector converged quickly and the chord's is at most
        :data:`MAX_JACOBIAN_AGE` points old (the parameter columns and the test function's row
        change slowly along the curve, and only steer the predictor and the corrector, never the
        converged point), else forward differences afresh."""
        if chord is not None and age < MAX_JACOBIAN_AGE:
            jac = chord.copy()
            jac[: self.system.m, : self.system.m] = mono - np.eye(self.system.m)
        else:
            jac = self.system.jacobian(x, fx, mono, self.settings.fd_step)
            age = 0
        if jac is None or not np.all(np.isfinite(jac)):
            return None
        point = CurvePoint(x.copy(), mono, null_vector(jac, previous_tangent), jac)
        point.jacobian_age = age
        return point

    def correct(self, x_pred, direction, jacobian, previous_tangent=None,
                age: int = MAX_JACOBIAN_AGE):
        """Chord Newton on ``F = 0``, ``direction . (x - x_pred) = 0`` with ``jacobian``, and
        once more with the Jacobian at ``x_pred`` if that fails (the chord's Jacobian may be a
        long step away); ``(point, iterations)`` or ``(None, iterations)``."""
        point, iterations = self._chord(x_pred, direction, jacobian, previous_tangent, age)
        if point is not None:
            return point, iterations
        lin = self._linearise(np.asarray(x_pred, dtype=np.float64))
        if lin is None or not np.all(np.isfinite(lin[1])):
            return None, iterations
        point, more = self._chord(x_pred, direction, lin[1], previous_tangent, 0)
        return point, iterations + more

    def _chord(self, x_pred, direction, jacobian, previous_tangent, age=MAX_JACOBIAN_AGE):
        """Newton's method with ``jacobian`` updated by Broyden's rank-one rule after each
        iteration (its ``(G, u)`` block set to the exact ``M - I`` of the iterate): superlinear
        where the plain chord method converges only linearly with a Jacobian a step away
        (Dennis & Schnabel, *Numerical Methods for Unconstrained Optimization* 1983, ch. 8)."""
        s = self.settings
        m = self.system.m
        x = np.array(x_pred, dtype=np.float64)
        jac = np.array(jacobian, dtype=np.float64)
        previous = None
        for iteration in range(1, s.max_corrector + 1):
            res = self.system.residual(x)
            if res is None:
                return None, iteration
            fx, mono = res
            if previous is not None:
                step, f_before = previous
                jac += np.outer(fx - f_before - jac @ step, step) / float(step @ step)
            jac[:m, :m] = mono - np.eye(m)
            try:
                dx = -np.linalg.solve(np.vstack([jac, direction]),
                                      np.append(fx, direction @ (x - x_pred)))
            except np.linalg.LinAlgError:
                return None, iteration
            if not np.all(np.isfinite(dx)):
                return None, iteration
            x = x + dx
            previous = (dx, fx)
            scale = 1.0 + np.max(np.abs(x))
            if np.max(np.abs(fx)) <= s.tol * scale and np.max(np.abs(dx)) <= s.tol * scale:
                quick = iteration <= 4
                point = self._point(x, fx, mono, previous_tangent if previous_tangent is not None
                                    else direction, jac if quick else None, age + 1)
                return point, iteration
        return None, s.max_corrector

    def start(self, x0, fixed: int) -> CurvePoint | None:
        """A first curve point from the guess ``x0``, corrected with component ``fixed`` of
        ``x`` held (the parameter of the one-parameter analysis that located it)."""
        x = np.array(x0, dtype=np.float64)
        direction = np.zeros(x.size)
        direction[fixed] = 1.0
        lin = self._linearise(x)
        for _ in range(3):  # Newton with a fresh Jacobian: the guess may be a bracket away
            if lin is None:
                return None
            fx, jac = lin
            if not (np.all(np.isfinite(fx)) and np.all(np.isfinite(jac))):
                return None
            point, _ = self.correct(x, direction, jac)
            if point is not None:
                self.system.accept(point)
                return point
            x = x + np.linalg.lstsq(np.vstack([jac, direction]), -np.append(fx, 0.0),
                                    rcond=None)[0]
            lin = self._linearise(x)
        return None

    def _linearise(self, x):
        """``(F(x), DF(x))``, or ``None`` on a numerical failure."""
        res = self.system.residual(x)
        if res is None:
            return None
        jac = self.system.jacobian(x, res[0], res[1], self.settings.fd_step)
        return None if jac is None else (res[0], jac)

    def _step_cap(self, tangent) -> float:
        m = self.system.m
        caps = [c / abs(tangent[m + i]) for i, c in enumerate(self.settings.max_parameter_step)
                if abs(tangent[m + i]) > 0]
        return min(caps) if caps else math.inf

    def run(self, first: CurvePoint, sense: float = 1.0) -> tuple[list, str, str]:
        """Follow the curve from ``first`` along ``sense * tangent``: ``(points, status,
        message)``, the points after ``first``."""
        s = self.settings
        w0, w1, a0, a1 = s.box
        point = CurvePoint(first.x.copy(), first.monodromy, sense * first.tangent, first.jacobian,
                           first.jacobian_age)
        self.system.accept(point)
        points = []
        ds = s.ds
        short = 0
        while len(points) < s.max_points:
            step = min(ds, self._step_cap(point.tangent))
            new, iterations = self.correct(point.x + step * point.tangent, point.tangent,
                                           point.jacobian, point.tangent, point.jacobian_age)
            if new is not None and float(new.tangent @ point.tangent) < math.cos(s.max_turn):
                new = None
            if new is None:
                ds = 0.5 * step
                if ds < s.ds_min:
                    return points, "corrector_failed", (
                        f"corrector failed with ds < {s.ds_min:g} at Omega = {point.omega:.9g}, "
                        f"alpha = {point.alpha:.9g}")
                continue
            reason = self.stop(new) if self.stop else None
            if reason == REJECT_POINT:
                return points, "stopped", f"ended before Omega = {new.omega:.9g}, alpha = {new.alpha:.9g}"
            self.system.accept(new)
            points.append(new)
            point = new
            # the chord corrector converges linearly: four iterations are a quick convergence
            if iterations <= 4:
                ds = min(s.ds_max, 1.5 * step)
            elif iterations >= 7:
                ds = max(s.ds_min, 0.5 * step)
            short = short + 1 if step < 10.0 * s.ds_min else 0
            if short >= STALL_STEPS:
                return points, "stalled", (f"stalled: {short} steps shorter than "
                                           f"{10 * s.ds_min:g} up to Omega = {new.omega:.9g}, "
                                           f"alpha = {new.alpha:.9g}")
            if not (w0 <= new.omega <= w1 and a0 <= new.alpha <= a1):
                return points, CURVE_OK, (f"left the box at Omega = {new.omega:.9g}, "
                                          f"alpha = {new.alpha:.9g}")
            if reason:
                return points, "stopped", reason
            if _closed(first, points):
                return points, CURVE_OK, "closed on itself"
        return points, "max_points", f"{s.max_points} points reached"

    def trace(self, first: CurvePoint, kind: str, n: int, level: float = math.nan) -> Curve:
        """The curve through ``first``, both directions, in one arclength order."""
        back, status_b, message_b = self.run(first, -1.0)
        if status_b == CURVE_OK and message_b == "closed on itself":
            fwd, status_f, message_f = [], CURVE_OK, ""
        else:
            fwd, status_f, message_f = self.run(first, 1.0)
        for p in back:
            p.tangent = -p.tangent
        curve = Curve(kind, n, level, back[::-1] + [first] + fwd)
        bad = [st for st in (status_b, status_f) if st != CURVE_OK]
        curve.status = bad[0] if bad else CURVE_OK
        curve.message = "; ".join(m for m in (message_b, message_f) if m)
        return curve


def _closed(first: CurvePoint, points: list) -> bool:
    if len(points) < 20:
        return False
    last = points[-1]
    gap = np.max(np.abs(last.x - first.x))
    step = np.max(np.abs(last.x - points[-2].x))
    return bool(gap < step and float(last.tangent @ first.tangent) > 0.9)


# -- codimension-two points -----------------------------------------------------------------
@dataclass
class CodimTwoPoint:
    """A located codimension-two point on curve ``curve`` between its points ``index`` and
    ``index + 1``; ``kind`` its name; ``located``: the bracket reached the tolerance."""

    kind: str
    omega: float
    alpha: float
    state: np.ndarray
    index: int
    curve: int = -1
    located: bool = True
    bracket: float = math.nan


def bisect(continuation: CurveContinuation, a: CurvePoint, b: CurvePoint, key,
           tol: float = 1e-8, max_bisections: int = 50):
    """``(lo, hi, located)``: corrected curve points on either side of a change of
    ``key(point)`` between ``a`` and ``b``, bisected in arclength along ``a``'s tangent (the
    two-parameter form of :class:`replicate.analysis.orbits.bifurcations.Locator`: the bracket is
    measured in both parameters)."""
    t = a.tangent
    s_lo, s_hi = 0.0, float(t @ (b.x - a.x))
    lo, hi = a, b
    key_lo = key(a)
    for _ in range(max_bisections):
        span = max(abs(hi.omega - lo.omega), abs(hi.alpha - lo.alpha))
        if span < tol:
            return lo, hi, True
        s_mid = 0.5 * (s_lo + s_hi)
        mid, _ = continuation.correct(a.x + s_mid * t, t, a.jacobian, t, age=0)
        if mid is None:
            return lo, hi, False
        if key(mid) == key_lo:
            lo, s_lo = mid, s_mid
        else:
            hi, s_hi = mid, s_mid
    return lo, hi, max(abs(hi.omega - lo.omega), abs(hi.alpha - lo.alpha)) < tol


def parameter_direction(point: CurvePoint) -> np.ndarray:
    """The curve's unit direction in the ``(Omega, alpha)`` plane at ``point``."""
    d = point.tangent[point.m: point.m + 2]
    norm = float(np.linalg.norm(d))
    return d / norm if norm > 0 else d


def locate_changes(continuation: CurveContinuation, curve: Curve, tests: dict,
                   tol: float = 1e-8) -> list[CodimTwoPoint]:
    """Every change of each test ``tests[name](point)`` (a hashable value) between consecutive
    points of ``curve``, located by :func:`bisect` and named ``name``. A test returning ``None``
    decides nothing (that pair is skipped)."""
    found = []
    pts = curve.points
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        for name, key in tests.items():
            ka, kb = key(a), key(b)
            if ka is None or kb is None or ka == kb:
                continue
            found.append(_between(name, i, *bisect(continuation, a, b, key, tol)))
    return found


def _between(name: str, index: int, lo: CurvePoint, hi: CurvePoint, ok: bool) -> CodimTwoPoint:
    """The codimension-two point ``name`` in the middle of a bisection's bracket ``lo``-``hi``."""
    return CodimTwoPoint(name, 0.5 * (lo.omega + hi.omega), 0.5 * (lo.alpha + hi.alpha),
                         0.5 * (lo.state + hi.state), index, located=ok,
                         bracket=max(abs(hi.omega - lo.omega), abs(hi.alpha - lo.alpha)))


def cusps(continuation: CurveContinuation, curve: Curve, tol: float = 1e-8) -> list[CodimTwoPoint]:
    """Cusps of a fold curve: the parameter-plane direction reverses between consecutive points
    (module docstring), located on the sign of its component along the earlier direction."""
    found = []
    pts = curve.points
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        da = parameter_direction(a)
        if float(da @ parameter_direction(b)) >= 0:
            continue
        found.append(_between("cusp", i, *bisect(
            continuation, a, b, lambda p, da=da: bool(float(parameter_direction(p) @ da) > 0),
            tol)))
    return found


def crossings_of(continuation: CurveContinuation, curve: Curve, alpha: float) -> list[CurvePoint]:
    """The curve's points at ``alpha`` exactly (one per crossing of the line ``alpha``),
    corrected with ``alpha`` held."""
    out = []
    pts = curve.points
    m = continuation.system.m
    direction = np.zeros(pts[0].x.size) if pts else None
    if direction is not None:
        direction[m + 1] = 1.0
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        da, db = a.alpha - alpha, b.alpha - alpha
        if da == 0.0:
            out.append(a)
            continue
        if da * db >= 0:
            continue
        w = da / (da - db)
        guess = (1 - w) * a.x + w * b.x
        guess[m + 1] = alpha
        point, _ = continuation.correct(guess, direction, a.jacobian, a.tangent, age=0)
        if point is not None:
            out.append(point)
    if pts and pts[-1].alpha == alpha:
        out.append(pts[-1])
    return out
