"""The generated results blocks of the README and of docs/claims.md, from a built case: its
claims report and summary.

The numbers the README quotes for the paper case (verdict counts, the A-vs-B measures, the
bifurcation analysis counts) are not typed by hand: rule ``readme_results`` writes them to
``results/<case>/readme_results.md``, and the README holds a copy of that file between the marker
lines :data:`BEGIN` and :data:`END`. The same rule writes ``results/<case>/claims_doc_results.md``:
the *named* blocks of ``docs/claims.md`` (each between the marker lines of :func:`markers`), e.g.
every claim's verdict with the numbers behind it. Tests (``tests/unit/test_readme_results.py``)
render the blocks from the pinned paper run (``tests/data/claims/``) and fail when the committed
README or docs/claims.md differs.

    python -m replicate.results.readme_results update README.md results/paper/readme_results.md
    python -m replicate.results.readme_results update docs/claims.md results/paper/claims_doc_results.md
    python -m replicate.results.readme_results check README.md results/paper/readme_results.md

``update`` replaces the file's block(s) by the generated ones (a generated file with named blocks
replaces each block of that name); ``check`` exits 1 if they differ.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Callable, Mapping, Sequence

import pandas as pd

from replicate import io
from replicate.results.claims import FAILS, HOLDS, NOT_EVALUABLE, UNDECIDED, VERDICTS
from replicate.results.summary import lookup, read_summary
from replicate.results.tables import markdown_table

BEGIN = (
    "<!-- BEGIN generated results (rule readme_results -> results/paper/readme_results.md; "
    "python -m replicate.results.readme_results update README.md ...): do not edit by hand -->"
)
END = "<!-- END generated results -->"

#: Names of the generated blocks of docs/claims.md, in the order the generated file holds them.
CLAIMS_DOC_BLOCKS = ("claims-verdicts",)


#: Where each named block comes from (the rule, its output, the file it goes into).
BLOCK_SOURCES = {
    **{name: ("readme_results", "results/paper/claims_doc_results.md", "docs/claims.md")
       for name in CLAIMS_DOC_BLOCKS},
    "decomposition": ("decomposition", "results/decomposition/readme_decomposition.md",
                      "README.md"),
}


def markers(name: str | None = None) -> tuple[str, str]:
    """The BEGIN and END marker lines of the block ``name`` (``None``: the README's block)."""
    if name is None:
        return BEGIN, END
    rule, output, into = BLOCK_SOURCES[name]
    return (
        f"<!-- BEGIN generated {name} (rule {rule} -> {output}; python -m "
        f"replicate.results.readme_results update {into} ...): do not edit by hand -->",
        f"<!-- END generated {name} -->",
    )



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


def render(claims: Sequence[Mapping], table: pd.DataFrame, report: str) -> str:
    """The block's Markdown (without the markers): ``claims`` as in ``claims_report.json``
    (``id``, ``verdict``), ``table`` the case's comparative summary (long form), ``report`` the
    claims report's path as the block cites it (``replicate.study.layout``)."""
    counts = {v: [c["id"] for c in claims if c["verdict"] == v] for v in VERDICTS}
    other = [c["id"] for c in claims if c["verdict"] not in VERDICTS]
    if other:
        raise ValueError(f"claims with verdicts other than {VERDICTS}: {other}")
    points = lookup(table, "A", "independent", "n_points")
    lo, hi = (lookup(table, "A", "independent", m) for m in ("omega_min", "omega_max"))
    lines = [
        f"{len(counts[HOLDS])} of the {len(claims)} claims we extracted hold, "
        f"{len(counts[FAILS])} do not, {len(counts[UNDECIDED])} are undecided (within the "
        f"numerical noise the null variants measure) and {len(counts[NOT_EVALUABLE])} cannot be "
        f"judged from the model (`{report}`; {_count(points)} Omega "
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
    bridged = [_count(lookup(table, s, "orbits", "orbit_sweep_jumps_bridged")) for s in ("A", "B")]
    lines.append(f"| up/down sweep jumps explained by a located bifurcation | {jumps[0]} | {jumps[1]} |")
    lines.append(f"| of those jumps, across unresolved sweep points (bridged) | {bridged[0]} | "
                 f"{bridged[1]} |")
    lines.append("")
    for verdict in VERDICTS:
        if counts[verdict]:
            ids = ", ".join(f"`{i}`" for i in counts[verdict])
            lines.append(f"- **{verdict}** ({len(counts[verdict])}): {ids}")
    return "\n".join(lines) + "\n"


def render_claims_verdicts(claims: Sequence[Mapping], table: pd.DataFrame, case: str,
                           report: str) -> str:
    """docs/claims.md's block ``claims-verdicts``: the verdict counts and, per claim, its verdict
    with the numbers its predicate compared (or why it cannot be judged), verdicts in the order
    of :data:`replicate.results.claims.VERDICTS`."""
    other = sorted({c["verdict"] for c in claims} - set(VERDICTS))
    if other:
        raise ValueError(f"claims with verdicts other than {VERDICTS}: {other}")
    ordered = sorted(claims, key=lambda c: VERDICTS.index(c["verdict"]))  # stable: claim order
    counts = ", ".join(f"{v}: {sum(c['verdict'] == v for c in claims)}" for v in VERDICTS)
    points = lookup(table, "A", "independent", "n_points")
    lo, hi = (lookup(table, "A", "independent", m) for m in ("omega_min", "omega_max"))
    rows = pd.DataFrame(
        [
            {
                "verdict": c["verdict"],
                "claim": f"`{c['id']}`",
                "numbers (the predicate's comparisons, or why it is not judged)": (
                    "; ".join(check for b in c.get("branches", []) for check in b["checks"])
                    or c.get("reason", "")
                ),
            }
            for c in ordered
        ]
    )
    return (
        f"{len(claims)} claims, `{case}` case, {_count(points)} Omega points per sweep on "
        f"[{_number(lo)}, {_number(hi)}]: {counts} (`{report}`).\n\n"
        + markdown_table(rows)
    )


def render_claims_doc(claims: Sequence[Mapping], table: pd.DataFrame, case: str,
                      report: str) -> str:
    """The generated file of docs/claims.md: each block of :data:`CLAIMS_DOC_BLOCKS` between its
    marker lines."""
    parts = {"claims-verdicts": render_claims_verdicts(claims, table, case, report)}
    out = []
    for name in CLAIMS_DOC_BLOCKS:
        begin, end = markers(name)
        out.append(f"{begin}\n{parts[name]}{end}\n")
    return "\n".join(out)


def write_block(summary_csv, report_json, output, case: str, report: str,
                claims_doc=None) -> str:
    """The workflow job: the README block of a built case, from its summary CSV and claims
    report, and (to ``claims_doc``) the blocks of docs/claims.md; ``report`` as for
    :func:`render`."""
    claims, table = io.read_json(report_json)["claims"], read_summary(summary_csv)
    block = render(claims, table, report)
    io.write_text(output, block)
    if claims_doc is not None:
        io.write_text(claims_doc, render_claims_doc(claims, table, case, report))
    return block


def _bounds(text: str, where: str, name: str | None = None) -> tuple[int, int]:
    """Start and end offsets of the content of block ``name`` between its marker lines."""
    begin, end_ = markers(name)
    begins, ends = text.count(begin + "\n"), text.count("\n" + end_)
    if begins != 1 or ends != 1:
        raise ValueError(
            f"{where}: must hold the marker lines once each (found {begins} x BEGIN, {ends} x END):"
            f"\n  {begin}\n  {end_}"
        )
    start = text.index(begin + "\n") + len(begin) + 1
    end = text.index("\n" + end_) + 1
    if end < start:
        raise ValueError(f"{where}: the END marker comes before the BEGIN marker")
    return start, end


def extract(text: str, where: str = "README", name: str | None = None) -> str:
    """The content of the generated block ``name`` of ``text``."""
    start, end = _bounds(text, where, name)
    return text[start:end]


def splice(text: str, block: str, where: str = "README", name: str | None = None) -> str:
    """``text`` with its generated block ``name`` replaced by ``block``."""
    start, end = _bounds(text, where, name)
    return text[:start] + block + text[end:]


def named_blocks(generated: str) -> dict[str | None, str]:
    """{name: content} of a generated file: its named blocks (:func:`markers`), or, if it has
    none, the whole file as the README's block (name ``None``)."""
    names = [n for n in BLOCK_SOURCES if markers(n)[0] in generated]
    if not names:
        return {None: generated}
    return {n: extract(generated, "the generated file", n) for n in names}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m replicate.results.readme_results",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("action", choices=("update", "check"))
    parser.add_argument("readme", type=Path, help="README.md or docs/claims.md")
    parser.add_argument("block", type=Path, help="results/<case>/readme_results.md or "
                                                 "results/<case>/claims_doc_results.md")
    args = parser.parse_args(argv)
    try:
        text = args.readme.read_text(encoding="utf-8")
        blocks = named_blocks(args.block.read_text(encoding="utf-8"))
        if args.action == "check":
            stale = [n for n, b in blocks.items() if extract(text, str(args.readme), n) != b]
            if stale:
                print(f"{args.readme}: the generated results block differs from {args.block}; run "
                      "`python -m replicate.results.readme_results update "
                      f"{args.readme} {args.block}`")
                return 1
            print(f"{args.readme}: the generated results block equals {args.block}")
            return 0
        for name, block in blocks.items():
            text = splice(text, block, str(args.readme), name)
        io.write_text(args.readme, text)
        print(f"{args.readme}: results block replaced by {args.block}")
        return 0
    except (OSError, ValueError) as exc:
        print(f"replicate.results.readme_results: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
