"""Figure: basins of attraction on the stroboscopic section (D, D') at coexistence frequencies.

One panel per Omega: each cell of the grid of initial conditions coloured by the stable periodic
orbit it settles on (Okabe-Ito colours, in the order of the basin table), grey for cells that
settle on none of them within the period limit (a chaotic or quasi-periodic attractor, or one
not traced), black for failed integrations; the orbits' points on the section as crosses. The
legend names each orbit by its stable sheet (``P1 b0 upper``: period, branch and, where the
branch has several stable sheets, which), as the continuation figure and the sweep-jump list
do, with its largest ``|D|``: two coexisting sheets of one branch are told apart.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from replicate.figures._sweep_style import STYLE, SYSTEM_NAMES  # noqa: E402

COLOURS = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#F0E442"]


def attractor_label(attractor: dict, fraction: float) -> str:
    """``P1 b0 upper, max|D| 1.32: 41%``: the stable sheet's name (the one the continuation
    figure and the sweep-jump list use, :mod:`replicate.analysis.orbits.sheets`), the orbit's
    largest ``|D|`` at this Omega, and the share of the grid's cells settling on it."""
    return f"{attractor['sheet']}, max|D| {attractor['abs_d_max']:.2f}: {fraction:.0%}"


def plot_basins(panels, system: str, table):
    with plt.rc_context(STYLE):
        n = max(1, len(panels))
        fig, axes = plt.subplots(1, n, figsize=(3.3 * n, 3.2), squeeze=False)
        for ax, panel in zip(axes[0], panels):
            k = len(panel["attractors"])
            colours = ["black", "0.8"] + [COLOURS[i % len(COLOURS)] for i in range(k)]
            # codes -2 (failed), -1 (other), 0..k-1 shifted to 0..k+1
            image = panel["labels"] + 2
            ax.imshow(image, origin="lower", aspect="auto", interpolation="nearest",
                      cmap=ListedColormap(colours), vmin=-0.5, vmax=k + 1.5,
                      extent=(panel["d"][0], panel["d"][-1], panel["rate"][0], panel["rate"][-1]))
            part = table[np.isclose(table["omega"], panel["omega"])]
            for i, a in enumerate(panel["attractors"]):
                frac = float(part.loc[part["attractor"] == i, "fraction"].iloc[0])
                ax.plot(a["points"][:, 0], a["points"][:, 1], "x", color="k", ms=5, mew=1.2)
                ax.plot([], [], "s", color=colours[i + 2], label=attractor_label(a, frac))
            other = float(part.loc[part["attractor"] == -1, "fraction"].iloc[0])
            ax.plot([], [], "s", color="0.8", label=f"chaotic/other: {other:.0%}")
            ax.set_title(f"$\\Omega$ = {panel['omega']:.4f}")
            ax.set_xlabel("$D$ at $\\tau = 0$")
            ax.set_ylabel("$D'$ at $\\tau = 0$")
            ax.legend(loc="upper right", fontsize=5, framealpha=0.85)
        if not panels:
            axes[0, 0].text(0.5, 0.5, "no coexisting stable orbits", ha="center", va="center")
            axes[0, 0].set_axis_off()
        fig.suptitle(f"{SYSTEM_NAMES[system]}: basins of attraction", y=0.99)
        fig.tight_layout()
    return fig
