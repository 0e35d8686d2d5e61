"""Claim verdicts along a map's parameter: each row's own claims report, one column per value.

Every verdict comes from the row's ``claims_report.json``, written by
:func:`replicate.results.claims.write_report` on the row's ``comparison_summary.csv``
(:mod:`replicate.results.maps.row`): the same summary and claims code as the case's own report.
"""

from __future__ import annotations

from typing import Iterable, Mapping

import pandas as pd

from replicate.results.claims import NOT_EVALUABLE
from replicate.results.summary import ORBITS

COLUMNS = ("parameter", "value", "claim", "section", "verdict", "reason")


def no_orbits_reason(parameter: str) -> str:
    return (f"the rows of the {parameter} map carry no bifurcation analysis "
            f"(maps.axes.{parameter}.orbits: false), on which this claim is judged")


def verdict_table(parameter: str, rows: Iterable[tuple[float, Mapping, Mapping]],
                  claim_branches: Mapping[str, Iterable[str]]) -> pd.DataFrame:
    """``rows``: (value, claims report, row record) of each row. ``claim_branches``: each claim's
    branches (``claims.yaml``), to name the reason of a claim judged on the bifurcation analysis
    in a map whose rows have none."""
    records = []
    for value, report, row in rows:
        for claim in report["claims"]:
            reason = claim.get("reason", "")
            if (claim["verdict"] == NOT_EVALUABLE and not row.get("orbits", False)
                    and ORBITS in tuple(claim_branches.get(claim["id"], ()))):
                reason = no_orbits_reason(parameter)
            records.append((parameter, float(value), claim["id"], claim["section"],
                            claim["verdict"], reason))
    table = pd.DataFrame(records, columns=list(COLUMNS))
    order = {c: i for i, c in enumerate(dict.fromkeys(table["claim"]))}
    table["_o"] = table["claim"].map(order)
    return table.sort_values(["_o", "value"], kind="stable").drop(columns="_o").reset_index(drop=True)


def wide(table: pd.DataFrame) -> pd.DataFrame:
    """Claims x values of the verdicts (claims in the table's order)."""
    claims = list(dict.fromkeys(table["claim"]))
    out = table.pivot(index="claim", columns="value", values="verdict").reindex(index=claims)
    out.columns.name = None
    return out
