"""The paper-case validation of the bifurcation analysis, as a check of a built case:

* at least ``min_fraction`` (99 %) of the sweeps' periodic points lie on a stable traced branch of
  the same period (``validation_<system>.json``): their Poincare sample within
  ``membership_rtol`` of the exact orbit, or no farther from it than the sweep's own integrator
  strays from it (its tolerances move the attractor), or farther but still settling;
* every jump of the up and down sweeps between two periodic attractors (consecutive resolved
  points, across unresolved ones: :func:`replicate.analysis.orbits.metrics.sweep_jumps`) is listed
  in ``sweep_jumps_<system>.csv``, and at least ``min_explained`` (95 %) are explained by a located
  bifurcation that ends the stable sheet they leave between the two points (within two grid
  steps); each other one is printed with the sheets and the left sheet's end;
* every stable fold whose stable sheet a sweep rode is where that sweep left the sheet, within
  two grid steps (:func:`replicate.analysis.orbits.metrics.fold_rides`): the located fold against
  the brute-force sweep's own loss of the attractor;
* no complex pair of mesh multipliers reaches the unit circle.

``python -m replicate.results.orbit_validation results/<case>`` prints one line per system and
exits 1 when a check fails.
"""

from __future__ import annotations

import sys
from pathlib import Path

from replicate.analysis.orbits.floquet import is_stable
from replicate.analysis.orbits.metrics import RIDE_AT_FOLD, NOT_RIDDEN, fold_rides
from replicate.io import is_provenance_file, read_csv, read_json, read_parquet


def _grid_step(membership) -> float:
    """The sweeps' Omega step, from two of their points (index and Omega)."""
    rows = membership.sort_values("point_index")
    first, last = rows.iloc[0], rows.iloc[-1]
    return float((last["omega"] - first["omega"]) / max(1, last["point_index"] - first["point_index"]))


def fold_ride_lines(case_dir, system) -> list[str]:
    case_dir = Path(case_dir)
    membership = read_csv(case_dir / "continuation" / f"membership_{system}.csv")
    rides = fold_rides(read_csv(case_dir / "tables" / f"bifurcation_points_{system}.csv"),
                       read_parquet(case_dir / "continuation" / f"branches_{system}.parquet"),
                       membership, _grid_step(membership))
    ridden = rides[rides["ride"] != NOT_RIDDEN]
    bad = ridden[ridden["ride"] != RIDE_AT_FOLD]
    lines = [f"{'ok' if bad.empty else 'FAIL'} {system}: {len(ridden) - len(bad)} of the "
             f"{len(ridden)} stable folds a sweep rode are where it left the sheet, within two "
             f"grid steps (largest gap {ridden['gap_steps'].abs().max():.3g} steps); "
             f"{len(rides) - len(ridden)} of the {len(rides)} stable folds no sweep rode"]
    lines += [f"    {r.ride}: {r.approach} sweep, fold at Omega {r.omega:.6f} (branch {r.branch}, "
              f"period {r.period}), {r.gap_steps:.3g} grid steps" for r in bad.itertuples(index=False)]
    return lines


def case_systems(case_dir) -> list[str]:
    """The systems with a bifurcation analysis under ``case_dir`` (the paper's A and B first)."""
    from replicate.results.summary import system_columns

    found = [p.name[len("validation_"):-len(".json")]
             for p in (Path(case_dir) / "continuation").glob("validation_*.json")
             if not is_provenance_file(p)]
    return system_columns(found)


def check(case_dir, systems=None, min_fraction: float = 0.99,
          min_explained: float = 0.95) -> list[str]:
    """Lines of the report; failures start with ``FAIL``. ``systems``: default every system
    the case's results hold (:func:`case_systems`); ``min_explained``: the share of the sweep
    jumps a located bifurcation must explain (each other one is listed by name)."""
    case_dir = Path(case_dir)
    systems = case_systems(case_dir) if systems is None else systems
    if not systems:
        return [f"FAIL: no continuation/validation_<system>.json under {case_dir}"]
    lines = []
    for system in systems:
        val = read_json(case_dir / "continuation" / f"validation_{system}.json")
        jumps = read_csv(case_dir / "continuation" / f"sweep_jumps_{system}.csv")
        frac = val["fraction_on_stable_branch"]
        unexplained = jumps[jumps["explained_by"].isna() | (jumps["explained_by"] == "")]
        explained = len(jumps) - len(unexplained)
        bridged = int((jumps["bridged"] > 0).sum()) if "bridged" in jumps else 0
        ok = frac is not None and frac >= min_fraction
        lines.append(f"{'ok' if ok else 'FAIL'} {system}: {val['on_stable_branch']} of "
                     f"{val['periodic_sweep_points']} periodic sweep points on a stable branch "
                     f"of the same period ({frac if frac is None else round(100 * frac, 2)} %, "
                     f"need {100 * min_fraction:g} %): {val['on_stable_branch_within_rtol']} with "
                     f"the Poincare sample within {val['membership_rtol']:g}, "
                     f"{val['on_stable_branch_sweep_integrator']} farther but no farther "
                     f"than the sweep's own integrator strays from the orbit, "
                     f"{val['on_stable_branch_slow_transient']} farther but still settling "
                     f"(within two grid steps of a located bifurcation, or within what the "
                     f"sweep's settling time leaves of a unit deviation, rho^(periods/n)); "
                     f"{val['on_stable_branch_within_1e-6']}"
                     f" within 1e-6; {val['misread_period']} misread by the sweep (the orbit's "
                     f"minimal period divides the sweep's period), not counted")
        jumps_ok = explained >= min_explained * len(jumps)
        lines.append(f"{'ok' if jumps_ok else 'FAIL'} {system}: {explained} of {len(jumps)} "
                     f"sweep jumps between periodic attractors explained by a located "
                     f"bifurcation ending the sheet they leave (need {100 * min_explained:g} %; "
                     f"{bridged} across unresolved sweep points); "
                     f"{len(unexplained)} unexplained, listed")
        for r in unexplained.itertuples(index=False):
            lines.append(f"    unexplained: {r.direction} sweep, Omega {r.omega_from:.6f} -> "
                         f"{r.omega_to:.6f} ({r.bridged} bridged), {r.sheet_from} -> "
                         f"{r.sheet_to}: {r.left_sheet_end}")
        lines += fold_ride_lines(case_dir, system)
        total, within = val["liouville_points"], val["liouville_within_bound"]
        lines.append(f"{'ok' if within == total else 'FAIL'} {system}: Liouville on {within} of "
                     f"{total} continued points ({val['liouville_within_1e-8']} within 1e-8, the "
                     f"rest within cond(M) times the shooting's rtol; largest error "
                     f"{val['liouville_error_max']})")
        cmax, bound = val["complex_pair_modulus_max"], val["complex_pair_modulus_bound"]
        ns_ok = cmax is None or is_stable(cmax)
        lines.append(f"{'ok' if ns_ok else 'FAIL'} {system}: largest complex-pair modulus "
                     f"{cmax} (bound exp(-xi33 n T) = {bound})")
    return lines + curve_lines(case_dir)


#: the status of a curve check that does not hold (reported, not failing: :func:`curve_lines`)
MISS = "MISS"


def curve_lines(case_dir) -> list[str]:
    """The checks of the bifurcation curves against the map rows' located points
    (``curves/validation.json``, :func:`replicate.results.maps.curves.check_all`), when the case has
    them: each located fold and doubling of period <= 2 on a curve within the tolerance; each
    located grazing too, or farther from tangency than the curve's crossing of its row (the
    one-parameter location counts boundary crossings, which the integrator sees only past a
    step); each curve crossing of a row a located point, or the partner of such a grazing, or,
    on an orbit the row did not trace, a point the row's analysis locates on a branch of that
    orbit traced from it (``GearCurveStudy.located_locally`` of
    :mod:`replicate.analysis.orbits.gear_curves`). A miss is reported as ``MISS``, not ``FAIL``:
    it does not fail the check (System A's curves stop at the kinks where they meet a grazing)."""
    path = Path(case_dir) / "curves" / "validation.json"
    if not path.exists():
        return []
    lines = []
    for system, v in read_json(path).items():
        tol = v["match_tolerance"]
        grazing_off = v["off_curve_by_kind"].get("grazing", 0)
        lines.append(
            f"{'ok' if v['off_curve_folds_doublings'] == 0 else MISS} {system} curves: "
            f"{v['located_on_curve']} of {v['located_points']} located folds, doublings and "
            f"grazings of the map rows on a curve within {tol:g} in Omega; "
            f"{v['off_curve_folds_doublings']} folds or doublings off every curve"
            + (f"; {v['detected_not_located']} detected but not located by their row, listed, "
               f"not counted" if v.get("detected_not_located") else ""))
        nearer = v["off_curve_grazings_nearer_tangency_on_curve"]
        lines.append(
            f"{'ok' if nearer == grazing_off else MISS} {system} curves: of {grazing_off} "
            f"grazings off their curve, {nearer} are farther from tangency than the curve's "
            f"crossing (largest tangency gap at a crossing "
            f"{v['off_curve_grazings_tangency_gap_curve_max']}, smallest at a located grazing "
            f"{v['off_curve_grazings_tangency_gap_located_min']})")
        unexplained = v["crossings_not_located_unexplained"]
        untraced = v["crossings_not_located_untraced"]
        lines.append(
            f"{'ok' if unexplained == 0 and untraced == 0 else MISS} {system} curves: "
            f"{v['crossings_located']} of {v['curve_crossings']} curve crossings of the rows are "
            f"located points; of the rest {v['crossings_not_located_grazing_partner']} are those "
            f"grazings' crossings, {v.get('crossings_located_locally', 0)} on orbits the row did "
            f"not trace are located by the row's analysis of that orbit, {untraced} on such "
            f"orbits are not, {unexplained} on a traced branch are not located")
    return lines


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python -m replicate.results.orbit_validation results/<case>", file=sys.stderr)
        return 2
    lines = check(args[0])
    print("\n".join(lines))
    return 1 if any(line.startswith("FAIL") for line in lines) else 0


if __name__ == "__main__":
    raise SystemExit(main())
