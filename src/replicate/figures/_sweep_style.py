"""Shared pieces of the sweep figures: style, motion-class colours and the class strip.

Not a figure itself; ``bifurcation``, ``lle`` and ``comparison`` import it so that the three
figures draw classes, failures and continuation directions the same way.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

STYLE = {
    "font.size": 7.5,
    "axes.labelsize": 7.5,
    "axes.titlesize": 7.5,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 0.9,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "legend.frameon": False,
    "savefig.dpi": 300,
    "figure.dpi": 150,
    "pdf.fonttype": 42,
}
COLUMN_WIDTH = 3.5  # inches, one journal column

#: Strip categories: (label, colour). Period-n windows beyond 5 share one colour.
#: Colour-blind safe and readable in grey-scale (tests/unit/test_sweep_figures.py checks both): the
#: hues of the Okabe-Ito palette (P2-P4 blue, P5 orange, P6+ reddish purple, QP bluish green,
#: chaos vermillion, unresolved yellow), each lightened or darkened towards white or black to its
#: own CIELAB lightness -- L* = 95, 79, 35, 22, 71, 62, 53, 44, 87, 0 -- so that any two classes
#: differ by about 8 in grey-scale and stay apart under simulated protan-, deutan- and tritanopia.
CATEGORIES = (
    ("P1", "#F1F1F1"),
    ("P2", "#98CAEF"),
    ("P3", "#005688"),
    ("P4", "#00375A"),
    ("P5", "#E6A019"),
    ("P6+", "#CD7DA9"),
    ("QP", "#009069"),
    ("chaos", "#AD4B00"),
    ("unres.", "#EADE40"),
    ("failed", "#000000"),
)
CATEGORY_INDEX = {label: i for i, (label, _) in enumerate(CATEGORIES)}
CATEGORY_CMAP = ListedColormap([c for _, c in CATEGORIES])

#: Line and dot colours of the sweep directions and the systems, drawn over each other: apart for
#: colour-blind readers and in grey-scale (L* 0 / 48 / 72 and 38 / 58; tests/unit/test_sweep_figures.py)
DIRECTION_COLOURS = {"none": "k", "up": "#1f78b4", "down": "#E69F00"}
DIRECTION_LABELS = {"none": "independent", "up": "sweep up", "down": "sweep down"}
SYSTEM_COLOURS = {"A": "#b2182b", "B": "#4393C3"}


class _SystemNames(dict):
    """The paper's systems by their description; any other system of a case by its name."""

    def __missing__(self, system):
        return f"System {system}"


SYSTEM_NAMES = _SystemNames(A="System A (piecewise-linear)", B="System B (polynomial)")


def category(motion_class: str, period: int) -> str:
    if motion_class == "periodic":
        return f"P{period}" if 1 <= period <= 5 else "P6+"
    return {"quasi-periodic": "QP", "chaotic": "chaos", "unresolved": "unres.", "failed": "failed"}[
        motion_class
    ]


def select(frame: pd.DataFrame, mode: str, direction: str) -> pd.DataFrame:
    rows = frame[(frame["mode"] == mode) & (frame["direction"] == direction)]
    return rows.sort_values("omega", kind="stable")


def bin_edges(omega: np.ndarray) -> np.ndarray:
    """Cell edges half-way between grid points (the class strip's cells)."""
    omega = np.asarray(omega, dtype=float)
    if omega.size == 1:
        return np.array([omega[0] - 0.5, omega[0] + 0.5])
    mid = 0.5 * (omega[1:] + omega[:-1])
    return np.concatenate([[2 * omega[0] - mid[0]], mid, [2 * omega[-1] - mid[-1]]])


def class_strip(ax, rows: pd.DataFrame, label: str | None = None) -> None:
    """One row of coloured cells, one per point, by motion category."""
    codes = np.array(
        [CATEGORY_INDEX[category(c, p)] for c, p in zip(rows["motion_class"], rows["period"])]
    )
    edges = bin_edges(rows["omega"].to_numpy())
    ax.pcolormesh(
        edges, [0, 1], codes[None, :], cmap=CATEGORY_CMAP, vmin=-0.5,
        vmax=len(CATEGORIES) - 0.5, shading="flat", rasterized=True,
    )
    ax.set_yticks([])
    ax.set_ylim(0, 1)
    if label:
        ax.set_ylabel(label, rotation=0, ha="right", va="center", labelpad=2)


def class_legend(fig, present: set[str], y: float = 0.0) -> None:
    handles = [
        Patch(facecolor=colour, edgecolor="0.3", linewidth=0.3, label=label)
        for label, colour in CATEGORIES
        if label in present
    ]
    fig.legend(
        handles=handles, loc="lower center", ncol=min(len(handles), 5), bbox_to_anchor=(0.5, y),
        handlelength=1.0, columnspacing=0.8, handletextpad=0.4,
    )


def present_categories(frame: pd.DataFrame) -> set[str]:
    return {category(c, p) for c, p in zip(frame["motion_class"], frame["period"])}


def mark_failures(ax, rows: pd.DataFrame, colour: str = "k") -> int:
    """Black crosses along the top edge at the Omega of every failed point; returns their count."""
    failed = rows[rows["status"] != 0]
    if len(failed):
        trans = blended_transform_factory(ax.transData, ax.transAxes)
        ax.plot(
            failed["omega"], np.full(len(failed), 0.97), "x", color=colour, ms=3, mew=0.7,
            transform=trans, clip_on=False, label="failed point",
        )
    return len(failed)


def scatter_maxima(ax, rows: pd.DataFrame, colour: str, label: str | None = None, size=0.15):
    """Every local maximum of X5 of every successful point, against Omega."""
    ok = rows[rows["status"] == 0]
    counts = np.array([len(m) for m in ok["maxima_x5"]], dtype=int)
    x = np.repeat(ok["omega"].to_numpy(), counts)
    y = np.concatenate([np.asarray(m, dtype=float) for m in ok["maxima_x5"]]) if len(ok) else []
    ax.scatter(
        x, y, s=size, c=colour, marker=".", linewidths=0, rasterized=True, label=label
    )


def new_figure(height: float, height_ratios, hspace: float = 0.08):
    """A one-column figure of stacked panels sharing the Omega axis (call inside ``rc_context``)."""
    fig, axes = plt.subplots(
        len(height_ratios), 1, figsize=(COLUMN_WIDTH, height), sharex=True,
        gridspec_kw={"height_ratios": height_ratios, "hspace": hspace},
    )
    return fig, np.atleast_1d(axes)


def panel_label(ax, text: str) -> None:
    ax.set_title(text, loc="left", pad=2, fontweight="bold")


def unique_legend(ax, **kwargs) -> None:
    """Legend with each label once (several sweeps may each add a 'failed point' entry)."""
    handles, labels = ax.get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    ax.legend(seen.values(), seen.keys(), **kwargs)
