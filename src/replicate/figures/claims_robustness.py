"""Figure: the paper's claims against the parameter sets of the robustness study, coloured by
verdict.

One row per claim (``data/published/claims.yaml`` order), one column per variant (the reference
first: the case's own values at the robustness resolution, then one changed unstated parameter or
System B polynomial order per column), coloured by :data:`VERDICT_COLOURS`. A row of one colour
is a verdict that does not depend on what the paper left unstated; a row with both HOLDS and
DOES NOT HOLD is a verdict that does.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from replicate.figures._sweep_style import STYLE  # noqa: E402
from replicate.results.claims import FAILS, HOLDS, NOT_EVALUABLE, UNDECIDED, VERDICTS  # noqa: E402
from replicate.results.robustness import robustness_classes  # noqa: E402

#: blue / orange (Okabe-Ito), Tol's indigo for UNDECIDED, light grey: apart for colour-blind
#: readers and in grey-scale (L* 46, 71, 22, 88), unlike green / red
#: (tests/unit/test_sweep_figures.py)
VERDICT_COLOURS = {HOLDS: "#0072B2", FAILS: "#E69F00", UNDECIDED: "#332288", NOT_EVALUABLE: "#DDDDDD"}


def draw_verdict_grid(ax, grid, colours, columns, rows, rotation=60, ha="right", lw=1.0) -> None:
    """Cells ``grid[i, j]`` (an index into ``colours``) of rows x columns, labelled, white lines
    between the cells (also the claims-along-a-parameter figure, figures/claims_map.py)."""
    ax.imshow(grid, cmap=ListedColormap(list(colours)), vmin=-0.5, vmax=len(colours) - 0.5,
              aspect="auto", interpolation="nearest")
    ax.set_xticks(range(len(columns)), columns, rotation=rotation, ha=ha)
    ax.set_yticks(range(len(rows)), rows)
    ax.set_xticks(np.arange(-0.5, len(columns)), minor=True)
    ax.set_yticks(np.arange(-0.5, len(rows)), minor=True)
    ax.grid(which="minor", color="white", lw=lw)
    ax.tick_params(which="minor", length=0)
    ax.tick_params(axis="both", which="major", length=0)


def plot_claims_robustness(table: pd.DataFrame, title: str = ""):
    """The figure for the robustness table (columns variant, claim, verdict)."""
    claims = list(dict.fromkeys(table["claim"]))
    variants = list(dict.fromkeys(table["variant"]))
    index = {v: i for i, v in enumerate(VERDICTS)}
    grid = np.full((len(claims), len(variants)), index[NOT_EVALUABLE])
    for r in table.itertuples(index=False):
        grid[claims.index(r.claim), variants.index(r.variant)] = index[r.verdict]
    status = robustness_classes(table).set_index("claim")["status"]
    with plt.rc_context(STYLE):
        width = 2.6 + 0.42 * len(variants)
        height = 0.9 + 0.19 * len(claims)
        fig, ax = plt.subplots(figsize=(width, height))
        draw_verdict_grid(ax, grid, [VERDICT_COLOURS[v] for v in VERDICTS], variants, claims,
                          rotation=60, ha="right")
        for i, claim in enumerate(claims):
            ax.text(len(variants) - 0.35, i, status.get(claim, ""), va="center", ha="left", fontsize=6,
                    clip_on=False)
        ax.legend(
            handles=[Patch(color=VERDICT_COLOURS[v], label=v) for v in VERDICTS],
            loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, borderaxespad=0.3,
        )
        if title:
            fig.suptitle(title, x=0.02, ha="left")
        fig.tight_layout()
    return fig


def make(table_csv, png, pdf, case_name: str = "") -> None:
    """Read the robustness table, draw, save."""
    from replicate.io import read_csv, save_figure

    table = read_csv(table_csv)
    fig = plot_claims_robustness(table, f"Claims vs parameter sets, case {case_name}" if case_name else "")
    save_figure(fig, png, pdf)
    plt.close(fig)
