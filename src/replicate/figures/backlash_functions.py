"""Figure: the backlash functions.

(a) f_PL and the four least-squares fits of Table 1 over 1.5 times the fit domain (shaded);
(b) each fit's deviation p(x) - f_PL(x); (c) the case's System B function against f_PL, with its
behaviour outside the fit domain and the tangent at the origin (slope alpha_1, negative for the
adopted polynomial: a negative stiffness that makes the centre of the backlash repelling, where
f_PL transmits no force at all).
One journal column wide (3.5 in), fonts >= 7 pt.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from replicate.figures._sweep_style import COLUMN_WIDTH  # noqa: E402
from replicate.figures._sweep_style import STYLE as JOURNAL_STYLE  # noqa: E402
from replicate.io import save_figure  # noqa: E402
from replicate.physics.backlash import (  # noqa: E402
    f_pl,
    odd_polynomial_derivative_values,
    odd_polynomial_values,
    read_fitted_coefficients,
    system_coefficients,
)
from replicate.physics.fit import recovered_setup  # noqa: E402

# the shared journal-column style, with a slightly larger legend and thicker lines for the four fits
STYLE = {**JOURNAL_STYLE, "legend.fontsize": 7, "lines.linewidth": 1.0}
ORDER_COLOURS = {3: "#1b9e77", 5: "#d95f02", 7: "#7570b3", 9: "#e7298a"}
# orders 7 and 9 nearly coincide; a dashed 9 lets the 7 show through
ORDER_STYLES = {9: (0, (3.0, 1.6))}
RANGE_FACTOR = 1.5  # plotted range in units of the fit half-width


def _shade(ax, half_width):
    ax.axvspan(-half_width, half_width, color="0.92", zorder=0, lw=0)


def plot_backlash_functions(
    fits: dict[int, np.ndarray],
    half_width: float,
    system_b: np.ndarray,
    b_case: float,
    system_b_label: str,
    b_fit: float = 1.0,
):
    """The three-panel figure. ``fits``: {order: coefficients} for b = ``b_fit`` on
    [-``half_width``, ``half_width``]; ``system_b``: the case's System B coefficients for its half
    backlash ``b_case``."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(3, 1, figsize=(COLUMN_WIDTH, 6.6), layout="constrained")
        ax_fit, ax_dev, ax_b = axes
        x_max = RANGE_FACTOR * half_width * b_fit
        x = np.linspace(-x_max, x_max, 3001)
        pl = f_pl(x, b_fit)

        # (a) f_PL and the fits
        _shade(ax_fit, half_width * b_fit)
        ax_fit.plot(x, pl, color="k", lw=1.6, label=r"$f_{PL}$")
        for order, coeffs in sorted(fits.items()):
            ax_fit.plot(x, odd_polynomial_values(x, coeffs), color=ORDER_COLOURS.get(order),
                        ls=ORDER_STYLES.get(order, "-"), label=f"order {order}")
        y_lim = 1.6 * float(np.max(np.abs(pl)))
        ax_fit.set_ylim(-y_lim, y_lim)
        ax_fit.set_xlim(-x_max, x_max)
        ax_fit.set_ylabel(r"$f(x)$")
        ax_fit.legend(loc="upper left", ncol=2, handlelength=1.6, columnspacing=1.0)
        ax_fit.text(0.98, 0.04, f"fit domain |x| ≤ {half_width:g}", transform=ax_fit.transAxes,
                    ha="right", va="bottom", fontsize=7, color="0.35")

        # (b) deviation from f_PL
        _shade(ax_dev, half_width * b_fit)
        x_in = np.linspace(-half_width * b_fit, half_width * b_fit, 2001)
        x_in = np.union1d(x_in, [-b_fit, b_fit])
        for order, coeffs in sorted(fits.items()):
            ax_dev.plot(x_in, odd_polynomial_values(x_in, coeffs) - f_pl(x_in, b_fit),
                        color=ORDER_COLOURS.get(order), ls=ORDER_STYLES.get(order, "-"),
                        label=f"order {order}")
        ax_dev.axhline(0, color="k", lw=0.5)
        for kink in (-b_fit, b_fit):
            ax_dev.axvline(kink, color="0.5", lw=0.5, ls=":")
        ax_dev.set_xlim(-1.05 * half_width * b_fit, 1.05 * half_width * b_fit)
        ax_dev.set_ylabel(r"$p(x) - f_{PL}(x)$")
        dev_lim = 1.45 * max(
            float(np.max(np.abs(odd_polynomial_values(x_in, c) - f_pl(x_in, b_fit))))
            for c in fits.values()
        )
        ax_dev.set_ylim(-dev_lim, dev_lim)
        ax_dev.legend(loc="upper center", ncol=4, handlelength=1.5, columnspacing=0.8,
                      handletextpad=0.4)

        # (c) System B function against f_PL, outside the fit domain and near the origin
        xb_max = RANGE_FACTOR * half_width * b_case
        xb = np.linspace(-xb_max, xb_max, 3001)
        _shade(ax_b, half_width * b_case)
        pl_b = f_pl(xb, b_case)
        ax_b.plot(xb, pl_b, color="k", lw=1.6, label=r"$f_{PL}$ (System A)")
        ax_b.plot(xb, odd_polynomial_values(xb, system_b), color=ORDER_COLOURS[7], lw=1.3,
                  label=system_b_label)
        slope = float(odd_polynomial_derivative_values(0.0, system_b))
        x_tan = np.array([-0.9, 0.9]) * b_case
        ax_b.plot(x_tan, slope * x_tan, color="#b2182b", lw=0.9, ls="--",
                  label=f"tangent at 0, slope {slope:.4f}")
        yb = 1.3 * float(np.max(np.abs(pl_b)))
        ax_b.set_ylim(-yb, yb)
        ax_b.set_xlim(-xb_max, xb_max)
        ax_b.set_xlabel(r"relative mesh displacement $x$ (units of $b_c$)")
        ax_b.set_ylabel(r"$f(x)$")
        ax_b.legend(loc="upper left", handlelength=1.8)
        if slope < 0:
            note = "negative slope at 0: the\ncentre of the backlash\nrepels ($f_{PL}$: no force)"
            ax_b.text(0.03, 0.71, note,
                      transform=ax_b.transAxes, fontsize=7, va="top", color="#b2182b")

        # inset: zoom on the dead zone, where the sign of the slope is visible
        inset = ax_b.inset_axes([0.62, 0.07, 0.36, 0.40])
        xz = np.linspace(-1.4 * b_case, 1.4 * b_case, 801)
        inset.plot(xz, f_pl(xz, b_case), color="k", lw=1.2)
        inset.plot(xz, odd_polynomial_values(xz, system_b), color=ORDER_COLOURS[7], lw=1.0)
        inset.plot(x_tan, slope * x_tan, color="#b2182b", lw=0.8, ls="--")
        inset.axhline(0, color="0.6", lw=0.4)
        inset.set_xlim(xz[0], xz[-1])
        zoom = 1.2 * float(np.max(np.abs(odd_polynomial_values(xz, system_b))))
        inset.set_ylim(-zoom, zoom)
        inset.tick_params(labelsize=7, length=2, pad=1)
        inset.set_title(r"zoom $|x| \leq 1.4\,b$", fontsize=7, pad=1.5)

        for ax, letter in zip(axes, "abc"):
            ax.text(-0.16, 1.0, f"({letter})", transform=ax.transAxes, fontsize=8,
                    fontweight="bold", va="top")
            ax.axhline(0, color="0.75", lw=0.4, zorder=0.5)
    return fig


def make_backlash_figure(case, fit_setup_path, table1_path, png_path, pdf_path) -> None:
    """Build the figure for ``case`` from the workflow's fit outputs and save PNG and PDF."""
    setup = recovered_setup(fit_setup_path)
    fits = read_fitted_coefficients(table1_path)
    system_b = system_coefficients(case, "B", fit_results=fits)
    source = case.system("B")["backlash"]
    label = (
        "System B, adopted (paper)"
        if source["coefficients"] == "published"
        else f"System B, fitted order {source['order']}"
    )
    fig = plot_backlash_functions(
        fits, setup.half_width, system_b, case.parameters["b"], label,
        b_fit=case.published["b"].value,
    )
    save_figure(fig, png_path, pdf_path)
    plt.close(fig)
