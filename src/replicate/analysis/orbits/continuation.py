"""Pseudo-arclength continuation of period-n orbits in the forcing frequency Omega.

The unknowns are ``x = (u, Omega)``: ``u`` the orbit's point on the section ``t = t0`` and the
frequency, which also sets the period ``T = 2 pi / Omega`` of the map. The branch is the curve
``G(u, Omega) = P^n(u; Omega) - u = 0``, followed by arclength ``s`` so that it turns around
folds (Keller 1977; Allgower & Georg, *Introduction to Numerical Continuation Methods* 1990,
ch. 2; Seydel 2010, section 4.5). One step:

1. **predictor**: ``x_p = x + ds t`` along the unit tangent ``t``, the null vector of
   ``DG = [M - I, dG/dOmega]`` oriented like the previous tangent;
2. **corrector**: Newton's method on ``G(x) = 0``, ``t . (x - x_p) = 0`` with the bordered
   Jacobian ``[[M - I, dG/dOmega], [t^T]]`` (``M`` from the variational equations;
   ``dG/dOmega`` from them too where the field can carry Omega as a state of rate 0, its last
   column, one integration per iterate (:func:`.shooting.stroboscopic_map_omega`), else by a
   central difference, two more maps);
3. **step control**: a failed corrector, or a new tangent turned by more than ``max_turn``,
   halves ``ds`` and retries; a quick convergence grows it; ``|Delta Omega|`` per step is
   capped so the branch is resolved on the scale of the sweeps' grid.
The stability and the events of each point are left to :mod:`.floquet` and
:mod:`.bifurcations`, which call :meth:`Continuation.correct` to locate them.

Why hand-written: pacopy (the suggested candidate) is archived and solves ``f(u, lambda) = 0``
for problems that bring their own Jacobian solver and inner product, with no hook for a failed
integration (a status on the point), for ending a branch on a state bound or outside the fit
domain, or for locating events of a piecewise-smooth field (grazing, border collisions); these
are most of the code here, and the predictor-corrector itself is about forty lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from replicate.analysis.orbits.shooting import (check_period, stroboscopic_map,
                                                stroboscopic_map_omega)
from replicate.ode import IntegratorOptions, VectorField

BRANCH_OK = "ok"
#: what a ``stop`` callback returns to refuse a converged point (the corrector jumped onto
#: another solution curve): the step is halved and retried, like a failed corrector
REJECT_STEP = object()


class EndBefore(str):
    """A ``stop`` message that ends the branch *without* the point it was given (the point lies
    past the end: e.g. on the other side of a doubling's vertex)."""


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control and stopping rules of a branch.

    ``ds``: first arclength step in ``(u, Omega)`` space; ``ds_min``/``ds_max``: its bounds;
    ``max_omega_step``: cap on ``|Delta Omega|`` per step; ``omega_min``/``omega_max``: the
    branch ends when it leaves this interval; ``max_points`` per branch; ``stall_steps``: the
    branch ends (``stalled``) after this many consecutive steps shorter than ``10 ds_min`` (the
    corrector converges only for steps near ``ds_min``: on an orbit whose multiplier of 1e4 and
    more amplifies the integration error of ``P^n`` to the corrector's tolerance, a step that
    grows after each success and halves after each failure otherwise crawls on at
    ``ds_min``-sized steps until ``max_points``); ``tol``: corrector
    convergence (max norm, relative to ``1 + |x|``); ``max_corrector`` Newton steps;
    ``max_turn``: largest angle (rad) between consecutive tangents; ``fd_step``: relative step of
    the central difference in Omega (where no ``omega_field`` is given); ``options`` of the
    integrator.
    """

    omega_min: float
    omega_max: float
    # no defaults for these: in the workflow they are continuation settings (the config schema
    # gives their defaults, OrbitStudySettings.continuation_settings passes them)
    ds: float
    ds_min: float
    max_omega_step: float
    max_points: int
    tol: float
    options: IntegratorOptions
    # constants of the method, no workflow setting
    ds_max: float = 0.2
    stall_steps: int = 100
    max_corrector: int = 7
    max_turn: float = 0.35
    fd_step: float = 1e-6

    def __post_init__(self):
        if not (0.0 < self.omega_min < self.omega_max < math.inf):
            raise ValueError(
                f"`omega_min`, `omega_max` must satisfy 0 < omega_min < omega_max, got "
                f"{self.omega_min!r}, {self.omega_max!r}")
        if not (0.0 < self.ds_min <= self.ds <= self.ds_max):
            raise ValueError(f"`ds` must satisfy 0 < ds_min <= ds <= ds_max, got "
                             f"{self.ds_min!r}, {self.ds!r}, {self.ds_max!r}")
        for name in ("max_omega_step", "tol", "max_turn", "fd_step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"`{name}` must be a finite number > 0, got {value!r}")
        for name in ("max_points", "max_corrector", "stall_steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"`{name}` must be an integer >= 1, got {value!r}")


@dataclass
class BranchPoint:
    """A converged point: orbit state ``u`` at ``omega``, monodromy ``M``, unit tangent."""

    omega: float
    state: np.ndarray
    monodromy: np.ndarray
    tangent: np.ndarray
    corrector_iterations: int

    @property
    def x(self) -> np.ndarray:
        return np.append(self.state, self.omega)


@dataclass
class Branch:
    """Points in arclength order; ``status`` ``"ok"`` or why the branch ended early."""

    n: int
    points: list = field(default_factory=list)
    status: str = BRANCH_OK
    message: str = ""


class Continuation:
    """Pseudo-arclength continuation of period-``n`` orbits of ``make_field(omega)``.

    ``make_field(omega)`` returns the :class:`VectorField` at that frequency (its ``period``
    sets the map); ``omega_field(omega)``, if given, the same field with Omega as its last
    state of rate 0 and period ``2 pi / Omega``, from whose variational equations
    ``dG/dOmega`` is taken (else it is a central difference of ``make_field``'s maps, the
    general path; the two are held together by tests/unit/test_continuation.py);
    ``stop(point)`` may return a message that ends the branch at that point
    (a state bound, the fit domain of System B, ...), an :class:`EndBefore` message that ends
    it before that point, or :data:`REJECT_STEP` to refuse the point and retry a shorter step.
    """

    def __init__(self, make_field: Callable[[float], VectorField], n: int,
                 settings: ContinuationSettings, *, t0: float = 0.0,
                 stop: Callable[[BranchPoint], str | None] | None = None,
                 omega_field: Callable[[float], VectorField] | None = None):
        self.make_field = make_field
        self.omega_field = omega_field
        self.n = check_period(n)
        self.settings = settings
        self.t0 = float(t0)
        self.stop = stop

    # -- the map and its derivatives ----------------------------------------------------------
    def _image(self, u, omega, monodromy):
        return stroboscopic_map(self.make_field(omega), u, self.n, t0=self.t0,
                                options=self.settings.options, monodromy=monodromy)

    def linearise(self, x):
        """``G(x)``, ``M`` and ``dG/dOmega`` at ``x``; ``None`` if an integration failed."""
        u, omega = x[:-1], float(x[-1])
        if not omega > 0:
            return None
        if self.omega_field is not None:
            ev = stroboscopic_map_omega(self.omega_field(omega), u, omega, self.n, t0=self.t0,
                                        options=self.settings.options)
            if ev.status != 0 or not (np.all(np.isfinite(ev.monodromy))
                                      and np.all(np.isfinite(ev.omega_derivative))):
                return None
            return ev.image - u, ev.monodromy, ev.omega_derivative
        ev = self._image(u, omega, True)
        if ev.status != 0 or not np.all(np.isfinite(ev.monodromy)):
            return None
        h = self.settings.fd_step * max(1.0, abs(omega))
        hi = self._image(u, omega + h, False)
        lo = self._image(u, omega - h, False)
        if hi.status != 0 or lo.status != 0:
            return None
        return ev.image - u, ev.monodromy, (hi.image - lo.image) / (2.0 * h)

    @staticmethod
    def tangent(monodromy, g_omega, previous=None) -> np.ndarray:
        """Unit null vector of ``[M - I, dG/dOmega]``, oriented along ``previous``."""
        m = monodromy.shape[0]
        jac = np.hstack([monodromy - np.eye(m), g_omega.reshape(-1, 1)])
        t = np.linalg.svd(jac)[2][-1]
        if previous is not None and float(t @ previous) < 0:
            t = -t
        return t

    def correct(self, x_pred, direction):
        """Newton corrector on ``G = 0``, ``direction . (x - x_pred) = 0``.

        Returns ``(point, iterations)``, or ``(None, iterations)`` when it fails.
        """
        s = self.settings
        x = np.array(x_pred, dtype=np.float64)
        for iteration in range(1, s.max_corrector + 1):
            lin = self.linearise(x)
            if lin is None:
                return None, iteration
            g, mono, g_omega = lin
            m = g.size
            bordered = np.zeros((m + 1, m + 1))
            bordered[:m, :m] = mono - np.eye(m)
            bordered[:m, m] = g_omega
            bordered[m] = direction
            rhs = -np.append(g, direction @ (x - x_pred))
            try:
                dx = np.linalg.solve(bordered, rhs)
            except np.linalg.LinAlgError:
                return None, iteration
            if not np.all(np.isfinite(dx)):
                return None, iteration
            scale = 1.0 + np.max(np.abs(x))
            converged = (np.max(np.abs(g)) <= s.tol * scale and np.max(np.abs(dx)) <= s.tol * scale)
            if converged:
                t = self.tangent(mono, g_omega, direction)
                return BranchPoint(float(x[-1]), x[:-1].copy(), mono, t, iteration), iteration
            x = x + dx
        return None, s.max_corrector

    def start(self, state, omega, direction: float) -> BranchPoint | None:
        """A first point from an orbit state at ``omega`` (corrected at fixed Omega), its
        tangent oriented so that Omega grows (``direction`` > 0) or falls (< 0)."""
        x = np.append(np.asarray(state, dtype=np.float64), float(omega))
        fix_omega = np.zeros(x.size)
        fix_omega[-1] = 1.0
        point, _ = self.correct(x, fix_omega)
        if point is None:
            return None
        if point.tangent[-1] * direction < 0:
            point.tangent = -point.tangent
        return point

    # -- the branch ---------------------------------------------------------------------------
    def run(self, first: BranchPoint) -> Branch:
        """Follow the branch from ``first`` along its tangent until a stopping rule ends it."""
        s = self.settings
        branch = Branch(self.n, [first])
        positions = np.empty((s.max_points + 1, first.x.size))  # every point's x, for _lapped
        positions[0] = first.x
        point = first
        ds = s.ds
        short_steps = 0
        while len(branch.points) < s.max_points:
            # cap the frequency step: the branch must be resolved on the sweeps' scale
            t_omega = abs(point.tangent[-1])
            step = min(ds, s.max_omega_step / t_omega) if t_omega > 0 else ds
            new, iterations = self.correct(point.x + step * point.tangent, point.tangent)
            if new is not None and float(new.tangent @ point.tangent) < math.cos(s.max_turn):
                new = None
            reason = self.stop(new) if (new is not None and self.stop) else None
            if reason is REJECT_STEP:
                new = None
            if isinstance(reason, EndBefore):
                branch.status = "stopped"
                branch.message = str(reason)
                break
            if new is None:
                ds = 0.5 * step
                if ds < s.ds_min:
                    # typically an orbit so unstable that the integration error of P^n, amplified
                    # by its largest multiplier, reaches the corrector's tolerance
                    branch.status = "corrector_failed"
                    branch.message = _ended(f"corrector failed with ds < {s.ds_min:g} after", point)
                    break
                continue
            branch.points.append(new)
            positions[len(branch.points) - 1] = new.x
            point = new
            short_steps = short_steps + 1 if step < 10.0 * s.ds_min else 0
            if short_steps >= s.stall_steps:
                branch.status = "stalled"
                branch.message = _ended(
                    f"stalled: {short_steps} steps shorter than {10 * s.ds_min:g} up to", point)
                break
            if iterations <= 3:
                ds = min(s.ds_max, 1.5 * step)
            elif iterations >= 6:
                ds = max(s.ds_min, 0.5 * step)
            if not (s.omega_min <= new.omega <= s.omega_max):
                branch.status = BRANCH_OK
                branch.message = f"left [{s.omega_min:g}, {s.omega_max:g}] at Omega = {new.omega:.9g}"
                break
            if reason:
                branch.status = "stopped"
                branch.message = reason
                break
            if _closed(branch):
                branch.message = "closed on itself (an isola)"
                break
            lap = _lapped(branch, positions[:len(branch.points)])
            if lap is not None:  # the curve is complete, as an isola's: the status stays ok
                branch.message = (f"returned to its own point {lap} at Omega = {new.omega:.9g} "
                                  "(it follows a closed curve that does not pass its first point; "
                                  "further steps would only repeat that curve)")
                break
        else:
            branch.status = "max_points"
            branch.message = f"{s.max_points} points reached at Omega = {point.omega:.9g}"
        return branch


def _ended(what: str, point: BranchPoint) -> str:
    """``what`` with the last point's Omega and largest multiplier modulus (why the corrector
    gives up there, usually: that multiplier amplifies the integration error of ``P^n``)."""
    rho = float(np.max(np.abs(np.linalg.eigvals(point.monodromy))))
    return f"{what} Omega = {point.omega:.9g} (largest multiplier modulus {rho:.3g})"


#: the newest points of a branch, which :func:`_lapped` does not compare the newest with (its
#: neighbours along the curve)
_LAP_MARGIN = 20


def _lapped(branch: Branch, positions: np.ndarray) -> int | None:
    """The first earlier point of the branch, not among its last :data:`_LAP_MARGIN`, that the
    newest point has come back to (within its last step, the tangents aligned), else None;
    ``positions``: the points' ``x``, in order.

    The isola test (:func:`_closed`, tried first) looks at the first point only. A branch can
    run into a closed curve that misses its first point (A's period-10 branch 21 at the paper
    resolution, entered after large corrector steps next to its seed), or pass its first point
    at more than a step (A's period-16 branch 11, which starts at the vertex of a doubling):
    it went round that curve up to ``max_points`` (branch 21: 6-7 times) or until it happened
    to pass within a step (branch 11: 3 times), and every fold and doubling on the curve was
    listed once per lap. Coming round the curve, the newest point is within its step of the
    first point before it is of any later one, so where :func:`_closed` ends a branch this test
    would have ended it at the same point."""
    points = branch.points
    if len(points) < 2 * _LAP_MARGIN:
        return None
    last = points[-1]
    step = np.max(np.abs(last.x - points[-2].x))
    gaps = np.max(np.abs(positions[:-_LAP_MARGIN] - last.x), axis=1)
    for k in np.flatnonzero(gaps < step):
        if float(last.tangent @ points[k].tangent) > 0.9:
            return int(k)
    return None


def _closed(branch: Branch) -> bool:
    """The branch has come back to its first point (more than a few steps later)."""
    if len(branch.points) < 20:
        return False
    first, last = branch.points[0], branch.points[-1]
    gap = np.max(np.abs(last.x - first.x))
    step = np.max(np.abs(last.x - branch.points[-2].x))
    return bool(gap < step and float(last.tangent @ first.tangent) > 0.9)
