"""Detection and location of bifurcations along a continued branch, and branch switching at a
period doubling.

Between two consecutive branch points a sign change of a test function (:mod:`.floquet`) marks
a bifurcation, which is then located by bisection in arclength: each trial point is the
pseudo-arclength corrector's solution on the hyperplane ``t_a . (x - x_a - s t_a) = 0``, so every
trial is a true orbit of the branch (Seydel 2010, section 5.1; Kuznetsov 2004, section 10.2):

* **fold**: the Omega-component of the tangent changes sign (a real multiplier through +1,
  located on ``det(M - I)``); a sign change of ``det(M - I)`` without the turn is reported as a
  **branch point**;
* **period doubling**: ``det(M + I)`` changes sign;
* **Neimark-Sacker**: the modulus of a complex pair crosses 1;
* **grazing**: the number of crossings of a contact boundary (``D = +b`` or ``D = -b``) per
  period changes, i.e. a local extremum of ``D`` touches the boundary (any extremum, not only the
  global ones: the crossing count sees each). For the piecewise-linear System A this is a
  border collision of the orbit with a switching surface; the multipliers are continuous there
  (the field is continuous, the saltation matrices are the identity) but not smooth, and the
  branch may lose or gain stability at the grazing point itself without any multiplier passing
  smoothly through the unit circle. Such points are reported with ``kind = "border_collision"``
  (stability differs on the two sides of the located grazing), the others as ``"grazing"``.
  The count brackets a grazing late (a pair of crossings inside one integrator step is not
  seen), so the bracket is then refined on the tangency condition itself (:mod:`.grazing`).

Location stops when the bracket is shorter than ``omega_tol`` in Omega (default 1e-7, so the
located Omega is good to better than 1e-6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from replicate.analysis.orbits.continuation import Branch, BranchPoint, Continuation
from replicate.analysis.orbits.floquet import (
    complex_pair_modulus,
    doubling_test,
    fold_test,
    is_stable,
    multipliers,
)
from replicate.analysis.orbits.grazing import LocatedGrazing, OrbitExtrema, cyclic_offset
from replicate.analysis.orbits.kinds import (  # noqa: F401 - re-exported: the kinds' old home
    BORDER_COLLISION,
    BRANCH_POINT,
    FOLD,
    GRAZING,
    KINDS,
    NEIMARK_SACKER,
    PERIOD_DOUBLING,
)
from replicate.analysis.orbits.shooting import stroboscopic_map



@dataclass
class BifurcationPoint:
    """A located bifurcation on branch ``branch_index`` between its points ``index`` and
    ``index + 1``. ``multiplier``: the critical one (nearest +1 for a fold, -1 for a doubling,
    largest modulus otherwise); ``flank``: ``+b``/``-b`` for a grazing; ``stable_before``/
    ``stable_after``: stability on the two sides (in arclength order); ``located``: the bracket
    reached ``omega_tol``."""

    kind: str
    omega: float
    n: int
    state: np.ndarray
    multiplier: complex
    index: int
    branch_index: int = -1
    flank: str = ""
    stable_before: bool = False
    stable_after: bool = False
    located: bool = True
    bracket: float = math.nan


def _stable(point: BranchPoint, extra_modulus: float) -> bool:
    return is_stable(np.append(multipliers(point.monodromy), extra_modulus))


def _critical(mu, target):
    return complex(mu[np.argmin(np.abs(mu - target))])


class Locator:
    """Bisection in arclength between two branch points for a change of ``key(point)``."""

    def __init__(self, continuation: Continuation, omega_tol: float = 1e-7,
                 max_bisections: int = 60):
        self.continuation = continuation
        self.omega_tol = omega_tol
        self.max_bisections = max_bisections

    def bisect(self, a: BranchPoint, b: BranchPoint, key: Callable[[BranchPoint], object]):
        """``(lo, hi, located)``: corrected points on either side of the change of ``key``
        (a trial point whose corrector fails or whose ``key`` is None ends it, not located)."""
        t = a.tangent
        s_hi = float(t @ (b.x - a.x))
        lo, hi = a, b
        s_lo = 0.0
        key_lo = key(a)
        for _ in range(self.max_bisections):
            if abs(hi.omega - lo.omega) < self.omega_tol and abs(s_hi - s_lo) < 1e-3:
                return lo, hi, True
            s_mid = 0.5 * (s_lo + s_hi)
            mid, _ = self.continuation.correct(a.x + s_mid * t, t)
            key_mid = None if mid is None else key(mid)
            if key_mid is None:
                return lo, hi, False
            if key_mid == key_lo:
                lo, s_lo = mid, s_mid
            else:
                hi, s_hi = mid, s_mid
        return lo, hi, abs(hi.omega - lo.omega) < self.omega_tol


def detect(branch: Branch, continuation: Continuation,
           crossings: Callable[[BranchPoint], tuple] | None = None,
           extra_modulus: float = 0.0, omega_tol: float = 1e-7,
           tangency: Callable[..., LocatedGrazing | None] | None = None,
           extrema: Callable[[BranchPoint], OrbitExtrema | None] | None = None,
           levels: dict[str, float] | None = None,
           refine: Callable[[BranchPoint, float], object] | None = None
           ) -> list[BifurcationPoint]:
    """All bifurcation points between consecutive points of ``branch``.

    ``crossings(point)`` returns the number of crossings of each contact boundary per period
    (``(n_plus, n_minus)``), for grazing; ``extra_modulus`` is the largest modulus of the
    multipliers not in ``point.monodromy`` (the gear model's axial ones), for stability.
    ``tangency(point, flank, t_start)``: the grazing of ``flank`` located on the tangency
    condition from a point of the bracket (:func:`.grazing.locate_grazing`, from the extremum
    at time ``t_start``, or, if None, the one nearest the level); where it returns one, the
    grazing is that point (the count brackets it late: module docstring of :mod:`.grazing`),
    else the bracket.
    ``extrema(point)`` (with ``levels``, the level of each flank): the orbit's extrema. A
    grazing is then an extremum that changes side of a level between two points, each one
    located, where the crossing count sees only the net change (two extrema crossing the level
    the opposite ways inside one step leave it unchanged).
    ``refine(point, target)``: a fold (``target = +1``) or doubling (``-1``) solved on its
    defining system from a point of its bracket
    (:func:`.two_parameter.locate_multiplier_point`), taken where the bisection's critical
    multiplier is further than :data:`NON_SMOOTH_MULTIPLIER` from the target and the solution
    is near (the bisection's corrector can jump between the two sheets next to a sharp fold).
    After the changes between two points are located, the stretches between the points that
    located them are tested again: two changes of one test inside a step (a doubling, a
    grazing, and back through -1) cancel at the step's ends but not at the grazing's.
    """
    scan = _Scan(continuation, branch.n, crossings, extra_modulus, omega_tol, tangency, extrema,
                 levels, refine)
    found = []
    pts = branch.points
    for i in range(len(pts) - 1):
        found.extend(scan.between(pts[i], pts[i + 1], i))
    found.sort(key=lambda bp: (bp.index, bp.omega))
    return found


def _sign(v) -> bool:
    return bool(v > 0)


def _doubling_key(p: BranchPoint):
    return _sign(doubling_test(p.monodromy))


def _fold_key(p: BranchPoint):
    return _sign(fold_test(p.monodromy)), _sign(p.tangent[-1])


def _pair_key(p: BranchPoint):
    return is_stable(complex_pair_modulus(multipliers(p.monodromy)))


#: a located fold or doubling whose critical multiplier is further than this from +1 or -1
#: did not see it pass through: the multiplier jumped across (System A at a grazing, where its
#: Jacobian jumps: a border collision) or the bisection's corrector changed sheet
NON_SMOOTH_MULTIPLIER = 1e-2
#: a fold or doubling solved on its defining system is taken within this of the bisection's
REFINE_REACH = 1e-4
#: across a grazing's bracket (to ``omega_tol``) the extremum's time moves by less than this
#: fraction of the orbit's span, or the change of side was another extremum's, not a grazing
SAME_EXTREMUM = 1e-2


class _Scan:
    """The tests of :func:`detect` between two points of a branch, and their location."""

    #: how many times the stretches between located points are tested again
    MAX_DEPTH = 3

    def __init__(self, continuation, n, crossings, extra_modulus, omega_tol, tangency, extrema,
                 levels, refine=None):
        self.locator, self.n, self.refine = Locator(continuation, omega_tol), n, refine
        self.crossings, self.extra_modulus, self.omega_tol = crossings, extra_modulus, omega_tol
        self.tangency, self.extrema = tangency, extrema
        self.levels = levels or {}
        if extrema is not None and not self.levels:
            raise ValueError("`extrema` needs the `levels` of the flanks, got none")

    def between(self, a: BranchPoint, b: BranchPoint, index: int, depth: int = 0):
        """The located points between ``a`` and ``b``, and those the stretches between the
        points that located them hold (to :attr:`MAX_DEPTH`; the grazings are complete at the
        first level where the extrema are given, and the stretches are tested for the
        multipliers' changes only)."""
        located = self._changes(a, b, index, top=depth == 0)
        found = [bp for bp, _, _ in located]
        if depth >= self.MAX_DEPTH or not located:
            return found
        t = a.tangent
        brackets = {(id(lo), id(hi)) for _, lo, hi in located}
        nodes = [a, b] + [q for _, lo, hi in located for q in (lo, hi)]
        nodes.sort(key=lambda q: float(t @ (q.x - a.x)))
        for p, q in zip(nodes[:-1], nodes[1:]):
            if p is q or (id(p), id(q)) in brackets or float(t @ (q.x - p.x)) <= 0.0:
                continue
            for bp in self.between(p, q, index, depth + 1):
                if not any(_same_point(bp, old, 10.0 * self.omega_tol) for old in found):
                    found.append(bp)
        return found

    def _changes(self, a, b, index, top):
        """``(point, lo, hi)`` of each test that changes between ``a`` and ``b`` (the grazings
        only if ``top``)."""
        out = []
        n = self.n
        if _doubling_key(a) != _doubling_key(b):
            lo, hi, ok = self.locator.bisect(a, b, _doubling_key)
            out.append((self._refined(self._point(PERIOD_DOUBLING, lo, hi, ok, index, n, -1.0),
                                      hi, -1.0), lo, hi))
        if _fold_key(a) != _fold_key(b):
            turned = _sign(a.tangent[-1]) != _sign(b.tangent[-1])
            kind = FOLD if turned else BRANCH_POINT
            if _sign(fold_test(a.monodromy)) != _sign(fold_test(b.monodromy)):
                key = lambda p: _sign(fold_test(p.monodromy))  # noqa: E731
            else:
                key = lambda p: _sign(p.tangent[-1])  # noqa: E731
            lo, hi, ok = self.locator.bisect(a, b, key)
            bp = self._point(kind, lo, hi, ok, index, n, 1.0)
            out.append((self._refined(bp, hi, 1.0) if kind == FOLD else bp, lo, hi))
        ma, mb = (complex_pair_modulus(multipliers(p.monodromy)) for p in (a, b))
        # the pair's own crossing of the unit circle: the stability rule applied to it alone
        if math.isfinite(ma) and math.isfinite(mb) and is_stable(ma) != is_stable(mb):
            lo, hi, ok = self.locator.bisect(a, b, _pair_key)
            out.append((self._point(NEIMARK_SACKER, lo, hi, ok, index, n, None), lo, hi))
        if top:
            out.extend(self._grazings(a, b, index))
        return out

    def _grazings(self, a, b, index, depth=0):
        out = []
        ea = eb = None
        if self.extrema is not None:
            ea, eb = self.extrema(a), self.extrema(b)
        pairing = ea.matched(eb) if ea is not None and eb is not None else None
        if pairing is not None:
            for flank, level in self.levels.items():
                changed = np.nonzero((ea.values > level) != (eb.values[pairing] > level))[0]
                found = [self._extremum_grazing(a, b, index, flank, level, ea, int(j))
                         for j in changed]
                out += [x for x in found if x is not None]
                if any(x is None for x in found):
                    # an extremum the bisection could not follow: the count's bracket, so that
                    # the grazing is listed (unlocated if it is), not lost
                    for extra in self._count_grazings(a, b, index, flanks=(flank,)):
                        if not any(_same_point(extra[0], x[0], 10.0 * self.omega_tol)
                                   for x in out):
                            out.append(extra)
            return out
        if ea is not None and eb is not None and depth < self.MAX_DEPTH:
            # a pair of extrema is born or dies between a and b (where D has an inflection
            # with a horizontal tangent): on either side of it the extrema pair up again
            lo, hi, _ = self.locator.bisect(a, b, lambda p: self._extremum_count(p))
            if lo is not a or hi is not b:
                out = self._grazings(a, lo, index, depth + 1) + self._grazings(hi, b, index,
                                                                                depth + 1)
                return out + self._count_grazings(lo, hi, index)
        return self._count_grazings(a, b, index)

    def _extremum_count(self, p):
        e = self.extrema(p)
        return None if e is None else e.values.size

    def _count_grazings(self, a, b, index, flanks=("+b", "-b")):
        """Grazings bracketed by a change of the crossing count of ``flanks`` (the order of
        ``crossings``: ``+b``, ``-b``)."""
        out = []
        if self.crossings is None:
            return out
        ca, cb = self.crossings(a), self.crossings(b)
        for k, flank in enumerate(("+b", "-b")):
            if flank not in flanks or ca[k] == cb[k]:
                continue
            lo, hi, ok = self.locator.bisect(a, b, lambda p, k=k: self.crossings(p)[k])
            out.append((self._grazing(lo, hi, ok, index, flank, None), lo, hi))
        return out

    def _extremum_grazing(self, a, b, index, flank, level, ea, j):
        """The grazing of extremum ``j`` of ``a``'s orbit, which is on the other side of
        ``level`` at ``b``: bisection on the side of the extremum nearest its time."""
        t_j, maximum = float(ea.times[j]), bool(ea.is_maximum[j])

        def side(p):
            e = self.extrema(p)
            k = None if e is None else e.nearest(t_j, maximum)
            return None if k is None else bool(e.values[k] > level)

        if side(a) is None or side(b) == side(a):
            return None  # the nearest extremum in time at b is not the one paired with j
        lo, hi, ok = self.locator.bisect(a, b, side)
        times = []
        for p in (lo, hi):
            e = self.extrema(p)
            k = None if e is None else e.nearest(t_j, maximum)
            times.append(None if k is None else float(e.times[k]))
        if None in times:
            return None
        if ok and abs(cyclic_offset(times[1] - times[0], ea.span)) > SAME_EXTREMUM * ea.span:
            # the side changed because the nearest extremum in time became another one, not
            # because one reached the level (its time jumps; one extremum's moves continuously)
            return None
        return self._grazing(lo, hi, ok, index, flank, times[1]), lo, hi

    def _grazing(self, lo, hi, ok, index, flank, t_start):
        stable_lo = _stable(lo, self.extra_modulus)
        stable_hi = _stable(hi, self.extra_modulus)
        kind = BORDER_COLLISION if stable_lo != stable_hi else GRAZING
        bp = self._point(kind, lo, hi, ok, index, self.n, None)
        bp.flank = flank
        exact = None
        if self.tangency is not None:
            exact = self.tangency(hi, flank, t_start)
        if exact is not None:
            bp.omega, bp.state = exact.omega, exact.state
            bp.bracket, bp.located = exact.omega_step, True
        return bp

    def _point(self, kind, lo, hi, ok, index, n, target):
        return _point(kind, lo, hi, ok, index, n, target, self.extra_modulus)

    def _refined(self, bp: BifurcationPoint, hi: BranchPoint, target: float) -> BifurcationPoint:
        """``bp`` solved on its defining system where its multiplier says the bisection
        missed it (:func:`detect`'s ``refine``)."""
        if (self.refine is None or not bp.located
                or abs(bp.multiplier - target) <= NON_SMOOTH_MULTIPLIER):
            return bp
        exact = self.refine(hi, target)
        if exact is None or abs(exact.omega - bp.omega) > REFINE_REACH:
            return bp
        bp.omega, bp.state = exact.omega, exact.state
        bp.multiplier = _critical(multipliers(exact.monodromy), target)
        bp.bracket = exact.omega_step
        return bp


def _same_point(a: BifurcationPoint, b: BifurcationPoint, omega_tol: float) -> bool:
    return a.kind == b.kind and a.flank == b.flank and abs(a.omega - b.omega) <= omega_tol


def _point(kind, lo, hi, ok, index, n, target, extra_modulus) -> BifurcationPoint:
    mu = multipliers(hi.monodromy)
    multiplier = _critical(mu, target) if target is not None else complex(mu[0])
    mid_state = 0.5 * (lo.state + hi.state)
    return BifurcationPoint(
        kind=kind, omega=0.5 * (lo.omega + hi.omega), n=n, state=mid_state,
        multiplier=multiplier, index=index,
        stable_before=_stable(lo, extra_modulus), stable_after=_stable(hi, extra_modulus),
        located=ok, bracket=abs(hi.omega - lo.omega),
    )




def switch_at_doubling(continuation_2n: Continuation, bp: BifurcationPoint,
                       monodromy: np.ndarray, offsets=(1e-3, 3e-3, 1e-2, 3e-2, 1e-1)):
    """A first point of the period-``2n`` branch born at the doubling ``bp``, with its tangent
    pointing away from the doubling.

    As a fixed-point curve of ``P^2n`` the doubled branch crosses the period-``n`` branch at
    ``(u*, Omega*)`` with a tangent ``(v, 0)``, ``v`` the eigenvector of the multiplier -1 of
    the ``n``-fold monodromy (a pitchfork of ``P^2n``; Kuznetsov 2004, section 10.3). The
    predictor ``(u* + h v, Omega*)`` is corrected on the hyperplane orthogonal to ``(v, 0)``,
    with Omega free, for growing ``h`` and both signs, until the corrected orbit is not the
    period-``n`` orbit itself (``|P^n(u) - u| > h / 10``). Returns a :class:`BranchPoint` or
    ``None``.
    """
    mu, vectors = np.linalg.eig(monodromy)
    v = np.real(vectors[:, int(np.argmin(np.abs(mu + 1.0)))])
    v /= np.linalg.norm(v)
    direction = np.append(v, 0.0)
    scale = 1.0 + np.max(np.abs(bp.state))
    settings = continuation_2n.settings
    for offset in offsets:
        h = offset * scale
        for sign_ in (1.0, -1.0):
            x_pred = np.append(bp.state + sign_ * h * v, bp.omega)
            point, _ = continuation_2n.correct(x_pred, direction)
            if point is None:
                continue
            half = stroboscopic_map(continuation_2n.make_field(point.omega), point.state, bp.n,
                                    t0=continuation_2n.t0, options=settings.options,
                                    monodromy=False)
            if half.status == 0 and np.max(np.abs(half.image - point.state)) > 0.1 * h:
                if float(point.tangent[:-1] @ (sign_ * v)) < 0:
                    point.tangent = -point.tangent
                return point
    return None
