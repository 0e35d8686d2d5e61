"""The bifurcation curves of a case over its e_a map, their checks, and the claims' thresholds
computed from them (the workflow job of ``workflow/rules/curves.smk``; docs/bifurcations.md,
section "Bifurcation curves in (Omega, e_a)").

For each system, :class:`replicate.analysis.orbits.gear_curves.GearCurveStudy` traces the curves
from the located points of the case's own bifurcation table (at the case's ``e_a``) and of every map
row's, then checks both directions against each map row.

**Claim thresholds.** A claim whose verdict changes between two map rows changes somewhere
between them; where the verdict rests on located bifurcations, the curves give that ``e_a``.
``B_leaves_period1_later`` compares where each system first leaves period 1 going up in Omega.
On a row that is the bifurcation ending the stable period-1 sheet that the row's independent
sweep leaves (:func:`departure`), and the top of the Omega range if the sweep never leaves
period 1 (censored, as the sweep metric is). Between two rows, ``Omega_S(e_a)`` is the lowest
crossing of the line ``e_a`` by the curves of the two rows' departures of ``S`` (the top of the
range where none crosses it), and the threshold is where ``Omega_B - Omega_A`` changes sign,
bisected to :data:`THRESHOLD_BRACKET`: either two curves cross there (uncertainty: the bracket
plus the curves' Omega error, the corrector's tolerance, over the slope of the difference) or a
departure appears or vanishes (a curve turns in ``e_a`` or leaves the range; uncertainty: the
bracket). A departure that is no bifurcation (a change of basin of the sweep's start) lies on no
curve: the rows alone bracket the change (midpoint, half the spacing). The map's own verdict is
judged on the independent sweep's first non-period-1 run (``claims_vs_e_a.csv``); a threshold is
``consistent`` when the curves' verdicts on both rows are the map's.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np
import pandas as pd

from replicate.analysis.orbits.gear_curves import CURVE_OF_KIND, MATCH_TOLERANCE, GearCurveStudy
from replicate.analysis.orbits.sheets import ENDING_KINDS, all_sheets, sheet_at
from replicate.analysis.orbits.tracing import GearOrbitStudy, OrbitStudySettings
from replicate.analysis.orbits.two_parameter import crossings_of

log = logging.getLogger(__name__)

SYSTEMS = ("A", "B")
THRESHOLD_COLUMNS = ["claim", "e_a", "uncertainty", "e_a_below", "e_a_above", "verdict_below",
                     "verdict_above", "map_verdict_below", "map_verdict_above", "consistent",
                     "rests_on", "note"]
#: bisection of a threshold in e_a stops at this bracket
THRESHOLD_BRACKET = 1e-7
LEAVES_PERIOD1 = "B_leaves_period1_later"
#: the claims whose thresholds the curves compute (the others are bracketed by the map's rows)
CURVE_CLAIMS = (LEAVES_PERIOD1,)


def build_studies(case, settings, omega_range, e_a_range, half_widths, fit_results=None,
                  root=None) -> dict[str, GearCurveStudy]:
    settings = OrbitStudySettings.from_mapping(settings, root)
    out = {}
    for system in SYSTEMS:
        study = GearOrbitStudy(case, system, settings, omega_range=omega_range,
                               fit_half_width=half_widths.get(system), fit_results=fit_results,
                               root=root)
        out[system] = GearCurveStudy(study, e_a_range)
    return out


def trace_all(curves: GearCurveStudy, case_table: pd.DataFrame, case_e_a: float,
              rows: dict[float, pd.DataFrame]) -> None:
    """Curves from the case's table first, then every row's, then their codimension-two
    points."""
    curves.trace_from(case_table, case_e_a, "case")
    for e_a, table in rows.items():
        curves.trace_from(table, e_a, f"row e_a={e_a:g}")
    curves.locate_codim2()


def check_all(curves: GearCurveStudy, rows: dict[float, pd.DataFrame],
              branches: dict[float, pd.DataFrame]) -> dict:
    """The two checks on every map row, and their totals (the validation summary)."""
    checks = [curves.check_row(table, e_a, f"e_a={e_a:g}", branches.get(e_a))
              for e_a, table in rows.items()]
    total = {k: sum(c[k] for c in checks) for k in
             ("located_points", "located_on_curve", "curve_crossings", "crossings_located",
              "crossings_not_located_on_traced_branch")}
    total["detected_not_located"] = sum(len(c["detected_not_located"]) for c in checks)
    # folds and doublings whose multiplier jumps across +-1 at a grazing, matched on a grazing curve
    total["folds_doublings_at_grazings"] = sum(len(c["at_grazing"]) for c in checks)
    by_kind = {}
    for c in checks:
        for o in c["off_curve"]:
            by_kind[o["kind"]] = by_kind.get(o["kind"], 0) + 1
    grazings = [o for c in checks for o in c["off_curve"] if o.get("tangency_gap_curve") is not None
                and o.get("tangency_gap_located") is not None]
    explained = {(c["e_a"], round(o["omega"], 4)) for c in checks for o in c["off_curve"]
                 if o.get("tangency_gap_curve") is not None
                 and o.get("tangency_gap_located") is not None
                 and o["tangency_gap_curve"] < o["tangency_gap_located"]}
    unlocated = [(c["e_a"], u) for c in checks for u in c["crossings_not_located"]]
    partner = [u for e, u in unlocated if u["kind"] == "grazing" and u["nearest_located"] is not None
               and u["nearest_located"] < 1e-3
               and any(k[0] == e and abs(k[1] - u["omega"]) < 2e-3 for k in explained)]
    return {"match_tolerance": MATCH_TOLERANCE, **total,
            "off_curve_by_kind": by_kind,
            # a grazing off its curve: which of the two is the tangency (an orbit's extremum at the
            # level), measured independently of both (GearCurveStudy.tangency_gap)
            "off_curve_grazings_nearer_tangency_on_curve": sum(
                o["tangency_gap_curve"] < o["tangency_gap_located"] for o in grazings),
            "off_curve_grazings_tangency_gap_curve_max": max(
                (o["tangency_gap_curve"] for o in grazings), default=None),
            "off_curve_grazings_tangency_gap_located_min": min(
                (o["tangency_gap_located"] for o in grazings), default=None),
            "off_curve_folds_doublings": sum(v for k, v in by_kind.items() if k != "grazing"),
            "crossings_not_located_grazing_partner": len(partner),
            # on an orbit the row did not trace: located there by the row's own analysis of
            # that orbit (GearCurveStudy.located_locally), or not
            "crossings_located_locally": sum(
                1 for _, u in unlocated if u not in partner and u.get("located_locally")),
            "crossings_not_located_untraced": sum(
                1 for _, u in unlocated if u not in partner and not u.get("on_traced_branch")
                and not u.get("located_locally")),
            "crossings_not_located_unexplained": sum(
                1 for _, u in unlocated if u not in partner and u.get("on_traced_branch")),
            "rows": checks}


# -- claim thresholds -------------------------------------------------------------------------
def departure(table: pd.DataFrame, branches: pd.DataFrame, membership: pd.DataFrame,
              lost: float | None, omega_max: float) -> tuple[float, pd.Series | None, str]:
    """Where the row's independent sweep first leaves period 1 going up in Omega, as a located
    bifurcation: ``(Omega, point, why)``. ``lost`` is the sweep's own metric (the start of its
    first run of non-period-1 points; ``None`` if it never leaves period 1). The departure is
    the end, going up in Omega, of the stable period-1 sheet (:mod:`.sheets`) that the sweep is
    on just before ``lost`` (the last periodic point below it on a stable branch, by its
    ``membership`` branch and segment), if that end is a located bifurcation between that point
    and ``lost``. A fold that the sweep rides onto another period-1 sheet is no departure (an
    earlier rule took the low-Omega branch's first fold, which the sweep passes on the upper
    sheet of the resonance: its verdicts on the rows were not the map's). Censored
    (``omega_max``, no point) where the sweep never leaves period 1; no point, with the reason,
    where its sheet does not end between (a change of basin of the sweep's fixed start) or ends
    at no located bifurcation."""
    if lost is None:
        return omega_max, None, "never leaves period 1"
    m = membership[(membership["mode"] == "independent") & (membership["omega"] < lost)
                   & (membership["period"] == 1) & membership["on_stable_branch"].astype(bool)]
    if not len(m):
        return lost, None, f"no period-1 sweep point on a traced stable branch below {lost:.6g}"
    last = m.sort_values("omega").iloc[-1]
    w0, branch = float(last["omega"]), int(last["branch"])
    sheet = sheet_at(all_sheets(branches, table), branch, int(last["segment"]))
    if sheet is None:
        return lost, None, f"the sweep point at {w0:.6g} lies on no stable sheet of branch {branch}"
    end = max(sheet.ends, key=lambda e: e.omega)
    if not end.omega <= lost:
        return lost, None, (f"its sheet (branch {branch}) is stable from the sweep's last "
                            f"period-1 point {w0:.6g} past the departure {lost:.6g}, to "
                            f"{end.omega:.6g}: a change of basin of the sweep's start")
    t = table[(table["branch"] == branch) & table["located"] & (table["kind"] == end.kind)
              & (table["omega"] == end.omega)] if end.kind in ENDING_KINDS else table.iloc[:0]
    if not len(t):
        return lost, None, (f"its sheet (branch {branch}) ends at {end.omega:.6g} at no located "
                            f"bifurcation ({end.reason})")
    return end.omega, t.iloc[0], ""


def first_period1_lost(summary: pd.DataFrame) -> dict[str, float | None]:
    """``{system: Omega}`` where the comparison summary's independent sweep first leaves period 1
    (its ``first_omega_period1_lost``; ``None`` where ``period1_never_lost``: the metric is then
    the top of the range, which a run starting at the last grid point also gives)."""
    def value(metric):
        row = summary[(summary["branch"] == "independent") & (summary["metric"] == metric)]
        if len(row) != 1:
            raise ValueError(f"a comparison summary without one independent {metric} row "
                             f"(found {len(row)})")
        return row.iloc[0]

    lost, never = value("first_omega_period1_lost"), value("period1_never_lost")
    return {s: None if float(never[s]) == 1 else float(lost[s]) for s in SYSTEMS}


def curve_of(curves: GearCurveStudy, point, e_a: float) -> int | None:
    """The curve through a located point of the row ``e_a`` (within MATCH_TOLERANCE)."""
    kind = CURVE_OF_KIND[point["kind"]]
    best, gap = None, math.inf
    for ci, (curve, _, _) in enumerate(curves.curves):
        if curve.kind != kind or curve.n != int(point["period"]):
            continue
        for p in curves.crossings(ci, e_a):
            if abs(p.omega - float(point["omega"])) < gap:
                best, gap = ci, abs(p.omega - float(point["omega"]))
    return best if gap <= MATCH_TOLERANCE else None


def departure_omega(curves: GearCurveStudy, candidates, e_a: float, omega_max: float):
    """``Omega_S(e_a)``: the lowest crossing of the line ``e_a`` by the candidate curves (the
    departure curves of the two rows), ``omega_max`` (never left, censored as the sweep metric
    is) where none crosses it."""
    hits = [p.omega for ci in candidates
            for p in crossings_of(curves.curves[ci][1], curves.curves[ci][0], e_a)]
    return min(hits) if hits else omega_max


def _row_bracket(claim: str, lo: float, hi: float, below: str, above: str, note: str) -> dict:
    """A change of ``claim``'s verdict between the rows ``lo`` and ``hi`` that no curve places:
    the rows' midpoint, half their spacing as its uncertainty, no curve verdict."""
    return {"claim": claim, "e_a": 0.5 * (lo + hi), "uncertainty": 0.5 * (hi - lo),
            "e_a_below": lo, "e_a_above": hi, "verdict_below": "", "verdict_above": "",
            "map_verdict_below": below, "map_verdict_above": above, "consistent": None,
            "rests_on": "map rows", "note": "bracketed by the rows only: " + note}


def leaves_period1_threshold(studies: dict, rows: dict[float, dict], map_verdicts: dict,
                             omega_max: float, branches: dict[float, dict],
                             memberships: dict[float, dict], lost: dict[float, dict]) -> list:
    """The e_a where ``B_leaves_period1_later`` changes (module docstring): one record per pair
    of consecutive rows whose curve verdicts differ, bisected on the sign of ``Omega_B -
    Omega_A``, each the lowest crossing of its system's departure curves at the two rows; and
    one, bracketed by the rows, where only the map's verdict changes.
    ``branches``/``memberships[e_a][system]``: the row's branch and membership tables;
    ``lost[e_a][system]``: where its sweep first leaves period 1 (:func:`departure`)."""
    values = sorted(rows)
    info, why = {}, {}
    for v in values:
        entry = {}
        for s in SYSTEMS:
            omega, point, reason = departure(rows[v][s], branches[v][s], memberships[v][s],
                                             lost[v][s], omega_max)
            entry[s] = (omega, None if point is None else curve_of(studies[s], point, v))
            if reason and point is None and omega < omega_max:
                why[(v, s)] = reason
        info[v] = entry
    out = []
    for lo, hi in zip(values, values[1:]):
        below = info[lo]["B"][0] > info[lo]["A"][0]
        above = info[hi]["B"][0] > info[hi]["A"][0]
        if below == above:
            m_lo, m_hi = map_verdicts.get(lo, ""), map_verdicts.get(hi, "")
            if m_lo != m_hi:
                out.append(_row_bracket(
                    LEAVES_PERIOD1, lo, hi, m_lo, m_hi,
                    "the departures keep their order on the rows (Omega_B - Omega_A "
                    f"{info[lo]['B'][0] - info[lo]['A'][0]:.4g} at {lo:g}, "
                    f"{info[hi]['B'][0] - info[hi]['A'][0]:.4g} at {hi:g}); the map's verdict "
                    "changes on its grid"))
            continue
        record = {"claim": LEAVES_PERIOD1, "e_a_below": lo, "e_a_above": hi,
                  "verdict_below": "HOLDS" if below else "DOES NOT HOLD",
                  "verdict_above": "HOLDS" if above else "DOES NOT HOLD",
                  "map_verdict_below": map_verdicts.get(lo, ""),
                  "map_verdict_above": map_verdicts.get(hi, ""),
                  "rests_on": "", "e_a": math.nan, "uncertainty": math.nan, "note": ""}
        record["consistent"] = bool(record["map_verdict_below"] == record["verdict_below"]
                                    and record["map_verdict_above"] == record["verdict_above"])
        candidates = {s: sorted({c for c in (info[lo][s][1], info[hi][s][1]) if c is not None})
                      for s in SYSTEMS}
        missing = [(s, v) for s in SYSTEMS for v in (lo, hi)
                   if info[v][s][0] < omega_max and info[v][s][1] is None]
        if missing:
            # a departure that is no bifurcation (the sweep's fixed start changes basin while its
            # sheet is still stable) is not on any curve: the rows alone bracket the change
            out.append({**_row_bracket(
                record["claim"], lo, hi, record["map_verdict_below"],
                record["map_verdict_above"], "; ".join(
                    f"{s} at {v:g}: " + why.get((v, s), "its departure lies on no traced curve")
                    for s, v in missing)),
                "verdict_below": record["verdict_below"], "verdict_above": record["verdict_above"],
                "consistent": record["consistent"]})
            continue
        record["rests_on"] = "; ".join(f"{s} curves {candidates[s]}" for s in SYSTEMS)

        def gap(e):
            return (departure_omega(studies["B"], candidates["B"], e, omega_max)
                    - departure_omega(studies["A"], candidates["A"], e, omega_max))

        a_, b_, g_a, g_b = lo, hi, gap(lo), gap(hi)
        if (g_a > 0) != below or (g_b > 0) != above:
            # the lowest crossing of a candidate curve is not the row's departure (it crosses
            # the row below it, on an orbit that is not the stable low-Omega one)
            record["note"] = (f"on the curves the departures' order at the rows is not the rows' "
                              f"own (Omega_B - Omega_A {g_a:.4g} at {lo:g}, {g_b:.4g} at {hi:g}): "
                              "a candidate curve crosses a row below its departure, on another orbit")
            out.append(record)
            continue
        while b_ - a_ > THRESHOLD_BRACKET:
            mid = 0.5 * (a_ + b_)
            g = gap(mid)
            if (g > 0) == (g_a > 0):
                a_, g_a = mid, g
            else:
                b_, g_b = mid, g
        record["e_a"] = 0.5 * (a_ + b_)
        tol = studies["A"].settings.tol * 2.0 * (1.0 + omega_max)
        if abs(g_a) < 0.1 and abs(g_b) < 0.1:
            # the two curves cross: their Omega error over the slope of the difference
            slope = abs(g_b - g_a) / (b_ - a_)
            record["uncertainty"] = 0.5 * (b_ - a_) + tol / max(slope, 1e-300)
            record["note"] = "A's and B's departure curves cross"
        else:
            # a departure appears or disappears (a curve turns in e_a or leaves the Omega range)
            record["uncertainty"] = 0.5 * (b_ - a_)
            record["note"] = ("a departure appears or vanishes there (its curve turns in e_a or "
                              f"leaves the Omega range): the gap jumps from {g_a:.4g} to {g_b:.4g}")
        out.append(record)
    return out




def row_bracketed_changes(verdicts: pd.DataFrame) -> list:
    """A record for each change of verdict between consecutive map rows of every claim the
    curves do not compute (:data:`CURVE_CLAIMS`): its verdicts rest on sweep statistics (counts,
    fractions, intervals of classes) that no bifurcation curve gives, so the rows alone bracket
    the change (midpoint, half the spacing). ``verdicts``: the map's ``claim``, ``value``,
    ``verdict`` columns (``claims_vs_e_a.csv``)."""
    out = []
    for claim, group in verdicts[~verdicts["claim"].isin(CURVE_CLAIMS)].groupby("claim", sort=True):
        by_value = dict(zip(group["value"].astype(float), group["verdict"]))
        values = sorted(by_value)
        for lo, hi in zip(values, values[1:]):
            if by_value[lo] == by_value[hi]:
                continue
            out.append(_row_bracket(claim, lo, hi, by_value[lo], by_value[hi],
                                    "the verdict rests on sweep statistics that no bifurcation "
                                    "curve gives"))
    return out


def curves_validation(studies: dict, checks: dict, cpu: dict) -> dict:
    return {s: {"curves": len(studies[s].curves),
                "curve_points": sum(len(c.points) for c, _, _ in studies[s].curves),
                "codim2_points": len(studies[s].codim2),
                "cpu_seconds": round(cpu[s], 1), **checks[s]} for s in SYSTEMS}


def run_case_curves(case, settings, omega_range, e_a_range, case_tables: dict,
                    row_tables: dict, map_verdicts: pd.DataFrame, half_widths: dict,
                    outputs: dict, *, row_branches: dict, row_memberships: dict,
                    row_summaries: dict, fit_results=None, root=None) -> dict:
    """The workflow job: trace, check, threshold, and write every output atomically.

    ``case_tables``/``row_tables[e_a]``: ``{system: bifurcation-table path}``;
    ``row_branches[e_a]``: ``{system: branch-table path}`` (which crossings a row could have
    located: those on a branch it traced); ``row_memberships[e_a]``: ``{system: membership
    path}`` and ``row_summaries[e_a]``: the row's comparison summary (where its sweeps leave
    period 1: :func:`departure`); ``map_verdicts``: every claim's verdicts along e_a on the map
    (``claim``, ``value``, ``verdict``: ``claims_vs_e_a.csv``); ``outputs``: paths ``curves_A``,
    ``curves_B`` (parquet), ``summary`` and ``codim2`` (CSV, both systems), ``thresholds``
    (CSV), ``validation`` (JSON)."""
    from replicate.io import read_csv, read_parquet, write_csv, write_json, write_parquet

    studies = build_studies(case, settings, omega_range, e_a_range, half_widths, fit_results, root)
    rows = {float(v): {s: read_csv(p[s]) for s in SYSTEMS} for v, p in row_tables.items()}
    case_e_a = float(case.parameters["e_a"])
    cpu, checks = {}, {}
    branches = {float(v): {s: read_parquet(p[s]) for s in SYSTEMS}
                for v, p in row_branches.items()}
    for s in SYSTEMS:
        started = time.process_time()
        trace_all(studies[s], read_csv(case_tables[s]), case_e_a,
                  {v: rows[v][s] for v in sorted(rows)})
        checks[s] = check_all(studies[s], {v: rows[v][s] for v in sorted(rows)},
                              {v: branches[v][s] for v in sorted(rows) if v in branches})
        cpu[s] = time.process_time() - started
        log.info("%s: %d curves in %.1f s CPU", s, len(studies[s].curves), cpu[s])
    memberships = {float(v): {s: read_csv(p[s]) for s in SYSTEMS}
                   for v, p in row_memberships.items()}
    lost = {float(v): first_period1_lost(read_csv(p)) for v, p in row_summaries.items()}
    leaves = map_verdicts[map_verdicts["claim"] == LEAVES_PERIOD1]
    records = leaves_period1_threshold(
        studies, rows, dict(zip(leaves["value"].astype(float), leaves["verdict"])),
        float(omega_range[1]), branches, memberships, lost)
    records += row_bracketed_changes(map_verdicts)
    thresholds = pd.DataFrame(records, columns=THRESHOLD_COLUMNS)
    for s in SYSTEMS:
        write_parquet(outputs[f"curves_{s}"], studies[s].curve_table(case.name))
    write_csv(outputs["summary"], pd.concat([studies[s].summary_table(case.name)
                                             for s in SYSTEMS], ignore_index=True))
    write_csv(outputs["codim2"], pd.concat([studies[s].codim2_table(case.name)
                                            for s in SYSTEMS], ignore_index=True))
    write_csv(outputs["thresholds"], thresholds)
    summary = curves_validation(studies, checks, cpu)
    write_json(outputs["validation"], _json_safe(summary))
    return summary


def _json_safe(value):
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return [_json_safe(v) for v in value.tolist()]
    if isinstance(value, (np.floating, float)):
        return None if not math.isfinite(float(value)) else float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
