"""Robustness of the claim verdicts to what the paper leaves unstated.

The case file's ``robustness:`` key lists values of unstated parameters (``e_a``, ``f_a``, ``phi``,
``beta_deg``) and polynomial orders for System B. Each becomes a *variant*: a derived study case,
identical to the base case except for that one setting (``one_at_a_time``) or for one combination
(``full``), plus the ``reference`` variant with nothing changed. A variant is an ordinary case:
its file is written by a rule (``results/<case>/robustness/variants/<variant>.yaml``) and it is
swept, summarised and judged by the same rules as any case, under the case name
``<case>/robustness/<variant>`` (so its outputs sit under ``results/<case>/robustness/<variant>/``),
at the profile's reduced robustness resolution. The reference variant runs at that resolution
too, so every verdict in the robustness table is measured the same way.

An ``order=n`` variant switches System B to this workflow's fitted polynomial of order n
(``backlash.system_b: {coefficients: fitted, order: n}``); System A is unchanged by it, so its
sweep is taken from the reference variant instead of being run again.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import pandas as pd
import yaml

from replicate import io
from replicate.config import load_case
from replicate.claims import FAILS, HOLDS, NOT_EVALUABLE, VERDICTS

#: case-name infix of derived robustness cases
SEPARATOR = "/robustness/"
REFERENCE = "reference"
#: label of the case itself (its own claims report, at the profile's full sweep resolution)
CASE_RUN = "case"
PARAMETERS = ("e_a", "f_a", "phi", "beta_deg")


@dataclass(frozen=True)
class Variant:
    """One parameter set: ``unstated`` values changed, and/or System B's polynomial ``order``."""

    name: str
    unstated: Mapping[str, float] = field(default_factory=dict)
    order: int | None = None

    @property
    def changes_system_a(self) -> bool:
        return bool(self.unstated)

    def describe(self, case) -> str:
        if self.name == REFERENCE:
            return "the case's own values"
        parts = [f"{k} = {v:g} (case: {case.parameters[k]:g})" for k, v in self.unstated.items()]
        if self.order is not None:
            parts.append(f"System B with the fitted order-{self.order} polynomial")
        return ", ".join(parts)


def _number(value: float) -> str:
    return f"{float(value):g}"


def variants(case, subset: str = "all") -> list[Variant]:
    """The variants of ``case`` (reference first), from its ``robustness:`` settings.

    ``subset`` ``first`` keeps only the first listed value of each parameter and the first order
    (a smaller grid for the ``ci`` profile); ``all`` keeps every value.
    """
    if subset not in ("all", "first"):
        raise ValueError(f"`subset` must be 'all' or 'first', got {subset!r}")
    settings = case.settings["robustness"]
    grid = {k: list(v) for k, v in settings["parameters"].items() if len(v)}
    orders = list(settings["orders"])
    if subset == "first":
        grid = {k: v[:1] for k, v in grid.items()}
        orders = orders[:1]
    out = [Variant(REFERENCE)]
    if settings["design"] == "one_at_a_time":
        for name in PARAMETERS:
            for value in grid.get(name, []):
                if not math.isclose(value, case.parameters[name]):
                    out.append(Variant(f"{name}={_number(value)}", {name: float(value)}))
    else:
        names = [n for n in PARAMETERS if n in grid]
        for combo in itertools.product(*(grid[n] for n in names)):
            changed = {n: float(v) for n, v in zip(names, combo) if not math.isclose(v, case.parameters[n])}
            if changed:
                label = ",".join(f"{n}={_number(v)}" for n, v in changed.items())
                out.append(Variant(label, changed))
    current = case.settings["backlash"]["system_b"]
    for order in orders:
        if current["coefficients"] == "fitted" and int(current["order"]) == int(order):
            continue
        out.append(Variant(f"order={int(order)}", {}, int(order)))
    names = [v.name for v in out]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:  # load_case refuses such a case file first; this keeps the names one-to-one
        raise ValueError(f"robustness variants of case {case.name!r} repeat the name(s) {repeated}")
    return out


def variant_case_name(case_name: str, variant: str) -> str:
    return f"{case_name}{SEPARATOR}{variant}"


def split_case_name(name: str) -> tuple[str, str | None]:
    """``('paper', 'e_a=0.05')`` for ``paper/robustness/e_a=0.05``; ``('paper', None)`` for a case."""
    if SEPARATOR in name:
        base, variant = name.split(SEPARATOR, 1)
        return base, variant
    return name, None


def variant_case_data(case, variant: Variant) -> dict:
    """The full case-file content of a variant of ``case`` (validated like any case file)."""
    data = copy.deepcopy(case.as_dict())
    data["description"] = f"Robustness variant '{variant.name}' of case '{case.name}': {variant.describe(case)}"
    for name, value in variant.unstated.items():
        old = data["unstated"][name]
        data["unstated"][name] = {
            "value": float(value),
            "reason": f"robustness variant of case '{case.name}' (its value {old['value']:g}: {old['reason']})",
        }
    if variant.order is not None:
        data["backlash"]["system_b"] = {"coefficients": "fitted", "order": int(variant.order)}
    # a variant is judged, not diagnosed or varied again
    data["diagnostics"] = []
    data["robustness"] = {"design": "one_at_a_time", "parameters": {}, "orders": []}
    return data


def variant_case(case, variant: Variant, path: str | Path, root: str | Path | None = None):
    """The :class:`~replicate.config.Case` of a variant (its file is ``path``, written by a rule;
    ``root`` is the workflow directory, as for :func:`~replicate.config.load_case`)."""
    return load_case(
        path, root=root, data=variant_case_data(case, variant), name=variant_case_name(case.name, variant.name)
    )


def find_variant(case, name: str, subset: str = "all") -> Variant:
    for v in variants(case, subset):
        if v.name == name:
            return v
    known = ", ".join(v.name for v in variants(case, subset))
    raise ValueError(f"`variant` must be one of {known}, got {name!r}")


def write_variant_case(case, name: str, path: str | Path, subset: str = "all") -> None:
    """Write the case file of variant ``name`` of ``case`` to ``path``."""
    data = variant_case_data(case, find_variant(case, name, subset))
    header = "# Generated by replicate.robustness from the case file; do not edit.\n"
    io.write_text(path, header + yaml.safe_dump(data, sort_keys=False))


# --------------------------------------------------------------------------------------------
# the verdict table


def verdict_table(reports: Mapping[str, Mapping], descriptions: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Claims x variants verdicts from the variants' ``claims_report.json`` contents.

    Rows: one per (variant, claim) with the verdict and the numbers behind it as text.
    """
    rows = []
    for variant, report in reports.items():
        for claim in report["claims"]:
            checks = "; ".join(c for b in claim["branches"] for c in b["checks"])
            rows.append(
                {
                    "variant": variant,
                    "changes": (descriptions or {}).get(variant, ""),
                    "claim": claim["id"],
                    "verdict": claim["verdict"],
                    "numbers": checks or claim.get("reason", ""),
                }
            )
    return pd.DataFrame(rows, columns=["variant", "changes", "claim", "verdict", "numbers"])


def robustness_classes(table: pd.DataFrame) -> pd.DataFrame:
    """Per claim: how many variants give each verdict, and whether the claim is robust.

    ``robust``: the same decided verdict (HOLDS or DOES NOT HOLD) in every variant where it is
    evaluable, and evaluable in the reference; ``fragile``: both HOLDS and DOES NOT HOLD occur;
    ``not evaluable``: never decided.
    """
    out = []
    for claim, part in table.groupby("claim", sort=False):
        counts = {v: int((part["verdict"] == v).sum()) for v in VERDICTS}
        ref = part.loc[part["variant"] == REFERENCE, "verdict"]
        ref = ref.iloc[0] if len(ref) else NOT_EVALUABLE
        if counts[HOLDS] and counts[FAILS]:
            status = "fragile"
        elif counts[HOLDS] or counts[FAILS]:
            status = f"robust ({HOLDS if counts[HOLDS] else FAILS})"
        else:
            status = "not evaluable"
        out.append({"claim": claim, "reference": ref, **counts, "status": status})
    return pd.DataFrame(out)


def markdown(table: pd.DataFrame, descriptions: Mapping[str, str], title: str) -> str:
    classes = robustness_classes(table)
    variants_ = list(dict.fromkeys(table["variant"]))
    short = {HOLDS: "holds", FAILS: "fails", NOT_EVALUABLE: "n/e"}
    lines = [f"# {title}", "", "## Variants", ""]
    lines += [f"- `{v}`: {descriptions.get(v, '')}" for v in variants_]
    lines += ["", "## Verdicts", "", "| claim | " + " | ".join(f"`{v}`" for v in variants_) + " | status |"]
    lines.append("|---" * (len(variants_) + 2) + "|")
    for row in classes.itertuples(index=False):
        part = table[table["claim"] == row.claim].set_index("variant")["verdict"]
        cells = [short[part.get(v, NOT_EVALUABLE)] for v in variants_]
        lines.append(f"| `{row.claim}` | " + " | ".join(cells) + f" | {row.status} |")
    lines += ["", "## Numbers behind each verdict", ""]
    for r in table.itertuples(index=False):
        lines.append(f"- `{r.variant}` / `{r.claim}`: {r.verdict} -- {r.numbers}")
    return "\n".join(lines) + "\n"


def write_robustness_table(
    report_paths: Sequence[str | Path],
    labels: Sequence[str],
    case,
    csv_path,
    md_path,
    subset: str = "all",
    profile: str = "",
) -> pd.DataFrame:
    """Gather claims reports into the robustness table (CSV and Markdown).

    ``labels[i]`` names ``report_paths[i]``: :data:`CASE_RUN` for the case's own report, else a
    variant name.
    """
    if len(report_paths) != len(labels):
        raise ValueError(
            f"`report_paths` and `labels` must have equal lengths, got {len(report_paths)} "
            f"and {len(labels)}"
        )
    by_name = {v.name: v for v in variants(case, subset)}
    unknown = [n for n in labels if n != CASE_RUN and n not in by_name]
    if unknown:
        raise ValueError(f"`labels` must be '{CASE_RUN}' or variants of case {case.name!r}, got {unknown}")
    reports = {name: io.read_json(p) for name, p in zip(labels, report_paths)}
    run = f"the case as run (profile '{profile}' sweep resolution)" if profile else "the case as run"
    descriptions = {
        name: run if name == CASE_RUN else f"{by_name[name].describe(case)}, at the robustness resolution"
        for name in labels
    }
    table = verdict_table(reports, descriptions)
    io.write_csv(csv_path, table)
    io.write_text(md_path, markdown(table, descriptions, f"Robustness of the claims, case `{case.name}`"))
    return table
