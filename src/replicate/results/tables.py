"""The paper's two tables, rebuilt: Table 1 (fit coefficients, checked against the printed digits,
with the fit quality per order) and Table 2 (the non-dimensional parameters of a case).

Every published number is read from ``data/published/`` (through :mod:`replicate.physics.backlash`
and :mod:`replicate.settings.published`); every value used comes from the validated case.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from replicate.io import read_csv, write_csv, write_text
from replicate.physics.backlash import (
    coefficient_array,
    read_adopted_polynomial,
    read_table1,
)
from replicate.physics.fit import (FitSetup, fit_polynomial, max_deviation, rms_deviation,
                                   slope_at_origin)

#: Relative change of a deviation measure (order n -> n + 2) below which we call it stabilised.
#: Our threshold, not the paper's: the paper says only that "the deviation stabilizes for
#: orders of 7 and above"; 5 % separates a refinement that matters from one that does not.
STABILISATION_TOLERANCE = 0.05


class Table1Mismatch(RuntimeError):
    """A fitted coefficient does not round to the digits printed in the paper."""


# --------------------------------------------------------------------------------------------
# Markdown
# --------------------------------------------------------------------------------------------


def _cell(value, float_format: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return format(value, float_format)
    return str(value).replace("|", "\\|")


def markdown_table(frame: pd.DataFrame, float_format: str = ".6g") -> str:
    """A pipe table of ``frame`` (floats with ``float_format``, booleans as yes / no)."""
    header = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "|".join("---" for _ in frame.columns) + "|"
    rows = [
        "| " + " | ".join(_cell(v, float_format) for v in row) + " |"
        for row in frame.astype(object).itertuples(index=False)
    ]
    return "\n".join([header, rule, *rows]) + "\n"


# --------------------------------------------------------------------------------------------
# Table 1
# --------------------------------------------------------------------------------------------


def fitted_orders(setup: FitSetup, orders, b: float) -> dict[int, list[float]]:
    return {order: fit_polynomial(setup, order, b).tolist() for order in orders}


def _comparison_row(source, order, power, printed, fitted) -> dict:
    return {
        "source": source,
        "order": order,
        "power": power,
        "published": printed.text,
        "fitted": fitted,
        "difference": fitted - printed.value,
        "printed_unit": f"{float(printed.unit):g}",
        "deviation_units": (fitted - printed.value) / float(printed.unit),
        "fitted_rounded": printed.format_like(fitted),
        "rounds_to_published": printed.rounds_to(fitted),
    }


def build_table1(setup: FitSetup, b: float, root=None) -> pd.DataFrame:
    """Fitted vs published coefficients of every order of Table 1, then the adopted formula.

    Rows with ``source == 'table'`` compare with Table 1 (all printed digits); rows with
    ``source == 'adopted'`` compare the 7th-order fit, rounded to four decimals, with the
    coefficients of the adopted System B function as printed in the paper's formula.
    """
    published = read_table1(root)
    fits = fitted_orders(setup, published, b)
    rows = [
        _comparison_row("table", order, power, printed, fits[order][i])
        for order, terms in published.items()
        for i, (power, printed) in enumerate(sorted(terms.items()))
    ]
    adopted = read_adopted_polynomial(root)
    adopted_order = 2 * len(adopted) - 1
    adopted_fit = fits.get(adopted_order) or fit_polynomial(setup, adopted_order, b).tolist()
    rows += [
        _comparison_row("adopted", adopted_order, power, printed, adopted_fit[i])
        for i, (power, printed) in enumerate(sorted(adopted.items()))
    ]
    return pd.DataFrame(rows)


def build_fit_quality(setup: FitSetup, b: float, root=None) -> pd.DataFrame:
    """Per order: max and RMS deviation from f_PL over the fit domain, and whether it has
    stabilised (every further order changes it by less than STABILISATION_TOLERANCE)."""
    published = read_table1(root)
    orders = sorted(published)
    rows = []
    for order in orders:
        coeffs = fit_polynomial(setup, order, b)
        dev, where = max_deviation(coeffs, setup.half_width, b)
        rows.append(
            {
                "order": order,
                "max_abs_deviation": dev,
                "x_at_max": where,
                "rms_deviation": rms_deviation(coeffs, setup.half_width, b),
                "slope_at_origin": slope_at_origin(coeffs),
                # the same measures for the printed coefficients, to show they agree
                "max_abs_deviation_published": max_deviation(
                    coefficient_array(published[order]), setup.half_width, b
                )[0],
            }
        )
    frame = pd.DataFrame(rows)
    for measure in ("max_abs_deviation", "rms_deviation"):
        add_stabilisation(frame, measure)
    return frame


def add_stabilisation(frame: pd.DataFrame, measure: str) -> pd.DataFrame:
    """Add ``<measure>_change`` (relative change from the previous order) and
    ``<measure>_stabilised`` (every later change is below STABILISATION_TOLERANCE) to ``frame``,
    whose rows are in increasing order."""
    change = frame[measure].diff() / frame[measure].shift()
    frame[f"{measure}_change"] = change
    ok = (change.abs() < STABILISATION_TOLERANCE).tolist()
    frame[f"{measure}_stabilised"] = [all(ok[i + 1 :]) for i in range(len(ok))]
    return frame


def stabilisation_order(quality: pd.DataFrame, measure: str = "max_abs_deviation") -> int | None:
    """The lowest order from which ``measure`` is stabilised (None if never)."""
    stable = quality.loc[quality[f"{measure}_stabilised"], "order"]
    return int(stable.min()) if len(stable) else None


def write_table1(setup: FitSetup, b: float, csv_path, md_path, root=None) -> pd.DataFrame:
    table = build_table1(setup, b, root)
    write_csv(csv_path, table)
    ok = bool(table["rounds_to_published"].all())
    lines = [
        "# Table 1: odd-polynomial least-squares fits to f_PL (b = 1)",
        "",
        f"Recovered fit set-up: {setup.describe()}.",
        "Deviation in units of the last printed digit of the published value; `rounds` = the "
        "fitted value rounded (half away from zero) to the printed precision equals the printed "
        "value.",
        "",
        "## Published table",
        "",
        markdown_table(_md_view(table[table["source"] == "table"]), ".10g"),
        "## Adopted System B function (coefficients printed with four decimals)",
        "",
        markdown_table(_md_view(table[table["source"] == "adopted"]), ".10g"),
        f"All coefficients reproduce the printed digits: {'yes' if ok else '**no**'}.",
        "",
    ]
    write_text(md_path, "\n".join(lines))
    return table


def _md_view(table: pd.DataFrame) -> pd.DataFrame:
    view = table[
        ["order", "power", "published", "fitted", "fitted_rounded", "deviation_units"]
    ].copy()
    view["deviation_units"] = view["deviation_units"].map(lambda v: f"{v:+.3f}")
    view["rounds"] = table["rounds_to_published"].map(lambda ok: "yes" if ok else "**NO**")
    return view


def write_fit_quality(setup: FitSetup, b: float, csv_path, md_path, root=None) -> pd.DataFrame:
    quality = build_fit_quality(setup, b, root)
    write_csv(csv_path, quality)
    max_from = stabilisation_order(quality, "max_abs_deviation")
    rms_from = stabilisation_order(quality, "rms_deviation")
    view = quality[
        ["order", "max_abs_deviation", "x_at_max", "max_abs_deviation_change", "rms_deviation",
         "rms_deviation_change", "slope_at_origin"]
    ].copy()
    for col in ("max_abs_deviation_change", "rms_deviation_change"):
        view[col] = view[col].map(lambda v: "" if math.isnan(v) else f"{100 * v:+.2f} %")
    claim_holds = max_from == 7 and rms_from == 7
    lines = [
        "# Table 1, fit quality: deviation of each fit from f_PL over the fit domain",
        "",
        f"Fit set-up: {setup.describe()}. Maximum of |p(x) - f_PL(x)| over [-B, B] found exactly "
        "(end points, kinks and critical points of each polynomial piece); RMS = "
        "sqrt(int (p - f_PL)^2 dx / 2B) from closed-form integrals. `change` = relative change "
        "from the previous order.",
        "",
        markdown_table(view, ".5g"),
        f"Stabilised (every further order changes the measure by less than "
        f"{100 * STABILISATION_TOLERANCE:g} %, our threshold): maximum deviation from order "
        f"{max_from}, RMS deviation from order {rms_from}.",
        "",
        "Paper: \"The deviation stabilizes for orders of 7 and above.\" "
        f"Holds: {'yes' if claim_holds else '**no**'}.",
        "",
    ]
    write_text(md_path, "\n".join(lines))
    return quality


def check_table1(csv_path, ok_path) -> None:
    """Raise :class:`Table1Mismatch` listing every coefficient that does not round to its
    printed digits; otherwise write a one-line confirmation to ``ok_path``."""
    table = read_csv(
        csv_path,
        columns=("source", "order", "power", "published", "fitted", "fitted_rounded", "rounds_to_published"),
        dtype={"published": str, "fitted_rounded": str},
    )
    bad = table[~table["rounds_to_published"].astype(bool)]
    if len(bad):
        lines = [
            f"{r.source} order {r.order}, x^{r.power}: fitted {r.fitted!r} rounds to "
            f"{r.fitted_rounded}, paper prints {r.published}"
            for r in bad.itertuples()
        ]
        raise Table1Mismatch(
            f"{csv_path}: {len(bad)} of {len(table)} coefficients do not reproduce the printed "
            "digits:\n  " + "\n  ".join(lines)
        )
    worst = table["deviation_units"].abs().max()
    write_text(
        ok_path,
        f"all {len(table)} coefficients round to the printed digits "
        f"(largest deviation {worst:.3f} of a last-digit unit)\n",
    )


# --------------------------------------------------------------------------------------------
# Table 2
# --------------------------------------------------------------------------------------------

#: How the paper (or its equations) writes the parameters it does not give a value for.
UNSTATED_SYMBOLS = {
    "beta_deg": "beta (deg)",
    "mu_p": "m_e / m_p",
    "mu_g": "m_e / m_g",
    "e_0": "e_0 / b_c",
    "e_a": "e_a / b_c",
    "f_a": "F_a / (k_avg b_c)",
    "omega_a_ratio": "omega_a / omega_m",
    "phi": "phi (rad)",
    "f_z": "F_z / (k_avg b_c)",
}


def build_table2(case) -> pd.DataFrame:
    """Every non-dimensional parameter of ``case``: first those the paper publishes (symbol,
    description, paper value, value used, overridden?), then those it leaves unstated (value
    and the case file's reason)."""
    rows = []
    for name, published in case.published.items():
        rows.append(
            {
                "group": "published",
                "name": name,
                "symbol": published.symbol,
                "description": published.description,
                "paper_value": published.value,
                "value_used": case.parameters[name],
                "overridden": name in case.overridden,
                "reason": "",
            }
        )
    for name, entry in case.settings["unstated"].items():
        rows.append(
            {
                "group": "unstated",
                "name": name,
                "symbol": UNSTATED_SYMBOLS.get(name, name),
                "description": "not stated in the paper; chosen by this project",
                "paper_value": float("nan"),
                "value_used": case.parameters[name],
                "overridden": False,
                "reason": case.reason(name),
            }
        )
    missing = set(case.parameters) - {r["name"] for r in rows}
    if missing:
        raise ValueError(f"case {case.name!r}: parameters {sorted(missing)} belong to no group")
    return pd.DataFrame(rows)


def write_table2(case, csv_path, md_path) -> pd.DataFrame:
    table = build_table2(case)
    write_csv(csv_path, table)
    published = table[table["group"] == "published"]
    unstated = table[table["group"] == "unstated"]
    lines = [
        f"# Table 2: non-dimensional parameters of case `{case.name}`",
        "",
        f"{case.settings['description']}",
        "",
        "## Published by the paper",
        "",
        markdown_table(
            published[["symbol", "description", "paper_value", "value_used", "overridden"]]
        ),
        "## Not stated by the paper (chosen by this project)",
        "",
        markdown_table(unstated[["symbol", "name", "value_used", "reason"]]),
    ]
    write_text(md_path, "\n".join(lines))
    return table
