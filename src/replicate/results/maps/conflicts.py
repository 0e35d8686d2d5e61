"""Where along a map's parameter every decidable claim holds, and otherwise which claims exclude
each other.

Read on a verdict table (claims x parameter values, :func:`replicate.results.maps.verdicts.wide`). A
verdict is *decidable* when it is HOLDS or DOES NOT HOLD; a claim *may hold* at a value unless
it DOES NOT HOLD there (an undecidable verdict is no evidence against it).

* **Consistent values**: those where no claim DOES NOT HOLD and at least one claim is decidable:
  there every decidable claim holds.
* If there is none, a set of claims *cannot hold together* when at every value at least one of
  them DOES NOT HOLD. A claim that DOES NOT HOLD at every value is such a set by itself (listed
  first, as ``never``); among the other claims the *smallest* such sets are found by trying every
  set of 2, 3, ... claims (a minimum set cover of the values by the claims' failures), up to
  :data:`MAX_SET_SIZE` claims, and all sets of the smallest size are listed.

For every claim of these sets the answer gives the ranges of parameter values (runs of
neighbouring grid values) where it holds.
"""

from __future__ import annotations

import itertools
import math
from typing import Sequence

import pandas as pd

from replicate.results.claims import FAILS, HOLDS

#: the largest conflicting set searched for (C(22, 6) = 74613 sets of the paper's 22 claims)
MAX_SET_SIZE = 6
#: at most this many smallest sets are listed (the answer says how many there are)
MAX_SETS_LISTED = 12


def _fails_mask(row: Sequence[str]) -> int:
    return sum(1 << k for k, verdict in enumerate(row) if verdict == FAILS)


def value_ranges(values: Sequence[float], flags: Sequence[bool]) -> list[tuple[float, float]]:
    """Runs of consecutive grid values where ``flags`` is true, as (first, last) values."""
    out, start = [], None
    for k, flag in enumerate(list(flags) + [False]):
        if flag and start is None:
            start = k
        elif not flag and start is not None:
            out.append((float(values[start]), float(values[k - 1])))
            start = None
    return out


def consistent_values(wide: pd.DataFrame) -> list[float]:
    """Values where no claim DOES NOT HOLD and at least one claim is decidable."""
    out = []
    for value in wide.columns:
        column = list(wide[value])
        if FAILS not in column and HOLDS in column:
            out.append(float(value))
    return out


def smallest_conflicting_sets(wide: pd.DataFrame, max_size: int = MAX_SET_SIZE) -> dict:
    """``never``: claims that DOES NOT HOLD at every value; ``sets``: all smallest sets (size >=
    2) of the other claims that cannot hold together (empty if the others share a value where
    each may hold, or none exists up to ``max_size`` -- then ``searched_up_to`` says so)."""
    values = list(wide.columns)
    full = (1 << len(values)) - 1
    masks = {claim: _fails_mask(list(wide.loc[claim])) for claim in wide.index}
    never = [c for c, m in masks.items() if m == full]
    others = [c for c, m in masks.items() if m not in (0, full)]
    union = 0
    for claim in others:
        union |= masks[claim]
    sets: list[tuple[str, ...]] = []
    size = None
    if union == full:
        for k in range(2, max_size + 1):
            sets = [combo for combo in itertools.combinations(others, k)
                    if _union(masks, combo) == full]
            if sets:
                size = k
                break
    return {"never": never, "sets": sets, "size": size, "searched_up_to": max_size,
            "others_share_a_value": union != full}


def _union(masks, combo) -> int:
    out = 0
    for claim in combo:
        out |= masks[claim]
    return out


def answer(wide: pd.DataFrame, parameter: str, case_value: float) -> dict:
    """The answer (a JSON-able dict): consistent values, else the conflicting sets, and the
    ranges where each claim involved holds."""
    values = [float(v) for v in wide.columns]
    decidable = [c for c in wide.index if any(v in (HOLDS, FAILS) for v in wide.loc[c])]
    out = {
        "parameter": parameter,
        "values": values,
        "case_value": float(case_value),
        "claims": list(wide.index),
        "decidable_claims": decidable,
        "consistent_values": consistent_values(wide),
    }
    involved = set()
    if not out["consistent_values"]:
        conflict = smallest_conflicting_sets(wide)
        out.update({k: conflict[k] for k in ("never", "size", "searched_up_to",
                                             "others_share_a_value")})
        out["sets_found"] = len(conflict["sets"])
        out["sets"] = [list(s) for s in conflict["sets"][:MAX_SETS_LISTED]]
        involved = set(conflict["never"]) | {c for s in out["sets"] for c in s}
    listed = [c for c in wide.index if c in involved or not out["consistent_values"]]
    out["holds_at"] = {
        claim: [list(r) for r in value_ranges(values, [v == HOLDS for v in wide.loc[claim]])]
        for claim in listed
    }
    out["undecided_at"] = {
        claim: [list(r) for r in value_ranges(values, [v not in (HOLDS, FAILS)
                                                       for v in wide.loc[claim]])]
        for claim in listed
    }
    if out["consistent_values"]:
        out["undecided_at_consistent"] = {
            str(v): [c for c in wide.index if wide.loc[c, v] not in (HOLDS, FAILS)]
            for v in out["consistent_values"]
        }
    return out


def _ranges_text(ranges, empty: str = "nowhere on the map") -> str:
    if not ranges:
        return empty
    return ", ".join(f"{a:g}" if math.isclose(a, b) else f"{a:g}-{b:g}" for a, b in ranges)


def markdown(result: dict, title: str) -> str:
    """The answer as Markdown (the claims report along the parameter)."""
    p = result["parameter"]
    values = result["values"]
    lines = [f"# {title}", "",
             f"{len(values)} values of `{p}` from {min(values):g} to {max(values):g} (the case: "
             f"{result['case_value']:g}); {len(result['decidable_claims'])} of "
             f"{len(result['claims'])} claims are decidable (HOLDS or DOES NOT HOLD) at one value "
             "at least. Definitions: `replicate.results.maps.conflicts`; the verdicts: "
             f"`tables/claims_vs_{p}.csv`.", ""]
    if result["consistent_values"]:
        lines.append(f"**Every decidable claim holds at `{p}` = "
                     f"{', '.join(f'{v:g}' for v in result['consistent_values'])}.**")
        for v, undecided in result["undecided_at_consistent"].items():
            if undecided:
                lines.append(f"- at {float(v):g} undecided: {', '.join(f'`{c}`' for c in undecided)}")
        return "\n".join(lines) + "\n"
    lines.append(f"**No value of `{p}` on the map has every decidable claim holding.**")
    if result["never"]:
        lines += ["", "Claims that do not hold at any value of the map (each cannot hold by "
                  "itself):", ""]
        lines += [f"- `{c}`" for c in result["never"]]
    lines.append("")
    if result["sets"]:
        lines.append(f"Smallest sets of the other claims that cannot hold together "
                     f"({result['size']} claims; {result['sets_found']} such sets"
                     + (f", the first {len(result['sets'])} listed" if result["sets_found"] > len(result["sets"]) else "")
                     + "):")
        lines.append("")
        lines += [f"- {{{', '.join(f'`{c}`' for c in s)}}}" for s in result["sets"]]
    elif result["others_share_a_value"]:
        lines.append("Without those, the other claims may all hold at one value at least.")
    else:
        lines.append(f"No set of at most {result['searched_up_to']} of the other claims cannot "
                     "hold together.")
    lines += ["", f"Where each claim holds, and where it is not decided (ranges of `{p}`):", "",
              "| claim | holds at | not decided at |", "|---|---|---|"]
    lines += [f"| `{c}` | {_ranges_text(r)} | {_ranges_text(result['undecided_at'][c], 'none')} |"
              for c, r in result["holds_at"].items()]
    return "\n".join(lines) + "\n"
