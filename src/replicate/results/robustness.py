"""Robustness of the claim verdicts to what the paper leaves unstated.

The case file's ``robustness:`` key lists values of unstated parameters (``e_a``, ``f_a``, ``phi``,
``beta_deg``) and polynomial orders for System B. Each becomes a *variant*: a derived study case,
identical to the base case except for that one setting (``one_at_a_time``) or for one combination
(``full``), plus the ``reference`` variant with nothing changed. A variant is an ordinary case:
its file is written by a rule (``results/<case>/robustness/variants/<variant>.yaml``) and it is
swept, summarised and judged by the same rules as any case, under the case name
``<case>/robustness/<variant>`` (so its outputs sit under ``results/<case>/robustness/<variant>/``),
at the reduced robustness settings of the workflow's resolution. The reference variant runs at that resolution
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
from replicate.results.claims import FAILS, HOLDS, NOT_EVALUABLE, UNDECIDED, VERDICTS
from replicate.settings.variant_names import variant_number as _number

#: case-name infix of derived robustness cases
SEPARATOR = "/robustness/"
REFERENCE = "reference"
#: label of the case itself (its own claims report, at the full sweep settings of the resolution)
CASE_RUN = "case"
PARAMETERS = ("e_a", "f_a", "phi", "beta_deg")
#: Parameters that do not enter the closed mesh equation for D (docs/model.md): the helix angle
#: and the mass ratios act only on the axial coordinates, e_0 only shifts X5. A variant changing
#: only these (or only the integrator tolerances) is a *null variant*: its verdicts must equal
#: the reference's, or the verdict is a fact about numerical noise, not about the model.
NULL_PARAMETERS = ("beta_deg", "mu_p", "mu_g", "e_0")
TOLERANCE_VARIANT = "tolerances"


@dataclass(frozen=True)
class Variant:
    """One parameter set: ``unstated`` values changed, and/or System B's polynomial ``order``."""

    name: str
    unstated: Mapping[str, float] = field(default_factory=dict)
    order: int | None = None
    #: integrator tolerances (sweeps and continuation) multiplied by this factor
    tolerance_factor: float | None = None

    @property
    def changes_system_a(self) -> bool:
        return bool(self.unstated) or self.tolerance_factor is not None

    @property
    def is_null(self) -> bool:
        """Changes nothing the mesh dynamics depends on (see :data:`NULL_PARAMETERS`)."""
        if self.name == REFERENCE or self.order is not None:
            return False
        return all(k in NULL_PARAMETERS for k in self.unstated)

    @property
    def reuses_mesh(self) -> bool:
        """A null variant of changed parameters (not of tolerances): on the mesh path its mesh
        equation is the reference's, so are its mesh results, bit for bit (the workflow takes
        them from the reference and checks one such variant run from scratch against it)."""
        return self.is_null and bool(self.unstated) and self.tolerance_factor is None

    def describe(self, case) -> str:
        if self.name == REFERENCE:
            return "the case's own values"
        parts = [f"{k} = {v:g} (case: {case.parameters[k]:g})" for k, v in self.unstated.items()]
        if self.tolerance_factor is not None:
            parts.append(f"integrator tolerances x {self.tolerance_factor:g}")
        if self.is_null:
            parts.append("null variant")
        if self.order is not None:
            parts.append(f"System B with the fitted order-{self.order} polynomial")
        return ", ".join(parts)


def variants(case, subset: str = "all") -> list[Variant]:
    """The variants of ``case`` (reference first), from its ``robustness:`` settings.

    ``subset`` ``first`` keeps only the first listed value of each parameter and the first order
    (a smaller grid for the ``ci`` resolution); ``all`` keeps every value.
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
    polynomials = [case.system(name)["backlash"] for name in case.fit_domain_systems]
    # an order variant changes the fit's polynomials: a case without one has no such variant
    for order in orders if polynomials else []:
        if polynomials and all(f.get("coefficients") == "fitted" and int(f["order"]) == int(order)
                               for f in polynomials):
            continue
        out.append(Variant(f"order={int(order)}", {}, int(order)))
    listed = [v.name for v in out]
    repeated = sorted({n for n in listed if listed.count(n) > 1})
    if repeated:  # load_case refuses such a case file first; this keeps the names one-to-one
        raise ValueError(f"robustness variants of case {case.name!r} repeat the name(s) {repeated}")
    names = {v.name for v in out}
    nulls = {k: list(v) for k, v in settings.get("null_parameters", {}).items() if len(v)}
    if subset == "first":
        nulls = {k: v[:1] for k, v in nulls.items()}
    for name in NULL_PARAMETERS:
        for value in nulls.get(name, []):
            label = f"{name}={_number(value)}"
            if label not in names and not math.isclose(value, case.parameters[name]):
                out.append(Variant(label, {name: float(value)}))
                names.add(label)
    factor = settings.get("null_tolerance_factor", 0.0)
    if factor:
        out.append(Variant(f"{TOLERANCE_VARIANT}={_number(factor)}", {}, None, float(factor)))
    return out


def null_variant_changes(table: pd.DataFrame, null_names: Sequence[str]) -> pd.DataFrame:
    """Rows of the robustness ``table`` where a null variant's verdict differs from the
    reference's (empty when every null variant agrees)."""
    ref = table[table["variant"] == REFERENCE].set_index("claim")["verdict"]
    part = table[table["variant"].isin(list(null_names))].copy()
    part["reference"] = part["claim"].map(ref)
    return part[part["verdict"] != part["reference"]][["variant", "claim", "verdict", "reference"]]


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
        fitted = {"coefficients": "fitted", "order": int(variant.order)}
        if "systems" in data:  # every system with the fit's polynomial takes the fitted one
            for entry in data["systems"]:
                if entry["name"] in case.fit_domain_systems:
                    entry["backlash"].update(fitted)
        else:
            data["backlash"]["system_b"] = fitted
    if variant.tolerance_factor is not None:
        data["description"] += " (the workflow scales the resolution's tolerances for it)"
    # a variant is judged, not diagnosed or varied again
    data["diagnostics"] = []
    data["basins"] = []
    data["robustness"] = {"design": "one_at_a_time", "parameters": {}, "orders": [],
                          "null_parameters": {}, "null_tolerance_factor": 0.0}
    return data


def variant_case(case, variant: Variant, path: str | Path, root: str | Path | None = None):
    """The :class:`~replicate.settings.case.Case` of a variant (its file is ``path``, written by a rule;
    ``root`` is the workflow directory, as for
    :func:`~replicate.physics.case_loading.load_case`)."""
    # imported here: the model (and numba) is not needed by the jobs that only read the
    # robustness tables (its figure and the claims map; its table job loads the case itself)
    from replicate.physics.case_loading import load_case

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
    header = "# Generated by replicate.results.robustness from the case file; do not edit.\n"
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
    short = {HOLDS: "holds", FAILS: "fails", UNDECIDED: "undecided", NOT_EVALUABLE: "n/e"}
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
    resolution: str = "",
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
    run = f"the case as run (resolution '{resolution}')" if resolution else "the case as run"
    descriptions = {
        name: run if name == CASE_RUN else f"{by_name[name].describe(case)}, at the robustness resolution"
        for name in labels
    }
    table = verdict_table(reports, descriptions)
    table["null_variant"] = [n in by_name and by_name[n].is_null for n in table["variant"]]
    io.write_csv(csv_path, table)
    io.write_text(md_path, markdown(table, descriptions, f"Robustness of the claims, case `{case.name}`"))
    return table


def check_null_variants(csv_path) -> list[str]:
    """Problems of a written robustness table: every null variant's verdict that differs from
    the reference's, one line each (empty list: all agree)."""
    table = pd.read_csv(csv_path)
    if "null_variant" not in table.columns:
        raise ValueError(f"{csv_path}: has no `null_variant` column; rebuild it with "
                         "`snakemake --forcerun robustness_table`")
    nulls = sorted(set(table.loc[table["null_variant"].astype(bool), "variant"]))
    changes = null_variant_changes(table, nulls)
    return [f"null variant `{r.variant}`: claim `{r.claim}` is {r.verdict}, the reference's is "
            f"{r.reference}" for r in changes.itertuples(index=False)]


def main(argv=None) -> int:
    """``python -m replicate.results.robustness CSV``: exit 1 when a null variant changed a
    verdict."""
    import sys

    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python -m replicate.results.robustness "
              "results/<case>/tables/claims_robustness.csv", file=sys.stderr)
        return 2
    problems = check_null_variants(args[0])
    for line in problems:
        print(line)
    table = pd.read_csv(args[0])
    n = int(table.loc[table["null_variant"].astype(bool), "variant"].nunique())
    print(f"{n} null variants, {len(problems)} verdicts differ from the reference")
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
