"""Figures of the bifurcation curves in (Omega, e_a): over the map of one system (its class and
largest-exponent rasters, :func:`replicate.figures.maps.plot_map`), A's and B's side by side, and
the map's verdict strip with the claims' thresholds computed from the curves.

Line style is the kind (fold solid, period doubling dashed, grazing dotted), colour the orbit's
period (period 1 black, period 2 vermilion: Okabe-Ito, drawn over a thin white casing so that
they read on every class colour); codimension-two points are open markers (cusp: triangle, a
curve meeting a grazing: circle, a fit-domain end: square).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from replicate.figures._sweep_style import COLUMN_WIDTH, STYLE, SYSTEM_NAMES  # noqa: E402
from replicate.figures.claims_map import plot_claims_map, verdict_grid  # noqa: E402
from replicate.figures.maps import PARAMETER_LABELS, plot_map  # noqa: E402

LINESTYLES = {"fold": "-", "period_doubling": "--", "grazing": ":"}
PERIOD_COLOURS = {1: "black", 2: "#D55E00"}
MARKERS = {"cusp": "^", "fold_grazing": "o", "doubling_grazing": "o", "leaves_fit_domain": "s"}


def draw_curves(ax, curves: pd.DataFrame, codim2: pd.DataFrame | None = None) -> None:
    """Every curve of ``curves`` (a curve table of one system) on ``ax`` in (Omega, e_a)."""
    for _, c in curves.groupby("curve", sort=True):
        colour = PERIOD_COLOURS.get(int(c["period"].iloc[0]), "grey")
        style = LINESTYLES.get(str(c["kind"].iloc[0]), "-")
        ax.plot(c["omega"], c["e_a"], color="white", lw=2.0, ls="-", alpha=0.6, zorder=5)
        ax.plot(c["omega"], c["e_a"], color=colour, lw=0.9, ls=style, zorder=6)
    if codim2 is not None and len(codim2):
        for kind, part in codim2.groupby("kind"):
            ax.plot(part["omega"], part["e_a"], ls="none", marker=MARKERS.get(kind, "x"), ms=4,
                    mfc="white", mec="black", mew=0.8, zorder=7)


def legend_handles():
    handles = [Line2D([], [], color="black", ls=LINESTYLES[k], label=k.replace("_", " "))
               for k in LINESTYLES]
    handles += [Line2D([], [], color=c, label=f"period {p}") for p, c in PERIOD_COLOURS.items()]
    handles += [Line2D([], [], ls="none", marker=m, mfc="white", mec="black",
                       label=k.replace("_", " ")) for k, m in MARKERS.items()
                if k != "doubling_grazing"]
    return handles


def plot_map_with_curves(table: pd.DataFrame, curves: pd.DataFrame, codim2: pd.DataFrame,
                         system: str, case_value: float, axial_level: float | None = None):
    fig = plot_map(table, system, case_value, axial_level=axial_level)
    for ax in fig.axes[:2]:
        limits = ax.get_xlim(), ax.get_ylim()
        draw_curves(ax, curves, codim2)
        ax.set_xlim(*limits[0])
        ax.set_ylim(*limits[1])
    # above the panels' titles: the class legend of plot_map holds the bottom
    fig.subplots_adjust(top=0.74)
    fig.legend(handles=legend_handles(), loc="upper center", ncol=7, fontsize="x-small",
               bbox_to_anchor=(0.5, 1.0), frameon=False)
    return fig


def plot_curves_side_by_side(curves: dict, codim2: pd.DataFrame, case_value: float,
                             box: tuple[float, float, float, float]):
    """A's and B's curves on the same axes (``curves[system]``: a curve table)."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(2 * COLUMN_WIDTH, 2.8), sharex=True, sharey=True,
                                 gridspec_kw={"wspace": 0.06})
        for ax, system in zip(axes, ("A", "B")):
            draw_curves(ax, curves[system], codim2[codim2["system"] == system])
            ax.axhline(case_value, color="black", lw=0.8, ls=(0, (3, 2)))
            ax.set_xlim(box[0], box[1])
            ax.set_ylim(box[2], box[3])
            ax.set_xlabel(r"$\Omega$")
            ax.set_title(f"{SYSTEM_NAMES[system]}: bifurcation curves", loc="left")
        axes[0].set_ylabel(PARAMETER_LABELS["e_a"])
        fig.subplots_adjust(bottom=0.3, top=0.9)
        fig.legend(handles=legend_handles(), loc="lower center", ncol=5, fontsize="x-small",
                   frameon=False)
    return fig


def plot_strip_with_thresholds(verdicts: pd.DataFrame, thresholds: pd.DataFrame,
                               case_value: float):
    """The map's verdict strip (:func:`plot_claims_map`) with each threshold the curves computed
    drawn at its e_a (interpolated between the strip's columns) across its claim's row."""
    fig = plot_claims_map(verdicts, case_value)
    ax = fig.axes[0]
    claims, values, _ = verdict_grid(verdicts)
    for r in thresholds.itertuples(index=False):
        # a change the rows alone bracket is the strip's own change of colour: not drawn again
        if r.claim not in claims or not np.isfinite(r.e_a) or r.rests_on == "map rows":
            continue
        x = float(np.interp(r.e_a, values, np.arange(len(values))))
        y = claims.index(r.claim)
        ax.plot([x, x], [y - 0.5, y + 0.5], color="black", lw=2.0, zorder=6)
        ax.annotate(f"{r.e_a:.4f}", (x, y - 0.5), textcoords="offset points", xytext=(2, 1),
                    fontsize="x-small", zorder=6)
    return fig
