"""Figure: Systems A and B side by side on shared axes (the paper's comparative reading).

(a) System A and (b) System B bifurcation diagrams of the independent sweep, same Omega and X5
axes, each with its class strip; (c) both largest exponents with their +/-2 sigma bands, the zero
line and the axial level. Failed points are black crosses, never data.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from replicate.analysis.sweep_table import read_sweep  # noqa: E402
from replicate.figures._sweep_style import (  # noqa: E402
    STYLE,
    SYSTEM_COLOURS,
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
from replicate.figures.lle import draw_lle, reference_lines  # noqa: E402
from replicate.io import save_figure  # noqa: E402


def plot_comparison(
    frames: dict[str, pd.DataFrame], axial_level: float | None = None, note: str = "",
    mode: str = "independent", direction: str = "none",
):
    with plt.rc_context(STYLE):
        ratios = [3.0, 0.22, 0.45, 3.0, 0.22, 0.45, 2.6]
        fig, axes = new_figure(6.2, ratios, hspace=0.06)
        bif = {"A": axes[0], "B": axes[3]}
        strips = {"A": axes[1], "B": axes[4]}
        axes[2].set_visible(False)
        axes[5].set_visible(False)
        ax_lle = axes[6]
        present = set()
        for letter, system in zip("ab", ("A", "B")):
            rows = select(frames[system], mode, direction)
            scatter_maxima(bif[system], rows, SYSTEM_COLOURS[system])
            mark_failures(bif[system], rows)
            class_strip(strips[system], rows, "class")
            panel_label(bif[system], f"({letter}) {SYSTEM_NAMES[system]}")
            bif[system].set_ylabel("maxima of $X_5$")
            draw_lle(ax_lle, rows, SYSTEM_COLOURS[system], f"System {system}", band=True)
            mark_failures(ax_lle, rows)
            present |= present_categories(rows)
        low = min(bif[s].get_ylim()[0] for s in bif)
        high = max(bif[s].get_ylim()[1] for s in bif)
        for ax in bif.values():
            ax.set_ylim(low, high)
        reference_lines(ax_lle, axial_level)
        panel_label(ax_lle, "(c) largest Lyapunov exponent")
        ax_lle.set_ylabel(r"$\lambda_1$")
        unique_legend(ax_lle, loc="upper left", bbox_to_anchor=(0.0, -0.32), ncol=2,
                      handlelength=1.2, columnspacing=0.8)
        ax_lle.set_xlabel(r"excitation frequency $\Omega$")
        omega = pd.concat([frames["A"]["omega"], frames["B"]["omega"]])
        ax_lle.set_xlim(omega.min(), omega.max())
        fig.suptitle(f"Systems A and B, {mode} sweep{note}", y=0.995)
        class_legend(fig, present)
        fig.subplots_adjust(left=0.17, right=0.98, top=0.94, bottom=0.19)
    return fig


def make(sweep_a, sweep_b, png_path, pdf_path, axial_level=None, note: str = "") -> None:
    frames = {"A": read_sweep(sweep_a), "B": read_sweep(sweep_b)}
    fig = plot_comparison(frames, axial_level, note)
    save_figure(fig, png_path, pdf_path)
    plt.close(fig)
