"""The paper's claims as executable predicates over the comparative summary table.

``data/published/claims.yaml`` lists each claim (restated in our words, with its section) and a
predicate: comparisons ``left op factor * right + offset`` of summary metrics
(:mod:`replicate.results.summary`) combined with ``all``/``any``, evaluated on one or more sweeps
(*branches*) with the quantifier ``any`` or ``all``. The verdict is

* ``HOLDS`` -- the predicate is true (on some/every branch, as the quantifier says);
* ``DOES NOT HOLD`` -- it is false on every evaluable branch (``any``) or on some branch (``all``);
* ``UNDECIDED`` -- a comparison it rests on is within its ``margin``: left and bound differ by no
  more than the numerical noise that the null variants measured (docs/claims.md, "Margins"), so
  the sign of the difference is not a fact about the model;
* ``NOT EVALUABLE`` -- a number it needs is missing, more than ``max_unclassified_fraction`` of a
  sweep it reads is unresolved or failed, or the claim has no predicate (``not_evaluable`` says
  why).

A claim that does not hold is a scientific result, not a failure: nothing here raises for it.
"""

from __future__ import annotations

import logging
import math
import operator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import pandas as pd

from replicate import io
from replicate.results.summary import (CONTINUATION, CROSS, METRICS, lookup, metric_scope,
                                       read_summary)
from replicate.settings.errors import ConfigError
from replicate.settings.paths import workflow_root
from replicate.settings.schema import load_schema, validate
from replicate.settings.strict_yaml import load_yaml

log = logging.getLogger("replicate")

HOLDS, FAILS, UNDECIDED, NOT_EVALUABLE = "HOLDS", "DOES NOT HOLD", "UNDECIDED", "NOT EVALUABLE"
VERDICTS = (HOLDS, FAILS, UNDECIDED, NOT_EVALUABLE)
#: a comparison within its margin (three-valued logic: True, False, WITHIN_MARGIN; None = missing)
WITHIN_MARGIN = "within margin"
_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


@dataclass(frozen=True)
class Claim:
    id: str
    section: str
    claim: str
    predicate: Mapping[str, Any] | None
    branches: tuple[str, ...] = ()
    quantifier: str = "all"
    tolerance: str = ""
    not_evaluable: str = ""


@dataclass(frozen=True)
class ClaimSet:
    claims: tuple[Claim, ...]
    max_unclassified_fraction: float
    source: str


def load_claims(path: str | Path | None = None, root: str | Path | None = None) -> ClaimSet:
    """Read and validate ``data/published/claims.yaml`` (default path under ``root``).

    Raises :class:`~replicate.settings.errors.ConfigError` listing every problem, each naming the claim:
    a comparison without ``left``, ``op`` or ``right``, a metric the summary does not report, a
    (system, branch, metric) the summary cannot produce
    (:data:`replicate.results.summary.METRIC_SCOPES`), a repeated id; then the schema. The workflow
    runs this when it is parsed, before any job.
    """
    path = Path(path) if path else workflow_root(root) / "data" / "published" / "claims.yaml"
    data = load_yaml(path)
    problems = _claim_problems(data, path)
    if problems:
        count = f"{len(problems)} problem{'s' if len(problems) != 1 else ''}"
        raise ConfigError(f"invalid claims ({count}):\n  " + "\n  ".join(problems))
    validate(data, load_schema("claims", root), path, what="claims")
    claims = []
    for raw in data["claims"]:
        claims.append(
            Claim(
                id=raw["id"],
                section=raw["section"],
                claim=" ".join(raw["claim"].split()),
                predicate=raw.get("predicate"),
                branches=tuple(raw.get("branches", ())),
                quantifier=raw.get("quantifier", "all"),
                tolerance=" ".join(raw.get("tolerance", "").split()),
                not_evaluable=" ".join(raw.get("not_evaluable", "").split()),
            )
        )
    settings = data["settings"]
    return ClaimSet(tuple(claims), float(settings["max_unclassified_fraction"]), data["source"])


_COMPARISON_KEYS = ("left", "op", "right")


def _claim_problems(data, path: Path) -> list[str]:
    """What the schema would report as an opaque "... or ..." (a predicate is one of several
    shapes) or cannot see (which metrics exist where), named by claim; [] if the claims are not
    a list of mappings (the schema then says so)."""
    claims = data.get("claims") if isinstance(data, dict) else None
    if not isinstance(claims, list):
        return []
    problems, seen = [], set()
    for index, raw in enumerate(claims):
        if not isinstance(raw, dict):
            continue
        name = f"claim `{raw.get('id', f'#{index + 1}')}` (claims.{index})"
        if raw.get("id") in seen:
            problems.append(f"{path}: {name}: the id is repeated; ids must be unique")
        seen.add(raw.get("id"))
        branches = raw.get("branches") or ()
        if isinstance(raw.get("predicate"), dict):
            _predicate_problems(raw["predicate"], "predicate", branches, f"{path}: {name}", problems)
    return problems


def _predicate_problems(predicate, where, branches, label, problems) -> None:
    if not isinstance(predicate, dict):
        return
    combined = [k for k in ("all", "any") if k in predicate]
    if combined:
        parts = predicate[combined[0]]
        for k, part in enumerate(parts if isinstance(parts, list) else []):
            _predicate_problems(part, f"{where}.{combined[0]}.{k}", branches, label, problems)
        return
    missing = [k for k in _COMPARISON_KEYS if k not in predicate]
    if missing:
        problems.append(
            f"{label}: comparison `{where}` is missing key(s) {', '.join(f'`{k}`' for k in missing)}; "
            f"a comparison needs {', '.join(_COMPARISON_KEYS)} (or combine comparisons with "
            "`all:` or `any:`)"
        )
    for side in ("left", "right"):
        term = predicate.get(side)
        if not isinstance(term, dict) or "metric" not in term:
            continue
        metric, system = term["metric"], term.get("system")
        if metric not in METRICS:
            problems.append(
                f"{label}: `{where}.{side}` names metric {metric!r}, which the summary does not "
                f"report; known metrics are {', '.join(METRICS)}"
            )
            continue
        systems, reported = metric_scope(metric)
        for branch in [term["branch"]] if "branch" in term else branches:
            if system not in systems or branch not in reported:
                problems.append(
                    f"{label}: `{where}.{side}` asks for metric {metric!r} of system {system!r} "
                    f"on branch {branch!r}, which the summary does not produce; {metric!r} "
                    f"exists for system(s) {', '.join(systems)} on branch(es) {', '.join(reported)}"
                )


def _terms(predicate):
    if predicate is None:
        return
    if "all" in predicate or "any" in predicate:
        for p in predicate.get("all", predicate.get("any", [])):
            yield from _terms(p)
    else:
        yield from (predicate[side] for side in ("left", "right") if side in predicate)


# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    """One evaluated comparison ``left op bound`` (``bound = factor * right + offset``): the
    numbers a verdict rests on. ``holds``: the comparison itself, whatever the margin;
    ``margin``: the half-width of its undecided band (0: none)."""

    left: float
    op: str
    bound: float
    margin: float
    holds: bool

    @property
    def within_margin(self) -> bool:
        return self.margin > 0.0 and abs(self.left - self.bound) <= self.margin


@dataclass
class BranchResult:
    branch: str
    verdict: str
    checks: list[str] = field(default_factory=list)
    numbers: dict[str, float] = field(default_factory=dict)
    reason: str = ""
    #: the comparisons evaluated, in the predicate's order (one missing a number is not here)
    comparisons: list[Comparison] = field(default_factory=list)


@dataclass
class ClaimResult:
    claim: Claim
    verdict: str
    branches: list[BranchResult]
    reason: str = ""

    def as_dict(self) -> dict:
        return {
            "id": self.claim.id,
            "section": self.claim.section,
            "claim": self.claim.claim,
            "tolerance": self.claim.tolerance,
            "quantifier": self.claim.quantifier,
            "verdict": self.verdict,
            "reason": self.reason,
            "branches": [
                {
                    "branch": b.branch,
                    "verdict": b.verdict,
                    "checks": b.checks,
                    "numbers": {k: (v if math.isfinite(v) else None) for k, v in b.numbers.items()},
                    "reason": b.reason,
                }
                for b in self.branches
            ],
        }


def _term_value(term, branch, table, numbers) -> tuple[float, str]:
    if "value" in term:
        return float(term["value"]), f"{term['value']:g}"
    br = term.get("branch", branch)
    value = lookup(table, term["system"], br, term["metric"])
    name = f"{term['system']}.{term['metric']}[{br}]"
    numbers[name] = value
    return value, f"{name} = {_num(value)}"


def _num(value: float) -> str:
    return "missing" if not math.isfinite(value) else f"{value:.4g}"


def _combine(parts, combinator: str):
    """``all``/``any`` over True, False, WITHIN_MARGIN and None (missing).

    ``all``: one False decides; else a missing number makes it missing; else a comparison within
    its margin makes it undecided. ``any``: one True decides, the rest in the mirror order.
    """
    decisive, other = (False, True) if combinator == "all" else (True, False)
    if any(p is decisive for p in parts):
        return decisive
    if any(p is None for p in parts):
        return None
    if any(p == WITHIN_MARGIN for p in parts):
        return WITHIN_MARGIN
    return other


def margin_width(margin: Mapping[str, Any] | None, left: float, bound: float) -> float:
    """The half-width of a comparison's undecided band: max(absolute, relative max(|l|, |b|))."""
    if not margin:
        return 0.0
    return max(float(margin.get("absolute", 0.0)),
               float(margin.get("relative", 0.0)) * max(abs(left), abs(bound)))


def _evaluate(predicate, branch, table, checks, numbers, comparisons):
    """True, False, WITHIN_MARGIN, or None when a number is missing."""
    if "all" in predicate or "any" in predicate:
        combinator = "all" if "all" in predicate else "any"
        parts = [_evaluate(p, branch, table, checks, numbers, comparisons)
                 for p in predicate[combinator]]
        return _combine(parts, combinator)
    left, ltext = _term_value(predicate["left"], branch, table, numbers)
    right, rtext = _term_value(predicate["right"], branch, table, numbers)
    factor, offset = float(predicate.get("factor", 1.0)), float(predicate.get("offset", 0.0))
    bound = factor * right + offset
    rhs = rtext
    if factor != 1.0:
        rhs = f"{factor:g} * ({rhs})"
    if offset != 0.0:
        rhs = f"{rhs} + {offset:g}"
    if factor != 1.0 or offset != 0.0:
        rhs = f"{rhs} = {_num(bound)}"
    if not (math.isfinite(left) and math.isfinite(bound)):
        checks.append(f"{ltext} {predicate['op']} {rhs}: not evaluable (missing number)")
        return None
    ok = bool(_OPS[predicate["op"]](left, bound))
    width = margin_width(predicate.get("margin"), left, bound)
    comparison = Comparison(left, predicate["op"], bound, width, ok)
    comparisons.append(comparison)
    if comparison.within_margin:
        checks.append(f"{ltext} {predicate['op']} {rhs}: {'true' if ok else 'false'}, but within "
                      f"the margin {width:.4g} of the null variants' noise: undecided")
        return WITHIN_MARGIN
    checks.append(f"{ltext} {predicate['op']} {rhs}: {'true' if ok else 'false'}"
                  + (f" (beyond the margin {width:.4g})" if width > 0.0 else ""))
    return ok


def _systems(predicate) -> set[str]:
    out = set()
    for term in _terms(predicate):
        if "system" in term:
            out |= {"A", "B"} if term["system"] == CROSS else {term["system"]}
    return out


def case_system_problems(claims: "ClaimSet", case) -> list[str]:
    """One line per claim that names a system ``case`` does not have (the claims of a case
    whose ``studies.claims`` is on are judged on its summary; such a claim could never be)."""
    have = set(case.system_names)
    problems = []
    for claim in claims.claims:
        missing = sorted(_systems(claim.predicate) - have) if claim.predicate else []
        if missing:
            problems.append(
                f"{case.path}: claim {claim.id!r} names system(s) {', '.join(missing)}, which "
                f"case {case.name!r} lacks (its systems: {', '.join(case.system_names)}); name "
                "its systems so, or set `studies.claims: false`"
            )
    return problems


def _unclassified(table, systems, branch, limit) -> str:
    """Reason the branch is too poorly classified to judge, or ''."""
    sweeps = ("up", "down") if branch == CONTINUATION else (branch,)
    for system in sorted(systems):
        for sweep in sweeps:
            value = lookup(table, system, sweep, "fraction_unclassified")
            if math.isfinite(value) and value > limit:
                return (
                    f"System {system}, {sweep} sweep: {value:.3g} of the range is unresolved or failed "
                    f"(more than {limit:g})"
                )
    return ""


def evaluate_claim(claim: Claim, table: pd.DataFrame, max_unclassified_fraction: float) -> ClaimResult:
    """Verdict of one claim on a summary long table
    (:func:`replicate.results.summary.read_summary`)."""
    if claim.predicate is None:
        return ClaimResult(claim, NOT_EVALUABLE, [], reason=claim.not_evaluable)
    results = []
    systems = _systems(claim.predicate)
    for branch in claim.branches:
        res = BranchResult(branch, NOT_EVALUABLE)
        value = _evaluate(claim.predicate, branch, table, res.checks, res.numbers,
                          res.comparisons)
        poor = _unclassified(table, systems, branch, max_unclassified_fraction)
        if poor:
            res.reason = poor
        elif value is None:
            res.reason = "a number the predicate needs is missing for this sweep"
        elif value == WITHIN_MARGIN:
            res.verdict = UNDECIDED
        else:
            res.verdict = HOLDS if value else FAILS
        results.append(res)
    verdict = combine_verdicts([r.verdict for r in results], claim.quantifier)
    reason = "; ".join(r.reason for r in results if r.reason) if verdict == NOT_EVALUABLE else ""
    if verdict == UNDECIDED:
        reason = ("a comparison it rests on is within its margin, the numerical noise measured by "
                  "the null variants (docs/claims.md, Margins)")
    return ClaimResult(claim, verdict, results, reason)


def combine_verdicts(verdicts: Sequence[str], quantifier: str) -> str:
    """The claim's verdict from its branches' verdicts.

    ``all``: one branch that does not hold decides; else one not evaluable makes the claim not
    evaluable; else one undecided makes it undecided; else it holds (no branch: not evaluable).
    ``any``: one branch that holds decides; else one undecided makes it undecided; else one that
    does not hold; else not evaluable.
    """
    if not verdicts:
        return NOT_EVALUABLE
    order = (FAILS, NOT_EVALUABLE, UNDECIDED, HOLDS) if quantifier == "all" else \
        (HOLDS, UNDECIDED, FAILS, NOT_EVALUABLE)
    return next(v for v in order if v in verdicts)


def evaluate(claims: ClaimSet, table: pd.DataFrame) -> list[ClaimResult]:
    """Verdicts of every claim."""
    return [evaluate_claim(c, table, claims.max_unclassified_fraction) for c in claims.claims]


def verdict_table(results: Sequence[ClaimResult]) -> pd.DataFrame:
    return pd.DataFrame(
        [(r.claim.id, r.claim.section, r.verdict) for r in results], columns=["claim", "section", "verdict"]
    )


def markdown(results: Sequence[ClaimResult], title: str) -> str:
    counts = {v: sum(r.verdict == v for r in results) for v in VERDICTS}
    lines = [
        f"# {title}",
        "",
        ", ".join(f"{v}: {n}" for v, n in counts.items()),
        "",
        "Each claim is restated in our words; its predicate and tolerance are ours "
        "(`data/published/claims.yaml`), the numbers come from `tables/comparison_summary.csv`.",
        "",
        "| claim | section | verdict |",
        "|---|---|---|",
    ]
    lines += [f"| `{r.claim.id}` | {r.claim.section} | **{r.verdict}** |" for r in results]
    for r in results:
        lines += ["", f"## `{r.claim.id}`: {r.verdict}", "", f"*{r.claim.section}* -- {r.claim.claim}", ""]
        if r.claim.tolerance:
            lines.append(f"Tolerance: {r.claim.tolerance} (quantifier over sweeps: {r.claim.quantifier}).")
        if r.reason:
            lines.append(f"{r.verdict.capitalize()}: {r.reason}.")
        for b in r.branches:
            lines.append(f"- {b.branch} sweep: **{b.verdict}**" + (f" ({b.reason})" if b.reason else ""))
            lines += [f"  - {c}" for c in b.checks]
    return "\n".join(lines) + "\n"


def write_report(summary_csv, md_path, json_path, title: str, claims_path=None, root=None) -> list[ClaimResult]:
    """Evaluate the claims on a summary CSV and write the Markdown and JSON claims report."""
    claims = load_claims(claims_path, root)
    results = evaluate(claims, read_summary(summary_csv))
    for r in results:
        log.info("%s: %s", r.claim.id, r.verdict)
    io.write_text(md_path, markdown(results, title))
    io.write_json(
        json_path,
        {
            "source": claims.source,
            "max_unclassified_fraction": claims.max_unclassified_fraction,
            "claims": [r.as_dict() for r in results],
        },
    )
    return results
