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
* **sweep jumps**: an up or down sweep changes attractor between two consecutive *resolved*
  points (on a traced branch, on a stable sheet of it, not misread: :mod:`.sheets`), whatever
  lies between them: points not periodic, on no branch or misread (the sweep had not settled)
  are *bridged*, and the list says how many. Two sheets joined along a branch join (one curve
  of orbits traced as two branches, :func:`branch_joins`) or round an isola's closing point
  are one attractor: no jump. Each jump names the sheet it left and the one it landed on; it is
  *explained* when an end of the left attractor that takes it away (a located fold, doubling,
  border collision, a birth at a doubling, a doubled branch's return to its shorter orbit at
  that orbit's located doubling) lies between the two points, within ``window`` grid steps. A
  jump whose left sheet ends otherwise (the Omega range, a failed corrector) or not between
  the points is listed unexplained, with the left sheet's end, never dropped.
* **ridden fold** (:func:`fold_rides`): a stable fold whose stable sheet (the run of stable
  branch points ending at the fold) carries points of the sweep that approaches it (the up
  sweep for a sheet below the fold's Omega, the down sweep for one above). The sweep must leave
  the sheet at the fold: its last point on the sheet lies within ``window`` grid steps of the
  located fold. A sweep that leaves earlier, or stays beyond, contradicts the located fold. A
  fold that no sweep rides shows no jump in the sweeps (they sit on another attractor there).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import pandas as pd

from replicate.analysis.orbits.kinds import (
    BORDER_COLLISION,
    FOLD,
    GRAZING,
    NEIMARK_SACKER,
    PERIOD_DOUBLING,
)
from replicate.analysis.orbits.sheets import (
    JOINED,
    Sheet,
    all_sheets,
    attractor_ids,
    end_messages,
    sheet_at,
)

#: metric name -> (description, unit), in the form of ``replicate.results.summary.METRICS``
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
    "orbit_sweep_jumps_bridged": (
        "of those, across one or more unresolved sweep points (bridged)", "count"),
    "orbit_stable_folds_ridden": (
        "stable folds whose stable sheet the approaching up or down sweep rode", "count"),
    "orbit_ridden_folds_left_at_fold": (
        "of those, the sweep left the sheet within two grid steps of the located fold", "count"),
}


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
    piece of the other branch that holds the joined orbit (:func:`_join_cover`)."""
    count = np.zeros(omega.size, dtype=np.int64)
    changes = {}
    if points is not None and len(points):
        mixed = points[points["stable_before"] != points["stable_after"]]
        changes = {b: rows["omega"].to_numpy() for b, rows in mixed.groupby("branch")}
    joins = branch_joins(branches)
    by_branch = {b: rows.sort_values("point") for b, rows in branches.groupby("branch", sort=False)}
    for branch_id, rows in by_branch.items():
        om = rows["omega"].to_numpy()
        st = rows["stable"].to_numpy()
        located = changes.get(branch_id, np.zeros(0))
        joined = {}
        for segment, other in joins.get(branch_id, ()):
            # the join point is the end of the segment that lies on the other branch's orbit
            end = om[0] if segment == 0 and _joined_at_start(rows, other) else om[-1]
            joined.setdefault(segment, []).append(_join_cover(by_branch.get(other), end))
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
            for a, b in joined.get(k, ()):
                pieces = [piece for lo_, hi_ in pieces
                          for piece in ((lo_, min(hi_, a)), (max(lo_, b), hi_))]
            # half-open so that a grid point on a shared end is counted once per sheet
            for lo, hi in pieces:
                if hi > lo:
                    count += (omega >= lo) & (omega < hi)
    return count


def _join_cover(rows: pd.DataFrame | None, omega: float) -> tuple[float, float]:
    """The Omega span of the piece of a branch (its rows, in arclength order) that holds its
    orbit at ``omega``: its segment nearest ``omega`` and the segments on from it in both
    directions while Omega keeps its sense (up to the next fold). A branch folded elsewhere
    covers other Omega with other orbits, which its whole span would wrongly include."""
    if rows is None or len(rows) < 2:
        return (math.inf, -math.inf) if rows is None or not len(rows) else \
            (float(rows["omega"].iloc[0]), float(rows["omega"].iloc[0]))
    om = rows["omega"].to_numpy()
    lo_, hi_ = np.minimum(om[:-1], om[1:]), np.maximum(om[:-1], om[1:])
    k = int(np.argmin(np.maximum(lo_ - omega, 0.0) + np.maximum(omega - hi_, 0.0)))
    sense = np.sign(np.diff(om))
    first = last = k
    while first > 0 and sense[first - 1] == sense[k]:
        first -= 1
    while last < sense.size - 1 and sense[last + 1] == sense[k]:
        last += 1
    return float(om[first:last + 2].min()), float(om[first:last + 2].max())


def _joined_at_start(rows: pd.DataFrame, other: int) -> bool:
    first = end_messages(rows["branch_message"].iloc[0], rows["origin"].iloc[0])[0]
    joined = JOINED.match(first)
    return bool(joined) and int(joined.group(1)) == other


def branch_joins(branches: pd.DataFrame) -> dict:
    """``{branch: [(segment, other), ...]}``: the end segments of a branch whose end point lies
    on the orbit of branch ``other`` (the half ended ``joined branch <other> at Omega = ...``):
    the two branches are one curve of orbits, joined along that segment."""
    out = {}
    for b, rows in branches.groupby("branch"):
        rows = rows.sort_values("point")
        last = len(rows) - 1
        messages = end_messages(rows["branch_message"].iloc[0], rows["origin"].iloc[0])
        for segment, message in zip((0 if last else -1, last - 1), messages):
            joined = JOINED.match(message)
            if joined:
                out.setdefault(b, []).append((segment, int(joined.group(1))))
    return out


def sweep_jumps(membership: pd.DataFrame, points: pd.DataFrame, branches: pd.DataFrame,
                grid_step: float, window: int = 2) -> tuple[int, int, list[dict]]:
    """Jumps of the up/down sweeps between periodic attractors, how many the end of the sheet
    they leave explains, and the list (see the module docstring, *sweep jumps*; the columns are
    :data:`JUMP_COLUMNS`)."""
    sheets = all_sheets(branches, points)
    ids = attractor_ids(sheets)
    reach = grid_step * window
    listed = []
    for direction in ("up", "down"):
        rows = membership[(membership["mode"] == "continuation")
                          & (membership["direction"] == direction)].sort_values("point_index")
        if direction == "down":
            rows = rows.iloc[::-1]
        prev = prev_sheet = None
        for row in rows.itertuples(index=False):
            sheet = _resolved_sheet(row, sheets)
            if sheet is None:
                continue
            if prev_sheet is not None and \
                    ids[(sheet.branch, sheet.first)] != ids[(prev_sheet.branch, prev_sheet.first)]:
                listed.append(_explain(prev, prev_sheet, row, sheet, sheets, ids, reach))
            prev, prev_sheet = row, sheet
    explained = sum(1 for j in listed if j["explained_by"])
    return len(listed), explained, listed


#: the columns of ``sweep_jumps_<system>.csv`` (one row per jump, :func:`sweep_jumps`)
JUMP_COLUMNS = ["direction", "omega_from", "omega_to", "bridged", "branch_from", "sheet_from",
                "branch_to", "sheet_to", "explained_by", "end_omega", "left_sheet_end"]


def _resolved_sheet(row, sheets) -> Sheet | None:
    """The stable sheet a sweep point lies on, or None: not on a traced branch, misread (its
    orbit has a shorter period than the sweep read: the sweep has not settled), or on a segment
    with two unstable ends."""
    if row.branch < 0 or getattr(row, "misread_period", 0):
        return None
    return sheet_at(sheets, int(row.branch), int(row.segment))


def _explain(a, left: Sheet, b, landed: Sheet, sheets, ids, reach) -> dict:
    """The jump from ``a`` on sheet ``left`` to ``b`` on ``landed``: explained by the end of the
    left attractor (its sheets, a join excluded) that lies between the two points (within
    ``reach``) and takes the attractor away; of several, the one nearest ``a``."""
    attractor = ids[(left.branch, left.first)]
    ends = [e for ss in sheets.values() for s in ss if ids[(s.branch, s.first)] == attractor
            for e in s.ends if e.joined < 0]
    lo, hi = min(a.omega, b.omega) - reach, max(a.omega, b.omega) + reach
    up = b.omega > a.omega
    # an end the sweep runs into (at or past ``a`` in its direction) before one behind it (a
    # sweep point that lagged past its sheet's end), each the nearest first
    between = sorted((e for e in ends if lo <= e.omega <= hi),
                     key=lambda e: (not e.explains, (e.omega < a.omega) == up,
                                    abs(e.omega - a.omega)))
    if between:
        end = between[0]
        described = end.reason
    else:
        ahead = [e for e in ends if (e.omega > a.omega) == up]
        end = min(ahead, key=lambda e: abs(e.omega - a.omega)) if ahead else None
        described = "no end between the points" + (
            f"; the next end in the sweep direction: {end.reason}" if end else "")
    explains = bool(between) and end.explains
    return {"direction": a.direction, "omega_from": a.omega, "omega_to": b.omega,
            "bridged": abs(int(b.point_index) - int(a.point_index)) - 1,
            "branch_from": int(a.branch), "sheet_from": left.name,
            "branch_to": int(b.branch), "sheet_to": landed.name,
            "explained_by": end.kind if explains else "",
            "end_omega": end.omega if between else math.nan,
            "left_sheet_end": described}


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
        "orbit_sweep_jumps_bridged": sum(1 for j in listed if j["bridged"] > 0),
        "orbit_stable_folds_ridden": int((rides != NOT_RIDDEN).sum()),
        "orbit_ridden_folds_left_at_fold": int((rides == RIDE_AT_FOLD).sum()),
    }
