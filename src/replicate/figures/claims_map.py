"""Figure: the paper's claims against the values of a map's parameter, coloured by verdict
(claims x values, the case's own value marked by a frame). The verdict colours are those of the
robustness figure (apart for colour-blind readers and in grey-scale)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from replicate.figures._sweep_style import STYLE  # noqa: E402
from replicate.figures.claims_robustness import VERDICT_COLOURS, draw_verdict_grid  # noqa: E402
from replicate.figures.maps import PARAMETER_LABELS  # noqa: E402
from replicate.results.claims import NOT_EVALUABLE, VERDICTS  # noqa: E402


def verdict_grid(table: pd.DataFrame):
    """(claims, values, codes): ``codes[i, j]`` the index in
    :data:`replicate.results.claims.VERDICTS` of claim i's verdict
    at value j."""
    claims = list(dict.fromkeys(table["claim"]))
    values = sorted(set(table["value"]))
    codes = np.full((len(claims), len(values)), VERDICTS.index(NOT_EVALUABLE))
    for r in table.itertuples(index=False):
        codes[claims.index(r.claim), values.index(r.value)] = VERDICTS.index(r.verdict)
    return claims, values, codes


def plot_claims_map(table: pd.DataFrame, case_value: float):
    """The figure of a verdict table (:func:`replicate.results.maps.verdicts.verdict_table`)."""
    parameter = str(table["parameter"].iloc[0])
    claims, values, codes = verdict_grid(table)
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(2.6 + 0.22 * len(values), 0.9 + 0.19 * len(claims)))
        draw_verdict_grid(ax, codes, [VERDICT_COLOURS[v] for v in VERDICTS],
                          [f"{v:.3g}" for v in values],
                          claims, rotation=90, ha="center", lw=0.8)
        ax.set_xlabel(PARAMETER_LABELS.get(parameter, parameter))
        nearest = int(np.argmin(np.abs(np.asarray(values) - case_value)))
        # above the white cell borders, and not clipped at the axes' edges
        ax.add_patch(Rectangle((nearest - 0.5, -0.5), 1.0, len(claims), fill=False, lw=1.8,
                               edgecolor="black", label="case", zorder=5, clip_on=False))
        shown = [v for v in VERDICTS if v in set(table["verdict"])]
        ax.legend(handles=[Patch(color=VERDICT_COLOURS[v], label=v) for v in shown]
                  + [Patch(fill=False, edgecolor="black", label=f"the case ({case_value:g})")],
                  loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, borderaxespad=0.3)
        fig.tight_layout()
    return fig
