"""Period-n orbits by single shooting: Newton's method on the n-fold stroboscopic map.

A period-n orbit of ``x' = f(t, x)`` with forcing period ``T`` is a fixed point of
``P^n``, ``P^n(u) = phi(t0 + n T; t0, u)`` (the flow over ``n T`` from the section ``t = t0``).
Newton's method solves ``G(u) = P^n(u) - u = 0`` with ``DG = M - I``, where the monodromy matrix
``M = dP^n/du`` is the tangent matrix of the variational equations ``Phi' = J Phi``,
``Phi(t0) = I``, integrated with the orbit (:func:`replicate.analysis.lyapunov.tangent_map`; for a
piecewise-smooth but continuous field such as System A the saltation matrices are the identity,
so ``Phi`` passes the kinks unchanged and the integrator's event location keeps every step on one
smooth side). Reference: Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed. 2010,
sections 7.1-7.3; Parker & Chua, *Practical Numerical Algorithms for Chaotic Systems* 1989, ch. 5.

Numerical failure (no convergence, an integration status, a singular ``M - I``) is a status with
a message in the result, never an exception.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from replicate.analysis.lyapunov import tangent_map
from replicate.ode import IntegratorOptions, VectorField, integrate_periods

ORBIT_CONVERGED = 0
ORBIT_NOT_CONVERGED = 1
ORBIT_INTEGRATION_FAILED = 2
ORBIT_SINGULAR = 3
ORBIT_MESSAGES = {
    ORBIT_CONVERGED: "converged",
    ORBIT_NOT_CONVERGED: "Newton's method did not converge",
    ORBIT_INTEGRATION_FAILED: "integration failed",
    ORBIT_SINGULAR: "M - I is singular (a multiplier at +1)",
}


@dataclass(frozen=True)
class ShootingSettings:
    """``tol``: convergence when ``|P^n(u) - u| <= tol (1 + |u|)`` and the last Newton step is
    below ``tol (1 + |u|)`` too (max norms); ``options`` of the integrator (its tolerances bound
    the residual ``tol`` can reach); ``max_iterations`` Newton steps.

    ``tol`` and ``options`` have no default: in the workflow they are the continuation settings
    ``tol``, ``rtol``, ``atol`` (``OrbitStudySettings.shooting``, defaults in the config schema).
    ``max_iterations`` and ``max_step`` are constants of the method, no workflow setting.
    """

    tol: float
    options: IntegratorOptions
    max_iterations: int = 12
    #: a Newton step longer than this times ``1 + |u|`` has left the basin of the method
    max_step: float = 10.0

    def __post_init__(self):
        if not (math.isfinite(self.tol) and 0.0 < self.tol < 1.0):
            raise ValueError(f"`tol` must be in (0, 1), got {self.tol!r}")
        if isinstance(self.max_iterations, bool) or not isinstance(self.max_iterations, int) \
                or self.max_iterations < 1:
            raise ValueError(f"`max_iterations` must be an integer >= 1, got {self.max_iterations!r}")


@dataclass(frozen=True)
class MapEvaluation:
    """``P^n(u)`` and, when asked for, ``M = dP^n/du``; ``status`` 0 = the integration succeeded."""

    image: np.ndarray
    monodromy: np.ndarray | None
    status: int
    message: str


def check_period(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"`n` (the period in forcing periods) must be an integer >= 1, got {n!r}")
    return int(n)


def stroboscopic_map(field: VectorField, u, n: int, *, t0: float = 0.0,
                     options: IntegratorOptions | None = None,
                     monodromy: bool = True) -> MapEvaluation:
    """``P^n(u)`` of ``field`` over ``n`` forcing periods from ``t0``, with its Jacobian ``M``
    if ``monodromy``. Never raises on numerical failure."""
    n = check_period(n)
    if field.period is None:
        raise ValueError(f"`field` {field.name!r} must have a forcing period")
    u = np.asarray(u, dtype=np.float64)
    if monodromy:
        tm = tangent_map(field, u, duration=n * field.period, t0=t0, options=options)
        return MapEvaluation(tm.final_state.copy(), tm.matrix.copy(), tm.status, tm.message)
    traj = integrate_periods(field, u, n_record=n, t0=t0, options=options)
    return MapEvaluation(traj.final_state.copy(), None, traj.status, traj.message)


@dataclass(frozen=True)
class OmegaMapEvaluation:
    """``P^n(u)``, ``M = dP^n/du`` and ``dP^n/dOmega`` at one Omega; ``status`` 0 = success."""

    image: np.ndarray
    monodromy: np.ndarray
    omega_derivative: np.ndarray
    status: int
    message: str


def stroboscopic_map_omega(field_omega: VectorField, u, omega: float, n: int, *,
                           t0: float = 0.0,
                           options: IntegratorOptions | None = None) -> OmegaMapEvaluation:
    """``P^n(u)``, its Jacobian ``M`` and its derivative in the forcing frequency, from one
    integration of the variational equations of ``field_omega``: a field whose last state is
    ``Omega`` itself with rate 0 (e.g. :func:`replicate.physics.model.mesh_omega_field`) and whose
    period is the forcing period ``T = 2 pi / Omega``. The tangent matrix from the identity has
    ``M`` in its state block and ``d phi(t; u, Omega)/dOmega`` at the fixed end time in its last
    column; the end time ``t0 + n T`` moves with Omega too (``d(n T)/dOmega = -n T / Omega``),
    which adds the field at the end point:
    ``dP^n/dOmega = dphi/dOmega - (n T / Omega) f(t0 + n T, P^n(u))``.
    One integration instead of the three of a central difference. Never raises on numerical
    failure (``status``)."""
    n = check_period(n)
    u = np.asarray(u, dtype=np.float64)
    m = u.size
    if field_omega.n_state != m + 1:
        raise ValueError(f"`field_omega` must have the {m} states of `u` and Omega, got "
                         f"n_state = {field_omega.n_state}")
    if field_omega.period is None:
        raise ValueError(f"`field_omega` {field_omega.name!r} must have a forcing period")
    duration = n * field_omega.period
    tm = tangent_map(field_omega, np.append(u, float(omega)), duration=duration, t0=t0,
                     options=options)
    end = tm.final_state.copy()
    rate = np.zeros(m + 1)
    if tm.status == 0:
        field_omega.rhs(t0 + duration, end, field_omega.params, rate)
    column = tm.matrix[:m, m] - (duration / float(omega)) * rate[:m]
    return OmegaMapEvaluation(end[:m], tm.matrix[:m, :m].copy(), column, tm.status,
                              tm.message)


@dataclass(frozen=True)
class PeriodicOrbit:
    """A fixed point ``state`` of ``P^n`` (the orbit's point on the section ``t = t0``), its
    monodromy matrix, ``residual = max|P^n(u) - u|``, Newton iterations, status and message."""

    state: np.ndarray
    n: int
    monodromy: np.ndarray
    residual: float
    iterations: int
    status: int
    message: str

    @property
    def ok(self) -> bool:
        return self.status == ORBIT_CONVERGED


def _norm(v) -> float:
    return float(np.max(np.abs(v)))


def find_periodic_orbit(field: VectorField, u0, n: int, *, settings: ShootingSettings,
                        t0: float = 0.0) -> PeriodicOrbit:
    """Newton's method for ``P^n(u) = u`` from the guess ``u0``.

    Each iteration integrates the state and the variational equations once over ``n T``
    and solves ``(M - I) du = -(P^n(u) - u)``. The monodromy returned is evaluated at the
    converged state (one more integration), so its multipliers belong to the orbit.
    """
    n = check_period(n)
    u = np.array(u0, dtype=np.float64)
    eye = np.eye(u.size)
    nan_matrix = np.full((u.size, u.size), np.nan)
    for iteration in range(1, settings.max_iterations + 1):
        ev = stroboscopic_map(field, u, n, t0=t0, options=settings.options)
        if ev.status != 0:
            return PeriodicOrbit(u, n, nan_matrix, math.nan, iteration,
                                 ORBIT_INTEGRATION_FAILED, f"integration failed: {ev.message}")
        residual = ev.image - u
        scale = 1.0 + _norm(u)
        try:
            step = np.linalg.solve(ev.monodromy - eye, -residual)
        except np.linalg.LinAlgError:
            return PeriodicOrbit(u, n, ev.monodromy, _norm(residual), iteration, ORBIT_SINGULAR,
                                 ORBIT_MESSAGES[ORBIT_SINGULAR])
        if _norm(residual) <= settings.tol * scale and _norm(step) <= settings.tol * scale:
            return PeriodicOrbit(u, n, ev.monodromy, _norm(residual), iteration, ORBIT_CONVERGED,
                                 ORBIT_MESSAGES[ORBIT_CONVERGED])
        if not np.all(np.isfinite(step)) or _norm(step) > settings.max_step * scale:
            break
        u = u + step
    ev = stroboscopic_map(field, u, n, t0=t0, options=settings.options)
    residual = _norm(ev.image - u) if ev.status == 0 else math.nan
    if ev.status == 0 and residual <= settings.tol * (1.0 + _norm(u)):
        return PeriodicOrbit(u, n, ev.monodromy, residual, settings.max_iterations,
                             ORBIT_CONVERGED, ORBIT_MESSAGES[ORBIT_CONVERGED])
    return PeriodicOrbit(u, n, ev.monodromy if ev.status == 0 else nan_matrix, residual,
                         settings.max_iterations, ORBIT_NOT_CONVERGED,
                         f"{ORBIT_MESSAGES[ORBIT_NOT_CONVERGED]} in {settings.max_iterations} "
                         f"iterations (residual {residual:.3g})")


def minimal_period(field: VectorField, orbit: PeriodicOrbit, *, t0: float = 0.0,
                   rtol: float = 1e-6, options: IntegratorOptions | None = None) -> int:
    """The smallest divisor ``m`` of ``orbit.n`` with ``P^m(u) = u`` to ``rtol`` (a period-2
    orbit found as a fixed point of ``P^4`` has minimal period 2)."""
    n = orbit.n
    u = orbit.state
    scale = rtol * (1.0 + _norm(u))
    for m in range(1, n):
        if n % m:
            continue
        ev = stroboscopic_map(field, u, m, t0=t0, options=options, monodromy=False)
        if ev.status == 0 and _norm(ev.image - u) <= scale:
            return m
    return n
