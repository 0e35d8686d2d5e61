"""The README's results block, generated from a built case: its claims report and summary.

The numbers the README quotes for the paper case (verdict counts, the A-vs-B measures, the
bifurcation analysis counts) are not typed by hand: rule ``readme_results`` writes them to
``results/<case>/readme_results.md``, and the README holds a copy of that file between the marker
lines :data:`BEGIN` and :data:`END`. A test (``tests/unit/test_readme_results.py``) renders the block
from the pinned paper run (``tests/data/claims/``) and fails when the committed README differs.

    python -m replicate.readme_results update README.md results/paper/readme_results.md
    python -m replicate.readme_results check README.md results/paper/readme_results.md

``update`` replaces the README's block by the file; ``check`` exits 1 if they differ.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Callable, Mapping, Sequence

import pandas as pd

from replicate import io
from replicate.claims import FAILS, HOLDS, NOT_EVALUABLE, UNDECIDED, VERDICTS
from replicate.summary import lookup, read_summary

BEGIN = (
    "<!-- BEGIN generated results (rule readme_results -> results/paper/readme_results.md; "
    "python -m replicate.readme_results update README.md ...): do not edit by hand -->"
)
END = "<!-- END generated results -->"

#: Verdicts in the order the block lists them.
VERDICT_ORDER = VERDICTS


def _number(value: float, digits: int = 3) -> str:
    """``digits`` significant digits; a missing value (NaN: not computed, e.g. nothing found) is
    shown as such, not as a number."""
    if not math.isfinite(value):
        return "n/a"
    return f"{value:.{digits}g}"


def _count(value: float) -> str:
    return "n/a" if not math.isfinite(value) else str(int(round(value)))


def _percent(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{_number(100 * value)} %"


#: Rows of the A-vs-B table: (label, summary branch, metric, format). The independent sweep for
#: the sweep measures (every point from the same start); ``orbits`` for the bifurcation analysis.
ROWS: tuple[tuple[str, str, str, Callable[[float], str]], ...] = (
    ("period-1 share of the Omega range", "independent", "fraction_period1", _percent),
    ("chaotic share of the Omega range", "independent", "fraction_chaotic", _percent),
    ("widest chaotic interval (Omega)", "independent", "chaotic_width_max", _number),
    ("largest Lyapunov exponent", "independent", "largest_lyapunov_max", lambda v: _number(v, 2)),
    ("period-1 first lost at Omega", "independent", "first_omega_period1_lost", _number),
    ("periodic branches traced by continuation", "orbits", "orbit_branches", _count),
    ("folds with a stable side (jumps)", "orbits", "orbit_stable_folds", _count),
    ("of those, ridden by the approaching up or down sweep", "orbits", "orbit_stable_folds_ridden",
     _count),
    ("of those, left by that sweep within two grid steps of the fold", "orbits",
     "orbit_ridden_folds_left_at_fold", _count),
    ("hysteresis loops", "orbits", "orbit_hysteresis_loops", _count),
    ("share of the range with coexisting attractors", "orbits", "orbit_fraction_coexistence",
     _percent),
    ("grazing points of attractors", "orbits", "orbit_attractor_grazing", _count),
    ("border collisions", "orbits", "orbit_border_collisions", _count),
    ("period doublings", "orbits", "orbit_period_doublings", _count),
    ("Neimark-Sacker points", "orbits", "orbit_neimark_sacker", _count),
    ("largest modulus of a complex multiplier pair", "orbits", "orbit_complex_pair_max",
     lambda v: _number(v, 5)),
    ("periodic sweep points on a traced stable branch", "orbits",
     "orbit_fraction_on_stable_branch", _percent),
)


def render(claims: Sequence[Mapping], table: pd.DataFrame, case: str) -> str:
    """The block's Markdown (without the markers): ``claims`` as in ``claims_report.json``
    (``id``, ``verdict``), ``table`` the case's comparative summary (long form)."""
    counts = {v: [c["id"] for c in claims if c["verdict"] == v] for v in VERDICT_ORDER}
    other = [c["id"] for c in claims if c["verdict"] not in VERDICT_ORDER]
    if other:
        raise ValueError(f"claims with verdicts other than {VERDICT_ORDER}: {other}")
    points = lookup(table, "A", "independent", "n_points")
    lo, hi = (lookup(table, "A", "independent", m) for m in ("omega_min", "omega_max"))
    lines = [
        f"{len(counts[HOLDS])} of the {len(claims)} claims we extracted hold, "
        f"{len(counts[FAILS])} do not, {len(counts[UNDECIDED])} are undecided (within the "
        f"numerical noise the null variants measure) and {len(counts[NOT_EVALUABLE])} cannot be "
        f"judged from the model (`results/{case}/claims_report.md`; {_count(points)} Omega "
        f"points per sweep on [{_number(lo)}, {_number(hi)}]).",
        "",
        "| | System A | System B |",
        "|---|---:|---:|",
    ]
    for label, branch, metric, fmt in ROWS:
        a, b = (fmt(lookup(table, system, branch, metric)) for system in ("A", "B"))
        lines.append(f"| {label} | {a} | {b} |")
    jumps = [
        f"{_count(lookup(table, s, 'orbits', 'orbit_sweep_jumps_explained'))} of "
        f"{_count(lookup(table, s, 'orbits', 'orbit_sweep_jumps'))}"
        for s in ("A", "B")
    ]
    lines.append(f"| up/down sweep jumps explained by a located bifurcation | {jumps[0]} | {jumps[1]} |")
    lines.append("")
    for verdict in VERDICT_ORDER:
        if counts[verdict]:
            ids = ", ".join(f"`{i}`" for i in counts[verdict])
            lines.append(f"- **{verdict}** ({len(counts[verdict])}): {ids}")
    return "\n".join(lines) + "\n"


def write_block(summary_csv, report_json, output, case: str) -> str:
    """The workflow job: the block of a built case, from its summary CSV and claims report."""
    block = render(io.read_json(report_json)["claims"], read_summary(summary_csv), case)
    io.write_text(output, block)
    return block


def _bounds(text: str, where: str) -> tuple[int, int]:
    """Start and end offsets of the block's content between the marker lines of ``text``."""
    begins, ends = text.count(BEGIN + "\n"), text.count("\n" + END)
    if begins != 1 or ends != 1:
        raise ValueError(
            f"{where}: must hold the marker lines once each (found {begins} x BEGIN, {ends} x END):"
            f"\n  {BEGIN}\n  {END}"
        )
    start = text.index(BEGIN + "\n") + len(BEGIN) + 1
    end = text.index("\n" + END) + 1
    if end < start:
        raise ValueError(f"{where}: the END marker comes before the BEGIN marker")
    return start, end


def extract(text: str, where: str = "README") -> str:
    """The content of the generated block of ``text``."""
    start, end = _bounds(text, where)
    return text[start:end]


def splice(text: str, block: str, where: str = "README") -> str:
    """``text`` with its generated block replaced by ``block``."""
    start, end = _bounds(text, where)
    return text[:start] + block + text[end:]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m replicate.readme_results", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("action", choices=("update", "check"))
    parser.add_argument("readme", type=Path)
    parser.add_argument("block", type=Path, help="results/<case>/readme_results.md")
    args = parser.parse_args(argv)
    try:
        text = args.readme.read_text(encoding="utf-8")
        block = args.block.read_text(encoding="utf-8")
        if args.action == "check":
            if extract(text, str(args.readme)) != block:
                print(f"{args.readme}: the generated results block differs from {args.block}; run "
                      f"`python -m replicate.readme_results update {args.readme} {args.block}`")
                return 1
            print(f"{args.readme}: the generated results block equals {args.block}")
            return 0
        io.write_text(args.readme, splice(text, block, str(args.readme)))
        print(f"{args.readme}: results block replaced by {args.block}")
        return 0
    except (OSError, ValueError) as exc:
        print(f"replicate.readme_results: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
