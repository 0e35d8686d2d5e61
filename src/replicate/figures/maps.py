"""Figure: the two-parameter map of one system -- motion class (left) and largest Lyapunov
exponent (right) over Omega x a parameter, from the independent sweeps of the map's rows.

Both systems' figures of one map share the colour scales: the classes use the sweep figures'
palette (Okabe-Ito hues at distinct lightness, :mod:`replicate.figures._sweep_style`), the
exponent the perceptually uniform, colour-blind safe ``cividis`` map over the range of both
systems. The case's own parameter value is marked by a dashed line (the case's operating line).
Failed points are black in the class map and blank in the exponent map (no number).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from replicate.figures._sweep_style import (  # noqa: E402
    CATEGORIES,
    CATEGORY_CMAP,
    CATEGORY_INDEX,
    COLUMN_WIDTH,
    STYLE,
    SYSTEM_NAMES,
    bin_edges,
    category,
    class_legend,
)
from replicate.results.maps.table import grid  # noqa: E402

LLE_CMAP = "cividis"
PARAMETER_LABELS = {"e_a": r"$e_a$", "phi": r"$\varphi$", "f_a": r"$f_a$"}


def class_codes(motion_class: np.ndarray, period: np.ndarray) -> np.ndarray:
    """Category index (:data:`CATEGORIES`) of each point; NaN where a row lacks the point."""
    out = np.full(motion_class.shape, np.nan)
    for idx in np.ndindex(motion_class.shape):
        if isinstance(motion_class[idx], str):
            out[idx] = CATEGORY_INDEX[category(motion_class[idx], int(period[idx]))]
    return out


def lle_limits(table: pd.DataFrame) -> tuple[float, float]:
    """The exponent colour range: every finite exponent of both systems' independent sweeps."""
    part = table[(table["mode"] == "independent") & (table["status"] == 0)]
    values = part["largest_lyapunov"].to_numpy(dtype=float)
    values = values[np.isfinite(values)]
    if not values.size:
        return -1.0, 1.0
    lo, hi = float(values.min()), float(values.max())
    return (lo - 0.5, hi + 0.5) if lo == hi else (lo, hi)


def _mark_case(ax, case_value: float) -> None:
    ax.axhline(case_value, color="white", lw=1.6, zorder=3)
    ax.axhline(case_value, color="black", lw=0.8, ls=(0, (3, 2)), zorder=4, label="case")


def plot_map(table: pd.DataFrame, system: str, case_value: float, axial_level: float | None = None):
    """The figure of ``system`` from a map table
    (:func:`replicate.results.maps.table.map_table`)."""
    parameter = str(table["parameter"].iloc[0])
    omega, values, cls = grid(table, system, "motion_class")
    _, _, per = grid(table, system, "period")
    _, _, lle = grid(table, system, "largest_lyapunov")
    _, _, status = grid(table, system, "status")
    codes = class_codes(cls, per)
    lle = np.where(status == 0, lle.astype(float), np.nan)
    vmin, vmax = lle_limits(table)
    x, y = bin_edges(omega), bin_edges(values)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(2 * COLUMN_WIDTH, 2.6), sharey=True,
                                 gridspec_kw={"wspace": 0.08})
        axes[0].pcolormesh(x, y, np.ma.masked_invalid(codes), cmap=CATEGORY_CMAP, vmin=-0.5,
                           vmax=len(CATEGORIES) - 0.5, shading="flat", rasterized=True)
        mesh = axes[1].pcolormesh(x, y, np.ma.masked_invalid(lle), cmap=LLE_CMAP, vmin=vmin,
                                  vmax=vmax, shading="flat", rasterized=True)
        bar = fig.colorbar(mesh, ax=axes[1], pad=0.02, fraction=0.05)
        bar.set_label("largest Lyapunov exponent")
        if axial_level is not None and vmin <= axial_level <= vmax:
            bar.ax.axhline(axial_level, color="white", lw=0.8)
        for ax in axes:
            _mark_case(ax, case_value)
            ax.set_xlabel(r"$\Omega$")
        axes[0].set_ylabel(PARAMETER_LABELS.get(parameter, parameter))
        axes[0].set_title(f"{SYSTEM_NAMES[system]}: motion class", loc="left")
        axes[1].set_title("largest Lyapunov exponent (same scale for A and B)", loc="left")
        present = {CATEGORIES[int(c)][0] for c in codes[np.isfinite(codes)]}
        fig.subplots_adjust(bottom=0.27, top=0.9)
        class_legend(fig, present, y=0.0)
    return fig
