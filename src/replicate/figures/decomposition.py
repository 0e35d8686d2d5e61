"""Figure ``results/<case>/figures/decomposition.(png|pdf)``: the backlash functions of the
case's systems, and for each summary metric the change from the reference to the target system
split into its factors (:mod:`replicate.results.decomposition`)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from replicate.figures._sweep_style import STYLE  # noqa: E402
from replicate.io import save_figure  # noqa: E402
from replicate.results.decomposition import RESIDUAL, TOTAL, DecompositionSpec  # noqa: E402
from replicate.results.summary import METRICS  # noqa: E402

#: Paul Tol's "bright" qualitative scheme (colour-blind safe): one colour per system, in order
SYSTEM_PALETTE = ("#EE6677", "#4477AA", "#228833", "#CCBB44", "#AA3377", "#66CCEE", "#BBBBBB")
#: bar colours: the total dark grey, the factors Tol's "muted" hues, the residual light grey
TOTAL_COLOUR, RESIDUAL_COLOUR = "0.25", "0.75"
LINE_STYLES = ("-", (0, (5, 2)), (0, (1, 1.5)), (0, (6, 2, 1, 2)), (0, (3, 3)), "-", (0, (2, 4)))
FACTOR_PALETTE = ("#332288", "#117733", "#DDCC77", "#CC6677", "#88CCEE", "#882255")


def plot_decomposition(frame: pd.DataFrame, spec: DecompositionSpec,
                       functions: Mapping[str, object], labels: Mapping[str, str], b: float):
    """``frame``: :func:`replicate.results.decomposition.decompose`; ``functions``: per system its
    :class:`~replicate.physics.backlash_family.BacklashFunction` (for panel (a)); ``b`` the half
    backlash."""
    n = len(frame)
    cols = 3
    rows = 1 + math.ceil(n / cols)
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(7.2, 1.9 * rows + 0.4))
        grid = fig.add_gridspec(rows, cols, hspace=0.75, wspace=0.45)
        ax_f = fig.add_subplot(grid[0, :2])
        ax_s = fig.add_subplot(grid[0, 2])
        x = np.linspace(-4.0 * b, 4.0 * b, 1601)
        for i, (system, fn) in enumerate(functions.items()):
            # colour and dash both differ, so systems that coincide somewhere (A and C outside
            # C's corners) stay apart
            style = dict(color=SYSTEM_PALETTE[i % len(SYSTEM_PALETTE)],
                         ls=LINE_STYLES[i % len(LINE_STYLES)], lw=1.6 if i == 0 else 1.0)
            ax_f.plot(x, fn.evaluate(x), label=f"{system}: {labels[system]}", **style)
            ax_s.plot(x, fn.slope(x), **style)
        ax_f.set_xlabel("$D$")
        ax_f.set_ylabel("$f(D)$")
        ax_f.set_title("(a) backlash functions", loc="left")
        ax_f.legend(loc="upper left", fontsize=5.5)
        ax_s.set_xlabel("$D$")
        ax_s.set_ylabel("$f'(D)$")
        ax_s.set_title("(b) their slopes", loc="left")
        ax_s.set_ylim(-0.5, 3.0)
        for ax in (ax_f, ax_s):
            ax.axvline(b, color="0.8", lw=0.5, zorder=0)
            ax.axvline(-b, color="0.8", lw=0.5, zorder=0)
        names = [TOTAL, *(f.name for f in spec.factors), RESIDUAL]
        ticks = [f"{spec.target}-{spec.reference}",
                 *(f"{f.result}-{f.source}" for f in spec.factors), "rest"]
        colours = [TOTAL_COLOUR, *(FACTOR_PALETTE[i % len(FACTOR_PALETTE)]
                                   for i in range(len(spec.factors))), RESIDUAL_COLOUR]
        for k, r in enumerate(frame.to_dict("records")):
            ax = fig.add_subplot(grid[1 + k // cols, k % cols])
            values = [r[c] for c in names]
            shown = [v if math.isfinite(v) else 0.0 for v in values]
            ax.bar(range(len(names)), shown, color=colours, width=0.7)
            for j, v in enumerate(values):
                # a null says so on the axis instead of drawing nothing; an exact 0 is marked
                # so that it does not read as a missing bar
                if not math.isfinite(v) or v == 0:
                    ax.text(j, 0, "n/a" if not math.isfinite(v) else "0", ha="center",
                            va="bottom", fontsize=5.5)
            ax.axhline(0, color="k", lw=0.5)
            ax.set_xticks(range(len(names)), ticks, rotation=45, ha="right", fontsize=5.5)
            ax.set_title(f"({chr(ord('c') + k)}) {r['metric']}\n[{r['branch']}]", loc="left",
                         fontsize=6.5)
            ax.set_ylabel(f"change ({METRICS[r['metric']][1]})", fontsize=6)
        handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colours]
        fig.legend(handles, ["total", *(f.label for f in spec.factors), "residual (interaction, rest)"],
                   loc="lower center", ncol=min(len(names), 3), fontsize=6,
                   bbox_to_anchor=(0.5, -0.01))
        fig.subplots_adjust(bottom=0.14, top=0.95, left=0.08, right=0.98)
    return fig


def make_decomposition_figure(frame, spec, functions, labels, b, png_path, pdf_path) -> None:
    fig = plot_decomposition(frame, spec, functions, labels, b)
    save_figure(fig, png_path, pdf_path)
    plt.close(fig)
