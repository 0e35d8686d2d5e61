"""The bifurcation curves of the gear model's low-period orbits in (Omega, e_a), started from the
points the one-parameter analysis located, and their checks against it.

The family is the reduced mesh equation (:mod:`.tracing`: state ``(D, D')``) with the frequency
Omega and the transmission-error amplitude ``e_a`` free (``e_a`` enters only the forcing
``e_a Omega^2 cos(Omega t)``). Every fold, period doubling and grazing of period <= the curves'
periods in a bifurcation table (the case's own analysis and each map row's, at that row's
``e_a``) is corrected onto its augmented system at its ``e_a`` (:mod:`.two_parameter`) and, unless
a curve traced already passes through it, continued both ways in the box of the map (the sweep's
Omega range times the map axis's range). On each curve the codimension-two points are located:
cusps of fold curves, fold or doubling curves meeting a grazing (the orbit's crossing count of
``D = +b`` or ``-b`` changes along them) and grazing curves meeting a fold or doubling (the
sign of ``det(M -/+ I)`` changes along them: there the grazing orbit's stability changes, the
two-parameter picture of a border collision), and, for System B, the end where the orbit leaves
the polynomial's fit domain.

What a grazing curve means for this model: on it an extremum of the mesh deflection ``D``
touches the backlash boundary, ``D = +b`` (tooth separation begins: contact loss) or ``D = -b``
(back-side contact begins). For System A the mesh force has a kink there, and the orbit's
monodromy is continuous but not differentiable across the curve (di Bernardo et al. 2008,
ch. 7); for System B nothing in its smooth field happens there (the level only marks where
contact would be lost).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from replicate.analysis.orbits.bifurcations import NON_SMOOTH_MULTIPLIER
from replicate.analysis.orbits.continuation import Branch
from replicate.analysis.orbits.floquet import gear_multipliers, is_stable
from replicate.analysis.orbits.grazing import (crossing_counts, flank_level, nearest_extremum,
                                              orbit_extrema)
from replicate.analysis.orbits.shooting import (find_periodic_orbit, minimal_period,
                                                stroboscopic_map)
from replicate.analysis.orbits.tracing import GearOrbitStudy, STATE_BOUND
from replicate.analysis.orbits.two_parameter import (
    DOUBLING_CURVE,
    FOLD_CURVE,
    GRAZING_CURVE,
    REJECT_POINT,
    CodimTwoPoint,
    CurveContinuation,
    CurveSettings,
    GrazingCurve,
    MultiplierCurve,
    TwoParameterFamily,
    crossings_of,
    cusps,
    locate_changes,
)
from replicate.ode import integrate_periods
from replicate.physics import model

log = logging.getLogger(__name__)

#: the one-parameter analysis' kinds (replicate.analysis.orbits.bifurcations) -> their curve
CURVE_OF_KIND = {"fold": FOLD_CURVE, "period_doubling": DOUBLING_CURVE, "grazing": GRAZING_CURVE,
                 "border_collision": GRAZING_CURVE}
#: a located point and a curve crossing of the same row are the same bifurcation within this
#: (in Omega; the one-parameter location brackets to 1e-7, the curve crossing is exact)
MATCH_TOLERANCE = 1e-6
#: a start point within this (in Omega) of a traced curve's crossing of its row is that curve's:
#: the check's own tolerance, since the rows locate every kind on its defining condition to far
#: better (a wider one, 1e-4, took a second grazing 1.5e-5 from another, of another extremum of
#: the same orbit, for the first one's curve, which then left it off every curve)
COVERED = MATCH_TOLERANCE
#: a curve crossing's orbit within this (relative, max norm) of a row's branch, interpolated
#: linearly between its points (at most one map continuation step apart), is on that branch
ON_BRANCH = 2e-2
#: a located point's orbit polished at fixed parameters is still that orbit within this (relative)
SAME_ORBIT = 1e-4
#: a crossing on an orbit its row did not trace is checked by the row's one-parameter analysis
#: of that orbit on a branch traced over this much of Omega either side of it
LOCAL_WINDOW = 0.003
#: a fold or doubling curve ending this near tangency ends at a grazing (:meth:`_ends_at_grazing`)
END_AT_GRAZING = 1e-3
#: step control of the gear's curves: the map's box in a few hundred steps (every crossing of a
#: row is corrected exactly, so the step only needs to resolve the curves' shape)
CURVE_STEPS = {"ds": 0.03, "ds_min": 1e-4, "ds_max": 0.3, "max_parameter_step": (0.08, 0.04),
               "max_points": 200}

CURVE_COLUMNS = ["case", "system", "curve", "kind", "period", "flank", "point", "omega", "e_a",
                 "d", "d_rate", "t_grazing", "mesh_multiplier_max", "stable", "crossings_plus",
                 "crossings_minus", "d_max", "d_min", "left_fit_domain"]
CURVE_SUMMARY_COLUMNS = ["case", "system", "curve", "kind", "period", "flank", "points",
                         "omega_min", "omega_max", "e_a_min", "e_a_max", "status", "message",
                         "first_end_tangency_gap", "last_end_tangency_gap", "origin"]
CODIM2_COLUMNS = ["case", "system", "curve", "curve_kind", "period", "kind", "flank", "omega",
                  "e_a", "d", "d_rate", "located", "bracket"]


class GearCurveStudy:
    """Bifurcation curves of one system of a case in (Omega, e_a) (module docstring).

    ``study``: the case's :class:`~replicate.analysis.orbits.tracing.GearOrbitStudy` (its mesh
    field, tolerances and fit domain); ``e_a_range`` the map axis's range; ``periods`` the orbit
    periods that get curves."""

    def __init__(self, study: GearOrbitStudy, e_a_range: tuple[float, float],
                 periods=(1, 2), curve_settings: dict | None = None):
        self.study = study
        self.b = float(study.p0[model.I_B])
        self.periods = tuple(int(n) for n in periods)
        box = (*study.omega_range, float(e_a_range[0]), float(e_a_range[1]))
        self.settings = CurveSettings(box=box, tol=study.settings.tol,
                                      **{**CURVE_STEPS, **(curve_settings or {})})
        self.curves: list = []  # (Curve, continuation, origin)
        self.codim2: list[CodimTwoPoint] = []
        self._crossing_cache: dict = {}
        self._properties: dict = {}
        self._row_studies: dict[float, GearOrbitStudy] = {}

    # -- the family -----------------------------------------------------------------------------
    def make_field(self, omega: float, e_a: float):
        p = model.with_omega(self.study.p0, omega)
        p[model.I_EA] = e_a
        return dataclasses.replace(self.study.mesh0, params=p, period=model.mesh_period(omega))

    def family(self, n: int) -> TwoParameterFamily:
        return TwoParameterFamily(self.make_field, n, self.study.settings.options)

    def properties(self, omega, e_a, state, n) -> dict:
        """Extremes of ``D`` and crossings of ``D = +-b`` per ``n`` periods (cached: the stop
        rule, the codimension-two tests and the tables ask for the same points)."""
        key = (n, float(omega), float(e_a), np.asarray(state, dtype=np.float64).tobytes())
        if key not in self._properties:
            self._properties[key] = self._properties_of(omega, e_a, state, n)
        return self._properties[key]

    def _properties_of(self, omega, e_a, state, n) -> dict:
        traj, extrema, _ = orbit_extrema(self.make_field(omega, e_a), state, n,
                                         self.study.settings.options)
        return {"status": traj.status, "d_max": float(traj.component_max),
                "d_min": float(traj.component_min),
                "crossings": crossing_counts(traj, extrema, self.b)}

    def outside_fit_domain(self, props) -> bool:
        hw = self.study.half_width
        return hw is not None and max(abs(props["d_max"]), abs(props["d_min"])) > hw

    # -- start points ---------------------------------------------------------------------------
    def grazing_time(self, omega, e_a, state, n, level) -> float | None:
        """The time of the local extremum of ``D`` on the orbit nearest ``level``."""
        extremum = nearest_extremum(self.make_field(omega, e_a), state, n, level,
                                    self.study.settings.options)
        return None if extremum is None else extremum.t

    def system_for(self, kind: str, n: int, omega, e_a, state, flank: str = ""):
        """The augmented system of ``kind`` at a located point and its first guess ``x``: the
        located orbit, polished by Newton's method at fixed ``(omega, e_a)`` where that stays on
        it (at a fold its Jacobian is singular, and it may converge to another orbit: the
        located state, good to the row's tolerance, is then the guess)."""
        field_ = self.make_field(omega, e_a)
        state = np.asarray(state, dtype=np.float64)
        orbit = find_periodic_orbit(field_, state, n, settings=self.study.shooting)
        if orbit.ok and np.max(np.abs(orbit.state - state)) <= SAME_ORBIT * (
                1.0 + np.max(np.abs(state))):
            u, monodromy = orbit.state, orbit.monodromy
        else:
            ev = stroboscopic_map(field_, state, n, options=self.study.settings.options)
            if ev.status != 0:
                return None, None
            u, monodromy = state, ev.monodromy
        if kind == GRAZING_CURVE:
            level = flank_level(flank, self.b)
            t_g = self.grazing_time(omega, e_a, u, n, level)
            if t_g is None:
                return None, None
            return GrazingCurve(self.family(n), 2, level), np.concatenate([u, [omega, e_a, t_g]])
        sign = 1.0 if kind == FOLD_CURVE else -1.0
        return MultiplierCurve(self.family(n), 2, sign, monodromy), np.append(u, [omega, e_a])

    def _stop(self, n):
        def stop(point):
            if np.max(np.abs(point.state)) > STATE_BOUND:
                return REJECT_POINT
            props = self.properties(point.omega, point.alpha, point.state, n)
            if props["status"] != 0:
                return REJECT_POINT
            if self.outside_fit_domain(props):
                return (f"left the fit domain |D| <= {self.study.half_width:g} at "
                        f"Omega = {point.omega:.9g}, e_a = {point.alpha:.9g}")
            return None
        return stop

    def covered(self, kind, n, flank, omega, e_a, state) -> bool:
        for ci, (curve, cont, _) in enumerate(self.curves):
            if curve.kind != kind or curve.n != n or (kind == GRAZING_CURVE and
                                                      curve.level != flank_level(flank, self.b)):
                continue
            for p in self.crossings(ci, e_a):
                if abs(p.omega - omega) < COVERED:
                    return True
        return False

    def trace_from(self, located: pd.DataFrame, e_a: float, origin: str) -> int:
        """Curves from the located points of one bifurcation table at ``e_a``; returns how many
        curves were started."""
        started = 0
        for r in located.itertuples(index=False):
            kind = CURVE_OF_KIND.get(r.kind)
            n = int(r.period)
            if kind is None or n not in self.periods or not bool(r.located):
                continue
            flank = str(r.flank) if isinstance(r.flank, str) else ""
            state = np.array([r.d, r.d_rate], dtype=np.float64)
            if self.covered(kind, n, flank, float(r.omega), e_a, state):
                continue
            system, x0 = self.system_for(kind, n, float(r.omega), e_a, state, flank)
            if system is None:
                log.info("%s: no orbit at the %s at Omega = %.6f, e_a = %g", self.study.system,
                         r.kind, r.omega, e_a)
                continue
            cont = CurveContinuation(system, self.settings, self._stop(n))
            first = cont.start(x0, fixed=system.m + 1)
            if first is None:
                log.info("%s: the %s at Omega = %.6f, e_a = %g did not correct onto its curve",
                         self.study.system, r.kind, r.omega, e_a)
                continue
            curve = cont.trace(first, kind, n, getattr(system, "level", math.nan))
            self.curves.append((curve, cont, f"{origin} {r.kind} at Omega = {float(r.omega):.6f}"))
            started += 1
            log.info("%s: curve %d (%s, period %d) from %s: %d points, Omega %.4f..%.4f, e_a "
                     "%.4f..%.4f (%s)", self.study.system, len(self.curves) - 1, kind, n,
                     origin, len(curve.points), min(p.omega for p in curve.points),
                     max(p.omega for p in curve.points), min(p.alpha for p in curve.points),
                     max(p.alpha for p in curve.points), curve.message)
        return started

    def crossings(self, ci: int, e_a: float) -> list:
        key = (ci, round(float(e_a), 12))
        if key not in self._crossing_cache:
            curve, cont, _ = self.curves[ci]
            self._crossing_cache[key] = crossings_of(cont, curve, e_a)
        return self._crossing_cache[key]

    # -- codimension-two points ---------------------------------------------------------------
    def locate_codim2(self) -> None:
        for ci, (curve, cont, _) in enumerate(self.curves):
            n = curve.n
            props = lambda p, n=n: self.properties(p.omega, p.alpha, p.state, n)  # noqa: E731
            tests = {}
            if curve.kind in (FOLD_CURVE, DOUBLING_CURVE):
                name = "fold_grazing" if curve.kind == FOLD_CURVE else "doubling_grazing"
                tests[f"{name}:+b"] = lambda p: props(p)["crossings"][0]
                tests[f"{name}:-b"] = lambda p: props(p)["crossings"][1]
            else:
                flank = "+b" if curve.level > 0 else "-b"
                tests[f"fold_grazing:{flank}"] = lambda p: bool(
                    np.linalg.det(p.monodromy - np.eye(2)) > 0)
                tests[f"doubling_grazing:{flank}"] = lambda p: bool(
                    np.linalg.det(p.monodromy + np.eye(2)) > 0)
            if self.study.half_width is not None:
                tests["leaves_fit_domain:"] = lambda p: self.outside_fit_domain(props(p))
            found = locate_changes(cont, curve, tests)
            if curve.kind == FOLD_CURVE:
                for c in cusps(cont, curve):
                    c.kind = "cusp:"
                    found.append(c)
            if curve.kind != GRAZING_CURVE:
                found += self._ends_at_grazing(curve)
            for c in found:
                c.curve = ci
            self.codim2 += found

    def _ends_at_grazing(self, curve) -> list[CodimTwoPoint]:
        """A fold or doubling curve's ends inside the box whose orbit is within
        :data:`END_AT_GRAZING` of tangency: the continuation stopped at the kink where it meets a
        grazing curve (System A), a codimension-two point located to the last step only."""
        w0, w1, a0, a1 = self.settings.box
        name = "fold_grazing" if curve.kind == FOLD_CURVE else "doubling_grazing"
        out = []
        for index, p in ((0, curve.points[0]), (len(curve.points) - 1, curve.points[-1])):
            if not (w0 < p.omega < w1 and a0 < p.alpha < a1):
                continue
            gaps = {flank: self.tangency_gap(p.omega, p.alpha, p.state, curve.n,
                                             flank_level(flank, self.b)) for flank in ("+b", "-b")}
            gaps = {k: g for k, g in gaps.items() if g is not None}
            if not gaps:
                continue
            flank = min(gaps, key=gaps.get)
            if gaps[flank] < END_AT_GRAZING:
                out.append(CodimTwoPoint(f"{name}:{flank}", p.omega, p.alpha, p.state.copy(),
                                         index, located=False, bracket=math.nan))
        return out

    # -- tables ---------------------------------------------------------------------------------
    def curve_table(self, case_name: str) -> pd.DataFrame:
        rows = []
        for ci, (curve, _, _) in enumerate(self.curves):
            flank = "" if curve.kind != GRAZING_CURVE else ("+b" if curve.level > 0 else "-b")
            for k, p in enumerate(curve.points):
                props = self.properties(p.omega, p.alpha, p.state, curve.n)
                mu = gear_multipliers(self.study.p0, p.monodromy,
                                      curve.n * model.mesh_period(p.omega))
                rows.append({
                    "case": case_name, "system": self.study.system, "curve": ci,
                    "kind": curve.kind, "period": curve.n, "flank": flank, "point": k,
                    "omega": p.omega, "e_a": p.alpha, "d": float(p.state[0]),
                    "d_rate": float(p.state[1]),
                    "t_grazing": float(p.x[4]) if curve.kind == GRAZING_CURVE else math.nan,
                    "mesh_multiplier_max": float(np.max(np.abs(np.linalg.eigvals(p.monodromy)))),
                    "stable": is_stable(mu), "crossings_plus": props["crossings"][0],
                    "crossings_minus": props["crossings"][1], "d_max": props["d_max"],
                    "d_min": props["d_min"], "left_fit_domain": self.outside_fit_domain(props),
                })
        return pd.DataFrame(rows, columns=CURVE_COLUMNS)

    def end_gap(self, curve, point) -> float:
        """How near a fold or doubling curve's end is to a grazing (:meth:`tangency_gap` to
        ``+b`` or ``-b``, the smaller): System A's curves have a kink where they meet a grazing
        curve, which ends the smooth continuation there (NaN for a grazing curve)."""
        if curve.kind == GRAZING_CURVE:
            return math.nan
        gaps = [self.tangency_gap(point.omega, point.alpha, point.state, curve.n, level)
                for level in (self.b, -self.b)]
        gaps = [g for g in gaps if g is not None]
        return min(gaps) if gaps else math.nan

    def summary_table(self, case_name: str) -> pd.DataFrame:
        rows = []
        for ci, (curve, _, origin) in enumerate(self.curves):
            om = [p.omega for p in curve.points]
            ea = [p.alpha for p in curve.points]
            rows.append({
                "case": case_name, "system": self.study.system, "curve": ci, "kind": curve.kind,
                "period": curve.n,
                "flank": "" if curve.kind != GRAZING_CURVE else ("+b" if curve.level > 0 else "-b"),
                "points": len(curve.points), "omega_min": min(om), "omega_max": max(om),
                "e_a_min": min(ea), "e_a_max": max(ea), "status": curve.status,
                "message": curve.message,
                "first_end_tangency_gap": self.end_gap(curve, curve.points[0]),
                "last_end_tangency_gap": self.end_gap(curve, curve.points[-1]),
                "origin": origin})
        return pd.DataFrame(rows, columns=CURVE_SUMMARY_COLUMNS)

    def codim2_table(self, case_name: str) -> pd.DataFrame:
        rows = []
        for c in self.codim2:
            curve = self.curves[c.curve][0]
            name, _, flank = c.kind.partition(":")
            rows.append({"case": case_name, "system": self.study.system, "curve": c.curve,
                         "curve_kind": curve.kind, "period": curve.n, "kind": name,
                         "flank": flank, "omega": c.omega, "e_a": c.alpha,
                         "d": float(c.state[0]), "d_rate": float(c.state[1]),
                         "located": c.located, "bracket": c.bracket})
        return pd.DataFrame(rows, columns=CODIM2_COLUMNS)

    def tangency_gap(self, omega, e_a, state, n, level) -> float | None:
        """``min |D_e - level|`` over the local extrema ``D_e`` of ``D`` on the orbit through
        ``state`` (re-solved at ``(omega, e_a)``; :func:`.grazing.nearest_extremum`): a measure of
        how near the orbit is to grazing, used to tell which of a located grazing and a curve
        crossing is nearer the tangency."""
        orbit = find_periodic_orbit(self.make_field(omega, e_a), state, n,
                                    settings=self.study.shooting)
        if not orbit.ok:
            return None
        extremum = nearest_extremum(self.make_field(omega, e_a), orbit.state, n, level,
                                    self.study.settings.options)
        return None if extremum is None else abs(extremum.value - level)

    # -- checks against the one-parameter analysis ----------------------------------------------
    def located_locally(self, crossing: dict, e_a: float) -> list[dict]:
        """The points the row's one-parameter analysis (:func:`.bifurcations.detect`, the
        study's tests and locators at ``e_a``) locates on a branch of the crossing's orbit traced
        from it over :data:`LOCAL_WINDOW` either side in Omega: for a crossing on an orbit the
        row did not trace (the rows trace the low-Omega branch and its doublings)."""
        row = self._row_studies.get(e_a)
        if row is None:
            row = self._row_studies[e_a] = self.study.with_e_a(e_a)
        n, omega, state = crossing["period"], float(crossing["omega"]), crossing["state"]
        lo, hi = row.omega_range
        # the row's own stopping rules (state bound, fit domain) on a window of its range
        cont = row.continuation(n, omega_range=(max(lo, omega - LOCAL_WINDOW),
                                                min(hi, omega + LOCAL_WINDOW)))
        # the branch through the crossing itself, both ways from it: corrected there on the
        # hyperplane of fixed Omega, or, at a fold (where M - I is singular and no orbit lies on
        # one side), on the one normal to the fold's null vector (v, 0)
        x = np.append(np.asarray(state, dtype=np.float64), omega)
        direction = np.zeros(x.size)
        direction[-1] = 1.0
        if crossing["kind"] == FOLD_CURVE:
            ev = stroboscopic_map(row.mesh_field(omega), state, n, options=row.settings.options)
            if ev.status == 0:
                null = np.linalg.svd(ev.monodromy - np.eye(x.size - 1))[2][-1]
                direction = np.append(null, 0.0)
        first, _ = cont.correct(x, direction)
        if first is None:
            return []
        halves = []
        for sense in (1.0, -1.0):
            start = dataclasses.replace(first, tangent=sense * first.tangent)
            halves.append(cont.run(start).points)
        # one branch in arclength order: the second half reversed, its tangents turned with it
        back = [dataclasses.replace(p, tangent=-p.tangent) for p in reversed(halves[1][1:])]
        branch = Branch(n, back + halves[0])
        return [_as_checked(bp) for bp in row.detect_on(branch, cont) if bp.kind in CURVE_OF_KIND]

    def row_crossings(self, e_a: float) -> list[dict]:
        """Every curve's crossings of the row ``e_a``, each with the minimal period ``m`` of its
        orbit. A period-``n`` curve that ran onto an orbit of period ``m < n`` crosses as a
        bifurcation of that orbit: a grazing as a grazing, a fold or doubling as what the
        multipliers of ``P^m`` say (``det(M_m^(n/m) - I) = 0`` where a multiplier of ``M_m`` is
        +1, a fold, or -1, a doubling; a pair of complex ``n/m``-th roots of unity is no
        codimension-one point of the period-``m`` orbit, and the crossing is not checked)."""
        out = []
        for ci, (curve, _, _) in enumerate(self.curves):
            flank = "" if curve.kind != GRAZING_CURVE else ("+b" if curve.level > 0 else "-b")
            for p in self.crossings(ci, e_a):
                kind, period = curve.kind, curve.n
                if period > 1:
                    field_ = self.make_field(p.omega, e_a)
                    period = minimal_period(field_, _Orbit(curve.n, p.state),
                                            options=self.study.settings.options)
                    if period < curve.n and kind != GRAZING_CURVE:
                        kind = self._kind_of_shorter(field_, p.state, period)
                        if kind is None:
                            continue
                out.append({"curve": ci, "kind": kind, "period": period, "flank": flank,
                            "omega": p.omega, "state": p.state.copy()})
        return out

    def _kind_of_shorter(self, field_, state, m: int) -> str | None:
        """Fold, doubling or neither (None) of the period-``m`` orbit through ``state``, by the
        multiplier of ``P^m`` nearest +1 or -1 (within :data:`NON_SMOOTH_MULTIPLIER`)."""
        ev = stroboscopic_map(field_, state, m, options=self.study.settings.options)
        if ev.status != 0:
            return None
        mu = np.linalg.eigvals(ev.monodromy)
        for target, kind in ((1.0, FOLD_CURVE), (-1.0, DOUBLING_CURVE)):
            if np.min(np.abs(mu - target)) <= NON_SMOOTH_MULTIPLIER:
                return kind
        return None

    def _tangencies(self, a, crossings, e_a) -> dict:
        """The distance to tangency of the orbit at a located grazing and at the nearest curve
        crossing (:meth:`tangency_gap`)."""
        c = min((c for c in crossings if _same(a, c)), key=lambda c: abs(c["omega"] - a["omega"]))
        level = flank_level(a["flank"], self.b)
        return {"tangency_gap_located": self.tangency_gap(a["omega"], e_a, a["state"],
                                                          a["period"], level),
                "tangency_gap_curve": self.tangency_gap(c["omega"], e_a, c["state"],
                                                        c["period"], level)}

    def on_traced_branch(self, branches: pd.DataFrame, crossing: dict, e_a: float) -> bool:
        """Whether the orbit of a curve crossing lies on a branch the row traced: a segment of
        a branch of its period bracketing its Omega whose interpolated section state is within
        :data:`ON_BRANCH` (relative) of an iterate of the crossing's orbit."""
        n, omega = crossing["period"], crossing["omega"]
        u = np.asarray(crossing["state"], dtype=np.float64)
        iterates = [u]
        if n > 1:
            traj = integrate_periods(self.make_field(omega, e_a), u, n_record=n - 1,
                                     options=self.study.settings.options)
            iterates += list(traj.poincare[: n - 1])
        scale = ON_BRANCH * (1.0 + float(np.max(np.abs(u))))
        for _, b in branches[branches["period"] == n].groupby("branch"):
            w = b["omega"].to_numpy()
            z = b[["d", "d_rate"]].to_numpy()
            for k in np.nonzero((w[:-1] - omega) * (w[1:] - omega) <= 0)[0]:
                f = 0.0 if w[k + 1] == w[k] else (omega - w[k]) / (w[k + 1] - w[k])
                guess = (1 - f) * z[k] + f * z[k + 1]
                if any(np.max(np.abs(guess - it)) <= scale for it in iterates):
                    return True
        return False

    def check_row(self, located: pd.DataFrame, e_a: float, row: str,
                  branches: pd.DataFrame | None = None) -> dict:
        """Both directions of the check on one bifurcation table at ``e_a``: each located point
        of a curve's kind and period on a curve within :data:`MATCH_TOLERANCE` in Omega, and
        each crossing of the row by a curve a located point of the table (or one the row
        detected without locating it). Points detected but not located are listed apart."""
        crossings = self.row_crossings(e_a)
        points = []
        for r in located.itertuples(index=False):
            if CURVE_OF_KIND.get(r.kind) is None or int(r.period) not in self.periods:
                continue
            points.append(_checked(r.kind, int(r.period), r.flank, float(r.omega),
                                   bool(r.located), complex(getattr(r, "multiplier_re", math.nan),
                                                            getattr(r, "multiplier_im", 0.0)),
                                   np.array([r.d, r.d_rate])))

        # a point the row detected but did not locate (its bisection stopped short of omega_tol,
        # often a turn of the tangent after a corrector jump, with the stability unchanged) is
        # listed, not checked: its Omega is not a located one
        not_located = [{k: v for k, v in a.items() if k != "state"} for a in points
                       if not a["located"]]
        off_curve, unmatched, off = [], [], set()
        for a in (a for a in points if a["located"]):
            gaps = [abs(a["omega"] - c["omega"]) for c in crossings if _same(a, c)]
            gap = min(gaps) if gaps else math.inf
            if gap > MATCH_TOLERANCE:
                off.add(id(a))
                entry = {**a, "nearest_crossing": None if math.isinf(gap) else gap}
                if a["kind"] == GRAZING_CURVE and not math.isinf(gap):
                    entry.update(self._tangencies(a, crossings, e_a))
                off_curve.append(entry)
        for c in crossings:
            gaps = [abs(a["omega"] - c["omega"]) for a in points if _same(a, c)]
            gap = min(gaps) if gaps else math.inf
            if gap > MATCH_TOLERANCE:
                entry = {**c, "nearest_located": None if math.isinf(gap) else gap}
                if branches is not None:
                    entry["on_traced_branch"] = self.on_traced_branch(branches, c, e_a)
                if branches is not None and not entry["on_traced_branch"]:
                    local = [abs(a["omega"] - c["omega"]) for a in self.located_locally(c, e_a)
                             if a["located"] and _same(a, c)]
                    entry["located_locally"] = bool(local) and min(local) <= MATCH_TOLERANCE
                unmatched.append(entry)
        located_points = len(points) - len(not_located)
        at_grazing = [{k: v for k, v in a.items() if k != "state"} for a in points
                      if a["located"] and a["at_grazing"] and id(a) not in off]
        return {"row": row, "e_a": float(e_a), "located_points": located_points,
                "located_on_curve": located_points - len(off_curve), "off_curve": off_curve,
                "at_grazing": at_grazing,
                "detected_not_located": not_located,
                "curve_crossings": len(crossings),
                "crossings_located": len(crossings) - len(unmatched),
                "crossings_not_located_on_traced_branch": sum(
                    bool(u.get("on_traced_branch")) for u in unmatched),
                "crossings_located_locally": sum(
                    bool(u.get("located_locally")) for u in unmatched),
                "crossings_not_located": unmatched}


def _checked(kind: str, period: int, flank, omega: float, located: bool, multiplier: complex,
             state) -> dict:
    """A located point as the row check compares it with the curves' crossings. A fold or
    doubling whose multiplier jumped across +-1 (further than NON_SMOOTH_MULTIPLIER from it, at a
    grazing) is a border collision, which lies on the grazing curve, not on a fold or doubling
    curve (``at_grazing``)."""
    curve_kind = CURVE_OF_KIND[kind]
    target = {FOLD_CURVE: 1.0, DOUBLING_CURVE: -1.0}.get(curve_kind)
    return {"kind": curve_kind, "period": period,
            "flank": str(flank) if curve_kind == GRAZING_CURVE and isinstance(flank, str) else "",
            "omega": omega, "located": located, "source_kind": kind, "state": state,
            "at_grazing": target is not None and abs(multiplier - target) > NON_SMOOTH_MULTIPLIER}


def _as_checked(bp) -> dict:
    return _checked(bp.kind, bp.n, bp.flank, bp.omega, bp.located, bp.multiplier, bp.state)


def _same(a: dict, c: dict) -> bool:
    """Whether located point ``a`` and curve crossing ``c`` are of one kind and period."""
    if a["period"] != c["period"]:
        return False
    if a.get("at_grazing") and c["kind"] == GRAZING_CURVE:
        return True  # a fold or doubling at a kink is a point of the grazing curve
    return a["kind"] == c["kind"] and a["flank"] == c["flank"]


class _Orbit(NamedTuple):
    """An orbit as :func:`.shooting.minimal_period` reads it."""

    n: int
    state: np.ndarray
