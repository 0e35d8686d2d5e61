"""Attribute the change of the summary metrics between two systems to factors (issue 15).

The paper credits System B's tamer dynamics to the smoothness of its backlash function. The
7th-order polynomial differs from System A's dead zone in more than smoothness: at the loaded
operating point its stiffness is 0.54 instead of 1, and outside its fit domain (|D| > 3) it
hardens. A case with a ``decomposition:`` block (``data/cases/decomposition.yaml``) has, besides
A and B, systems that differ from one of them in one factor alone, and this module attributes

    total  = m(target) - m(reference)                       (B - A)
    factor = m(to) - m(from)           for each factor      (C - A: smoothness, D - A: stiffness
                                                              at the operating point, B - E:
                                                              hardening beyond the fit domain)
    residual = total - sum(factors)

for every listed summary metric ``m`` (a one-at-a-time decomposition, as in a sensitivity
analysis around the reference: A. Saltelli et al., *Global Sensitivity Analysis: The Primer*,
Wiley 2008, section 1.2.3). The residual is what the factors do not explain: their interaction,
and whatever else differs between the two systems (the polynomial's negative stiffness inside
the backlash, its curvature within the fit domain). A metric that is missing for any system it
needs gives a null, never a number.

The same module judges the paper's claims with each non-reference system in the place of B
(:func:`substitute_verdicts`): "would the claim still hold if System B were C?", through the
same summary and claims code as the case.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import pandas as pd

from replicate import io
from replicate.results.claims import evaluate, load_claims
from replicate.results.summary import METRICS, SummarySettings, lookup, read_summary, summarize

#: the name of the leftover column: total minus the factors
RESIDUAL = "residual"
#: the name of the README's generated block (replicate.results.readme_results.markers)
README_BLOCK = "decomposition"
TOTAL = "total"


@dataclass(frozen=True)
class Factor:
    """One factor: the change from system ``source`` to system ``result``."""

    name: str
    label: str
    source: str
    result: str


@dataclass(frozen=True)
class DecompositionSpec:
    """A case's ``decomposition:`` block (workflow/schemas/case.schema.yaml, which holds the
    default metric list): the change ``reference`` -> ``target`` and its factors."""

    reference: str
    target: str
    factors: tuple[Factor, ...]
    metrics: tuple[tuple[str, str], ...]

    @classmethod
    def from_mapping(cls, block: Mapping) -> "DecompositionSpec":
        factors = tuple(Factor(f["name"], f["label"], f["from"], f["to"]) for f in block["factors"])
        metrics = tuple((m["metric"], m["branch"]) for m in block["metrics"])
        unknown = sorted({m for m, _ in metrics} - set(METRICS))
        if unknown:
            raise ValueError(f"`decomposition.metrics` names unknown metric(s) {unknown}; the "
                             "summary reports those of replicate.results.summary.METRICS")
        return cls(block["reference"], block["target"], factors, metrics)

    @property
    def systems(self) -> tuple[str, ...]:
        """Every system the decomposition reads, reference and target first."""
        names = [self.reference, self.target]
        for f in self.factors:
            names += [f.source, f.result]
        return tuple(dict.fromkeys(names))


def _change(table: pd.DataFrame, metric: str, branch: str, source: str, result: str) -> float:
    a, b = lookup(table, source, branch, metric), lookup(table, result, branch, metric)
    return b - a if math.isfinite(a) and math.isfinite(b) else math.nan


def decompose(table: pd.DataFrame, spec: DecompositionSpec) -> pd.DataFrame:
    """One row per metric: the metric's value for each system, the total change, each factor's
    change and the residual (module docstring). ``table``: a summary long table
    (:func:`replicate.results.summary.read_summary`)."""
    rows = []
    for metric, branch in spec.metrics:
        row = {"metric": metric, "branch": branch, "unit": METRICS[metric][1]}
        for system in spec.systems:
            row[system] = lookup(table, system, branch, metric)
        total = _change(table, metric, branch, spec.reference, spec.target)
        row[TOTAL] = total
        parts = [_change(table, metric, branch, f.source, f.result) for f in spec.factors]
        for factor, value in zip(spec.factors, parts):
            row[factor.name] = value
        known = math.isfinite(total) and all(math.isfinite(v) for v in parts)
        row[RESIDUAL] = total - sum(parts) if known else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def substitute_verdicts(points: pd.DataFrame, orbits: Mapping[str, Mapping[str, pd.DataFrame]],
                        settings: SummarySettings, reference: str, systems: Sequence[str],
                        claims) -> pd.DataFrame:
    """The claims' verdicts with each of ``systems`` in the place of B (``reference`` in the
    place of A): a claim x system table. ``points``: the sweep tables of all systems;
    ``orbits``: per system its bifurcation analysis tables (as :func:`summarize` takes them)."""
    out = {}
    for system in systems:
        pair = {"A": reference, "B": system}  # a system may stand for both (a control)
        part = pd.concat([points[points["system"] == own].assign(system=name)
                          for name, own in pair.items()], ignore_index=True)
        pair_orbits = {name: orbits[own] for name, own in pair.items() if own in orbits}
        pair_settings = dataclasses.replace(settings, fit_domain_systems=tuple(
            name for name, own in pair.items() if own in settings.fit_domain_systems))
        table = summarize(part, pair_settings, pair_orbits).table
        out[system] = {r.claim.id: r.verdict for r in evaluate(claims, table)}
    frame = pd.DataFrame(out)
    frame.index.name = "claim"
    return frame.reset_index()


def _fmt(value: float, unit: str) -> str:
    if not math.isfinite(value):
        return "n/a"
    if unit in ("count", "flag"):
        return f"{value:+.0f}" if value else "0"
    return f"{value:+.4g}" if value else "0"


def markdown(frame: pd.DataFrame, spec: DecompositionSpec, verdicts: pd.DataFrame,
             labels: Mapping[str, str], title: str) -> str:
    """The decomposition table, the systems and the substitute verdicts as Markdown."""
    lines = [f"# {title}", "", "Systems:", ""]
    lines += [f"- **{s}**: {labels.get(s, s)}" for s in spec.systems]
    lines += ["", f"Change {spec.reference} -> {spec.target} (`{TOTAL}`) and its factors:", ""]
    lines += [f"- `{f.name}` = {f.result} - {f.source}: {f.label}" for f in spec.factors]
    lines += [f"- `{RESIDUAL}` = {TOTAL} - the factors (their interaction and what else differs)",
              ""]
    heads = ["metric", "branch", *spec.systems, TOTAL, *(f.name for f in spec.factors), RESIDUAL]
    lines += ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for r in frame.to_dict("records"):
        values = [f"{r[s]:.4g}" if math.isfinite(r[s]) else "n/a" for s in spec.systems]
        changes = [_fmt(r[c], r["unit"]) for c in (TOTAL, *(f.name for f in spec.factors), RESIDUAL)]
        lines.append("| " + " | ".join([f"`{r['metric']}`", r["branch"], *values, *changes]) + " |")
    systems = [c for c in verdicts.columns if c != "claim"]
    lines += ["", f"The paper's claims with each system in the place of B ({spec.reference} as A):",
              "", "| claim | " + " | ".join(systems) + " |", "|---|" + "---|" * len(systems)]
    for r in verdicts.to_dict("records"):
        lines.append(f"| `{r['claim']}` | " + " | ".join(r[s] for s in systems) + " |")
    return "\n".join(lines) + "\n"


def readme_block(frame: pd.DataFrame, verdicts: pd.DataFrame, spec: DecompositionSpec,
                 table: pd.DataFrame, case: str, files: Mapping[str, str]) -> str:
    """The README's block of the decomposition (its numbers all from the results): the table of
    changes, the largest factor of each metric, and the claims whose verdict changes when B is
    replaced by another system. ``files`` names the case's ``markdown`` and ``claims`` tables as
    the block cites them (``replicate.study.layout``)."""
    n = lookup(table, spec.reference, "independent", "n_points")
    lo = lookup(table, spec.reference, "independent", "omega_min")
    hi = lookup(table, spec.reference, "independent", "omega_max")
    points = f"{n:.0f}" if math.isfinite(n) else "n/a"
    factors = [f.name for f in spec.factors]
    lines = [
        f"Case `{case}`, {points} Omega points per sweep on [{lo:.4g}, {hi:.4g}]: each metric "
        f"for every system, its change {spec.reference} -> {spec.target} and the change each "
        f"factor makes alone (`{files['markdown']}`).",
        "",
        "| metric | " + " | ".join(spec.systems) + f" | {spec.target} - {spec.reference} | "
        + " | ".join(f"{f.name} ({f.result} - {f.source})" for f in spec.factors)
        + " | residual |",
        "|---|" + "---|" * (len(spec.systems) + len(factors) + 2),
    ]
    for r in frame.to_dict("records"):
        values = [f"{r[s]:.4g}" if math.isfinite(r[s]) else "n/a" for s in spec.systems]
        changes = [_fmt(r[c], r["unit"]) for c in (TOTAL, *factors, RESIDUAL)]
        lines.append(f"| `{r['metric']}` [{r['branch']}] | " + " | ".join(values + changes) + " |")
    lines += ["", "The factor with the largest change of each metric:", ""]
    for r in frame.to_dict("records"):
        known = {f: r[f] for f in factors if math.isfinite(r[f])}
        if not known or not math.isfinite(r[TOTAL]):
            lines.append(f"- `{r['metric']}`: not decomposed (a system lacks the number)")
            continue
        top = max(known, key=lambda f: abs(known[f]))
        if known[top] == 0:
            lines.append(f"- `{r['metric']}`: no factor changes it on its own "
                         f"(total {_fmt(r[TOTAL], r['unit'])})")
        else:
            lines.append(f"- `{r['metric']}`: {top} ({_fmt(known[top], r['unit'])} of a total "
                         f"{_fmt(r[TOTAL], r['unit'])}; residual {_fmt(r[RESIDUAL], r['unit'])})")
    others = [c for c in verdicts.columns if c not in ("claim", spec.target)]
    changed = verdicts[(verdicts[others].ne(verdicts[spec.target], axis=0)).any(axis=1)] \
        if others else verdicts.iloc[0:0]
    lines += ["", f"Claims whose verdict changes when another system takes {spec.target}'s place "
              f"({len(changed)} of {len(verdicts)}; `{files['claims']}`):",
              ""]
    if len(changed):
        heads = [spec.target, *others]
        lines += ["| claim | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
        for r in changed.to_dict("records"):
            lines.append(f"| `{r['claim']}` | " + " | ".join(r[h] for h in heads) + " |")
    else:
        lines.append("none.")
    return "\n".join(lines) + "\n"


def write_decomposition(spec: DecompositionSpec, summary_csv, sweeps: Mapping[str, str],
                        orbit_paths: Mapping[str, Mapping[str, str]], settings: SummarySettings,
                        labels: Mapping[str, str], claims_path, csv_path, verdicts_path, md_path,
                        readme_path, case: str, cited: Mapping[str, str]
                        ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Decompose the case's summary, judge the substitutes, write the CSV tables, the Markdown
    and the README block (between the markers of ``replicate.results.readme_results``; ``cited``
    as :func:`readme_block`'s ``files``)."""
    from replicate.results.readme_results import markers
    from replicate.results.summary import read_points

    table = read_summary(summary_csv)
    frame = decompose(table, spec)
    systems = list(sweeps)
    points = read_points([sweeps[s] for s in systems])
    orbits = {
        s: {"points": io.read_csv(p["points"]), "branches": io.read_parquet(p["branches"]),
            "membership": io.read_csv(p["membership"])}
        for s, p in orbit_paths.items()
    }
    substitutes = [s for s in systems if s != spec.reference]
    verdicts = substitute_verdicts(points, orbits, settings, spec.reference, substitutes,
                                   load_claims(claims_path))
    io.write_csv(csv_path, frame)
    io.write_csv(verdicts_path, verdicts)
    io.write_text(md_path, markdown(frame, spec, verdicts, labels, f"Decomposition, case `{case}`"))
    begin, end = markers(README_BLOCK)
    io.write_text(readme_path, f"{begin}\n{readme_block(frame, verdicts, spec, table, case, cited)}{end}\n")
    return frame, verdicts
