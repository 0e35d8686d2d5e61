"""Figure: diagnostics of the motion at one frequency -- the paper's phase portraits, Poincare
sections and spectra at chosen Omega.

Four panels for one system at one Omega, after the same transient as the sweep point:
(a) time history of X5 over the last periods with the stroboscopic samples marked; (b) phase
portrait X5 against X6; (c) stroboscopic Poincare section (X5, X6) at tau = t0 + j T,
T = 2 pi / Omega, with ``section_periods`` samples, enough to show a closed curve (quasi-periodic)
or a fractal cloud (chaotic); (d) amplitude spectrum of X5 (Hann-windowed FFT of the recorded
window, mean removed) against frequency in units of the mesh frequency Omega, with the mesh
frequency, its multiples and its fractions 1/2 .. 1/n marked (1/n shows up in a period-n
motion). Title: Omega, class, period, largest exponent. The window drawn is recorded by
:mod:`replicate.analysis.diagnostics` (this module draws tables and arrays only).

The points are picked from the sweep classification by :func:`pick_points`: for each class
present, period-1, the widest window of one period n >= 2, quasi-periodic and chaotic, the centre
point of its widest interval (intervals as in :mod:`replicate.results.summary`), preferring the
independent sweep; plus the frequencies listed under the case's ``diagnostics:`` key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from replicate.analysis.orbits.metrics import runs  # noqa: E402
from replicate.analysis.diagnostics import Trajectory, amplitude_spectrum  # noqa: E402
from replicate.figures._sweep_style import STYLE, SYSTEM_NAMES  # noqa: E402
from replicate.figures.diagnostic_keys import AUTO_KINDS, POINT_KEY, omega_key  # noqa: E402
from replicate.results.summary import cell_widths  # noqa: E402

KIND_TITLES = {
    "period1": "period-1",
    "period_n": "widest period-n window",
    "quasi_periodic": "quasi-periodic",
    "chaotic": "chaotic",
    POINT_KEY: "one point, independent start",
}


@dataclass(frozen=True)
class DiagnosticPoint:
    """A point to diagnose: ``row`` is its sweep-table row (None if the kind is absent)."""

    key: str
    system: str
    omega: float | None
    row: pd.Series | None = field(default=None, compare=False)
    reason: str = ""


def _branch(frame: pd.DataFrame) -> pd.DataFrame:
    for mode, direction in (("independent", "none"), ("continuation", "up"), ("continuation", "down")):
        rows = frame[(frame["mode"] == mode) & (frame["direction"] == direction)]
        if len(rows):
            return rows.sort_values("omega", kind="mergesort").reset_index(drop=True)
    raise ValueError("`frame` must hold at least one sweep, got an empty table")


def _widest_centre(rows: pd.DataFrame, mask: np.ndarray, split_by=None):
    """Row at the centre of the widest run of ``mask`` (runs split where ``split_by`` changes)."""
    widths = cell_widths(rows["omega"].to_numpy())
    best, best_width = None, -1.0
    labels = None if split_by is None else rows[split_by].to_numpy()
    for a, b in runs(mask):
        start = a
        for i in range(a + 1, b + 2):
            if i == b + 1 or (labels is not None and labels[i] != labels[start]):
                w = widths[start:i].sum()
                if w > best_width:
                    best, best_width = (start, i - 1), w
                start = i
    if best is None:
        return None
    return rows.iloc[(best[0] + best[1]) // 2]


def pick_points(frame: pd.DataFrame, system: str, listed_omegas=()) -> list[DiagnosticPoint]:
    """The points to diagnose for one system's sweep table, in :func:`figure_keys` order."""
    rows = _branch(frame[frame["system"] == system])
    cls, period = rows["motion_class"].to_numpy(), rows["period"].to_numpy()
    masks = {
        "period1": (cls == "periodic") & (period == 1),
        "period_n": (cls == "periodic") & (period >= 2),
        "quasi_periodic": cls == "quasi-periodic",
        "chaotic": cls == "chaotic",
    }
    out = []
    for kind in AUTO_KINDS:
        row = _widest_centre(rows, masks[kind], "period" if kind == "period_n" else None)
        if row is None:
            out.append(DiagnosticPoint(kind, system, None, None, f"no {KIND_TITLES[kind]} point in the sweep"))
        else:
            out.append(DiagnosticPoint(kind, system, float(row["omega"]), row))
    omega = rows["omega"].to_numpy()
    for w in listed_omegas:
        nearest = rows.iloc[int(np.argmin(np.abs(omega - w)))]
        out.append(DiagnosticPoint(omega_key(w), system, float(w), nearest))
    return out


# --------------------------------------------------------------------------------------------
# the figure


def plot_diagnostics(
    trajectory: Trajectory | None,
    point: DiagnosticPoint,
    motion_class: str = "",
    period: int = 0,
    largest_lyapunov: float = math.nan,
    largest_lyapunov_err: float = math.nan,
    history_periods: int = 20,
):
    """The four-panel figure; ``trajectory`` None draws a labelled empty figure (kind absent)."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(7.0, 5.2))
        (ax_t, ax_p), (ax_s, ax_f) = axes
        name = SYSTEM_NAMES[point.system]
        if trajectory is None:
            for ax in axes.flat:
                ax.set_axis_off()
            fig.suptitle(f"{name}: {KIND_TITLES.get(point.key, point.key)}")
            fig.text(0.5, 0.5, point.reason or "no point", ha="center", va="center")
            return fig
        n = trajectory.samples_per_period
        period_time = 2.0 * math.pi / point.omega
        keep = min(len(trajectory.tau), history_periods * n)
        cycles = trajectory.tau[-keep:] / period_time
        ax_t.plot(cycles, trajectory.x5[-keep:], color="k", lw=0.6)
        ax_t.plot(cycles[n - 1 :: n], trajectory.x5[-keep:][n - 1 :: n], "o", ms=2.5, color="#e31a1c",
                  label=r"$\tau = jT$")
        ax_t.set_xlabel(r"time in mesh periods $\tau / T$")
        ax_t.set_ylabel("$X_5$")
        ax_t.set_xlim(cycles[0], cycles[-1])
        ax_t.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.1)
        ax_t.set_title(f"(a) time history, last {history_periods} periods", loc="left")

        ax_p.plot(trajectory.x5, trajectory.x6, color="k", lw=0.3, alpha=0.6)
        ax_p.plot(trajectory.section_x5, trajectory.section_x6, ".", ms=2.0, color="#e31a1c")
        ax_p.set_xlabel("$X_5$")
        ax_p.set_ylabel("$X_6 = X_5'$")
        ax_p.set_title("(b) phase portrait", loc="left")

        ax_s.plot(trajectory.section_x5, trajectory.section_x6, ".", ms=1.5, color="#08519c")
        # at least 5 % of the orbit's extent, so a periodic point shows as dots, not integrator noise
        for axis, sec, full in (("x", trajectory.section_x5, trajectory.x5), ("y", trajectory.section_x6, trajectory.x6)):
            centre = 0.5 * (sec.max() + sec.min())
            half = max(0.5 * (sec.max() - sec.min()), 0.025 * (full.max() - full.min()), 1e-12) * 1.1
            getattr(ax_s, f"set_{axis}lim")(centre - half, centre + half)
        ax_s.ticklabel_format(useOffset=False)
        ax_s.set_xlabel("$X_5(jT)$")
        ax_s.set_ylabel("$X_6(jT)$")
        ax_s.set_title(f"(c) Poincare section, {len(trajectory.section_x5)} periods", loc="left")

        freq, amp = amplitude_spectrum(trajectory.x5, n)
        top = 4.0
        fractions = sorted({1.0 / d for d in range(2, 6)} | ({1.0 / period} if period > 1 else set()))
        for k in (1, 2, 3):
            ax_f.axvline(k, color="#e31a1c", lw=0.6, ls=":", zorder=0, label=r"$k\Omega$" if k == 1 else None)
        for fr in fractions:
            ax_f.axvline(fr, color="#4292c6", lw=0.6, ls="--", zorder=0,
                         label=r"$\Omega/n$, n = 2..5" + (f", {period}" if period > 5 else "") if fr == fractions[0] else None)
        ax_f.semilogy(freq[1:], amp[1:], color="k", lw=0.6)
        ax_f.set_xlim(0, top)
        visible = amp[1:][freq[1:] <= top]
        if visible.size and visible.max() > 0:
            ax_f.set_ylim(max(visible.max() * 1e-7, 1e-14), visible.max() * 3)
        ax_f.set_xlabel(r"frequency / mesh frequency $\Omega$")
        ax_f.set_ylabel("amplitude of $X_5$")
        ax_f.legend(loc="upper right")
        ax_f.set_title("(d) amplitude spectrum", loc="left")

        label = f"period-{period}" if motion_class == "periodic" else (motion_class or "unclassified")
        lle = "" if not math.isfinite(largest_lyapunov) else f", largest exponent {largest_lyapunov:.4f}"
        if math.isfinite(largest_lyapunov_err) and lle:
            lle += f" $\\pm$ {largest_lyapunov_err:.1g}"
        what = KIND_TITLES.get(point.key, "listed frequency")
        periodic = motion_class == "periodic"
        period_text = f"period {period}" if periodic else "no period"
        fig.suptitle(f"{name}, {what}\n$\\Omega$ = {point.omega:.5g}: {label} ({period_text}){lle}")
        fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig
