"""Figure: the continued periodic branches over the brute-force bifurcation diagram.

(a) local maxima of X5 from the sweeps (all modes, grey) with, for every traced branch, the
largest X5 on the orbit: solid where the orbit is stable, dashed where it is unstable;
bifurcation points marked by kind. (b) the largest modulus of the two mesh multipliers along each
branch (the four axial multipliers are always inside the unit circle), with the unit circle as a
line: a branch is stable below it. Colours tell the period; each stable sheet carries its name
(``P1 b0 upper``: period, branch and, where the branch has several, which sheet), the name the
basin legends and the sweep-jump list use.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from replicate.analysis.sweep_table import read_sweep  # noqa: E402
from replicate.figures._sweep_style import STYLE, SYSTEM_NAMES, new_figure, panel_label  # noqa: E402
from replicate.io import read_csv, read_parquet, save_figure  # noqa: E402

#: Okabe-Ito colours by period (colour-blind safe), cycling for longer periods.
PERIOD_COLOURS = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#F0E442"]
KIND_MARKERS = {
    "fold": ("o", "fold"),
    "period_doubling": ("s", "period doubling"),
    "border_collision": ("D", "border collision"),
    "grazing": ("v", "grazing"),
    "branch_point": ("x", "branch point"),
    "neimark_sacker": ("*", "Neimark-Sacker"),
}


def _period_colour(period: int) -> str:
    return PERIOD_COLOURS[int(np.log2(period)) % len(PERIOD_COLOURS)] if period & (period - 1) == 0 \
        else PERIOD_COLOURS[(period + 3) % len(PERIOD_COLOURS)]


def _stability_runs(stable: np.ndarray):
    """Index runs ``[i, j]`` of equal stability, sharing their end points so lines join."""
    start = 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            yield start, min(i, len(stable) - 1), bool(stable[start])
            start = i


def plot_continuation(sweep: pd.DataFrame, branches: pd.DataFrame, points: pd.DataFrame,
                      system: str):
    with plt.rc_context(STYLE):
        fig, (ax, ax_mu) = new_figure(4.6, [3.0, 1.6], hspace=0.1)
        ok = sweep[sweep["status"] == 0]
        om = np.repeat(ok["omega"].to_numpy(), ok["maxima_x5"].map(len).to_numpy())
        mx = np.concatenate([np.asarray(v, dtype=float) for v in ok["maxima_x5"]]) \
            if len(ok) else np.zeros(0)
        ax.scatter(om, mx, s=0.1, c="0.7", lw=0, rasterized=True, label="sweeps")
        seen = set()
        for branch_id, rows in branches.groupby("branch", sort=True):
            rows = rows.sort_values("point")
            period = int(rows["period"].iloc[0])
            colour = _period_colour(period)
            x = rows["omega"].to_numpy()
            stable = rows["stable"].to_numpy()
            for i, j, is_stable in _stability_runs(stable):
                label = None
                if (period, is_stable) not in seen:
                    seen.add((period, is_stable))
                    label = f"period {period}, {'stable' if is_stable else 'unstable'}"
                style = "-" if is_stable else "--"
                ax.plot(x[i : j + 1], rows["x5_max"].to_numpy()[i : j + 1], style, color=colour,
                        lw=0.8, label=label)
                ax_mu.plot(x[i : j + 1], rows["mesh_multiplier_max"].to_numpy()[i : j + 1],
                           style, color=colour, lw=0.8)
        for kind, (marker, label) in KIND_MARKERS.items():
            sel = points[points["kind"] == kind] if len(points) else points
            if not len(sel):
                continue
            y = [_x5_at(branches, int(r.branch), float(r.omega)) for r in sel.itertuples()]
            ax.scatter(sel["omega"], y, marker=marker, s=14, facecolor="none",
                       edgecolor="k", lw=0.6, zorder=5, label=label)
        ax_mu.axhline(1.0, color="k", lw=0.5)
        ax_mu.set_yscale("log")
        ax.set_ylabel("max of $X_5$ on the orbit")
        ax_mu.set_ylabel(r"max $|\mu|$ (mesh)")
        ax_mu.set_xlabel(r"excitation frequency $\Omega$")
        ax.set_xlim(sweep["omega"].min(), sweep["omega"].max())
        ax_mu.set_xlim(ax.get_xlim())
        panel_label(ax, "(a) branches over the sweeps")
        panel_label(ax_mu, "(b) Floquet multipliers")
        ax.legend(loc="upper right", fontsize=5, ncol=2, markerscale=1.5, framealpha=0.8)
        fig.suptitle(f"{SYSTEM_NAMES[system]}: continued orbits", y=0.995)
        fig.subplots_adjust(left=0.17, right=0.98, top=0.93, bottom=0.1)
        _name_sheets(ax, branches, points)  # last: it places the names in the final layout
    return fig


def _name_sheets(ax, branches: pd.DataFrame, points: pd.DataFrame) -> None:
    """Each stable sheet's name (:mod:`replicate.analysis.orbits.sheets`, ``P1 b0 upper``: the names
    of the basin legends and the sweep-jump list) at its highest X5, where it does not overlap a
    name placed already: the sheets spanning the widest Omega range first. Between 0.6 and 1.4
    the period-n sheets lie closer than their names are wide; the names left out are counted in
    a note on the panel (every sheet is named in the sweep-jump list and the basin legends)."""
    from replicate.analysis.orbits.sheets import all_sheets

    labels = []
    for branch_id, sheets in all_sheets(branches, points).items():
        rows = branches[branches["branch"] == branch_id].sort_values("point")
        x, y = rows["omega"].to_numpy(), rows["x5_max"].to_numpy()
        for sheet in sheets:
            k = sheet.first + int(np.argmax(y[sheet.first:sheet.last + 1]))
            span = float(np.ptp(x[sheet.first:sheet.last + 1]))
            labels.append((-span, sheet.name, x[k], y[k], _period_colour(sheet.period)))
    renderer = ax.figure.canvas.get_renderer()
    placed, left_out = [], 0
    for _, name, xk, yk, colour in sorted(labels, key=lambda item: (item[0], item[1])):
        text = ax.annotate(name, (xk, yk), xytext=(0, 1.5), textcoords="offset points",
                           ha="center", va="bottom", fontsize=3.5, color=colour, zorder=6)
        box = text.get_window_extent(renderer).expanded(1.05, 1.2)
        if any(box.overlaps(other) for other in placed):
            text.remove()
            left_out += 1
        else:
            placed.append(box)
    if left_out:
        ax.text(0.01, 0.01, f"{len(placed)} of {len(labels)} stable sheets named here (the others "
                "too close to a named one; all in the sweep-jump list and the basin legends)",
                transform=ax.transAxes, fontsize=3.5, color="0.3", ha="left", va="bottom")


def _x5_at(branches: pd.DataFrame, branch_id: int, omega: float) -> float:
    rows = branches[branches["branch"] == branch_id]
    if not len(rows):
        return float("nan")
    k = int(np.argmin(np.abs(rows["omega"].to_numpy() - omega)))
    return float(rows["x5_max"].to_numpy()[k])


def make(sweep_path, branches_path, points_path, png_path, pdf_path, system: str) -> None:
    sweep = read_sweep(sweep_path)
    branches = read_parquet(branches_path)
    points = read_csv(points_path)
    fig = plot_continuation(sweep, branches, points, system)
    save_figure(fig, png_path, pdf_path)
    plt.close(fig)
