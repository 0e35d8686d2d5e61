"""The stable sheets of the traced branches: the periodic attractors, each with the name the basin
legends, the continuation figure and the sweep-jump list share, and the reason each one ends.

A **stable sheet** is a maximal run of stable points of one branch (in arclength order), extended
into a neighbouring segment whose other end is unstable up to the located bifurcation inside it
(a fold, doubling or border collision, from ``bifurcation_points_<system>.csv``). Each sheet has
two **ends**, one per arclength direction: that located point, or the end of the branch itself
with the reason its half ended (``branch_message``), or, where the stability changes between two
branch points without a located point, the stable point next to it (``unlocated``). Its **name**
is ``P<period> b<branch>`` and, where the branch has several stable sheets, their rank by the
largest ``|D|`` on the orbit: ``lower``/``upper``, ``lower``/``middle``/``upper``, or ``s1``,
``s2``, ... (the S-shaped resonance of a softening or hardening branch has a lower and an upper
stable sheet over the same Omega interval).

A sheet that ends where its branch joined another branch's orbit (``joined branch k``) goes on
as a sheet of that branch: the two are one **attractor** (:func:`attractor_ids`).

End reasons (:func:`end_reason`) say whether the end is a bifurcation that takes the attractor
away (``explains``): a located fold, doubling or border collision with a stable side; a branch
born at a doubling (its first point is the doubling, located on the parent); a doubled branch
that returned to its shorter orbit ("period fell", "ran onto its own orbit": the vertex of a
doubling); an end for a numerical or bookkeeping reason (the Omega range, a failed corrector,
``max_points``, a stall, the state bound, the fit domain) explains nothing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

from replicate.analysis.orbits.kinds import (
    BORDER_COLLISION,
    BRANCH_POINT,
    FOLD,
    GRAZING,
    PERIOD_DOUBLING,
)

#: the message of a branch half that ended on another branch's orbit (GearOrbitStudy._traced_already)
JOINED = re.compile(r"joined branch (\d+) at Omega")
#: the doubling a doubled branch's end names (GearOrbitStudy._end_reason, _traced_already)
LOCATED = re.compile(r"located at Omega = ([0-9.]+)")
#: located kinds at which a sheet can end (a stability change on the branch)
ENDING_KINDS = (FOLD, PERIOD_DOUBLING, BORDER_COLLISION, GRAZING, BRANCH_POINT)
#: the kind of the end of a sheet where its isola closes (no end: the sheet goes on round it)
CLOSED = "closed"
#: ranks of a branch's stable sheets by their largest |D|, for two and three sheets
_RANK_NAMES = {2: ("lower", "upper"), 3: ("lower", "middle", "upper")}


@dataclass(frozen=True)
class SheetEnd:
    """One end of a stable sheet: its Omega, what it is (``kind``: a located kind, ``branch
    end`` or ``unlocated``), a readable ``reason``, whether it takes the attractor away
    (``explains``) and, for a join, the branch joined (``joined``, else -1)."""

    omega: float
    kind: str
    reason: str
    explains: bool
    joined: int = -1


@dataclass(frozen=True)
class Sheet:
    """A stable sheet (module docstring): branch points ``first..last`` (arclength positions),
    ``lo``/``hi`` its Omega span (to its ends), ``abs_d_max`` its largest ``|D|`` and its two
    ends in arclength order."""

    branch: int
    period: int
    first: int
    last: int
    lo: float
    hi: float
    abs_d_max: float
    ends: tuple[SheetEnd, SheetEnd]
    name: str = ""


def end_messages(message: str, origin: str) -> tuple[str, str]:
    """The messages of a branch's first and last point: the joined branch runs from the end of
    its downward half to the end of its upward half, and ``branch_message`` joins the halves'
    messages in that order (``"; "``); a branch born at a doubling has one half, from its birth
    (its first point, message ``""``) along the switching tangent."""
    messages = str(message).split("; ")
    if str(origin).startswith("doubling at"):
        return "", messages[0]
    return messages[0], messages[-1] if len(messages) > 1 else ""


def branch_end(message: str, origin: str, omega: float, at_birth: bool) -> SheetEnd:
    """The :class:`SheetEnd` of a branch's own end, from the half's message (or its origin)."""
    if at_birth:
        return SheetEnd(omega, "branch end", f"born at the {origin}", True)
    joined = JOINED.match(message)
    if joined:
        return SheetEnd(omega, "branch end", message, False, int(joined.group(1)))
    # the vertex of a doubled branch, at the shorter orbit's doubling (located on that orbit
    # when the branch ended, GearOrbitStudy._shorter_doubling; an end whose doubling was not
    # located there explains nothing)
    vertex = (message.startswith("period fell") or message.startswith("ran onto its own orbit")) \
        and "not located" not in message
    located = LOCATED.search(message) if vertex else None
    # the attractor ends at the vertex itself, which a step passing it may leave up to a step
    # beyond the branch's last point
    at = float(located.group(1)) if located else omega
    return SheetEnd(at, "branch end", message or "end of the branch", vertex)


def end_reason(kind: str, omega: float, stable_before: bool, stable_after: bool) -> SheetEnd:
    """The :class:`SheetEnd` at a located bifurcation point."""
    return SheetEnd(float(omega), kind, f"{kind} at Omega = {omega:.6f}",
                    bool(stable_before != stable_after))


def _abs_d(rows: pd.DataFrame) -> np.ndarray:
    if "d_max" in rows and "d_min" in rows:
        return np.maximum(np.abs(rows["d_max"].to_numpy(float)), np.abs(rows["d_min"].to_numpy(float)))
    return np.full(len(rows), np.nan)


def _located_in(points: pd.DataFrame | None, k: int, om_a: float, om_b: float, st_a: bool,
                st_b: bool, d_a: float, d_b: float):
    """The located stability change inside segment ``k`` (points ``a = k``, ``b = k + 1``), or
    None: a point of an ending kind whose sides are the segment's, on that segment (the table's
    ``segment``; a table without it: within :data:`FALLBACK_REACH` of the segment's Omega span,
    since a fold lies beyond both of its segment's ends); of several, the one whose D is nearest
    the segment's interpolated D."""
    if points is None or not len(points) or "stable_before" not in points:
        return None
    sel = points[points["kind"].isin(ENDING_KINDS)
                 & (points["stable_before"].astype(bool) == st_a)
                 & (points["stable_after"].astype(bool) == st_b)]
    if "segment" in sel:
        sel = sel[sel["segment"] == k]
    else:
        lo, hi = min(om_a, om_b) - FALLBACK_REACH, max(om_a, om_b) + FALLBACK_REACH
        sel = sel[(sel["omega"] >= lo) & (sel["omega"] <= hi)]
    if not len(sel):
        return None
    if len(sel) > 1:
        if "d" in sel and np.isfinite(d_a) and np.isfinite(d_b):
            w = (sel["omega"].to_numpy() - om_a) / (om_b - om_a) if om_b != om_a else 0.0
            gap = np.abs(sel["d"].to_numpy() - ((1 - w) * d_a + w * d_b))
        else:
            gap = np.abs(sel["omega"].to_numpy() - 0.5 * (om_a + om_b))
        return sel.iloc[int(np.argmin(gap))]
    return sel.iloc[0]


#: how far beyond its segment's Omega span a located point may lie in a bifurcation table
#: without the ``segment`` column (the default ``max_omega_step``)
FALLBACK_REACH = 0.005


def branch_sheets(rows: pd.DataFrame, points: pd.DataFrame | None) -> list[Sheet]:
    """The stable sheets of one branch (its rows of the branch table; ``points``: the located
    bifurcation points of that branch)."""
    rows = rows.sort_values("point")
    branch, period = int(rows["branch"].iloc[0]), int(rows["period"].iloc[0])
    om = rows["omega"].to_numpy(float)
    st = rows["stable"].to_numpy().astype(bool)
    d = rows["d"].to_numpy(float) if "d" in rows else np.full(om.size, np.nan)
    abs_d = _abs_d(rows)
    message = str(rows["branch_message"].iloc[0]) if "branch_message" in rows else ""
    origin = str(rows["origin"].iloc[0]) if "origin" in rows else ""
    first_msg, last_msg = end_messages(message, origin)
    born = origin.startswith("doubling at")
    closed = message.startswith("closed on itself")
    sheets = []
    k = 0
    while k < om.size:
        if not st[k]:
            k += 1
            continue
        first = k
        while k + 1 < om.size and st[k + 1]:
            k += 1
        last = k
        k += 1
        ends = []
        for at, step in ((first, -1), (last, 1)):
            beyond = at + step
            if not 0 <= beyond < om.size:
                if closed:
                    # an isola's two ends are one orbit: the sheet goes on round it
                    ends.append(SheetEnd(float(om[at]), CLOSED, "the isola closes", False, branch))
                    continue
                message = first_msg if step < 0 else last_msg
                ends.append(branch_end(message, origin, om[at], born and step < 0))
                continue
            a, b = (beyond, at) if step < 0 else (at, beyond)
            p = _located_in(points, a, om[a], om[b], st[a], st[b], d[a], d[b])
            if p is None:
                ends.append(SheetEnd(float(om[at]), "unlocated",
                                     f"stability changes between branch points {a} and {b} "
                                     f"(Omega {om[a]:.6f}, {om[b]:.6f}), not located", False))
            else:
                ends.append(end_reason(p["kind"], p["omega"], p["stable_before"], p["stable_after"]))
        span = [om[first], om[last], ends[0].omega, ends[1].omega]
        sheets.append(Sheet(branch, period, first, last, min(span), max(span),
                            float(np.nanmax(abs_d[first:last + 1])) if np.isfinite(abs_d).any()
                            else float("nan"), (ends[0], ends[1])))
    return _named(sheets, wraps=len(sheets) > 1 and _wraps(sheets))


def _wraps(sheets: list[Sheet]) -> bool:
    """The first and the last sheet of an isola meet where it closes: one sheet."""
    return sheets[0].ends[0].kind == CLOSED and sheets[-1].ends[1].kind == CLOSED


def _named(sheets: list[Sheet], wraps: bool = False) -> list[Sheet]:
    """The sheets with their names (module docstring): ranked by their largest |D|, the two
    pieces of a sheet round an isola's closing point (``wraps``) as one."""
    if not sheets:
        return sheets
    base = f"P{sheets[0].period} b{sheets[0].branch}"
    units = [[i] for i in range(len(sheets))]
    if wraps:
        units = [[0, len(sheets) - 1]] + units[1:-1]
    if len(units) == 1:
        return [_with_name(s, base) for s in sheets]
    amplitude = [max(sheets[i].abs_d_max for i in unit) for unit in units]
    ranked = all(np.isfinite(amplitude))
    # without the orbits' D (a slim branch table) the sheets are numbered in arclength order
    order = sorted(range(len(units)), key=lambda u: (amplitude[u] if ranked else 0.0, u))
    numbered = tuple(f"s{r + 1}" for r in range(len(units)))
    words = _RANK_NAMES.get(len(units), numbered) if ranked else numbered
    names = {i: words[r] for r, u in enumerate(order) for i in units[u]}
    return [_with_name(s, f"{base} {names[i]}") for i, s in enumerate(sheets)]


def _with_name(sheet: Sheet, name: str) -> Sheet:
    from dataclasses import replace

    return replace(sheet, name=name)


def all_sheets(branches: pd.DataFrame, points: pd.DataFrame | None = None) -> dict[int, list[Sheet]]:
    """``{branch: [Sheet, ...]}`` of every traced branch (none for a branch never stable)."""
    if not len(branches):
        return {}
    by_branch = {b: rows for b, rows in points.groupby("branch")} \
        if points is not None and len(points) else {}
    return {int(b): branch_sheets(rows, by_branch.get(b))
            for b, rows in branches.groupby("branch", sort=True)}


def sheet_at(sheets: dict[int, list[Sheet]], branch: int, segment: int) -> Sheet | None:
    """The sheet of branch ``branch`` that holds its segment ``segment`` (the interval between
    its points ``segment`` and ``segment + 1``, the membership's ``segment``), or None (a segment
    with two unstable ends). A segment with one stable end belongs to that end's sheet."""
    for s in sheets.get(int(branch), ()):
        if s.first - 1 <= segment <= s.last:
            return s
    return None


def sheet_at_omega(sheets: dict[int, list[Sheet]], branch: int, omega: float,
                   abs_d: float | None = None) -> Sheet | None:
    """The sheet of ``branch`` whose Omega span holds ``omega``; of several (a folded branch),
    the one whose largest ``|D|`` is nearest ``abs_d`` (the orbit's), else the first."""
    found = [s for s in sheets.get(int(branch), ()) if s.lo - 1e-9 <= omega <= s.hi + 1e-9]
    if len(found) > 1 and abs_d is not None and np.isfinite(abs_d):
        found.sort(key=lambda s: abs(s.abs_d_max - abs_d))
    return found[0] if found else None


def _sheet_stopped_short(sheets: dict[int, list[Sheet]], branch: int, omega: float) -> Sheet | None:
    """The sheet of ``branch`` whose end nearest ``omega`` is the branch's own end (a corrector
    that failed, a stall: an end that explains nothing and joins nothing), when no sheet of the
    branch spans ``omega``: the branch stopped short of where another branch found its orbit
    again (e.g. at a grazing, where the corrector's Newton map has a kink), so the join goes on
    from that end. None if the nearest end is a bifurcation or the branch has no sheet."""
    best = None
    for s in sheets.get(int(branch), ()):
        for end in s.ends:
            if best is None or abs(end.omega - omega) < abs(best[1].omega - omega):
                best = (s, end)
    if best is None:
        return None
    sheet, end = best
    return sheet if end.kind == "branch end" and not end.explains and end.joined < 0 else None


def attractor_ids(sheets: dict[int, list[Sheet]]) -> dict[tuple[int, int], int]:
    """``{(branch, first): id}``: sheets joined along a branch join (an end ``joined branch k``
    whose Omega lies on a sheet of branch ``k``, or beyond branch ``k``'s sheets where that
    branch stopped short, :func:`_sheet_stopped_short`) share an id, every other sheet has its
    own."""
    keys = [(s.branch, s.first) for ss in sheets.values() for s in ss]
    parent = {k: k for k in keys}

    def find(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for ss in sheets.values():
        for s in ss:
            for end in s.ends:
                if end.joined < 0:
                    continue
                other = ss[0] if end.kind == CLOSED else (
                    sheet_at_omega(sheets, end.joined, end.omega)
                    or _sheet_stopped_short(sheets, end.joined, end.omega))
                if other is not None:
                    parent[find((s.branch, s.first))] = find((other.branch, other.first))
    roots = sorted({find(k) for k in keys})
    ids = {r: i for i, r in enumerate(roots)}
    return {k: ids[find(k)] for k in keys}


def sheet_table(sheets: dict[int, list[Sheet]]) -> pd.DataFrame:
    """One row per sheet: name, branch, period, its points, Omega span, largest |D| and both
    ends (Omega, kind, reason, explains)."""
    rows = []
    for ss in sheets.values():
        for s in ss:
            row = {"name": s.name, "branch": s.branch, "period": s.period, "first_point": s.first,
                   "last_point": s.last, "omega_lo": s.lo, "omega_hi": s.hi,
                   "abs_d_max": s.abs_d_max}
            for side, end in zip(("start", "end"), s.ends):
                row |= {f"{side}_omega": end.omega, f"{side}_kind": end.kind,
                        f"{side}_reason": end.reason, f"{side}_explains": end.explains}
            rows.append(row)
    return pd.DataFrame(rows)
