"""Figure: largest Lyapunov exponent of one system against Omega.

The independent sweep's largest exponent with a band of +/- 2 standard errors (block averages),
the continuation sweeps (up, down) as thin lines, the zero line (quasi-periodic level) and the
axial level -min(xi11, xi22) that a periodic motion of this model sits at (four exponents are set
by the linear axial subsystem). Failed points are black crosses on the top edge, not data.
A strip beneath gives the independent sweep's motion classes.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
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
    present_categories,
    unique_legend,
    select,
)
from replicate.io import save_figure  # noqa: E402

BAND_SIGMAS = 2.0


def draw_lle(ax, rows: pd.DataFrame, colour: str, label: str, band: bool, lw: float = 0.8):
    """Largest exponent of the successful points (gaps at failed points), optional +/-2 sigma band."""
    ok = rows["status"].to_numpy() == 0
    omega = rows["omega"].to_numpy()
    lle = np.where(ok, rows["largest_lyapunov"].to_numpy(), np.nan)  # NaN = deliberate line gap
    err = np.where(ok, rows["largest_lyapunov_err"].to_numpy(), np.nan)
    if band:
        ax.fill_between(
            omega, lle - BAND_SIGMAS * err, lle + BAND_SIGMAS * err, color=colour, alpha=0.25,
            lw=0, label=rf"$\pm{BAND_SIGMAS:g}\sigma$ ({label})",
        )
    ax.plot(omega, lle, color=colour, lw=lw, label=label)


def reference_lines(ax, axial_level: float | None):
    ax.axhline(0.0, color="0.3", lw=0.6, ls="-", zorder=0)
    if axial_level is not None:
        ax.axhline(axial_level, color="0.5", lw=0.6, ls=":", zorder=0,
                   label=rf"axial $-\xi$ = {axial_level:g}")


def plot_lle(frame: pd.DataFrame, system: str, axial_level: float | None = None, note: str = ""):
    with plt.rc_context(STYLE):
        fig, (ax, strip) = new_figure(3.3, [3.0, 0.22])
        indep = select(frame, "independent", "none")
        for direction in ("up", "down"):
            rows = select(frame, "continuation", direction)
            if len(rows):
                draw_lle(ax, rows, DIRECTION_COLOURS[direction], DIRECTION_LABELS[direction],
                         band=False, lw=0.5)
                mark_failures(ax, rows, DIRECTION_COLOURS[direction])
        if len(indep):
            draw_lle(ax, indep, DIRECTION_COLOURS["none"], "independent", band=True)
            mark_failures(ax, indep)
            class_strip(strip, indep, "class")
        else:
            strip.set_visible(False)
        reference_lines(ax, axial_level)
        ax.set_ylabel(r"largest exponent $\lambda_1$")
        unique_legend(ax, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, handlelength=1.2,
                      columnspacing=0.8, borderaxespad=0.2)
        strip.set_xlabel(r"excitation frequency $\Omega$")
        strip.set_xlim(frame["omega"].min(), frame["omega"].max())
        fig.suptitle(f"{SYSTEM_NAMES[system]}{note}", y=0.995)
        class_legend(fig, present_categories(indep) if len(indep) else set())
        fig.subplots_adjust(left=0.18, right=0.98, top=0.76, bottom=0.25)
    return fig


def make(sweep_path, png_path, pdf_path, system: str, axial_level=None, note: str = "") -> None:
    frame = read_sweep(sweep_path)
    fig = plot_lle(frame, system, axial_level, note)
    save_figure(fig, png_path, pdf_path)
    plt.close(fig)
