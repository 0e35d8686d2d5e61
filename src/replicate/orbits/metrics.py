"""Summary metrics of the bifurcation analysis: the numbers the claims about jumps, coexisting
attractors, grazing and the Hopf route are judged by (pseudo-branch ``orbits`` of the summary).

Inputs per system: the located bifurcation points (``bifurcation_points_<system>.csv``), the
branch points (``branches_<system>.parquet``), the membership of the sweeps' periodic points
(``membership_<system>.csv``) and the sweep table. Definitions:

* **stable fold**: a fold with exactly one stable side; the branch turns and the stable orbit is
  lost, so a sweep must jump there. These are the model's jumps between periodic attractors. (A
  turning point with stable orbits on both sides is the vertex of a doubled branch at its
  doubling, where the two prongs are one orbit shifted by n periods: no jump.)
* **hysteresis loop**: two consecutive stable folds of one branch with only unstable orbits
  between them (an S-shaped branch: the up sweep jumps at one fold, the down sweep at the other).
* **attractor grazing**: a grazing or border collision with a stable side (a periodic attractor
  whose local extremum of D touches ``+b`` or ``-b``); ``_front`` at ``D = +b`` (contact loss
  begins or ends), ``_back`` at ``D = -b`` (the back flank is reached).
* **coexistence**: at each Omega of the sweep grid, the attractors are the stable orbits of
  every traced branch (a branch folded over that Omega counts once per stable sheet) plus one
  non-periodic attractor if some sweep found chaotic or quasi-periodic motion there. The
  coexistence width is the total grid cell width (``summary.cell_widths``) where that count is
  at least 2.
* **sweep jumps explained**: consecutive points of an up or down sweep, both periodic and on a
  traced branch, whose orbits are not joined along a branch without a fold between them (a jump
  of the sweep); *explained* when a located fold, doubling, grazing/border collision lies within
  ``window`` grid steps on one of the two branches, or one of the branches ends there. Two
  steps are no jump: across the point where one branch ran onto the other's orbit (they are one
  curve of orbits, :func:`branch_joins`), and between a sample the membership placed on the
  parent of a doubling as misread (Newton from it fell onto the parent, next to which the child
  runs) and the child born there, when the sweep read the child's period at both and the
  misread point lies within the child's Omega span (:func:`_misread_child`).
* **ridden fold** (:func:`fold_rides`): a stable fold whose stable sheet (the run of stable
  branch points ending at the fold) carries points of the sweep that approaches it (the up
  sweep for a sheet below the fold's Omega, the down sweep for one above). The sweep must leave
  the sheet at the fold: its last point on the sheet lies within ``window`` grid steps of the
  located fold. A sweep that leaves earlier, or stays beyond, contradicts the located fold. A
  fold that no sweep rides shows no jump in the sweeps (they sit on another attractor there).
"""

from __future__ import annotations

import math
import re
from typing import Sequence

import numpy as np
import pandas as pd

from replicate.orbits.bifurcations import (
    BORDER_COLLISION,
    FOLD,
    GRAZING,
    NEIMARK_SACKER,
    PERIOD_DOUBLING,
)

#: metric name -> (description, unit), in the form of ``replicate.summary.METRICS``
ORBIT_METRICS: dict[str, tuple[str, str]] = {
    "orbit_branches": ("periodic branches traced by continuation", "count"),
    "orbit_stable_folds": ("folds with a stable side: jumps between periodic attractors", "count"),
    "orbit_hysteresis_loops": ("S-shaped branch segments between two stable folds", "count"),
    "orbit_period_doublings": ("located period doublings", "count"),
    "orbit_neimark_sacker": ("located Neimark-Sacker points", "count"),
    "orbit_complex_pair_max": ("largest modulus of a complex pair of mesh multipliers", "modulus"),
    "orbit_grazing": ("grazing points and border collisions on all branches", "count"),
    "orbit_attractor_grazing": ("grazing points and border collisions with a stable side", "count"),
    "orbit_attractor_grazing_front": ("attractor grazing at D = +b", "count"),
    "orbit_attractor_grazing_back": ("attractor grazing at D = -b", "count"),
    "orbit_border_collisions": ("grazing points where the stability changes", "count"),
    "orbit_coexistence_intervals": ("Omega intervals with two or more attractors", "count"),
    "orbit_coexistence_width": ("total width of those intervals", "Omega"),
    "orbit_fraction_coexistence": ("their width as a fraction of the Omega range", "fraction"),
    "orbit_fraction_on_stable_branch": (
        "fraction of the sweeps' periodic points lying on a stable traced branch", "fraction"),
    "orbit_sweep_jumps": ("jumps of the up/down sweeps between two periodic attractors", "count"),
    "orbit_sweep_jumps_explained": ("of those, explained by a located bifurcation", "count"),
    "orbit_stable_folds_ridden": (
        "stable folds whose stable sheet the approaching up or down sweep rode", "count"),
    "orbit_ridden_folds_left_at_fold": (
        "of those, the sweep left the sheet within two grid steps of the located fold", "count"),
}

#: the message of a branch that ended on another branch's orbit (GearOrbitStudy._traced_already)
_JOINED = re.compile(r"joined branch (\d+) at Omega")

RIDE_AT_FOLD, RIDE_LEFT_EARLY, RIDE_PAST_FOLD = "left at the fold", "left early", "past the fold"
NOT_RIDDEN = "not ridden"


def runs(mask: Sequence[bool]) -> list[tuple[int, int]]:
    """Maximal runs of True as inclusive index pairs ``(first, last)``."""
    mask = np.asarray(mask, dtype=bool)
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        elif not m and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(mask) - 1))
    return out


def _stable_sheet(omega: np.ndarray, stable: np.ndarray, fold_omega: float,
                  stable_before: bool) -> list[int]:
    """Branch point positions of the stable run that ends at the fold: the turning point of
    ``omega`` nearest ``fold_omega``, then stable points away from it on the stable side
    (``stable_before``: lower positions). Empty if the branch does not turn or the stable side
    has no branch point (a stable piece shorter than one continuation step)."""
    step = np.diff(omega)
    turns = [t for t in range(1, omega.size - 1) if step[t - 1] * step[t] < 0]
    if not turns:
        return []
    t = min(turns, key=lambda k: abs(omega[k] - fold_omega))
    direction = -1 if stable_before else 1
    k = t if stable[t] else t + direction
    run = []
    while 0 <= k < stable.size and stable[k]:
        run.append(k)
        k += direction
    return run


def fold_rides(points: pd.DataFrame, branches: pd.DataFrame, membership: pd.DataFrame,
               grid_step: float, window: int = 2) -> pd.DataFrame:
    """Per stable fold: the sweep direction that approaches its stable sheet, whether that
    sweep rode the sheet, and where it left it (see the module docstring, *ridden fold*).

    Columns: ``omega``, ``branch``, ``period``, ``approach`` (``up``/``down``, empty when the
    sheet has no branch point), ``ride`` (:data:`RIDE_AT_FOLD`, :data:`RIDE_LEFT_EARLY`,
    :data:`RIDE_PAST_FOLD` or :data:`NOT_RIDDEN`) and ``gap_steps`` (grid steps from the sweep's
    last point on the sheet to the fold, positive before it; NaN when not ridden).
    """
    rows = []
    if not len(points):
        return pd.DataFrame(rows, columns=["omega", "branch", "period", "approach", "ride", "gap_steps"])
    folds = points[(points["kind"] == FOLD) & (points["stable_before"] != points["stable_after"])]
    sweeps = membership[membership["mode"] == "continuation"]
    for f in folds.itertuples(index=False):
        b = branches[branches["branch"] == f.branch].sort_values("point")
        om, st = b["omega"].to_numpy(), b["stable"].to_numpy().astype(bool)
        sheet = _stable_sheet(om, st, f.omega, bool(f.stable_before))
        if not sheet:
            rows.append((f.omega, f.branch, f.period, "", NOT_RIDDEN, math.nan))
            continue
        # a sheet below the fold's Omega is entered by the up sweep, one above by the down sweep
        approach = "up" if np.median(om[sheet[:5]]) < f.omega else "down"
        lo, hi = min(sheet), max(sheet)
        # membership segment k is the branch interval between points k and k + 1
        on = sweeps[(sweeps["direction"] == approach) & (sweeps["branch"] == f.branch)
                    & (sweeps["segment"] >= lo - 1) & (sweeps["segment"] <= hi)]
        if not len(on):
            rows.append((f.omega, f.branch, f.period, approach, NOT_RIDDEN, math.nan))
            continue
        last = on["omega"].max() if approach == "up" else on["omega"].min()
        gap = (f.omega - last if approach == "up" else last - f.omega) / grid_step
        ride = RIDE_AT_FOLD if -window <= gap <= window else \
            RIDE_LEFT_EARLY if gap > window else RIDE_PAST_FOLD
        rows.append((f.omega, f.branch, f.period, approach, ride, gap))
    return pd.DataFrame(rows, columns=["omega", "branch", "period", "approach", "ride", "gap_steps"])


def hysteresis_loops(points: pd.DataFrame) -> int:
    count = 0
    # the points of one branch are in arclength order in the table (detect() sorts by index)
    for _, rows in points.groupby("branch", sort=False):
        folds = rows[rows["kind"] == FOLD]
        flags = list(zip(folds["stable_before"], folds["stable_after"]))
        for (b0, a0), (b1, a1) in zip(flags, flags[1:]):
            if b0 and not a0 and not b1 and a1:
                count += 1
    return count


def stable_sheets(branches: pd.DataFrame, omega: np.ndarray,
                  points: pd.DataFrame | None = None) -> np.ndarray:
    """Number of stable periodic orbits at each ``omega``: one per stable piece of a branch
    segment that brackets it. A segment with one stable and one unstable end is stable from its
    stable end up to the located bifurcation point inside it (from ``points``), if any. The
    segment along which a branch joined another (:func:`branch_joins`) counts only outside the
    other branch's Omega span, which holds that orbit already."""
    count = np.zeros(omega.size, dtype=np.int64)
    changes = {}
    if points is not None and len(points):
        mixed = points[points["stable_before"] != points["stable_after"]]
        changes = {b: rows["omega"].to_numpy() for b, rows in mixed.groupby("branch")}
    joins = branch_joins(branches)
    spans = _branch_spans(branches)
    for branch_id, rows in branches.groupby("branch", sort=False):
        rows = rows.sort_values("point")
        om = rows["omega"].to_numpy()
        st = rows["stable"].to_numpy()
        located = changes.get(branch_id, np.zeros(0))
        joined = {}
        for segment, other in joins.get(branch_id, ()):
            joined.setdefault(segment, []).append(other)
        for k in range(len(om) - 1):
            lo, hi = sorted((om[k], om[k + 1]))
            if not (st[k] or st[k + 1]):
                continue
            if not (st[k] and st[k + 1]):
                inside = located[(located >= lo) & (located <= hi)]
                if not inside.size:
                    continue
                stable_end = om[k] if st[k] else om[k + 1]
                cut = inside[np.argmin(np.abs(inside - stable_end))]
                lo, hi = sorted((stable_end, cut))
            pieces = [(lo, hi)]
            for other in joined.get(k, ()):
                a, b = spans[other]
                pieces = [piece for lo_, hi_ in pieces
                          for piece in ((lo_, min(hi_, a)), (max(lo_, b), hi_))]
            # half-open so that a grid point on a shared end is counted once per sheet
            for lo, hi in pieces:
                if hi > lo:
                    count += (omega >= lo) & (omega < hi)
    return count


def _branch_spans(branches: pd.DataFrame) -> dict:
    """``{branch: (lowest, highest Omega of its points)}``."""
    return {b: (rows["omega"].min(), rows["omega"].max()) for b, rows in branches.groupby("branch")}


def _segment_spans(branches: pd.DataFrame) -> dict:
    """``{branch: [(lo, hi) of each segment's Omega]}``."""
    out = {}
    for b, rows in branches.groupby("branch"):
        om = rows.sort_values("point")["omega"].to_numpy()
        out[b] = [tuple(sorted((om[k], om[k + 1]))) for k in range(len(om) - 1)]
    return out


def sweep_jumps(membership: pd.DataFrame, points: pd.DataFrame, branches: pd.DataFrame,
                grid_step: float, window: int = 2) -> tuple[int, int, list[dict]]:
    """Jumps of the up/down sweeps between periodic attractors, and how many a located
    bifurcation point explains (see the module docstring)."""
    folds_by_branch = {b: rows for b, rows in points[points["kind"] == FOLD].groupby("branch")}
    ends = doubling_ends(branches)
    joins = branch_joins(branches)
    parents = doubling_parents(points, branches)
    spans = _branch_spans(branches)
    segments = _segment_spans(branches)
    reach = grid_step * window
    listed = []
    for direction in ("up", "down"):
        rows = membership[(membership["mode"] == "continuation")
                          & (membership["direction"] == direction)].sort_values("point_index")
        if direction == "down":
            rows = rows.iloc[::-1]
        prev = None
        for row in rows.itertuples(index=False):
            if prev is not None and abs(row.point_index - prev.point_index) == 1 \
                    and row.branch >= 0 and prev.branch >= 0:
                jump = row.branch != prev.branch and not (
                    _across_join(prev, row, joins, segments, reach)
                    or _misread_child(prev, row, parents, spans))
                if row.branch == prev.branch:
                    lo, hi = sorted((prev.segment, row.segment))
                    folds = folds_by_branch.get(row.branch)
                    jump = folds is not None and bool(
                        ((folds["omega"] >= min(prev.omega, row.omega) - grid_step)
                         & (folds["omega"] <= max(prev.omega, row.omega) + grid_step)).any()
                        and hi - lo > 2)
                if jump:
                    listed.append(_explain(prev, row, points, ends, reach))
            prev = row
    explained = sum(1 for j in listed if j["explained_by"])
    return len(listed), explained, listed


def branch_joins(branches: pd.DataFrame) -> dict:
    """``{branch: [(segment, other), ...]}``: the end segments of a branch whose end point lies
    on the orbit of branch ``other`` (the half ended ``joined branch <other> at Omega = ...``):
    the two branches are one curve of orbits, joined along that segment."""
    out = {}
    for b, rows in branches.groupby("branch"):
        for segment, _, message, _ in _branch_ends(rows):
            joined = _JOINED.match(message)
            if joined:
                out.setdefault(b, []).append((segment, int(joined.group(1))))
    return out


def _branch_ends(rows: pd.DataFrame) -> list[tuple]:
    """``(segment, end Omega, message, at_birth)`` of a branch's first and last points (a
    branch of one point has no segment: ``-1``).

    The joined branch runs from the end of its downward half to the end of its upward half, and
    ``branch_message`` joins the halves' messages in that order (``"; "``); a branch born at a
    doubling has one half, from its birth (its first point) along the switching tangent."""
    rows = rows.sort_values("point")
    om = rows["omega"].to_numpy()
    messages = str(rows["branch_message"].iloc[0]).split("; ")
    born = str(rows["origin"].iloc[0]).startswith("doubling at")
    halves = ["", *messages] if born else (messages + [""])[:2]
    last = len(om) - 1
    return [(0 if last else -1, om[0], halves[0], born), (last - 1, om[-1], halves[-1], False)]


def doubling_parents(points: pd.DataFrame, branches: pd.DataFrame) -> dict:
    """``{child: {parent, ...}}``: the branches on which the doubling a branch was born at
    (its origin ``doubling at <Omega>``, to 6 decimals) is located."""
    doublings = points[points["kind"] == PERIOD_DOUBLING] if len(points) else points
    out = {}
    for b, rows in branches.groupby("branch"):
        origin = str(rows["origin"].iloc[0])
        if not origin.startswith("doubling at "):
            continue
        at = float(origin.removeprefix("doubling at "))
        near = doublings[(doublings["omega"] - at).abs() <= 5.1e-7]
        out[b] = {int(p) for p in near["branch"] if p != b}
    return out


def _across_join(a, b, joins, spans, reach) -> bool:
    """The sweep steps from one branch to the other across the segment along which one joined
    the other: within ``reach`` of it in Omega, and the point on the joining branch on that
    segment or the next (not on another sheet of that branch folded back near the join)."""
    for on_j, j, k in ((a, a.branch, b.branch), (b, b.branch, a.branch)):
        for segment, other in joins.get(j, ()):
            if other != k or abs(int(on_j.segment) - segment) > 1:
                continue
            lo, hi = spans[j][segment]
            if min(a.omega, b.omega) - reach <= hi and lo <= max(a.omega, b.omega) + reach:
                return True
    return False


def _misread_child(a, b, parents, spans) -> bool:
    """One point's period-``n`` sample was placed on the period-``n/k`` parent as misread
    (Newton from it converged to the parent, which the child orbit lies next to past the
    doubling), the other lies on the child born at a doubling of that parent, the sweep read the
    child's period at both, and the misread point lies where the child exists: the sweep was on
    the child all along, and did not jump."""
    for m, c in ((a, b), (b, a)):
        lo, hi = spans.get(c.branch, (math.inf, -math.inf))
        if getattr(m, "misread_period", 0) and m.period == c.period \
                and m.branch in parents.get(c.branch, ()) and lo <= m.omega <= hi:
            return True
    return False


def doubling_ends(branches: pd.DataFrame) -> dict:
    """Per branch, the Omega of its ends that lie at a period doubling located on its parent
    (or child) branch: the first point of a branch born at a doubling, and an end where it
    rejoined the shorter orbit ("period fell to ..."). An end for any other reason (the Omega
    range, a failed corrector, ``max_points``, a join) is no bifurcation and explains no jump."""
    return {b: [end for _, end, message, at_birth in _branch_ends(rows)
                if at_birth or message.startswith("period fell")]
            for b, rows in branches.groupby("branch")}


def _explain(a, b, points, ends, reach):
    lo, hi = min(a.omega, b.omega) - reach, max(a.omega, b.omega) + reach
    near = points[(points["branch"].isin([a.branch, b.branch]))
                  & (points["omega"] >= lo) & (points["omega"] <= hi)
                  & points["kind"].isin([FOLD, PERIOD_DOUBLING, GRAZING, BORDER_COLLISION])]
    kinds = sorted(set(near["kind"]))
    for br in (a.branch, b.branch):
        if any(lo <= e <= hi for e in ends.get(br, ())):
            kinds.append("doubling_at_branch_end")
    return {"omega_from": a.omega, "omega_to": b.omega, "direction": a.direction,
            "branch_from": int(a.branch), "branch_to": int(b.branch),
            "explained_by": ",".join(kinds)}


def orbit_metrics(points: pd.DataFrame, branches: pd.DataFrame, membership: pd.DataFrame,
                  sweep: pd.DataFrame, omega: np.ndarray, widths: np.ndarray) -> dict:
    """The ``ORBIT_METRICS`` of one system. ``omega``/``widths``: the sweep grid and its cells."""
    kinds = points["kind"] if len(points) else pd.Series([], dtype=str)
    # a fold that loses (or gains) stability; a turning point with stable orbits on both sides
    # is the vertex of a doubled branch at its doubling (the two prongs are one orbit), no jump
    one_stable_side = points["stable_before"] != points["stable_after"] if len(points) else kinds
    grazing = points[kinds.isin([GRAZING, BORDER_COLLISION])] if len(points) else points
    attractor_grazing = grazing[grazing["stable_before"] | grazing["stable_after"]]
    # (a failed point has motion_class "failed", so no status column is needed)
    nonperiodic = sweep[sweep["motion_class"].isin(["chaotic", "quasi-periodic"])]
    chaotic_at = np.isin(np.round(omega, 12), np.round(nonperiodic["omega"].to_numpy(), 12))
    count = stable_sheets(branches, omega, points) + chaotic_at.astype(np.int64)
    mask = count >= 2
    spans = runs(mask)
    width = float(np.sum(widths[mask]))
    span = float(omega[-1] - omega[0])
    step = span / max(1, omega.size - 1)
    n_jumps, n_explained, listed = sweep_jumps(membership, points, branches, step)
    rides = fold_rides(points, branches, membership, step)["ride"]
    mu_complex = []
    for re_, im_ in zip(branches.get("mesh_multipliers_re", []),
                        branches.get("mesh_multipliers_im", [])):
        mu = np.asarray(re_) + 1j * np.asarray(im_)
        mesh = mu[np.abs(mu.imag) > 1e-12]
        mu_complex.append(float(np.max(np.abs(mesh))) if mesh.size else math.nan)
    return {
        "orbit_branches": int(branches["branch"].nunique()) if len(branches) else 0,
        "orbit_stable_folds": int(((kinds == FOLD) & one_stable_side).sum()) if len(points) else 0,
        "orbit_hysteresis_loops": hysteresis_loops(points) if len(points) else 0,
        "orbit_period_doublings": int((kinds == PERIOD_DOUBLING).sum()),
        "orbit_neimark_sacker": int((kinds == NEIMARK_SACKER).sum()),
        "orbit_complex_pair_max": float(np.nanmax(mu_complex)) if np.isfinite(mu_complex).any()
        else math.nan,
        "orbit_grazing": int(len(grazing)),
        "orbit_attractor_grazing": int(len(attractor_grazing)),
        "orbit_attractor_grazing_front": int((attractor_grazing["flank"] == "+b").sum()),
        "orbit_attractor_grazing_back": int((attractor_grazing["flank"] == "-b").sum()),
        "orbit_border_collisions": int((kinds == BORDER_COLLISION).sum()),
        "orbit_coexistence_intervals": len(spans),
        "orbit_coexistence_width": width,
        "orbit_fraction_coexistence": width / span if span > 0 else math.nan,
        # a period the sweep misread next to a doubling is a sweep error, not counted
        "orbit_fraction_on_stable_branch": float(
            membership["on_stable_branch"].sum()
            / max(1, int((membership.get("misread_period", 0) == 0).sum())))
        if len(membership) else math.nan,
        "orbit_sweep_jumps": n_jumps,
        "orbit_sweep_jumps_explained": n_explained,
        "orbit_stable_folds_ridden": int((rides != NOT_RIDDEN).sum()),
        "orbit_ridden_folds_left_at_fold": int((rides == RIDE_AT_FOLD).sum()),
    }
