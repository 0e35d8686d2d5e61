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
from replicate.analysis.orbits.grazing import LocatedGrazing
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
        """``(lo, hi, located)``: corrected points on either side of the change of ``key``."""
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
            if mid is None:
                return lo, hi, False
            if key(mid) == key_lo:
                lo, s_lo = mid, s_mid
            else:
                hi, s_hi = mid, s_mid
        return lo, hi, abs(hi.omega - lo.omega) < self.omega_tol


def detect(branch: Branch, continuation: Continuation,
           crossings: Callable[[BranchPoint], tuple] | None = None,
           extra_modulus: float = 0.0, omega_tol: float = 1e-7,
           tangency: Callable[[BranchPoint, str], LocatedGrazing | None] | None = None,
           ) -> list[BifurcationPoint]:
    """All bifurcation points between consecutive points of ``branch``.

    ``crossings(point)`` returns the number of crossings of each contact boundary per period
    (``(n_plus, n_minus)``), for grazing; ``extra_modulus`` is the largest modulus of the
    multipliers not in ``point.monodromy`` (the gear model's axial ones), for stability.
    ``tangency(point, flank)``: the grazing of ``flank`` located on the tangency condition from
    a point of the bracket the crossing count gave (:func:`.grazing.locate_grazing`); where it
    returns one, the grazing is that point (the count brackets it late: module docstring of
    :mod:`.grazing`), else the count's bracket.
    """
    locator = Locator(continuation, omega_tol)
    found = []
    pts = branch.points

    def sign(v):
        return bool(v > 0)

    tests = (
        (PERIOD_DOUBLING, lambda p: sign(doubling_test(p.monodromy)), -1.0),
        (FOLD, lambda p: (sign(fold_test(p.monodromy)), sign(p.tangent[-1])), 1.0),
    )
    for i in range(len(pts) - 1):
        a, b = pts[i], pts[i + 1]
        for kind, key, target in tests:
            if key(a) == key(b):
                continue
            if kind == FOLD:
                turned = sign(a.tangent[-1]) != sign(b.tangent[-1])
                kind_here = FOLD if turned else BRANCH_POINT
                key_here = (lambda p: sign(fold_test(p.monodromy))) if \
                    sign(fold_test(a.monodromy)) != sign(fold_test(b.monodromy)) else \
                    (lambda p: sign(p.tangent[-1]))
            else:
                kind_here, key_here = kind, key
            lo, hi, ok = locator.bisect(a, b, key_here)
            found.append(_point(kind_here, lo, hi, ok, i, branch.n, target, extra_modulus))
        ma, mb = (complex_pair_modulus(multipliers(p.monodromy)) for p in (a, b))
        # the pair's own crossing of the unit circle: the stability rule applied to it alone
        if math.isfinite(ma) and math.isfinite(mb) and is_stable(ma) != is_stable(mb):
            lo, hi, ok = locator.bisect(
                a, b, lambda p: is_stable(complex_pair_modulus(multipliers(p.monodromy))))
            found.append(_point(NEIMARK_SACKER, lo, hi, ok, i, branch.n, None, extra_modulus))
        if crossings is not None:
            ca, cb = crossings(a), crossings(b)
            for k, flank in enumerate(("+b", "-b")):
                if ca[k] == cb[k]:
                    continue
                lo, hi, ok = locator.bisect(a, b, lambda p, k=k: crossings(p)[k])
                stable_lo, stable_hi = _stable(lo, extra_modulus), _stable(hi, extra_modulus)
                kind_here = BORDER_COLLISION if stable_lo != stable_hi else GRAZING
                bp = _point(kind_here, lo, hi, ok, i, branch.n, None, extra_modulus)
                bp.flank = flank
                exact = tangency(hi, flank) if tangency is not None else None
                if exact is not None:
                    bp.omega, bp.state = exact.omega, exact.state
                    bp.bracket, bp.located = exact.omega_step, True
                found.append(bp)
    found.sort(key=lambda bp: (bp.index, bp.omega))
    return found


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
