"""Figure: bifurcation diagram of one system, local maxima of X5 against Omega.

(a) independent mode (every point from the same initial state), with the motion-class strip of
each point beneath; (b) continuation mode, the upward sweep and the downward sweep in two colours,
with one class strip per direction. Failed points are black crosses on the top edge and black cells
in the strip; they are never drawn as data. One journal column wide.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import pandas as pd  # noqa: E402

from replicate.analysis.sweep_table import read_sweep  # noqa: E402
from replicate.figures._sweep_style import (  # noqa: E402
    DIRECTION_COLOURS,
    DIRECTION_LABELS,
    STYLE,
    SYSTEM_NAMES,
    class_legend,
    class_strip,
    mark_failures,
    new_figure,
    panel_label,
    present_categories,
    unique_legend,
    scatter_maxima,
    select,
)
from replicate.io import save_figure  # noqa: E402


#: legend enlargement of the maxima dots (drawn at s=0.15 in the panels)
MAXIMA_MARKERSCALE = 12

def plot_bifurcation(frame: pd.DataFrame, system: str, note: str = ""):
    """The figure for the sweep table ``frame`` of ``system`` (``note`` goes into the title)."""
    with plt.rc_context(STYLE):
        has_cont = bool((frame["mode"] == "continuation").any())
        has_indep = bool((frame["mode"] == "independent").any())
        ratios, kinds = [], []
        if has_indep:
            ratios += [3.0, 0.22]
            kinds += ["indep", "strip-none"]
        if has_cont:
            ratios += [0.45, 3.0, 0.22, 0.22]
            kinds += ["gap", "cont", "strip-up", "strip-down"]
        fig, axes = new_figure(1.0 + 0.62 * sum(ratios), ratios, hspace=0.06)
        panels = dict(zip(kinds, axes))
        letter = iter("ab")
        if has_indep:
            ax = panels["indep"]
            rows = select(frame, "independent", "none")
            scatter_maxima(ax, rows, DIRECTION_COLOURS["none"])
            mark_failures(ax, rows)
            panel_label(ax, f"({next(letter)}) independent")
            class_strip(panels["strip-none"], rows, "class")
        if has_cont:
            panels["gap"].set_visible(False)
            ax = panels["cont"]
            for direction in ("up", "down"):
                rows = select(frame, "continuation", direction)
                scatter_maxima(ax, rows, DIRECTION_COLOURS[direction], DIRECTION_LABELS[direction])
                mark_failures(ax, rows, DIRECTION_COLOURS[direction])
                class_strip(panels[f"strip-{direction}"], rows, direction)
            panel_label(ax, f"({next(letter)}) continuation")
            unique_legend(ax, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=3,
                          markerscale=MAXIMA_MARKERSCALE, handletextpad=0.2, borderaxespad=0.1,
                          columnspacing=0.8)
            # the scale is for the tiny maxima dots; the failure cross keeps its own size (scaled,
            # it was drawn across the panel)
            for handle in ax.get_legend().legend_handles:
                if isinstance(handle, Line2D):
                    handle.set_markersize(handle.get_markersize() / MAXIMA_MARKERSCALE)
        for kind in ("indep", "cont"):
            if kind in panels:
                panels[kind].set_ylabel("local maxima of $X_5$")
        axes[-1].set_xlabel(r"excitation frequency $\Omega$")
        omega = frame["omega"]
        axes[-1].set_xlim(omega.min(), omega.max())
        fig.suptitle(f"{SYSTEM_NAMES[system]}{note}", y=0.995)
        class_legend(fig, present_categories(frame))
        fig.subplots_adjust(left=0.17, right=0.98, top=0.93, bottom=0.16)
    return fig


def make(sweep_path, png_path, pdf_path, system: str, note: str = "") -> None:
    frame = read_sweep(sweep_path)
    fig = plot_bifurcation(frame, system, note)
    save_figure(fig, png_path, pdf_path)
    plt.close(fig)
