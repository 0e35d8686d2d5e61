"""Compare two paper-resolution result trees on the terms a performance change must keep.

    python benchmarks/compare_paper_trees.py REFERENCE_RESULTS NEW_RESULTS [--json OUT]

The terms are issue 24's "What must not move"; each is checked on what both trees hold (a term
with nothing to compare says so: a sweep-stage run has no bifurcation tables):

* ``sweep class/period``: every point (case, system, mode, direction, point_index) of every sweep
  table has the same motion class and period. A point the reference left ``unresolved`` may be
  resolved in the new tree (the adaptive transient's extension exists to do that): it is listed
  as ``resolved`` and is no violation; every other change is one.
* ``sweep points``: both trees hold the same points at the same Omega.
* ``largest exponent``: on the points of the same class and period, ``|lle_new - lle_ref| <=
  sqrt(err_ref^2 + err_new^2)``, the combined standard error. A periodic point's exponent comes
  from its orbit's monodromy and is reported with error 0 (it is not an average); its
  difference between two runs is the orbit's convergence and integration error, held to
  ``--monodromy-atol`` (1e-4: a fiftieth of the classifier's zero band 0.005, so no class
  threshold is near).
* ``folds/doublings``: per (case, system, kind, period) the same number of events in
  ``tables/bifurcation_points_*.csv``, each within 1e-7 in Omega of its partner (in Omega order);
  ``grazings`` within one branch step (``--branch-step``, the continuation's ``max_omega_step``).
* ``basins``: on the panels (case, system, Omega) both trees have, labels identical on the smooth
  systems (``--smooth``), each attractor's fraction within 0.5 percentage points elsewhere.
* ``verdicts``: every claim's (and claim branch's) verdict of every ``claims_report.json`` equal.

``--noise TREE``: a noise tree of the reference (``benchmarks/noise_tree.py``: the reference path
after a null change of the integrator's rtol). Where a sweep is sensitive (a continuation through
chaos and tori hands each point the previous one's end state, so any change upstream, rounding
included, can move a point onto another attractor), the reference path moves too: a point whose
class or exponent the noise tree also moves is noted, not counted, and the noise tree's own
counts are shown in column ``noise``.

Prints one row per term (compared, violations, worst) and the details of every violation; exits
1 on any violation, 0 otherwise.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

KEY = ["case", "system", "mode", "direction", "point_index"]
SWEEP_COLUMNS = KEY + ["omega", "status", "motion_class", "period", "largest_lyapunov",
                       "largest_lyapunov_err"]
DOUBLING_ATOL = 1e-7


def sweep_tables(root: Path) -> dict[tuple[str, str], pd.DataFrame]:
    """(case dir, system) -> the system's sweep rows: the gathered ``sweep_{system}.parquet``, or
    else its chunk and continuation parts (a tree still being built)."""
    out = {}
    for sweep_dir in sorted(root.glob("**/sweep")):
        if not sweep_dir.is_dir():
            continue
        where = str(sweep_dir.parent.relative_to(root))
        systems = {p.stem.removeprefix("sweep_") for p in sweep_dir.glob("sweep_*.parquet")}
        systems |= {p.name for p in sweep_dir.iterdir() if p.is_dir()}
        for system in sorted(systems):
            gathered = sweep_dir / f"sweep_{system}.parquet"
            parts = ([gathered] if gathered.exists() else
                     sorted(sweep_dir.glob(f"{system}/independent/*.parquet"))
                     + sorted(sweep_dir.glob(f"{system}/continuation_*.parquet")))
            if parts:
                frame = pd.concat([pd.read_parquet(p, columns=SWEEP_COLUMNS) for p in parts],
                                  ignore_index=True)
                out[(where, system)] = frame
    return out


class Term:
    def __init__(self, name: str, bound: str):
        self.name, self.bound = name, bound
        self.compared = 0
        self.worst = 0.0
        self.violations: list[str] = []
        #: the sweep point of each violation (None: not a point's)
        self.keys: list = []
        self.notes: list[str] = []
        self.noise: int | None = None

    def violate(self, text: str, key=None) -> None:
        self.violations.append(text)
        self.keys.append(key)

    def excuse(self, noisy: set) -> None:
        """Move the violations at the points in ``noisy`` (where the noise tree differs from
        the reference on this term too) to the notes."""
        kept = [(v, k) for v, k in zip(self.violations, self.keys) if k is None or k not in noisy]
        self.notes += [f"as in the noise tree: {v}" for v, k in zip(self.violations, self.keys)
                       if k is not None and k in noisy]
        self.violations, self.keys = [v for v, _ in kept], [k for _, k in kept]

    def row(self) -> str:
        state = "n/a" if not self.compared else ("FAIL" if self.violations else "ok")
        noise = "" if self.noise is None else f" {self.noise:>6}"
        return (f"{self.name:<22} {self.bound:<34} {self.compared:>8} {len(self.violations):>6}"
                f"{noise} {self.worst:>11.3g}  {state}")


def compare_sweeps(ref_root, new_root, terms, monodromy_atol):
    ref, new = sweep_tables(ref_root), sweep_tables(new_root)
    cls, pts, lle = terms["class"], terms["points"], terms["lle"]
    unresolved = {}
    for key in sorted(set(ref) | set(new)):
        if key not in ref or key not in new:
            pts.notes.append(f"{'/'.join(key)}: only in the {'reference' if key in ref else 'new'}"
                             " tree (not compared)")
            continue
        a = ref[key].set_index(KEY).sort_index()
        b = new[key].set_index(KEY).sort_index()
        unresolved[key] = (int((a["motion_class"] == "unresolved").sum()),
                           int((b["motion_class"] == "unresolved").sum()), len(a), len(b))
        pts.compared += len(a)
        if not a.index.equals(b.index):
            pts.violate(f"{'/'.join(key)}: points differ ({len(a)} vs {len(b)})")
            common = a.index.intersection(b.index)
            a, b = a.loc[common], b.loc[common]
        omega_gap = np.abs(a["omega"].to_numpy() - b["omega"].to_numpy())
        pts.worst = max(pts.worst, float(omega_gap.max(initial=0.0)))
        if np.any(omega_gap > 0):
            pts.violate(f"{'/'.join(key)}: Omega grids differ by {omega_gap.max():.3g}")
        cls.compared += len(a)
        changed = (a["motion_class"] != b["motion_class"]) | (a["period"] != b["period"])
        for idx in a.index[changed.to_numpy()]:
            before = f"{a.at[idx, 'motion_class']}/{a.at[idx, 'period']}"
            after = f"{b.at[idx, 'motion_class']}/{b.at[idx, 'period']}"
            text = (f"{'/'.join(key)} {idx[2]}/{idx[3]} point {idx[4]} "
                    f"(Omega {a.at[idx, 'omega']:.6f}): {before} -> {after}")
            if a.at[idx, "motion_class"] == "unresolved":
                cls.notes.append("resolved: " + text)
            else:
                cls.violate(text, (key, idx))
        same = ~changed & (a["status"] == 0) & (b["status"] == 0)
        la, lb = a.loc[same, "largest_lyapunov"], b.loc[same, "largest_lyapunov"]
        ea, eb = a.loc[same, "largest_lyapunov_err"], b.loc[same, "largest_lyapunov_err"]
        combined = np.hypot(ea.to_numpy(), eb.to_numpy())
        bound = np.where(combined > 0, combined, monodromy_atol)
        gap = np.abs(la.to_numpy() - lb.to_numpy())
        lle.compared += int(same.sum())
        if gap.size:
            lle.worst = max(lle.worst, float(np.max(gap / bound)))
        for j in np.flatnonzero(gap > bound):
            idx = la.index[j]
            lle.violate(f"{'/'.join(key)} {idx[2]}/{idx[3]} point {idx[4]}: "
                        f"{la.iloc[j]:.6g} vs {lb.iloc[j]:.6g} (bound {bound[j]:.3g})", (key, idx))
    return unresolved


def paired_files(ref_root, new_root, pattern, term):
    """(path relative to the trees, reference file, new file) of every reference file matching
    ``pattern`` that the new tree has too; the others are noted on ``term``."""
    for path in sorted(ref_root.glob(pattern)):
        rel = path.relative_to(ref_root)
        if (new_root / rel).exists():
            yield rel, path, new_root / rel
        else:
            term.notes.append(f"{rel}: not in the new tree")


def compare_bifurcations(ref_root, new_root, terms, branch_step):
    fd, gr = terms["folds"], terms["grazings"]
    for rel, path, other in paired_files(ref_root, new_root,
                                         "**/tables/bifurcation_points_*.csv", fd):
        a, b = pd.read_csv(path), pd.read_csv(other)
        for (kind, period), rows in a.groupby(["kind", "period"]):
            term, atol = (gr, branch_step) if kind == "grazing" else (fd, DOUBLING_ATOL)
            partner = b[(b["kind"] == kind) & (b["period"] == period)]
            oa, ob = np.sort(rows["omega"].to_numpy()), np.sort(partner["omega"].to_numpy())
            term.compared += len(oa)
            if len(oa) != len(ob):
                term.violate(f"{rel} {kind} period {period}: {len(oa)} vs {len(ob)}")
                continue
            gap = np.abs(oa - ob)
            if gap.size:
                term.worst = max(term.worst, float(gap.max()))
            for x, y in zip(oa[gap > atol], ob[gap > atol]):
                term.violate(f"{rel} {kind} period {period}: {x:.10f} vs {y:.10f}")
        extra = set(map(tuple, b[["kind", "period"]].values)) - set(map(tuple, a[["kind", "period"]].values))
        for kind, period in sorted(extra):
            (gr if kind == "grazing" else fd).violate(f"{rel}: new {kind} period {period}")


def compare_basins(ref_root, new_root, terms, smooth):
    term = terms["basins"]
    for rel, path, other in paired_files(ref_root, new_root,
                                         "**/continuation/basins_*.parquet", term):
        system = path.stem.removeprefix("basins_")
        a, b = pd.read_parquet(path), pd.read_parquet(other)
        b_by_omega = {round(float(o), 9): row for o, row in zip(b["omega"], b.itertuples())}
        for row in a.itertuples():
            partner = b_by_omega.get(round(float(row.omega), 9))
            if partner is None:
                term.violate(f"{rel}: no panel at Omega {row.omega:.6f} in the new tree")
                continue
            la, lb = np.asarray(row.labels), np.asarray(partner.labels)
            term.compared += 1
            if system in smooth:
                differ = int(np.sum(la != lb)) if la.shape == lb.shape else la.size
                term.worst = max(term.worst, float(differ))
                if differ:
                    term.violate(f"{rel} Omega {row.omega:.6f}: {differ} labels differ")
            else:
                codes = np.union1d(la, lb)
                gaps = [abs(np.mean(la == c) - np.mean(lb == c)) * 100 for c in codes]
                term.worst = max(term.worst, max(gaps))
                if max(gaps) > 0.5:
                    term.violate(f"{rel} Omega {row.omega:.6f}: a fraction moves by "
                                           f"{max(gaps):.2f} points")


def verdicts(report: dict) -> dict[str, str]:
    out = {}
    for claim in report.get("claims", []):
        name = claim.get("claim", "?")
        out[name] = claim.get("verdict", "")
        for branch in claim.get("branches", []):
            out[f"{name} [{branch.get('branch')}]"] = branch.get("verdict", "")
    return out


def compare_verdicts(ref_root, new_root, terms):
    term = terms["verdicts"]
    for rel, path, other in paired_files(ref_root, new_root, "**/claims_report.json", term):
        a = verdicts(json.loads(path.read_text()))
        b = verdicts(json.loads(other.read_text()))
        term.compared += len(a)
        for name in sorted(set(a) | set(b)):
            if a.get(name) != b.get(name):
                term.violate(f"{rel}: {name[:80]}: {a.get(name)} -> {b.get(name)}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("reference", type=Path, help="the reference results/ directory")
    parser.add_argument("new", type=Path, help="the results/ directory to check")
    parser.add_argument("--monodromy-atol", type=float, default=1e-4)
    parser.add_argument("--branch-step", type=float, default=0.005,
                        help="continuation max_omega_step of the resolution (paper: 0.005)")
    parser.add_argument("--smooth", nargs="*", default=["B", "C", "E"],
                        help="systems with a smooth field, whose basin labels must be identical")
    parser.add_argument("--json", type=Path, help="also write the table and details here")
    parser.add_argument("--noise", type=Path,
                        help="a noise tree of the reference (benchmarks/noise_tree.py: the "
                        "reference path after a null change): a sweep point's change that the "
                        "noise tree shows too is noted, not a violation; its counts are shown")
    parser.add_argument("--details", type=int, default=30, help="details printed per term")
    args = parser.parse_args(argv)
    terms = {
        "points": Term("sweep points", "same points, same Omega"),
        "class": Term("sweep class/period", "identical (unresolved may resolve)"),
        "lle": Term("largest exponent", "<= combined std error (x bound)"),
        "folds": Term("folds/doublings", f"<= {DOUBLING_ATOL:g} in Omega"),
        "grazings": Term("grazings", f"<= one branch step {args.branch_step:g}"),
        "basins": Term("basins", "smooth: identical; else <= 0.5 pt"),
        "verdicts": Term("verdicts", "identical"),
    }
    unresolved = compare_sweeps(args.reference, args.new, terms, args.monodromy_atol)
    if args.noise:
        noise_terms = {k: Term(t.name, t.bound) for k, t in terms.items()}
        compare_sweeps(args.reference, args.noise, noise_terms, args.monodromy_atol)
        for name in ("class", "lle"):
            terms[name].noise = len(noise_terms[name].violations)
            terms[name].excuse({k for k in noise_terms[name].keys if k is not None})
    compare_bifurcations(args.reference, args.new, terms, args.branch_step)
    compare_basins(args.reference, args.new, terms, set(args.smooth))
    compare_verdicts(args.reference, args.new, terms)
    noise = f" {'noise':>6}" if args.noise else ""
    print(f"{'term':<22} {'bound':<34} {'compared':>8} {'viol.':>6}{noise} {'worst':>11}  state")
    for term in terms.values():
        print(term.row())
    print("\nunresolved points (reference -> new) per sweep table:")
    for key, (ua, ub, na, nb) in unresolved.items():
        print(f"  {'/'.join(key):<28} {ua:>4} -> {ub:<4} of {na}")
    for term in terms.values():
        for line in term.violations[:args.details]:
            print(f"VIOLATION {term.name}: {line}")
        if len(term.violations) > args.details:
            print(f"VIOLATION {term.name}: ... {len(term.violations) - args.details} more")
        for line in term.notes[:args.details]:
            print(f"note {term.name}: {line}")
    if args.json:
        args.json.write_text(json.dumps({
            "reference": str(args.reference), "new": str(args.new),
            "terms": {k: {"bound": t.bound, "compared": t.compared, "worst": t.worst,
                          "violations": t.violations, "notes": t.notes}
                      for k, t in terms.items()},
            "unresolved": {"/".join(k): {"reference": v[0], "new": v[1], "points": v[2]}
                           for k, v in unresolved.items()},
        }, indent=1) + "\n")
    return 1 if any(t.violations for t in terms.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
