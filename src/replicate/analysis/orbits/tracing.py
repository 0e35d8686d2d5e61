"""The bifurcation analysis of one case and system of the gear model.

It works on the reduced mesh equation (:func:`replicate.physics.model.mesh_model`, state
``(D, D')``): the axial coordinates do not feed back, so the orbits, their mesh multipliers and
every bifurcation are those of the 2-state equation, and the four axial multipliers are known in
closed form (:func:`replicate.analysis.orbits.floquet.gear_multipliers`). The 6-state orbit, needed
only for X5 (the paper's plotted coordinate), is the mesh orbit plus the periodic steady state of
the linear axial system, ``a* = (I - expm(A n T))^-1 a(nT; a = 0)``.

Seeding (so that every periodic attractor the sweeps saw lies on a traced branch): the low-Omega
period-1 orbit first, then every periodic sweep point (independent, up, down), in order; a point
whose orbit already lies on a traced branch of the same period is *covered*, any other is
refined by Newton's method and starts a new branch, continued both ways. Each located period
doubling on a branch starts the doubled branch (up to ``max_period``).
"""

from __future__ import annotations

import copy
import dataclasses
import logging
import math
import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, NamedTuple

import numpy as np
import pandas as pd

from replicate.analysis.orbits.bifurcations import (
    PERIOD_DOUBLING,
    BifurcationPoint,
    detect,
    switch_at_doubling,
)
from replicate.analysis.orbits.continuation import (
    BRANCH_OK,
    REJECT_STEP,
    EndBefore,
    Branch,
    BranchPoint,
    Continuation,
    ContinuationSettings,
)
from replicate.analysis.orbits.floquet import (complex_pair_modulus, gear_multipliers, is_stable,
                                               multipliers)
from replicate.analysis.orbits.grazing import (LocatedGrazing, crossing_counts, flank_level,
                                              locate_grazing, orbit_extrema)
from replicate.analysis.orbits.shooting import ShootingSettings, find_periodic_orbit, minimal_period
from replicate.analysis.orbits.two_parameter import locate_multiplier_point
from replicate.ode import IntegratorOptions, VectorField, integrate_periods
from replicate.physics import model

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class OrbitStudySettings:
    """Settings of the analysis (``workflow/config.yaml``, ``resolutions.<r>.continuation``).

    No field has a default here: the defaults, the allowed values and what each setting means
    are those of ``workflow/schemas/config.schema.yaml`` (``$defs.continuation``), which
    :meth:`from_mapping` fills in and checks. ``max_period``: longest period traced (in mesh
    periods); ``max_branches`` per system; ``ds``, ``ds_min``, ``max_omega_step``,
    ``max_points``: continuation step control; ``rtol``/``atol``: integrator tolerances of the
    shooting; ``method``: its Runge-Kutta pair (``auto``: chosen by the backlash function,
    :meth:`for_field`); ``tol``: Newton convergence; ``membership_rtol``: a sweep point lies on a
    branch when its Poincare sample is this close (relative) to an iterate of the branch's orbit
    at its Omega; ``seed_transient``: periods of the low-Omega transient before the first Newton
    solve; ``basin_grid``, ``basin_max_periods``: the basin grids; ``end_outside_fit_domain``: end a
    System B branch (status ``stopped``) where its orbit leaves the polynomial's fit domain
    (every branch point records ``left_fit_domain`` either way); ``seed_from_sweeps``: also
    start branches from the sweeps' periodic attractors not yet on a branch.
    """

    max_period: int
    max_branches: int
    ds: float
    ds_min: float
    max_omega_step: float
    max_points: int
    rtol: float
    atol: float
    method: str
    tol: float
    membership_rtol: float
    seed_transient: int
    basin_grid: int
    basin_max_periods: int
    end_outside_fit_domain: bool
    seed_from_sweeps: bool

    @classmethod
    def from_mapping(cls, settings: Mapping | None, root=None) -> "OrbitStudySettings":
        """The continuation ``settings`` given, every other field at the schema's default (of the
        workflow directory ``root``; default: :func:`replicate.settings.paths.workflow_root`); raises
        :class:`~replicate.settings.errors.ConfigError` naming each unknown key, or each bad value and
        what the schema allows."""
        from replicate.settings.defaults import check_settings, known_settings, settings_defaults

        label = "continuation settings"
        settings = {**settings_defaults("continuation", root),
                    **known_settings(cls, settings, label)}
        check_settings("continuation", settings, label, root)
        return cls(**settings)

    def for_field(self, backlash) -> "OrbitStudySettings":
        """These settings for a field with the backlash function ``backlash`` (a
        :class:`replicate.physics.backlash_family.BacklashFunction`): ``method`` ``auto`` becomes
        DOP853 for a polynomial (Systems B and E), DOPRI5 for every other kind; an explicit method
        is kept.

        Why (``benchmarks/bench_shooting_method.py``, the map with its monodromy at the
        shooting's rtol 1e-10, median over Omega): DOP853 takes 0.59-0.63x DOPRI5's time on the
        polynomials, whose derivatives stay moderate over the orbit; on f_PL (A, D) every kink
        ends a step by event location and on the smoothed dead zone (C) the corner band's steep
        higher derivatives keep the steps short, so there the 8th-order pair costs 1.1-1.2x
        (it wins only at low Omega, where the orbit stays in contact). DOPRI5 is also the choice
        for a kind not measured (the tabulated interpolant's curvature jumps at every knot)."""
        from replicate.physics.backlash_family import Polynomial

        if self.method != "auto":
            return self
        return dataclasses.replace(
            self, method="dop853" if isinstance(backlash, Polynomial) else "dopri5")

    @property
    def options(self) -> IntegratorOptions:
        """The integrator's options; ``method`` ``auto`` not yet bound to a field
        (:meth:`for_field`) is DOPRI5, right for every field."""
        # a state bound and a step cap keep a diverging Newton iterate from integrating for
        # minutes: no orbit of the mesh equation comes near them
        return IntegratorOptions(rtol=self.rtol, atol=self.atol, state_bound=STATE_BOUND,
                                 max_steps=1_000_000,
                                 method="dopri5" if self.method == "auto" else self.method)

    @property
    def shooting(self) -> ShootingSettings:
        """The Newton solver of the orbits, at these tolerances."""
        return ShootingSettings(tol=self.tol, options=self.options)

    def continuation_settings(self, omega_min: float, omega_max: float) -> ContinuationSettings:
        """The step control of a branch on ``[omega_min, omega_max]``, at these settings."""
        return ContinuationSettings(omega_min=omega_min, omega_max=omega_max, ds=self.ds,
                                    ds_min=self.ds_min, max_omega_step=self.max_omega_step,
                                    max_points=self.max_points, tol=self.tol,
                                    options=self.options)


class BranchHit(NamedTuple):
    """Where :meth:`GearOrbitStudy.on_branch` places a sweep point's Poincare sample ``z``.

    ``branch`` (index), ``stable`` (all six multipliers inside the unit circle), ``distance``
    (of ``z`` to the nearest iterate of the orbit, relative to ``1 + max|z|``), ``segment`` (the
    branch interval ``[segment, segment + 1]`` the orbit was found from), ``rho`` (largest mesh
    multiplier modulus), ``nearest`` (that iterate, a mesh state on the section ``t = 0 mod T``;
    ``None`` where it is unknown)."""

    branch: int
    stable: bool
    distance: float
    segment: int
    rho: float
    nearest: np.ndarray | None = None


@dataclass
class TracedBranch:
    branch: Branch
    origin: str
    bifurcations: list = field(default_factory=list)
    records: list = field(default_factory=list)


class GearOrbitStudy:
    """Branches and bifurcation points of one case and system (see the module docstring)."""

    def __init__(self, case, system: str, settings: OrbitStudySettings, *,
                 omega_range: tuple[float, float], fit_half_width: float | None = None,
                 coefficients=None, fit_results=None, root=None):
        self.case = case
        self.system = system
        self.omega_range = (float(omega_range[0]), float(omega_range[1]))
        self.half_width = fit_half_width
        self.full0 = model.gear_model(case, system, self.omega_range[0], coefficients=coefficients,
                                      fit_results=fit_results, root=root)
        self.mesh0 = model.mesh_field_from(self.full0)
        self.mesh_omega0 = model.mesh_omega_field(self.mesh0)
        self.p0 = self.full0.params
        # the integrator's method follows the backlash function (OrbitStudySettings.for_field)
        self.settings = settings.for_field(model.backlash_of(self.p0))
        self.shooting = self.settings.shooting
        self.branches: list[TracedBranch] = []
        self._orbit_cache: dict[tuple, dict] = {}
        self._doublings: list[tuple[int, float]] = []

    def with_e_a(self, e_a: float) -> "GearOrbitStudy":
        """This study at another transmission-error amplitude (the maps' axis; it enters only
        the forcing, ``p[I_EA]``): the same fields and settings, no branches traced yet."""
        other = copy.copy(self)
        other.p0 = self.p0.copy()
        other.p0[model.I_EA] = float(e_a)
        other.branches, other._orbit_cache, other._doublings = [], {}, []
        return other

    # -- fields --------------------------------------------------------------------------------
    def mesh_field(self, omega: float) -> VectorField:
        return dataclasses.replace(self.mesh0, params=model.with_omega(self.p0, omega),
                                   period=model.mesh_period(omega))

    def mesh_omega_field(self, omega: float) -> VectorField:
        """The mesh equation at ``omega`` with Omega as a third state (the continuation's
        ``dG/dOmega`` from the variational equations,
        :func:`replicate.physics.model.mesh_omega_field`)."""
        return dataclasses.replace(self.mesh_omega0, params=model.with_omega(self.p0, omega),
                                   period=model.mesh_period(omega))

    def full_field(self, omega: float) -> VectorField:
        return dataclasses.replace(self.full0, params=model.with_omega(self.p0, omega),
                                   period=model.mesh_period(omega))

    def continuation(self, n: int, birth: float | None = None, traced: list | None = None,
                     omega_range: tuple[float, float] | None = None) -> Continuation:
        """The continuation of period-``n`` orbits with this study's stopping rules.
        ``traced``: the point lists of the branch being traced (its halves so far; the last one
        grows with every accepted point), against which a new point is checked for an orbit
        traced already (:meth:`_traced_already`). ``omega_range``: a window of the study's."""
        cs = self.settings.continuation_settings(*(omega_range or self.omega_range))
        seen = {"traced": traced if traced is not None else [[]]}
        return Continuation(self.mesh_field, n, cs,
                            stop=lambda point: self._stop(point, n, seen, birth),
                            omega_field=self.mesh_omega_field)

    def _stop(self, point: BranchPoint, n: int, seen: dict, birth: float | None = None) -> str | None:
        """Why the branch ends at ``point`` (a message), :data:`REJECT_STEP`, or ``None``.
        ``birth``: the Omega of the doubling the branch was born at, if it was."""
        reason = self._end_reason(point, n, seen, birth)
        if reason is None:
            reason = self._traced_already(point, n, seen["traced"], birth)
        elif reason is not REJECT_STEP and not isinstance(reason, EndBefore):
            # a point kept as the end for another reason may also lie on another branch's
            # orbit: the join is recorded first (branch_joins reads it from the message's start)
            joined = self._traced_already(point, n, seen["traced"], birth)
            if joined is not None and not isinstance(joined, EndBefore):
                reason = f"{joined}, and {reason}"
        if reason is None:
            seen["traced"][-1].append(point)
        return reason

    def _end_reason(self, point: BranchPoint, n: int, seen: dict, birth: float | None = None) -> str | None:
        """The state bound, the fit domain and the return to a shorter orbit (:meth:`_stop`)."""
        if np.max(np.abs(point.state)) > STATE_BOUND:
            return f"state bound {STATE_BOUND:g} exceeded at Omega = {point.omega:.9g}"
        if self.settings.end_outside_fit_domain and self.half_width is not None:
            props = self.orbit_properties(point, n)
            if max(abs(props["d_max"]), abs(props["d_min"])) > self.half_width:
                return (f"left the fit domain |D| <= {self.half_width:g} of the polynomial at "
                        f"Omega = {point.omega:.9g}")
        # A period-n branch born at a doubling meets a period-n/q orbit again at a doubling
        # (a branch point of P^n), the vertex of the doubled branch; past it the continuation
        # would follow the shorter orbit or the same orbit shifted by n/q periods. It ends
        # there, where the shorter orbit's multiplier reaches -1: the doubling is located on the
        # shorter orbit itself (:meth:`_shorter_doubling`) and named in the message. A dip of the
        # distance to the shorter orbit alone ends nothing (it ended branches 0.01 and more
        # before their vertex, where the orbit went on).
        field_ = self.mesh_field(point.omega)
        scale = 1.0 + np.max(np.abs(point.state))
        for q in _prime_factors(n):
            image = integrate_periods(field_, point.state, n_record=n // q,
                                      options=self.settings.options)
            if not image.ok:
                continue
            # a step across the vertex of the doubling lands on the other half of the doubled
            # branch, the same orbit shifted by n/q periods: clearly nearer the previous point's
            # shifted image than the previous point itself
            last = seen.get(q)
            if last is not None and np.max(np.abs(point.state - last[1])) < \
                    0.5 * np.max(np.abs(point.state - last[0])):
                located = self._shorter_doubling(last[0], last[2], n // q, last[3])
                return EndBefore(f"period fell to {n // q} at Omega = {last[2]:.9g} (passed the "
                                 f"vertex of a doubling of the period-{n // q} orbit"
                                 f"{_located_text(located)})")
            distance = np.max(np.abs(image.final_state - point.state)) / scale
            # the corrected point *is* the shorter orbit: either the branch has arrived at a
            # doubling of it (the two curves of fixed points of P^n cross there), or the
            # corrector jumped onto the parent branch, which runs close by next to a doubling;
            # arrival only at a doubling located there other than the one the branch was born at
            if distance <= SAME_ORBIT_EXACT:
                located = self._shorter_doubling(point.state, point.omega, n // q, 0.0)
                if located is None or (birth is not None and abs(located[0] - birth) <= 1e-6):
                    return REJECT_STEP
                return (f"period fell to {n // q} at Omega = {point.omega:.9g} (rejoined the "
                        f"period-{n // q} orbit at its doubling{_located_text(located)})")
            sense = 0.0 if last is None else math.copysign(1.0, point.omega - last[2])
            seen[q] = (point.state, image.final_state, point.omega, sense)
        return None

    def _shorter_doubling(self, state, omega: float, m: int,
                          sense: float) -> tuple[float, float] | None:
        """``(Omega*, bracket)``: the doubling of the period-``m`` orbit next to ``state`` (a
        point of a doubled branch near its vertex) at ``omega``: the period-``m`` orbit is
        corrected by Newton's method from ``state`` and followed in Omega (fixed-Omega Newton)
        up to two ``max_omega_step`` in the sense ``sense`` (both senses where it is 0) until
        ``det(M + I)`` of its monodromy changes sign, then bisected to :data:`DOUBLING_OMEGA_TOL`.
        None where there is no such orbit or no sign change within reach."""
        from replicate.analysis.orbits.floquet import doubling_test

        start = find_periodic_orbit(self.mesh_field(omega), np.asarray(state), m,
                                    settings=self.shooting)
        if not start.ok:
            return None
        reach = 2.0 * self.settings.max_omega_step
        steps = 16
        for direction in ((sense,) if sense else (1.0, -1.0)):
            lo, lo_orbit = omega, start
            g_lo = doubling_test(start.monodromy)
            for k in range(1, steps + 1):
                hi = omega + direction * reach * k / steps
                orbit = find_periodic_orbit(self.mesh_field(hi), lo_orbit.state, m,
                                            settings=self.shooting)
                if not orbit.ok:
                    break
                if np.sign(doubling_test(orbit.monodromy)) != np.sign(g_lo):
                    return self._bisect_doubling(lo, lo_orbit, hi, orbit, m, g_lo)
                lo, lo_orbit = hi, orbit
        return None

    def _bisect_doubling(self, lo: float, lo_orbit, hi: float, hi_orbit, m: int, g_lo: float):
        """Bisection in Omega of a sign change of ``det(M + I)`` of the period-``m`` orbit
        between ``lo`` (its orbit ``lo_orbit``, test value ``g_lo``) and ``hi`` (``hi_orbit``):
        each midpoint's orbit by Newton's method from the nearer side's, else from the other's;
        None where neither converges before the bracket reaches :data:`DOUBLING_OMEGA_TOL`."""
        from replicate.analysis.orbits.floquet import doubling_test

        while abs(hi - lo) > DOUBLING_OMEGA_TOL:
            mid = 0.5 * (lo + hi)
            for start in (lo_orbit, hi_orbit):
                orbit = find_periodic_orbit(self.mesh_field(mid), start.state, m,
                                            settings=self.shooting)
                if orbit.ok:
                    break
            else:
                return None
            if np.sign(doubling_test(orbit.monodromy)) == np.sign(g_lo):
                lo, lo_orbit = mid, orbit
            else:
                hi, hi_orbit = mid, orbit
        return 0.5 * (lo + hi), abs(hi - lo)

    def _end_grazing(self, point: BranchPoint, n: int) -> tuple[float, float, str] | None:
        """``(Omega*, bracket, flank)``: a grazing of the period-``n`` orbit just beyond
        ``point``, the last point of a half whose corrector failed or stalled (at a grazing the
        Newton map of System A's orbit has a kink, and the predictor-corrector may not step
        across it).
        The orbit is corrected at fixed Omega (Newton's method from the previous orbit) at
        distances from the end that double from ``100 DOUBLING_OMEGA_TOL`` up to two
        ``max_omega_step``, in the half's sense (its last tangent), until the number of
        crossings of ``D = +b`` or ``D = -b`` per ``n`` periods changes, then bisected to
        :data:`DOUBLING_OMEGA_TOL` (or as far as Newton's method converges next to the kink:
        the bracket says how far). None where no count changes within reach."""
        sense = math.copysign(1.0, point.tangent[-1])
        crossings = self.crossings(n)
        base = crossings(point)
        reach = 2.0 * self.settings.max_omega_step
        first = 100.0 * DOUBLING_OMEGA_TOL  # nearer, Newton's method mostly fails (the kink)
        offsets = [first * 2.0 ** k for k in range(int(math.log2(reach / first)) + 1)] + [reach]
        lo, lo_state = point.omega, point.state

        def corrected(omega, state):
            orbit = find_periodic_orbit(self.mesh_field(omega), state, n, settings=self.shooting)
            if not orbit.ok:
                return None, None
            probe = BranchPoint(omega, orbit.state, orbit.monodromy, point.tangent, 0)
            return orbit.state, crossings(probe)

        # Newton's method fails next to the grazing (the kink), so a failure moves on to the
        # next distance from the last orbit found
        hi = None
        for offset in offsets:
            omega = point.omega + sense * offset
            state, counts = corrected(omega, lo_state)
            if state is None:
                continue
            changed = [i for i in (0, 1) if counts[i] != base[i]]
            if changed:
                hi, hi_state, which = omega, state, changed[0]
                break
            lo, lo_state = omega, state
        if hi is None:
            return None
        while abs(hi - lo) > DOUBLING_OMEGA_TOL:
            mid = 0.5 * (lo + hi)
            state, counts = corrected(mid, lo_state)
            if state is None:
                state, counts = corrected(mid, hi_state)
            if state is None:
                break  # next to the kink: the bracket found so far
            if counts[which] == base[which]:
                lo, lo_state = mid, state
            else:
                hi, hi_state = mid, state
        return 0.5 * (lo + hi), abs(hi - lo), ("+b", "-b")[which]

    def _explain_end(self, half: Branch, n: int) -> None:
        """A half whose corrector failed or stalled gets the first grazing beyond its end
        (:meth:`_end_grazing`) in its message, with its distance from the end, else the grazing
        on its last step, or that there is neither. On System A a grazing next to the end is the
        kink the corrector could not step across; on the smooth systems it is only the nearest
        located point."""
        if half.status not in ("corrector_failed", "stalled") or not half.points:
            return
        end = half.points[-1]
        found = self._end_grazing(end, n)
        if found is None and len(half.points) >= 2:
            # the grazing may lie on the last step itself (the branch's bifurcation points
            # locate it there, in arclength)
            crossings, before = self.crossings(n), half.points[-2]
            changed = [i for i in (0, 1) if crossings(before)[i] != crossings(end)[i]]
            if changed:
                half.message += (f" (a grazing of D = {('+b', '-b')[changed[0]]} on its last step, "
                                 f"between Omega = {before.omega:.9g} and {end.omega:.9g}, located "
                                 "with the branch's bifurcation points)")
                return
        if found is None:
            half.message += " (no grazing within two max_omega_step beyond it or on its last step)"
        else:
            half.message += (f" (the first grazing beyond it: D = {found[2]} at Omega = "
                             f"{found[0]:.9g} +- {found[1]:.1g}, {abs(found[0] - end.omega):.2g} "
                             "from the end, by fixed-Omega Newton)")

    def _traced_already(self, point: BranchPoint, n: int, own: list,
                        birth: float | None = None) -> str | None:
        """Why the branch being traced ends at ``point``: its orbit is one traced already,
        on another branch of period ``n`` (the branch has run onto it: it was seeded where that
        branch had ended early, or from a sweep point the other covers only elsewhere), or on
        this branch itself shifted by ``j`` periods (it has passed the vertex of a doubled
        branch, whose two prongs are one orbit: the second prong would repeat every point and
        bifurcation of the first). ``own``: this branch's halves so far. The branch ends with
        ``point`` on another branch (the joined branches are one curve) and before it on its own
        shifted orbit (:class:`EndBefore`).

        Candidates are the segments bracketing ``point.omega`` (another branch's with the
        membership's margin of half ``max_omega_step`` beyond its ends) whose interpolated state
        lies within the segment's spread of an iterate of ``point`` (any iterate for another
        branch, ``P^j`` with ``0 < j < n`` for this one); the decision is Newton's: the orbit
        corrected from the segment's state at this Omega has ``point``'s iterate within
        :data:`SAME_ORBIT_EXACT` (relative to ``1 + max|u|``). Without the test, such duplicates
        counted their stable stretches twice as coexisting attractors, and their grazing points
        and doublings twice.
        """
        omega = point.omega
        margin = 0.5 * self.settings.max_omega_step
        candidates = []
        for bi, tb in enumerate(self.branches):
            if tb.branch.n == n:
                candidates += [(bi, a, b) for a, b in zip(tb.branch.points, tb.branch.points[1:])
                               if min(a.omega, b.omega) - margin <= omega
                               <= max(a.omega, b.omega) + margin]
        if n > 1:
            for half in own:
                candidates += [(None, a, b) for a, b in zip(half, half[1:])
                               if min(a.omega, b.omega) <= omega <= max(a.omega, b.omega)]
        if not candidates:
            return None
        field_ = self.mesh_field(omega)
        scale = 1.0 + np.max(np.abs(point.state))
        iterates = _iterates(field_, point.state, n, self.settings.options)
        if not np.isfinite(iterates).all():
            return None  # a failed integration (NaN rows) decides nothing: no join
        for bi, a, b in candidates:
            guess, reach = _segment_guess(a, b, omega, scale)
            shifts = iterates if bi is not None else iterates[1:]
            if np.min(np.max(np.abs(shifts - guess), axis=1)) > reach:
                continue
            orbit = find_periodic_orbit(field_, guess, n, settings=self.shooting)
            if not orbit.ok:
                continue
            gaps = np.max(np.abs(shifts - orbit.state), axis=1)
            j = int(np.argmin(gaps))
            if gaps[j] > SAME_ORBIT_EXACT * scale:
                continue
            if bi is not None:
                # kept: the step from the last point to it is the piece of the curve between
                # the two branches (orbit_metrics counts it once, stable_sheets)
                return f"joined branch {bi} at Omega = {omega:.9g} (the same period-{n} orbit)"
            m = math.gcd(n, j + 1)
            before = own[-1][-1] if own and own[-1] else point
            located = self._shorter_doubling(before.state, before.omega, m, 0.0)
            text = _located_text(located)
            if located is None and birth is not None and \
                    abs(birth - omega) <= 2.0 * self.settings.max_omega_step:
                # round the bubble and back to the vertex it was born at (far from the point,
                # the shorter orbit is no Newton start): the birth doubling, located on the parent
                text = f", located at Omega = {birth:.9g} (its birth, on the parent branch)"
            return EndBefore(f"ran onto its own orbit shifted by {j + 1} periods at Omega = "
                             f"{omega:.9g} (the vertex of a doubled branch: a doubling of the "
                             f"period-{m} orbit{text})")
        return None

    # -- orbit properties ---------------------------------------------------------------------
    def orbit_properties(self, point: BranchPoint, n: int) -> dict:
        """D extrema and boundary crossings of the mesh orbit over ``n`` periods (cached)."""
        # keyed by the orbit itself: an ``id`` of a branch point can be reused by a later one
        # once the first is freed (a rejected bisection or corrector point), which returned
        # another orbit's crossings and D extremes, and made the grazing count depend on memory
        # layout (null variants differed in it)
        key = (n, float(point.omega), point.state.tobytes())
        if key in self._orbit_cache:
            return self._orbit_cache[key]
        traj, extrema, maxima = orbit_extrema(self.mesh_field(point.omega), point.state, n,
                                              self.settings.options)
        out = {
            "status": traj.status,
            "d_max": traj.component_max,
            "d_min": traj.component_min,
            "d_maxima": maxima.tolist(),
            "extrema": extrema,
            "crossings": crossing_counts(traj, extrema, float(self.p0[model.I_B])),
        }
        self._orbit_cache[key] = out
        return out

    def crossings(self, n: int):
        return lambda point: self.orbit_properties(point, n)["crossings"]

    def tangency(self, n: int, cont: Continuation):
        """The grazing of ``D = +b`` or ``-b`` (``flank``) by the period-``n`` orbit, located on
        the tangency condition from a branch point next to it (:func:`.grazing.locate_grazing`)."""
        b = float(self.p0[model.I_B])

        def locate(point: BranchPoint, flank: str, t_start: float | None = None
                   ) -> LocatedGrazing | None:
            return locate_grazing(self.mesh_field, n, flank_level(flank, b), point.state,
                                  point.omega, self.settings.options, t0=cont.t0,
                                  t_start=t_start)
        return locate

    def detect_on(self, branch: Branch, cont: Continuation) -> list[BifurcationPoint]:
        """The bifurcation points of a period-``branch.n`` branch of this study
        (:func:`.bifurcations.detect` with the study's tests and locators)."""
        n = branch.n
        return detect(branch, cont, self.crossings(n), tangency=self.tangency(n, cont),
                      extrema=self.extrema(n), levels=self.flank_levels(),
                      refine=self.multiplier_point(n, cont))

    def multiplier_point(self, n: int, cont: Continuation):
        """The fold (``target = +1``) or doubling (``-1``) of the period-``n`` orbit solved on
        its defining system from a branch point next to it
        (:func:`.two_parameter.locate_multiplier_point`)."""
        def locate(point: BranchPoint, target: float):
            return locate_multiplier_point(self.mesh_field, n, target, point.state, point.omega,
                                           point.monodromy, self.settings.options, t0=cont.t0)
        return locate

    def extrema(self, n: int):
        return lambda point: self.orbit_properties(point, n)["extrema"]

    def flank_levels(self) -> dict[str, float]:
        b = float(self.p0[model.I_B])
        return {"+b": flank_level("+b", b), "-b": flank_level("-b", b)}

    def axial_periodic_state(self, point: BranchPoint, n: int) -> np.ndarray:
        """The 6-state of the orbit on the section: mesh state plus the axial steady state."""
        full = self.full_field(point.omega)
        duration = n * full.period
        y0 = model.full_state(0.0, point.state, np.zeros(4), full.params)
        traj = integrate_periods(full, y0, n_record=n, options=self.settings.options)
        forced = traj.final_state[:4]
        phi = model.axial_transition(full.params, duration)
        axial = np.linalg.solve(np.eye(4) - phi, forced)
        return model.full_state(0.0, point.state, axial, full.params)

    def record(self, tb: TracedBranch, index: int, point: BranchPoint) -> dict:
        n = tb.branch.n
        props = self.orbit_properties(point, n)
        duration = n * model.mesh_period(point.omega)
        mu = gear_multipliers(self.p0, point.monodromy, duration)
        mesh_mu = multipliers(point.monodromy)
        y6 = self.axial_periodic_state(point, n)
        traj = integrate_periods(self.full_field(point.omega), y6, n_record=n,
                                 extremum_component=4, options=self.settings.options)
        return {
            "point": index,
            "omega": point.omega,
            "d": float(point.state[0]),
            "d_rate": float(point.state[1]),
            "orbit_state": y6.tolist(),
            "x5_maxima": traj.maxima_values.tolist(),
            "x5_max": float(traj.component_max),
            "d_max": float(props["d_max"]),
            "d_min": float(props["d_min"]),
            "d_maxima": props["d_maxima"],
            "crossings_plus": props["crossings"][0],
            "crossings_minus": props["crossings"][1],
            "mesh_multipliers_re": mesh_mu.real.tolist(),
            "mesh_multipliers_im": mesh_mu.imag.tolist(),
            "multipliers_abs": np.abs(mu).tolist(),
            "multipliers_re": mu.real.tolist(),
            "multipliers_im": mu.imag.tolist(),
            "mesh_multiplier_max": float(np.max(np.abs(mesh_mu))),
            "stable": is_stable(mu),
            "left_fit_domain": bool(self.half_width is not None and
                                    max(abs(props["d_max"]), abs(props["d_min"])) > self.half_width),
            # det M of the mesh monodromy times the axial product, against exp(div n T): the
            # determinant itself, not the product of the computed eigenvalues, whose smallest
            # is ill-conditioned next to a multiplier of 1e3 or more
            "liouville_error": float(abs(
                np.linalg.det(point.monodromy)
                * np.prod(np.exp(model.axial_eigenvalues(self.p0) * duration)).real
                / math.exp(model.divergence(self.p0) * duration) - 1.0)),
            # det M is computed to about cond(M) times the relative accuracy of M's entries:
            # the Liouville check is ill-conditioned on strongly unstable orbits
            "liouville_condition": float(np.linalg.cond(point.monodromy)),
            "orbit_residual": float(np.max(np.abs(traj.final_state - y6))),
        }

    # -- tracing ------------------------------------------------------------------------------
    def trace(self, state, omega: float, n: int, origin: str, *,
              first: BranchPoint | None = None,
              birth: float | None = None) -> TracedBranch | None:
        """The branch through the orbit ``(state, omega)`` of period ``n``, both directions; or,
        from a ready ``first`` point (a branch born at a doubling), along its tangent only."""
        traced = [[first]] if first is not None else []
        halves = {}
        if first is not None:
            cont = self.continuation(n, birth, traced)
            halves[1.0] = cont.run(first)
            self._explain_end(halves[1.0], n)
        for sense in (-1.0, 1.0) if first is None else ():
            # each half with its own stopping state (the previous point, the largest distance)
            cont = self.continuation(n, birth, traced)
            start = cont.start(state, omega, sense)
            if start is None:
                return None
            traced.append([start])
            halves[sense] = cont.run(start)
            self._explain_end(halves[sense], n)
            if halves[sense].message.startswith("closed"):
                break  # an isola: one direction went all the way round
        down = halves.get(-1.0)
        up = halves.get(1.0)
        points = []
        if down is not None:
            for point in down.points:  # the joined branch runs in the up half's orientation
                point.tangent = -point.tangent
            points = down.points[::-1]
        if up is not None:
            points = points + (up.points[1:] if points else up.points)
        branch = Branch(n, points)
        done = [h for h in (down, up) if h is not None]
        bad = [h for h in done if h.status != BRANCH_OK]
        branch.status = bad[0].status if bad else "ok"
        branch.message = "; ".join(h.message for h in done if h.message)
        tb = TracedBranch(branch, origin)
        tb.bifurcations = self.detect_on(branch, cont)
        self.branches.append(tb)
        for bp in tb.bifurcations:
            bp.branch_index = len(self.branches) - 1
        log.info("%s %s: branch %d, period %d from %s: %d points, Omega %.4f..%.4f, %d "
                 "bifurcation points (%s)", self.case.name, self.system, len(self.branches) - 1,
                 n, origin, len(branch.points), min(p.omega for p in branch.points),
                 max(p.omega for p in branch.points), len(tb.bifurcations), branch.message)
        return tb

    def trace_doublings(self, tb: TracedBranch, queue: list):
        n = tb.branch.n
        if 2 * n > self.settings.max_period:
            return
        for bp in tb.bifurcations:
            if bp.kind != PERIOD_DOUBLING or self._attached(2 * n, bp.omega):
                continue
            self._doublings.append((2 * n, bp.omega))
            cont2 = self.continuation(2 * n)
            start = switch_at_doubling(cont2, bp, _monodromy_near(self, bp, n, tb.branch.points[bp.index]))
            if start is None:
                log.info("%s %s: no period-%d orbit found at the doubling at %.6f",
                         self.case.name, self.system, 2 * n, bp.omega)
                continue
            queue.append((start.state, start.omega, 2 * n, f"doubling at {bp.omega:.6f}",
                          start, bp.omega))

    def _attached(self, n: int, omega: float, ends_only: bool = False) -> bool:
        """A period-``n`` branch already starts or ends (rejoins) at the doubling at ``omega``."""
        reach = 2.0 * self.settings.max_omega_step
        ends = [] if ends_only else list(self._doublings)
        if any(m == n and abs(o - omega) < reach for m, o in ends):
            return True
        # a doubled branch passes through the doubling point (u*, Omega*) of the shorter orbit:
        # any of its points near it in Omega and in state means the branch is traced already
        parent = [bp for tb in self.branches for bp in tb.bifurcations
                  if bp.kind == PERIOD_DOUBLING and 2 * bp.n == n and abs(bp.omega - omega) < 1e-9]
        for tb in self.branches:
            if tb.branch.n != n:
                continue
            if abs(tb.branch.points[0].omega - omega) < reach or \
                    abs(tb.branch.points[-1].omega - omega) < reach:
                return True
            for bp in parent:
                scale = 0.2 * (1.0 + np.max(np.abs(bp.state)))
                if any(abs(pt.omega - omega) < reach and np.max(np.abs(pt.state - bp.state)) < scale
                       for pt in tb.branch.points):
                    return True
        return False

    # -- membership ---------------------------------------------------------------------------
    def on_branch(self, z, omega: float, n: int):
        """The :class:`BranchHit` of the traced orbit of period ``n`` nearest the Poincare point
        ``z`` at ``omega``, or ``None``.

        The orbit is Newton's from ``z`` itself when that converges to an orbit of minimal
        period ``n`` (the sweep's own orbit): it belongs to a branch when one of its points lies
        within the spread of a branch segment bracketing ``omega``. Otherwise each such segment's
        interpolated state is corrected at fixed Omega. Next to a doubling, Newton from the
        segment's state tends to the period-``n/2`` orbit, which is why ``z`` is tried first.

        Next to a fold the sweep's own orbit lies within reach of segments on both sides of it
        (the stable sheet and the unstable one): of the segments of one branch that give the
        same orbit, the one whose interpolated state is nearest that orbit is its segment (the
        fold-ride and sweep-jump metrics read from it which side of a fold a sweep point is
        on). Of two branches that give the same orbit, the earlier one is its branch.
        """
        best = None
        field_ = self.mesh_field(omega)
        scale = 1.0 + np.max(np.abs(z))
        options = self.settings.options
        own = find_periodic_orbit(field_, z, n, settings=self.shooting)
        own_points = _iterates(field_, own.state, n, options) if own.ok else None
        if own_points is not None and not _of_minimal_period(own_points):
            own_points = None
        for bi, tb in enumerate(self.branches):
            if tb.branch.n != n:
                continue
            pts = tb.branch.points
            for k in range(len(pts) - 1):
                a, b = pts[k], pts[k + 1]
                # a margin, so that a point between the last sampled point and the true fold
                # (or branch end) is still tried
                margin = 0.5 * self.settings.max_omega_step
                if not (min(a.omega, b.omega) - margin <= omega <= max(a.omega, b.omega) + margin):
                    continue
                # Newton may converge to another orbit (a stable one next to this unstable
                # branch, the parent next to a doubling): only an orbit within the segment's
                # own spread is this branch's
                guess, reach = _segment_guess(a, b, omega, scale)
                if own_points is not None and \
                        np.min(np.max(np.abs(own_points - guess), axis=1)) <= reach:
                    orbit, points = own, own_points
                else:
                    iterates = _iterates(field_, guess, n, options)
                    # a cheap filter only: the decision is made on the corrected orbit below;
                    # a failed integration of the guess (NaN rows) filters nothing out
                    if np.isfinite(iterates).all() and \
                            np.min(np.max(np.abs(iterates - z), axis=1)) > PREFILTER * scale:
                        continue
                    orbit = find_periodic_orbit(field_, guess, n, settings=self.shooting)
                    if not orbit.ok or np.max(np.abs(orbit.state - guess)) > reach:
                        continue
                    points = _iterates(field_, orbit.state, n, options)
                    if not _of_minimal_period(points):
                        continue
                gaps = np.max(np.abs(points - z), axis=1)
                dist = float(np.min(gaps) / scale)
                guess_gap = float(np.min(np.max(np.abs(points - guess), axis=1)))
                # across branches the nearer orbit wins and a tie keeps the earlier branch (two
                # branches can trace one orbit); within a branch a tie goes to the nearer segment
                if best is None or dist < best.distance or (
                        dist == best.distance and bi == best.branch and guess_gap < best_guess_gap):
                    mu = gear_multipliers(self.p0, orbit.monodromy, n * field_.period)
                    rho = float(np.max(np.abs(multipliers(orbit.monodromy))))
                    best = BranchHit(bi, is_stable(mu), dist, k, rho,
                                     points[int(np.argmin(gaps))].copy())
                    best_guess_gap = guess_gap
        return best

    def run(self, sweep: pd.DataFrame | None, sweep_resolution=None) -> None:
        """Trace the branches, then place every periodic point of ``sweep`` on them.

        ``sweep_resolution`` (the sweeps' :class:`~replicate.analysis.sweep.SweepResolution`) gives
        the periods each sweep point had to settle, for the slow-transient test of the membership;
        without it only the located bifurcations mark slow transients.
        """
        self.trace_from_rest()
        self.place(sweep, sweep_resolution)

    def traced(self) -> bytes:
        """The traced branches and what tracing them cached, all of the mesh equation alone,
        pickled (for :meth:`take_traced`)."""
        return pickle.dumps({"branches": self.branches, "doublings": self._doublings,
                             "orbit_cache": self._orbit_cache}, protocol=pickle.HIGHEST_PROTOCOL)

    def take_traced(self, traced: bytes) -> None:
        """Take the branches :meth:`traced` gave for a study of the same mesh equation (a null
        robustness variant's reference) instead of tracing them (:meth:`trace_from_rest`): they
        are the same bit for bit; the tables' 6-state columns are this study's (:meth:`record`)."""
        state = pickle.loads(traced)
        self.branches = state["branches"]
        self._doublings = state["doublings"]
        self._orbit_cache = state["orbit_cache"]

    def trace_from_rest(self) -> None:
        """Trace the low-Omega period-1 orbit's branch and, from it, the doublings' branches."""
        s = self.settings
        queue = []
        lo = self.omega_range[0]
        field_ = self.mesh_field(lo)
        # (D, D') from the mesh quantities alone, as the sweeps start: through the 6-state rest
        # state it would carry the rounding of X5 - c X1 + c X3 (e_0, the helix angle, the mass
        # ratios), and the null variants' branches would differ from the reference's by it
        z_rest = model.rest_mesh_state(self.p0, self.system)
        traj = integrate_periods(field_, z_rest, n_transient=s.seed_transient, n_record=1,
                                 options=s.options)
        if traj.ok:
            queue.append((traj.final_state, lo, 1, "low-Omega period-1 orbit", None, None))
        self._drain(queue)

    def place(self, sweep: pd.DataFrame | None, sweep_resolution=None) -> None:
        """Place every periodic point of ``sweep`` on the traced branches (:meth:`run`)."""
        s = self.settings
        self.membership = []
        if sweep is None:
            return
        rows = sweep[(sweep["status"] == 0) & (sweep["motion_class"] == "periodic")
                     & (sweep["period"] <= s.max_period)]
        grid = np.unique(sweep["omega"].to_numpy())
        step = float(grid[-1] - grid[0]) / max(1, grid.size - 1)
        for row in rows.itertuples(index=False):
            self.membership.append(self._membership_row(row, step, sweep_resolution))

    def _membership_row(self, row, step: float, sweep_resolution) -> dict:
        """Where one periodic sweep point lies (a row of ``membership_<system>.csv``); seeds a
        branch from it when none covers it (``seed_from_sweeps``)."""
        s = self.settings
        omega, n = float(row.omega), int(row.period)
        z = model.mesh_state(0.0, np.asarray(row.final_state), model.with_omega(self.p0, omega))
        hit = self._same_orbit(self.on_branch(z, omega, n), SAME_ORBIT_LOOSE)
        if hit is None and s.seed_from_sweeps and len(self.branches) < s.max_branches:
            orbit = find_periodic_orbit(self.mesh_field(omega), z, n, settings=self.shooting)
            if orbit.ok:
                m = minimal_period(self.mesh_field(omega), orbit, options=s.options)
                self._drain([(orbit.state, omega, m,
                              f"sweep point {row.mode}/{row.direction} #{row.point_index}",
                              None, None)])
                hit = self._same_orbit(self.on_branch(z, omega, n), SAME_ORBIT_LOOSE)
        # a sweep that has not settled next to a doubling can read a period-m orbit as
        # period n = k m (its samples alternate, slowly decaying): the orbit's minimal period
        # decides, and such points are listed as misread, not counted against the branches
        misread = 0
        if hit is None:
            for m in (d for d in range(1, n) if n % d == 0):
                shorter = self._same_orbit(self.on_branch(z, omega, m), SAME_ORBIT_LOOSE)
                if shorter is not None:
                    hit, misread = shorter, m
                    break
        within = hit is not None and hit.distance <= s.membership_rtol
        # near a bifurcation the leading multiplier approaches the unit circle and a sweep's
        # finite transient cannot settle to membership_rtol (critical slowing down)
        near = hit is not None and any(
            abs(o - omega) <= 2 * step for o in self._bifurcation_omegas(hit.branch))
        # the same slowing down away from a located bifurcation (a multiplier that stays
        # near -1 over an interval): what the sweep's settling time leaves of a unit
        # deviation, rho^(periods / n), bounds the distance it can have reached
        residual = spread = math.nan
        if hit is not None and sweep_resolution is not None:
            settled = settling_periods(row.mode, omega, sweep_resolution)
            residual = hit.rho ** (settled / (misread or n))
            if not within and hit.nearest is not None and hit.rho < 1.0:
                spread = self.sweep_integrator_spread(z, hit, misread or n, omega, row,
                                                      sweep_resolution, settled)
        slow = bool(hit is not None and hit.distance <= residual)
        integrator = bool(hit is not None and hit.distance <= spread)
        return {
            "mode": row.mode, "direction": row.direction, "point_index": int(row.point_index),
            "omega": omega, "period": n,
            "branch": -1 if hit is None else hit.branch,
            "segment": -1 if hit is None else hit.segment,
            "stable": bool(hit is not None and hit.stable),
            "within_rtol": bool(within),
            "within_sweep_integrator": integrator,
            "near_bifurcation": bool(near),
            "slow_transient": slow,
            "misread_period": misread,
            "on_stable_branch": bool(hit is not None and not misread and hit.stable
                                     and (within or integrator or near or slow)),
            "distance": math.nan if hit is None else hit.distance,
            "sweep_integrator_spread": spread,
            "residual_bound": residual,
        }

    def sweep_integrator_spread(self, z, hit: BranchHit, n: int, omega: float, row,
                                resolution, settled: int) -> float:
        """How far (relative to ``1 + max|z|``) the sweep's own integrator strays from the
        orbit's iterate ``hit.nearest`` when started on it: the largest distance of its samples
        at multiples of ``n`` periods over :data:`SPREAD_ITERATIONS` n-periods, once the start's
        deviation has decayed (``rho^k < 1e-3``, ``k`` at most the n-periods the sweep point
        itself settled).

        The sweep integrates at its tolerances (rtol 1e-6 by default), the shooting at 1e-10:
        the sweep's attractor is the exact orbit seen through the sweep's integration error, whose
        size depends on the field (a smoothed dead zone's corners, with curvature ~1/epsilon,
        put it near 3e-5 where Systems A and B stay within 1e-5), and whose direction moves with
        the adaptive step grid's phase against the forcing, period after period. A sweep sample
        no farther from the orbit than this spread is the orbit seen through that integrator."""
        from replicate.analysis.sweep import instrumented_field, integrator_options

        settle = max(1, math.ceil(math.log(1e-3) / math.log(max(hit.rho, 1e-300))))
        settle = min(settle, max(1, settled // n))
        full = instrumented_field(self.full_field(omega), omega)
        if resolution.equations == "mesh":
            field_, start = model.mesh_field_from(full), np.asarray(hit.nearest)
        else:
            axial = np.asarray(row.final_state)[:4]
            field_, start = full, model.full_state(0.0, hit.nearest, axial, full.params)
        traj = integrate_periods(field_, start, n_transient=settle * n,
                                 n_record=SPREAD_ITERATIONS * n,
                                 options=integrator_options(resolution))
        if not traj.ok:
            return math.nan
        samples = np.asarray(traj.poincare)[n - 1::n]
        if resolution.equations != "mesh":
            samples = np.array([model.mesh_state(0.0, y, full.params) for y in samples])
        deviation = np.max(np.abs(samples - np.asarray(hit.nearest)), axis=1)
        return float(np.max(deviation) / (1.0 + np.max(np.abs(z))))

    def _bifurcation_omegas(self, index: int) -> list[float]:
        """Located bifurcations of branch ``index``, and those of its ends that lie at a
        doubling (its birth, a return to the shorter orbit: located on that orbit)."""
        from replicate.analysis.orbits.sheets import branch_end, end_messages

        tb = self.branches[index]
        out = [bp.omega for bp in tb.bifurcations]
        first, last = end_messages(tb.branch.message, tb.origin)
        for point, message, at_birth in ((tb.branch.points[0], first, tb.origin.startswith("doubling at")),
                                         (tb.branch.points[-1], last, False)):
            end = branch_end(message, tb.origin, point.omega, at_birth)
            if end.explains:
                out.append(point.omega)
        return out

    @staticmethod
    def _same_orbit(hit, rtol):
        """``hit`` of :meth:`on_branch` if its orbit is within ``rtol`` of the point, else None."""
        return hit if hit is not None and hit.distance <= rtol else None

    def _drain(self, queue):
        while queue and len(self.branches) < self.settings.max_branches:
            state, omega, n, origin, first, doubling = queue.pop(0)
            if doubling is not None and self._attached(n, doubling, ends_only=True):
                continue
            z = np.asarray(state)
            # covered only if a traced orbit is this very orbit (both are Newton-converged)
            if self.branches and self._same_orbit(self.on_branch(z, omega, n), SAME_ORBIT_EXACT):
                continue
            tb = self.trace(z, omega, n, origin, first=first, birth=doubling)
            if tb is not None:
                self.trace_doublings(tb, queue)

    # -- tables -------------------------------------------------------------------------------
    def branch_table(self) -> pd.DataFrame:
        rows = []
        for bi, tb in enumerate(self.branches):
            for k, point in enumerate(tb.branch.points):
                rec = self.record(tb, k, point)
                rows.append({"case": self.case.name, "system": self.system, "branch": bi,
                             "period": tb.branch.n, "origin": tb.origin,
                             "branch_status": tb.branch.status,
                             "branch_message": tb.branch.message, **rec})
        return pd.DataFrame(rows)

    def bifurcation_table(self) -> pd.DataFrame:
        rows = []
        for tb in self.branches:
            for bp in tb.bifurcations:
                rows.append({"case": self.case.name, "system": self.system, "kind": bp.kind,
                             "omega": bp.omega, "period": bp.n, "branch": bp.branch_index,
                             "multiplier_re": bp.multiplier.real,
                             "multiplier_im": bp.multiplier.imag,
                             "multiplier_abs": abs(bp.multiplier), "flank": bp.flank,
                             "stable_before": bp.stable_before, "stable_after": bp.stable_after,
                             "located": bp.located, "bracket": bp.bracket,
                             "d": float(bp.state[0]), "d_rate": float(bp.state[1]),
                             "segment": bp.index})
        return pd.DataFrame(rows, columns=BIFURCATION_COLUMNS)

    def complex_pair_max(self) -> float:
        vals = [complex_pair_modulus(np.linalg.eigvals(p.monodromy))
                for tb in self.branches for p in tb.branch.points]
        vals = [v for v in vals if math.isfinite(v)]
        return max(vals) if vals else math.nan


#: Two converged orbits are the same when an iterate of one is this close (relative) to the other;
#: a sweep's Poincare sample (finite transient, rtol 1e-6) is taken as a sample of a traced orbit
#: when it is within the looser distance, and refined and traced as a new branch otherwise.
SAME_ORBIT_EXACT = 1e-6
SAME_ORBIT_LOOSE = 1e-3
#: A sweep point is compared with a branch's corrected orbit only if the interpolated branch state
#: is within this relative distance of it (a coarse branch step interpolates poorly near a peak).
PREFILTER = 0.5
#: A doubling of the shorter orbit where a doubled branch ends is located to this (in Omega).
DOUBLING_OMEGA_TOL = 1e-7
#: n-periods of the sweep integrator's samples from which its spread about an orbit is taken
#: (:meth:`GearOrbitStudy.sweep_integrator_spread`).
SPREAD_ITERATIONS = 64
#: A branch ends when a component of (D, D') exceeds this (far outside any sweep's range).
STATE_BOUND = 1e3


def settling_periods(mode: str, omega: float, resolution) -> int:
    """Mesh periods a sweep point of ``mode`` integrates before its Poincare sample is taken:
    its transient plus its record (:func:`replicate.analysis.sweep.simulate_point`). A continuation
    point counts the continuation transient (its first point had the full one: this errs on the
    short side, which only loosens the slow-transient test at that one point)."""
    from replicate.analysis.sweep import point_transient_periods, record_periods

    return (point_transient_periods(omega, resolution, handed_over=mode == "continuation")
            + record_periods(omega, resolution))


def _located_text(located: tuple[float, float] | None) -> str:
    """The located doubling in a branch-end message (``", located at Omega = ..."``)."""
    if located is None:
        return ", not located within two max_omega_step"
    return f", located at Omega = {located[0]:.9g} +- {located[1]:.1g}"


def _prime_factors(n: int) -> list[int]:
    out, q = [], 2
    while q * q <= n:
        if n % q == 0:
            out.append(q)
            while n % q == 0:
                n //= q
        q += 1
    if n > 1:
        out.append(n)
    return out


BIFURCATION_COLUMNS = ["case", "system", "kind", "omega", "period", "branch", "multiplier_re",
                       "multiplier_im", "multiplier_abs", "flank", "stable_before",
                       "stable_after", "located", "bracket", "d", "d_rate", "segment"]


def _of_minimal_period(points: np.ndarray) -> bool:
    """The orbit with iterates ``points`` (``u, P(u), ..., P^(n-1)(u)`` of a fixed point of
    ``P^n``) is not of a shorter period ``n / q``."""
    n = len(points)
    scale = 1.0 + np.max(np.abs(points[0]))
    return all(np.max(np.abs(points[n // q] - points[0])) / scale > SAME_ORBIT_EXACT
               for q in _prime_factors(n))


def _segment_guess(a: BranchPoint, b: BranchPoint, omega: float, scale: float):
    """The state of the branch segment ``a``-``b`` interpolated (linearly in Omega, clamped to
    the segment) at ``omega``, and the segment's reach: its spread plus :data:`SAME_ORBIT_LOOSE`
    times ``scale``. An orbit farther than that from the guess is not this segment's."""
    w = 0.0 if b.omega == a.omega else (omega - a.omega) / (b.omega - a.omega)
    w = min(1.0, max(0.0, w))
    guess = (1 - w) * a.state + w * b.state
    return guess, np.max(np.abs(b.state - a.state)) + SAME_ORBIT_LOOSE * scale


def _iterates(field_: VectorField, u, n: int, options) -> np.ndarray:
    """``u, P(u), ..., P^(n-1)(u)``."""
    if n == 1:
        return np.asarray(u, dtype=np.float64).reshape(1, -1)
    traj = integrate_periods(field_, u, n_record=n - 1, options=options)
    return np.vstack([np.asarray(u, dtype=np.float64), traj.poincare[: n - 1]])


def _monodromy_near(study: GearOrbitStudy, bp: BifurcationPoint, n: int, fallback) -> np.ndarray:
    orbit = find_periodic_orbit(study.mesh_field(bp.omega), bp.state, n, settings=study.shooting)
    return orbit.monodromy if orbit.ok else fallback.monodromy


__all__ = ["OrbitStudySettings", "GearOrbitStudy", "run_case_study", "run_case_basins"]


LIOUVILLE_RTOL = 1e-8


def liouville_check(branches: pd.DataFrame, rtol: float) -> dict:
    """Liouville on every continued point: ``det M`` times the axial product against
    ``exp(div n T)``, to :data:`LIOUVILLE_RTOL`, or, where ``M`` is ill-conditioned (a strongly
    unstable orbit), to ``cond(M) * rtol``: what a monodromy whose entries carry the
    integrator's relative tolerance allows (the relative error of ``det M`` is at most
    ``cond(M)`` times that of ``M``)."""
    if not len(branches):
        return {"liouville_points": 0, "liouville_within_1e-8": 0, "liouville_within_bound": 0}
    error = branches["liouville_error"].to_numpy()
    bound = np.maximum(LIOUVILLE_RTOL, branches["liouville_condition"].to_numpy() * rtol)
    return {"liouville_points": int(error.size),
            "liouville_within_1e-8": int(np.sum(error <= LIOUVILLE_RTOL)),
            "liouville_within_bound": int(np.sum(error <= bound))}


def validation_summary(study: GearOrbitStudy, branches: pd.DataFrame,
                       membership: pd.DataFrame) -> dict:
    """Checks of the analysis against the sweeps and against structure (JSON-safe)."""
    on = membership[membership["branch"] >= 0] if len(membership) else membership
    n = int(len(membership))
    return {
        "system": study.system,
        "branches": int(len(study.branches)),
        "branch_points": int(len(branches)),
        "periodic_sweep_points": n,
        "on_traced_branch": int(len(on)),
        "on_stable_branch": int(membership["on_stable_branch"].sum()) if n else 0,
        "on_stable_branch_within_rtol": int((membership["on_stable_branch"]
                                             & membership["within_rtol"]).sum()) if n else 0,
        "on_stable_branch_within_1e-6": int((membership["on_stable_branch"]
                                             & (membership["distance"] <= 1e-6)).sum()) if n else 0,
        "on_stable_branch_sweep_integrator": int((membership["on_stable_branch"]
                                                  & ~membership["within_rtol"]
                                                  & membership["within_sweep_integrator"]).sum())
        if n else 0,
        "on_stable_branch_slow_transient": int((membership["on_stable_branch"]
                                                & ~membership["within_rtol"]
                                                & ~membership["within_sweep_integrator"]).sum())
        if n else 0,
        "membership_rtol": study.settings.membership_rtol,
        "misread_period": int((membership["misread_period"] > 0).sum()) if n else 0,
        # the sweeps' misread periods are classification errors of the sweep, not points the
        # continuation could place on a branch of that period
        "fraction_on_stable_branch": float(
            membership["on_stable_branch"].sum() / max(1, int((membership["misread_period"] == 0).sum())))
        if n else None,
        "distance_median": float(on["distance"].median()) if len(on) else None,
        "distance_max": float(on["distance"].max()) if len(on) else None,
        "liouville_error_max": float(branches["liouville_error"].max()) if len(branches) else None,
        **liouville_check(branches, study.settings.rtol),
        "complex_pair_modulus_max": study.complex_pair_max(),
        # a complex pair of the planar mesh map has |mu|^2 = det M = exp(-2 xi33 n T) < 1, so it
        # never reaches the unit circle; its largest possible modulus on the traced branches:
        "complex_pair_modulus_bound": max(
            (math.exp(-float(study.p0[model.I_XI33]) * tb.branch.n * model.mesh_period(pt.omega))
             for tb in study.branches for pt in tb.branch.points), default=math.nan),
    }


def run_case_study(case_file, system: str, sweep_path, settings, branches_out, points_out,
                   membership_out, validation_out, jumps_out=None, *, fit_setup=None,
                   case_name=None, root=None, fit_results=None,
                   sweep_resolution=None, traced_out=None, traced_in=None) -> GearOrbitStudy:
    """The workflow job: analyse one system of a case and write its tables atomically.

    ``sweep_resolution``: the mapping of the sweeps' resolution (for the membership's
    slow-transient test, see :meth:`GearOrbitStudy.run`). ``traced_out``: a file receiving the
    traced branches (:meth:`GearOrbitStudy.traced`, pickled: an intermediate between two jobs
    of one run); ``traced_in``: such a file of a study of the same mesh equation, whose
    branches are taken instead of tracing them again."""
    from replicate.analysis.sweep import (SweepResolution, fit_half_width, load_sweep_case,
                                          read_sweep)
    from replicate.io import (read_checked_bytes, write_checked_bytes, write_csv, write_json,
                              write_parquet)

    case = load_sweep_case(case_file, case_name, root)
    settings = OrbitStudySettings.from_mapping(settings, root)
    omega = case.settings["sweep"]["omega"]
    has_domain = system in case.fit_domain_systems and fit_setup
    half_width = fit_half_width(case, fit_setup) if has_domain else None
    study = GearOrbitStudy(case, system, settings, omega_range=(omega["start"], omega["stop"]),
                           fit_half_width=half_width, fit_results=fit_results, root=root)
    sweep = read_sweep(sweep_path)
    resolution = None if sweep_resolution is None else SweepResolution.from_mapping(sweep_resolution)
    if traced_in is None:
        study.trace_from_rest()
    else:
        study.take_traced(read_checked_bytes(traced_in))
    if traced_out is not None:
        write_checked_bytes(traced_out, study.traced())
    study.place(sweep, resolution)
    branches = study.branch_table()
    membership = pd.DataFrame(study.membership, columns=MEMBERSHIP_COLUMNS)
    write_parquet(branches_out, branches)
    points = study.bifurcation_table()
    write_csv(points_out, points)
    write_csv(membership_out, membership)
    if jumps_out is not None:
        from replicate.analysis.orbits.metrics import JUMP_COLUMNS, sweep_jumps

        grid = np.unique(sweep["omega"].to_numpy())
        step = float(grid[-1] - grid[0]) / max(1, grid.size - 1)
        listed = sweep_jumps(membership, points, branches, step)[2] if len(branches) else []
        write_csv(jumps_out, pd.DataFrame(listed, columns=JUMP_COLUMNS))
    summary = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in validation_summary(study, branches, membership).items()}
    write_json(validation_out, summary)
    return study


MEMBERSHIP_COLUMNS = ["mode", "direction", "point_index", "omega", "period", "branch", "segment",
                      "stable", "within_rtol", "within_sweep_integrator", "near_bifurcation",
                      "slow_transient", "misread_period", "on_stable_branch", "distance",
                      "sweep_integrator_spread", "residual_bound"]


# -- basins of attraction at coexistence points -----------------------------------------------


def coexistence_omegas(branches: pd.DataFrame, omega_grid: np.ndarray, count: int = 2) -> list:
    """Up to ``count`` frequencies where stable periodic orbits coexist: the middle of the
    widest run of grid points with two or more stable sheets, then of the next widest run."""
    from replicate.analysis.orbits.metrics import stable_sheets
    from replicate.analysis.orbits.metrics import runs as index_runs

    sheets = stable_sheets(branches, omega_grid)
    runs = sorted(index_runs(sheets >= 2), key=lambda r: (omega_grid[r[0]] - omega_grid[r[1]], r[0]))
    return [float(omega_grid[(lo + hi) // 2]) for lo, hi in runs[:count]]


def attractors_at(study: GearOrbitStudy, branches: pd.DataFrame, omega: float) -> list[dict]:
    """The stable periodic orbits at ``omega``: each branch segment that brackets it, corrected
    by Newton's method at ``omega`` and kept if its multipliers there lie inside the unit circle;
    duplicates removed. The segment's end flags do not decide: a stable stretch shorter than one
    continuation step (a period-16 orbit of the paper's System A between its birth and its next
    doubling) has one stable end or none, and is still an attractor at ``omega``. As in
    :meth:`GearOrbitStudy.on_branch`, only an orbit within the segment's own spread is the
    segment's (Newton from an unstable sheet may reach a stable orbit of another branch), and
    only one of minimal period ``n`` (next to a doubling, Newton on a period-2m segment may reach
    the period-m orbit, which is that orbit's, not this branch's)."""
    from replicate.analysis.orbits.sheets import all_sheets

    field_ = study.mesh_field(omega)
    sheets = all_sheets(branches)
    found = []
    for branch_id, rows in branches.groupby("branch", sort=True):
        rows = rows.sort_values("point")
        om = rows["omega"].to_numpy()
        z = rows[["d", "d_rate"]].to_numpy()
        n = int(rows["period"].iloc[0])
        for k in range(len(om) - 1):
            if not (min(om[k], om[k + 1]) <= omega <= max(om[k], om[k + 1])):
                continue
            w = 0.0 if om[k + 1] == om[k] else (omega - om[k]) / (om[k + 1] - om[k])
            guess = (1 - w) * z[k] + w * z[k + 1]
            orbit = find_periodic_orbit(field_, guess, n, settings=study.shooting)
            reach = np.max(np.abs(z[k + 1] - z[k])) + SAME_ORBIT_LOOSE * (1.0 + np.max(np.abs(guess)))
            if not orbit.ok or np.max(np.abs(orbit.state - guess)) > reach:
                continue
            mu = gear_multipliers(study.p0, orbit.monodromy, n * field_.period)
            if not is_stable(mu):
                continue
            points = _iterates(field_, orbit.state, n, study.settings.options)
            if not _of_minimal_period(points):
                continue
            scale = 1e-6 * (1.0 + np.max(np.abs(points)))
            if any(np.min(np.max(np.abs(a["points"] - points[0]), axis=1)) < scale for a in found):
                continue
            extremes = integrate_periods(field_, orbit.state, n_record=n, extremum_component=0,
                                         options=study.settings.options)
            found.append({"branch": int(branch_id), "period": n, "points": points,
                          "segment": k, "sheet": attractor_name(sheets, int(branch_id), n, k),
                          "abs_d_max": float(max(abs(extremes.component_max),
                                                 abs(extremes.component_min)))})
    return found


def attractor_name(sheets: dict, branch: int, period: int, segment: int) -> str:
    """The name of the stable sheet holding ``segment`` of ``branch``
    (:mod:`replicate.analysis.orbits.sheets`: ``P1 b0 upper``), the name the basin legends, the
    continuation figure and the sweep-jump list share; a stable stretch between two unstable
    branch points (shorter than one continuation step) is named by its segment."""
    from replicate.analysis.orbits.sheets import sheet_at

    sheet = sheet_at(sheets, branch, segment)
    return sheet.name if sheet is not None else f"P{period} b{branch} segment {segment}"


def run_case_basins(case_file, system: str, branches_path, sweep_path, settings, table_out,
                    grids_out, *, integrator, listed=(), case_name=None, root=None,
                    fit_results=None):
    """The workflow job: basins of one system at its coexistence frequencies (and ``listed``);
    the basin table and the label grids (one row per Omega, for the figures). ``integrator``:
    the basins' tolerances (``rtol``, ``atol``: ``resolutions.<r>.basins``)."""
    import json

    from replicate.analysis.orbits.basins import basin_options, basins
    from replicate.analysis.sweep import load_sweep_case, read_sweep
    from replicate.io import write_csv, write_parquet
    from replicate.physics.backlash_family import Polynomial

    case = load_sweep_case(case_file, case_name, root)
    settings = OrbitStudySettings.from_mapping(settings, root)
    grid, max_periods = settings.basin_grid, settings.basin_max_periods
    omega = case.settings["sweep"]["omega"]
    study = GearOrbitStudy(case, system, settings, omega_range=(omega["start"], omega["stop"]),
                           fit_results=fit_results, root=root)
    from replicate.io import read_parquet

    branches = read_parquet(branches_path)
    listed = list(listed) or list(case.settings.get("basins", []))
    grid_omega = np.unique(read_sweep(sweep_path)["omega"].to_numpy())
    omegas = sorted(set(coexistence_omegas(branches, grid_omega)) | {float(o) for o in listed})
    rows, panels = [], []
    # events are located only where they are kinks of the field (System A's kind); DOP853 where
    # it measured faster at the basins' rtol 1e-8 (bench_basins.py): the polynomial functions
    # (B, E: 0.40-0.43x the time with the events off); the smoothed dead zone (C) gains more
    # with DOPRI5 kept (0.77-0.79x, DOP853 0.90-0.93x)
    kinks = model.events_are_kinks(study.p0)
    smooth = isinstance(model.backlash_of(study.p0), Polynomial)
    options = basin_options(float(integrator["rtol"]), float(integrator["atol"]),
                            "dop853" if smooth else "dopri5")
    for om in omegas:
        attractors = attractors_at(study, branches, om)
        pts = np.vstack([a["points"] for a in attractors]) if attractors else np.zeros((0, 2))
        d_lo = min(-2.0 * float(study.p0[model.I_B]), *(pts[:, 0] - 1.0)) if len(pts) else -2.0
        d_hi = max(3.0, *(pts[:, 0] + 1.0)) if len(pts) else 3.0
        r_lim = max(1.0, *(np.abs(pts[:, 1]) + 1.0)) if len(pts) else 1.0
        d_values = np.linspace(d_lo, d_hi, grid)
        r_values = np.linspace(-r_lim, r_lim, grid)
        labels = basins(study.mesh_field(om), d_values, r_values,
                        [a["points"] for a in attractors], max_periods=max_periods,
                        options=options, locate_events=kinks)
        total = labels.size
        for i, a in enumerate(attractors):
            rows.append({"case": case.name, "system": system, "omega": om, "attractor": i,
                         "kind": f"period-{a['period']}", "branch": a["branch"],
                         "sheet": a["sheet"], "abs_d_max": a["abs_d_max"],
                         "d": float(a["points"][0, 0]), "d_rate": float(a["points"][0, 1]),
                         "cells": int(np.sum(labels == i)),
                         "fraction": float(np.sum(labels == i) / total)})
        for code, kind in ((-1, "chaotic/other"), (-2, "failed")):
            rows.append({"case": case.name, "system": system, "omega": om, "attractor": code,
                         "kind": kind, "branch": -1, "sheet": kind, "abs_d_max": math.nan,
                         "d": math.nan, "d_rate": math.nan,
                         "cells": int(np.sum(labels == code)),
                         "fraction": float(np.sum(labels == code) / total)})
        panels.append({"omega": om, "rows": int(labels.shape[0]), "cols": int(labels.shape[1]),
                       "labels": labels.ravel().tolist(), "d": d_values.tolist(),
                       "rate": r_values.tolist(),
                       "attractors": json.dumps([{"branch": a["branch"], "period": a["period"],
                                                  "sheet": a["sheet"],
                                                  "abs_d_max": a["abs_d_max"],
                                                  "points": a["points"].tolist()}
                                                 for a in attractors])})
        log.info("%s %s: basins at Omega = %.6f, %d attractors, %d x %d cells", case.name,
                 system, om, len(attractors), grid, grid)
    table = pd.DataFrame(rows, columns=BASIN_COLUMNS)
    write_csv(table_out, table)
    write_parquet(grids_out, pd.DataFrame(panels, columns=GRID_COLUMNS))
    return table


def basin_panel(grids: pd.DataFrame, omega: float) -> dict:
    """The panel (label grid, axes, attractors) at ``omega`` of a basin-grid table."""
    import json

    row = grids.iloc[int(np.argmin(np.abs(grids["omega"].to_numpy() - omega)))]
    attractors = [{**a, "points": np.asarray(a["points"], dtype=np.float64).reshape(-1, 2)}
                  for a in json.loads(row["attractors"])]
    return {"omega": float(row["omega"]), "d": np.asarray(row["d"]),
            "rate": np.asarray(row["rate"]), "attractors": attractors,
            "labels": np.asarray(row["labels"], dtype=np.int64).reshape(int(row["rows"]),
                                                                         int(row["cols"]))}


GRID_COLUMNS = ["omega", "rows", "cols", "labels", "d", "rate", "attractors"]


BASIN_COLUMNS = ["case", "system", "omega", "attractor", "kind", "branch", "sheet", "abs_d_max",
                 "d", "d_rate", "cells", "fraction"]
