"""What the figures draw, read back from their artists and compared with values computed here
independently of the plotting code: the backlash functions (Table 1's fits, the published
polynomial, f_PL), the continued branches (stability as line style, the multipliers, the
bifurcation markers) and the decomposition (each bar the table's number)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from replicate.physics.backlash import coefficient_array, read_adopted_polynomial, read_table1  # noqa: E402


def _dead_zone(x, b):
    """f_PL written out: 0 inside |x| <= b, x -/+ b outside."""
    return np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))


def _odd_polynomial(x, coefficients):
    """sum_k c_k x^(2k+1), term by term."""
    return sum(c * x ** (2 * k + 1) for k, c in enumerate(coefficients))


def _lines(ax):
    return {line.get_label(): line for line in ax.get_lines()}


@pytest.fixture
def close_figures():
    yield
    plt.close("all")


# --------------------------------------------------------------------------------------------
# the backlash functions (Table 1)


def test_backlash_figure_draws_table1_and_the_published_polynomial(repo_root, close_figures):
    from replicate.figures.backlash_functions import plot_backlash_functions

    adopted = coefficient_array(read_adopted_polynomial(repo_root))
    fits = {order: coefficient_array(t) for order, t in read_table1(repo_root).items()}
    half_width = 3.0
    fig = plot_backlash_functions(fits, half_width, adopted, 1.0, "System B")
    ax_fit, ax_dev, ax_b = fig.axes[:3]

    lines = _lines(ax_fit)
    x = lines["$f_{PL}$"].get_xdata()
    np.testing.assert_allclose(lines["$f_{PL}$"].get_ydata(), _dead_zone(x, 1.0), atol=1e-15)
    for order, coefficients in fits.items():
        line = lines[f"order {order}"]
        np.testing.assert_allclose(line.get_ydata(), _odd_polynomial(line.get_xdata(), coefficients),
                                   rtol=1e-12, atol=1e-12)
    # (b): each fit's deviation from f_PL, over the fit domain only
    for order, coefficients in fits.items():
        line = _lines(ax_dev)[f"order {order}"]
        xd = line.get_xdata()
        assert xd.min() == -half_width and xd.max() == half_width
        np.testing.assert_allclose(line.get_ydata(),
                                   _odd_polynomial(xd, coefficients) - _dead_zone(xd, 1.0),
                                   rtol=1e-12, atol=1e-12)
    # (c): System B's function and its tangent at 0, whose slope is the linear coefficient
    lines = _lines(ax_b)
    xb = lines["System B"].get_xdata()
    np.testing.assert_allclose(lines["System B"].get_ydata(), _odd_polynomial(xb, adopted),
                               rtol=1e-12, atol=1e-12)
    (tangent,) = [line for label, line in lines.items() if label.startswith("tangent at 0")]
    slope = np.diff(tangent.get_ydata())[0] / np.diff(tangent.get_xdata())[0]
    assert slope == pytest.approx(adopted[0], rel=1e-12)
    # the fit domain is shaded on every panel
    for ax in (ax_fit, ax_dev, ax_b):
        (span,) = [p for p in ax.patches if p.get_facecolor()[:3] == pytest.approx((0.92,) * 3)]
        assert (span.get_x(), span.get_x() + span.get_width()) == (-half_width, half_width)


# --------------------------------------------------------------------------------------------
# the continued branches


def _continuation_inputs():
    omegas = np.linspace(1.0, 1.4, 5)
    sweep = pd.DataFrame({"status": [0, 0, 3, 0, 0], "omega": omegas,
                          "maxima_x5": [[1.0], [1.1, 1.2], [], [1.3], [1.4]]})
    # branch 0 (period 1): stable, stable, unstable, unstable, stable; branch 1 (period 2) unstable
    branches = pd.DataFrame({
        "branch": [0] * 5 + [1] * 3,
        "point": [0, 1, 2, 3, 4, 0, 1, 2],
        "period": [1] * 5 + [2] * 3,
        "omega": [*omegas, 1.1, 1.2, 1.3],
        "stable": [True, True, False, False, True, False, False, False],
        "x5_max": [2.0, 2.1, 2.2, 2.3, 2.4, 3.0, 3.1, 3.2],
        "mesh_multiplier_max": [0.5, 0.9, 1.5, 1.2, 0.8, 2.0, 2.5, 3.0],
    })
    points = pd.DataFrame({"kind": ["fold", "period_doubling"], "branch": [0, 0],
                           "omega": [1.2, 1.3]})
    return sweep, branches, points


def test_continuation_figure_draws_stability_as_line_style(close_figures):
    from replicate.figures.continuation import plot_continuation

    sweep, branches, points = _continuation_inputs()
    fig = plot_continuation(sweep, branches, points, "A")
    ax, ax_mu = fig.axes[:2]
    drawn = [(line.get_xdata().tolist(), line.get_ydata().tolist(), line.get_linestyle())
             for line in ax.get_lines()]
    # a run of equal stability reaches on to the next run's first point, so the curve is
    # unbroken: the step into a change of stability is drawn in the style it leaves
    omegas = branches["omega"].tolist()
    assert drawn == [
        (omegas[0:3], [2.0, 2.1, 2.2], "-"),
        (omegas[2:5], [2.2, 2.3, 2.4], "--"),
        (omegas[4:5], [2.4], "-"),
        ([1.1, 1.2, 1.3], [3.0, 3.1, 3.2], "--"),
    ]
    multipliers = [(np.asarray(line.get_ydata()).tolist(), line.get_linestyle())
                   for line in ax_mu.get_lines()]
    assert multipliers == [([0.5, 0.9, 1.5], "-"), ([1.5, 1.2, 0.8], "--"), ([0.8], "-"),
                           ([2.0, 2.5, 3.0], "--"), ([1.0, 1.0], "-")]
    # the last line is the unit circle: a branch is stable below it
    assert ax_mu.get_lines()[-1].get_transform() is not ax_mu.transData
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["sweeps", "period 1, stable", "period 1, unstable", "period 2, unstable",
                      "fold", "period doubling"]
    # each stable sheet named at its highest X5 (branch 0's two, numbered without D extremes;
    # the unstable branch 1 has none)
    names = [(t.get_text(), t.xy) for t in ax.texts]
    assert names == [("P1 b0 s1", (omegas[1], 2.1)), ("P1 b0 s2", (omegas[4], 2.4))]


def test_continuation_figure_names_no_two_sheets_on_top_of_each_other(close_figures):
    """A second branch on the first one's points (its sheets' names would fall on theirs): each
    position is named once, and a note counts the names left out."""
    from replicate.figures.continuation import plot_continuation

    sweep, branches, points = _continuation_inputs()
    twin = branches[branches["branch"] == 0].assign(branch=2)
    fig = plot_continuation(sweep, pd.concat([branches, twin], ignore_index=True), points, "A")
    ax = fig.axes[0]
    named = [t for t in ax.texts if t.get_text().startswith("P")]
    assert sorted(t.get_text() for t in named) == ["P1 b0 s1", "P1 b0 s2"]
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in named]
    assert not boxes[0].overlaps(boxes[1])
    notes = [t.get_text() for t in ax.texts if not t.get_text().startswith("P")]
    assert len(notes) == 1 and notes[0].startswith("2 of 4 stable sheets named here")


def test_continuation_figure_marks_bifurcations_on_their_branch(close_figures):
    from replicate.figures.continuation import plot_continuation

    sweep, branches, points = _continuation_inputs()
    fig = plot_continuation(sweep, branches, points, "A")
    ax = fig.axes[0]
    scatters = {c.get_label(): c.get_offsets() for c in ax.collections}
    np.testing.assert_allclose(scatters["fold"], [[1.2, 2.2]], rtol=1e-15)
    np.testing.assert_allclose(scatters["period doubling"], [[1.3, 2.3]], rtol=1e-15)
    # the sweeps' maxima of X5, every one of each good point, none of the failed one
    np.testing.assert_allclose(scatters["sweeps"],
                               [[1.0, 1.0], [1.1, 1.1], [1.1, 1.2], [1.3, 1.3], [1.4, 1.4]],
                               rtol=1e-15)


# --------------------------------------------------------------------------------------------
# the decomposition


def test_decomposition_figure_draws_each_number_of_the_table(close_figures):
    from replicate.figures.decomposition import plot_decomposition
    from replicate.physics.backlash_family import PiecewiseLinear, SmoothedDeadZone
    from replicate.results.decomposition import DecompositionSpec

    spec = DecompositionSpec.from_mapping({
        "reference": "A", "target": "B",
        "factors": [{"name": "smooth", "label": "smoothness", "from": "A", "to": "C"},
                    {"name": "soft", "label": "softness", "from": "C", "to": "B"}],
        "metrics": [{"metric": "fraction_period1", "branch": "independent"},
                    {"metric": "omega_span", "branch": "independent"}],
    })
    frame = pd.DataFrame([
        {"metric": "fraction_period1", "branch": "independent", "unit": "fraction",
         "total": 0.3, "smooth": 0.1, "soft": 0.25, "residual": -0.05},
        {"metric": "omega_span", "branch": "independent", "unit": "Omega",
         "total": float("nan"), "smooth": 0.0, "soft": 1.5, "residual": float("nan")},
    ])
    functions = {"A": PiecewiseLinear(b=1.0, k=1.0), "B": PiecewiseLinear(b=1.0, k=0.5),
                 "C": SmoothedDeadZone(epsilon=0.2, b=1.0)}
    labels = {"A": "dead zone", "B": "softer", "C": "smoothed"}
    fig = plot_decomposition(frame, spec, functions, labels, 1.0)
    ax_f, ax_s, *bars = fig.axes
    for system, fn in functions.items():
        line = _lines(ax_f)[f"{system}: {labels[system]}"]
        np.testing.assert_allclose(line.get_ydata(), fn.evaluate(line.get_xdata()), atol=1e-15)
    x = np.linspace(-4.0, 4.0, 1601)
    np.testing.assert_allclose(ax_s.get_lines()[1].get_ydata(), np.where(np.abs(x) > 1.0, 0.5, 0.0))
    assert len(bars) == 2
    for ax, row, letter in zip(bars, frame.to_dict("records"), "cd"):
        heights = [p.get_height() for p in ax.patches]
        expected = [row[c] for c in ("total", "smooth", "soft", "residual")]
        assert heights == [v if math.isfinite(v) else 0.0 for v in expected]
        ticks = [t.get_text() for t in ax.get_xticklabels()]
        assert ticks == ["B-A", "C-A", "B-C", "rest"]
        notes = sorted(t.get_text() for t in ax.texts)
        missing = sum(not math.isfinite(v) for v in expected)
        zeros = sum(v == 0 for v in expected)
        assert notes == sorted(["n/a"] * missing + ["0"] * zeros)
        assert ax.get_title(loc="left") == f"({letter}) {row['metric']}\n[{row['branch']}]"
