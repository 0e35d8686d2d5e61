"""A grazing of a periodic orbit located on the tangency condition, at fixed parameters.

A grazing is where a local extremum of ``D`` on the orbit touches a level ``D = L`` (a contact
boundary, ``L = +b`` or ``-b``). Counting the orbit's crossings of ``L`` brackets it, but only
where the count changes, and an integrator that detects crossings by a sign change between the
ends of a step misses a pair of crossings inside one step: the count changes late, when the
extremum has gone past ``L`` by about ``D'' h^2 / 8`` (``h`` the step), 1e-7 to 1e-3 in ``D``
on the gear's fields. So the bracket that the count gives is refined on the condition itself:
Newton's method on the square system in ``(u, Omega, t_g)``

    P^n(u) - u = 0,   D(t_g) - L = 0,   D'(t_g) = 0

(the orbit condition plus the tangency condition; di Bernardo, Budd, Champneys & Kowalczyk,
*Piecewise-smooth Dynamical Systems*, Springer 2008, ch. 7.3) with the second parameter of the
two-parameter curves held fixed: the same residual as
:class:`replicate.analysis.orbits.two_parameter.GrazingCurve`, whose curves then pass through the
located point. On System A the flow is once differentiable at a grazing (the field is continuous,
its Jacobian jumps), so Newton's method converges there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from replicate.analysis.orbits.two_parameter import GrazingCurve, TwoParameterFamily
from replicate.ode import IntegratorOptions, VectorField, integrate_periods

#: samples per forcing period from which an orbit's extrema are picked (a parabola through the
#: three samples around each gives its value to about 1e-10 in ``D`` on the gear's orbits)
EXTREMUM_SAMPLES = 2048


def cyclic_offset(dt, span: float):
    """``dt`` wrapped into ``[-span / 2, span / 2)``: a time difference on a periodic orbit."""
    return (dt + 0.5 * span) % span - 0.5 * span


@dataclass(frozen=True)
class OrbitExtrema:
    """Every local extremum of ``D`` on ``n`` periods of a periodic orbit, in time order:
    ``times`` (absolute, in ``[t0, t0 + span]``), ``values``, ``span = n T``. On a smooth ``D``
    maxima and minima alternate, so an extremum is a maximum where it lies above the one
    before it (cyclically: the orbit is periodic)."""

    times: np.ndarray
    values: np.ndarray
    span: float

    @property
    def is_maximum(self) -> np.ndarray:
        return self.values > np.roll(self.values, 1)

    def crossings(self, level: float) -> int:
        """The orbit's crossings of ``D = level`` over its span: ``D`` is monotone between two
        consecutive extrema, so it crosses the level once between each pair on opposite sides
        of it (exact, where an event count misses a pair of crossings inside one step)."""
        above = self.values > level
        return int(np.sum(above != np.roll(above, -1)))

    def matched(self, other: "OrbitExtrema") -> np.ndarray | None:
        """For each extremum of this orbit, the index of the same extremum on ``other`` (a
        nearby orbit of the branch): the cyclic shift that pairs maxima with maxima and moves
        the times least; ``None`` where the orbits have different numbers of extrema (a pair
        was born or died between them)."""
        m = self.values.size
        if other.values.size != m or m < 2:
            return None
        best, best_cost = None, math.inf
        for shift in range(m):
            index = (np.arange(m) + shift) % m
            if np.any(other.is_maximum[index] != self.is_maximum):
                continue
            cost = float(np.sum(np.abs(cyclic_offset(other.times[index] - self.times,
                                                     self.span))))
            if cost < best_cost:
                best, best_cost = index, cost
        return best

    def nearest(self, t: float, maximum: bool) -> int | None:
        """The index of the extremum of the kind ``maximum`` nearest the time ``t`` (cyclic)."""
        same = np.nonzero(self.is_maximum == maximum)[0]
        if not same.size:
            return None
        return int(same[np.argmin(np.abs(cyclic_offset(self.times[same] - t, self.span)))])


def orbit_extrema(field_: VectorField, state, n: int, options: IntegratorOptions,
                  t0: float = 0.0):
    """``(traj, extrema, maxima)``: the trajectory of ``n`` periods from ``state`` with every
    local extremum of ``D`` located on the dense output (and its event log), those extrema
    (``None`` if the integration failed, the buffer was too short or they do not alternate)
    and the values of the maxima among them."""
    limit = 128 * n + 128  # maxima and minima (the maxima alone: 64 n + 64, the default)
    traj = integrate_periods(field_, np.asarray(state, dtype=np.float64), n_record=n, t0=t0,
                             extremum_component=0, max_extrema=limit, log_minima=True,
                             max_events=limit, options=options)
    times, values = traj.maxima_times, traj.maxima_values
    # a maximum lies above both neighbours (whether or not the extrema alternate)
    maxima = values[(values > np.roll(values, 1)) & (values > np.roll(values, -1))]
    if traj.status != 0 or traj.n_maxima > limit or values.size < 2 or values.size % 2:
        return traj, None, maxima
    extrema = OrbitExtrema(times=times, values=values, span=n * field_.period)
    if np.any(extrema.is_maximum == np.roll(extrema.is_maximum, 1)):
        return traj, None, maxima
    return traj, extrema, maxima


def crossing_counts(traj, extrema: OrbitExtrema | None, b: float) -> tuple[int, int]:
    """Crossings of ``D = +b`` and ``D = -b`` over the orbit's span: from its extrema
    (:meth:`OrbitExtrema.crossings`), else (no extrema) from the event log of ``traj``."""
    if extrema is not None:
        return extrema.crossings(b), extrema.crossings(-b)
    codes = traj.event_codes
    return int(np.sum(np.abs(codes) == 1)), int(np.sum(np.abs(codes) == 2))


def flank_level(flank: str, b: float) -> float:
    """The level of a grazing's ``flank``: ``+b`` or ``-b`` of the backlash ``b``."""
    if flank not in ("+b", "-b"):
        raise ValueError(f"a grazing's `flank` must be '+b' or '-b', got {flank!r}")
    return b if flank == "+b" else -b


@dataclass(frozen=True)
class Extremum:
    """A local extremum of component ``D`` on an orbit: its time ``t`` (from the section), its
    value, and ``+1`` for a maximum, ``-1`` for a minimum."""

    t: float
    value: float
    sign: int


def nearest_extremum(field_: VectorField, state, n: int, level: float,
                     options: IntegratorOptions, t0: float = 0.0,
                     component: int = 0) -> Extremum | None:
    """The local extremum of ``D`` (``component``) nearest ``level`` on ``n`` periods from
    ``state``, from :data:`EXTREMUM_SAMPLES` samples per period (``None`` if the integration
    fails or ``D`` has no interior extremum)."""
    traj = integrate_periods(field_, np.asarray(state, dtype=np.float64), n_record=n,
                             samples_per_period=EXTREMUM_SAMPLES, t0=t0, options=options)
    if traj.status != 0:
        return None
    # d[k] at t0 + (k - 1) dt (k = 0 .. n S + 1; the samples are at t0 + j dt, j = 1 .. n S):
    # the orbit is periodic, so d[0], the sample before t0, is the one before its end, and an
    # extremum at the section is found too
    d = np.concatenate([[float(traj.samples[-2, component]), float(state[component])],
                        traj.samples[:, component]])
    inner = np.nonzero((d[1:-1] - d[:-2]) * (d[2:] - d[1:-1]) <= 0)[0] + 1
    if not inner.size:
        return None
    y0, y1, y2 = d[inner - 1], d[inner], d[inner + 1]
    curvature = y0 - 2.0 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(curvature != 0, 0.5 * (y0 - y2) / curvature, 0.0)
    peak = y1 - 0.25 * (y0 - y2) * shift
    best = int(np.argmin(np.abs(peak - level)))
    dt = field_.period / EXTREMUM_SAMPLES
    t = (inner[best] - 1 + shift[best]) * dt
    if t <= 0.0:
        t += n * field_.period
    return Extremum(t=float(t), value=float(peak[best]), sign=-1 if curvature[best] > 0 else 1)


@dataclass
class LocatedGrazing:
    """The solution of the tangency system: the orbit's ``state`` on the section at ``omega``,
    the time ``t_grazing`` of the touching extremum, and the last Newton step in Omega (the
    ``bracket`` of the bifurcation table's grazing rows located this way: with quadratic
    convergence the error after it is far smaller)."""

    omega: float
    state: np.ndarray
    t_grazing: float
    omega_step: float


def locate_grazing(make_field: Callable[[float], VectorField], n: int, level: float,
                   state, omega: float, options: IntegratorOptions, *, t0: float = 0.0,
                   tol: float = 1e-11, max_newton: int = 12, fd_step: float = 1e-6,
                   max_omega_shift: float = 0.05, t_start: float | None = None
                   ) -> LocatedGrazing | None:
    """The grazing of ``D = level`` by the period-``n`` orbit of ``make_field(Omega)`` through
    ``(state, omega)`` near it (a point of the bracket that the crossing count gave): Newton's
    method on ``(u, Omega, t_g)`` (module docstring), started from the extremum nearest
    ``level`` (:func:`nearest_extremum`), or from the extremum at the (absolute) time
    ``t_start``: where two extrema near the level may graze it, the one that does. ``None`` if
    it does not converge to ``tol`` (max norm of the residual) within ``max_newton`` steps or
    moves Omega by more than ``max_omega_shift``."""
    if not (math.isfinite(level) and omega > 0):
        raise ValueError(f"`level` must be finite and `omega` > 0, got {level!r}, {omega!r}")
    u = np.asarray(state, dtype=np.float64)
    if t_start is None:
        extremum = nearest_extremum(make_field(omega), u, n, level, options, t0=t0)
        if extremum is None:
            return None
        t_start = t0 + extremum.t
    family = TwoParameterFamily(lambda w, _alpha: make_field(w), n, options, t0=t0)
    system = GrazingCurve(family, u.size, level)
    m = u.size
    solved = system.solve_at_fixed_alpha(np.concatenate([u, [omega, 0.0, t_start]]), tol=tol,
                                         max_newton=max_newton, fd_step=fd_step,
                                         max_omega_shift=max_omega_shift)
    if solved is None:
        return None
    x, step, _ = solved
    return LocatedGrazing(omega=float(x[m]), state=x[:m].copy(), t_grazing=float(x[m + 2]),
                          omega_step=step)
