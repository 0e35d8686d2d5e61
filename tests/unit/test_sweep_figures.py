"""The sweep figures, checked by content on a constructed sweep table (failed points included):
the plotted points and lines are the table's values (matplotlib artists' data), the class strips
are the table's classes, titles, panel labels, axis labels and legends are present, and the saved
files are PNG/PDF of the journal-column size."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from replicate.analysis import sweep
from replicate.analysis.classify import classify_motion
from replicate.figures import bifurcation, comparison, lle
from replicate.figures._sweep_style import CATEGORY_INDEX, COLUMN_WIDTH, SYSTEM_NAMES, category, select
from replicate.io import write_parquet

PNG_DPI = 150  # see test_figure_files_are_png_and_pdf_of_the_column_width


def logistic_table(system, points=60, failed=(5, 31)):
    """Sweep-table rows whose 'maxima' are logistic-map iterates (a period-doubling cascade).

    The three sweeps differ (maxima and exponents shifted by direction, B's by system), so a
    figure that draws one sweep's data under another's label is caught."""
    omega = np.linspace(0.1, 3.0, points)
    rows = []
    for mode, direction in (("independent", "none"), ("continuation", "up"), ("continuation", "down")):
        for i, w in enumerate(omega):
            base = dict(case="synthetic", system=system, mode=mode, direction=direction,
                        point_index=i, omega=float(w))
            if i in failed:
                rows.append({**base, **sweep.failed_record(2, "step size below floor", [0] * 6)})
                continue
            r = 2.9 + 1.1 * (w - 0.1) / 2.9
            x = 0.3
            for _ in range(300):
                x = r * x * (1 - x)
            seq = []
            for _ in range(64):
                x = r * x * (1 - x)
                seq.append(x)
            seq = np.array(seq)
            lam = float(np.mean(np.log(np.abs(r * (1 - 2 * seq)) + 1e-300))) * 0.05
            cls, period = classify_motion(seq, 1.0, lam, 1e-3)
            shift = {"none": 0.0, "up": 0.5, "down": -0.5}[direction] + (0.25 if system == "B" else 0.0)
            lam += 0.002 * shift
            rows.append({**base, "status": 0, "status_message": "", "poincare_x5": seq,
                         "poincare_d": seq - 0.5, "maxima_x5": 1 + 3 * seq + shift,
                         "final_state": [0.0] * 6, "lyapunov_spectrum": [lam] + [-0.02] * 5,
                         "largest_lyapunov": lam, "largest_lyapunov_err": 1e-3, "max_abs_d": 2.0, "min_d": 0.5,
                         "contact_loss_fraction": 0.1, "left_fit_domain": False,
                         "motion_class": cls, "period": period})
    return sweep.gather([sweep.records_frame(rows)])


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweepfig")
    paths = {}
    for system in "AB":
        paths[system] = root / f"sweep_{system}.parquet"
        write_parquet(paths[system], logistic_table(system, failed=(5, 31) if system == "A" else ()))
    return root, paths


def test_table_has_failed_points_and_several_classes(tables):
    frame = sweep.read_sweep(tables[1]["A"])
    assert (frame["status"] != 0).sum() == 6
    assert {"periodic", "chaotic", "failed"} <= set(frame["motion_class"])


def panel(fig, title):
    """The axes whose left title is ``title``."""
    (ax,) = [ax for ax in fig.axes if ax.get_title(loc="left") == title]
    return ax


def scatter_of(ax, label=None):
    """Offsets of the one scatter (PathCollection) of ``ax`` with that label."""
    found = [c for c in ax.collections if type(c).__name__ == "PathCollection"
             and (label is None or c.get_label() == label)]
    assert len(found) == 1, [c.get_label() for c in ax.collections]
    return np.asarray(found[0].get_offsets())


def expected_maxima(rows):
    ok = rows[rows["status"] == 0]
    x = np.repeat(ok["omega"].to_numpy(), [len(m) for m in ok["maxima_x5"]])
    return np.column_stack([x, np.concatenate([np.asarray(m, float) for m in ok["maxima_x5"]])])


def strip_codes(ax):
    (mesh,) = [c for c in ax.collections if type(c).__name__ == "QuadMesh"]
    return np.asarray(mesh.get_array()).ravel()


def expected_codes(rows):
    return np.array([CATEGORY_INDEX[category(c, p)] for c, p in zip(rows["motion_class"], rows["period"])])


def line(ax, label):
    (found,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.asarray(found.get_xdata(), float), np.asarray(found.get_ydata(), float)


def legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_bifurcation_figure_plots_the_tables_maxima_and_classes(tables):
    frame = sweep.read_sweep(tables[1]["A"])
    fig = bifurcation.plot_bifurcation(frame, "A", note=", test")
    assert fig._suptitle.get_text() == SYSTEM_NAMES["A"] + ", test"
    assert fig.get_size_inches()[0] == COLUMN_WIDTH
    indep = select(frame, "independent", "none")
    ax_a = panel(fig, "(a) independent")
    np.testing.assert_array_equal(scatter_of(ax_a), expected_maxima(indep))
    ax_b = panel(fig, "(b) continuation")
    for direction, label in (("up", "sweep up"), ("down", "sweep down")):
        np.testing.assert_array_equal(scatter_of(ax_b, label), expected_maxima(select(frame, "continuation", direction)))
    assert {"sweep up", "sweep down", "failed point"} <= set(legend_texts(ax_b))
    assert ax_a.get_ylabel() == ax_b.get_ylabel() == "local maxima of $X_5$"
    assert fig.axes[-1].get_xlabel() == r"excitation frequency $\Omega$"
    # the strips: one cell per point, coloured by the point's class, in Omega order
    strips = [ax for ax in fig.axes if ax.get_ylabel() in ("class", "up", "down")]
    assert [ax.get_ylabel() for ax in strips] == ["class", "up", "down"]
    for ax, direction in zip(strips, ("none", "up", "down")):
        rows = select(frame, "independent" if direction == "none" else "continuation", direction)
        np.testing.assert_array_equal(strip_codes(ax), expected_codes(rows))
    # the class legend names exactly the categories present
    present = {category(c, p) for c, p in zip(frame["motion_class"], frame["period"])}
    assert set(t.get_text() for t in fig.legends[0].get_texts()) == present
    plt.close(fig)


def test_figure_files_are_png_and_pdf_of_the_column_width(tables):
    root, paths = tables
    png, pdf = root / "bif.png", root / "bif.pdf"
    bifurcation.make(paths["A"], png, pdf, "A")
    image = plt.imread(png)
    # one journal column at the figure's dpi, and not a blank canvas. (STYLE's savefig.dpi 300
    # is not in effect: io.save_figure runs after the rc_context of the plot has closed, so the
    # PNG is saved at figure.dpi, 150.)
    assert image.shape[1] == round(COLUMN_WIDTH * PNG_DPI)
    assert (image[..., :3] < 0.5).mean() > 0.005
    assert pdf.read_bytes().startswith(b"%PDF")


def test_bifurcation_marks_failed_points_and_plots_no_nan(tables):
    frame = sweep.read_sweep(tables[1]["A"])
    fig = bifurcation.plot_bifurcation(frame, "A")
    crosses = [line for ax in fig.axes for line in ax.get_lines() if line.get_marker() == "x"]
    assert sum(len(line.get_xdata()) for line in crosses) == 6  # 2 failed points x 3 sweeps
    for ax in fig.axes:
        for coll in ax.collections:
            offsets = np.asarray(coll.get_offsets())
            if offsets.size:
                assert np.isfinite(offsets).all()


def test_lle_figure_plots_the_tables_exponents(tables):
    frame = sweep.read_sweep(tables[1]["A"])
    fig = lle.plot_lle(frame, "A", axial_level=-0.02)
    ax = fig.axes[0]
    assert fig._suptitle.get_text() == SYSTEM_NAMES["A"]
    assert ax.get_ylabel() == r"largest exponent $\lambda_1$"
    for direction, label in (("none", "independent"), ("up", "sweep up"), ("down", "sweep down")):
        rows = select(frame, "independent" if direction == "none" else "continuation", direction)
        x, y = line(ax, label)
        ok = rows["status"].to_numpy() == 0
        np.testing.assert_array_equal(x, rows["omega"])
        np.testing.assert_array_equal(y[ok], rows["largest_lyapunov"][ok])
        assert np.isnan(y[~ok]).all()  # failed points are gaps, not data
    # the +/- 2 sigma band of the independent sweep spans lle -/+ 2 err at every successful point
    indep = select(frame, "independent", "none")
    ok = indep[indep["status"] == 0]
    (band,) = [c for c in ax.collections if c.get_label().startswith(r"$\pm2\sigma$")]
    vertices = np.concatenate([p.vertices for p in band.get_paths()])
    for w, l, e in zip(ok["omega"], ok["largest_lyapunov"], ok["largest_lyapunov_err"]):
        at = vertices[np.isclose(vertices[:, 0], w, rtol=0, atol=1e-12), 1]
        assert np.isclose(at, l - 2 * e).any() and np.isclose(at, l + 2 * e).any(), w
    _, axial = line(ax, "axial $-\\xi$ = -0.02")
    np.testing.assert_array_equal(axial, [-0.02, -0.02])
    np.testing.assert_array_equal(strip_codes(fig.axes[1]), expected_codes(indep))
    assert "axial $-\\xi$ = -0.02" in legend_texts(ax)
    plt.close(fig)


def test_comparison_figure_plots_both_systems(tables):
    frames = {s: sweep.read_sweep(tables[1][s]) for s in "AB"}
    fig = comparison.plot_comparison(frames, axial_level=-0.02)
    assert fig._suptitle.get_text() == "Systems A and B, independent sweep"
    ax_c = panel(fig, "(c) largest Lyapunov exponent")
    limits = []
    for letter, system in zip("ab", "AB"):
        rows = select(frames[system], "independent", "none")
        ax = panel(fig, f"({letter}) {SYSTEM_NAMES[system]}")
        np.testing.assert_array_equal(scatter_of(ax), expected_maxima(rows))
        limits.append(ax.get_ylim())
        x, y = line(ax_c, f"System {system}")
        ok = rows["status"].to_numpy() == 0
        np.testing.assert_array_equal(x, rows["omega"])
        np.testing.assert_array_equal(y[ok], rows["largest_lyapunov"][ok])
    assert limits[0] == limits[1]  # shared X5 axis, so the two diagrams compare by eye
    assert {"System A", "System B"} <= set(legend_texts(ax_c))
    plt.close(fig)


def test_lle_and_comparison_files(tables):
    root, paths = tables
    lle.make(paths["A"], root / "lle.png", root / "lle.pdf", "A", axial_level=-0.02)
    comparison.make(paths["A"], paths["B"], root / "cmp.png", root / "cmp.pdf", axial_level=-0.02)
    for name in ("lle", "cmp"):
        assert plt.imread(root / f"{name}.png").shape[1] == round(COLUMN_WIDTH * PNG_DPI)
        assert (root / f"{name}.pdf").read_bytes().startswith(b"%PDF")


def test_figures_are_byte_reproducible(tables):
    root, paths = tables
    bifurcation.make(paths["B"], root / "b1.png", root / "b1.pdf", "B")
    bifurcation.make(paths["B"], root / "b2.png", root / "b2.pdf", "B")
    assert (root / "b1.png").read_bytes() == (root / "b2.png").read_bytes()
    assert (root / "b1.pdf").read_bytes() == (root / "b2.pdf").read_bytes()


def test_failed_points_are_missing_in_the_lle_figure_and_the_summary(tables):
    """A failed point's exponent is null: no line, band or maximum is drawn or computed from it."""
    from replicate.results.summary import lookup, summarize

    frame = sweep.read_sweep(tables[1]["A"])
    failed = frame["status"] != 0
    assert frame.loc[failed, "largest_lyapunov"].isna().all()
    fig = lle.plot_lle(frame, "A", axial_level=-0.02)
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    indep = frame[(frame["mode"] == "independent")].sort_values("omega")
    y = np.asarray(lines["independent"].get_ydata(), dtype=float)
    np.testing.assert_array_equal(np.isnan(y), indep["status"].to_numpy() != 0)
    ok = indep[indep["status"] == 0]
    np.testing.assert_allclose(y[~np.isnan(y)], ok["largest_lyapunov"])

    table = summarize(frame).table
    assert lookup(table, "A", "independent", "largest_lyapunov_max") == ok["largest_lyapunov"].max()
    assert lookup(table, "A", "independent", "mean_contact_loss_fraction") == ok["contact_loss_fraction"].mean()
    assert lookup(table, "A", "independent", "fraction_failed") > 0


# --------------------------------------------------------------------------------------------
# colours: safe for colour-blind readers and readable in grey-scale

#: Machado, Oliveira & Fernandes (2009), severity 1, on linear RGB
_CVD = {
    "protanopia": [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]],
    "deuteranopia": [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]],
    "tritanopia": [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602], [0.004733, 0.691367, 0.303900]],
}


def _lab(colour, vision=None):
    """CIELAB (D65) of a matplotlib colour, as seen with ``vision`` (a key of _CVD) or normally."""
    from matplotlib.colors import to_rgb

    c = np.asarray(to_rgb(colour))
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    if vision:
        lin = np.clip(np.asarray(_CVD[vision]) @ lin, 0, 1)
    xyz = np.array([[0.4124564, 0.3575761, 0.1804375], [0.2126729, 0.7151522, 0.0721750],
                    [0.0193339, 0.1191920, 0.9503041]]) @ lin / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def _closest(colours: dict, distance):
    import itertools

    return min((distance(colours[a], colours[b]), a, b) for a, b in itertools.combinations(colours, 2))


def test_class_palette_is_readable_in_grey_scale_and_for_colour_blind_readers():
    """Any two motion classes differ in lightness (grey-scale print) and stay apart under
    simulated protan-, deutan- and tritanopia; the old red/green palette failed both (e.g. P3 and
    P6+ were 3 apart in lightness and 5 apart for deuteranopes)."""
    from replicate.figures._sweep_style import CATEGORIES

    colours = dict(CATEGORIES)
    lightness, a, b = _closest(colours, lambda x, y: abs(_lab(x)[0] - _lab(y)[0]))
    assert lightness >= 7.5, f"{a} and {b} differ by only {lightness:.1f} in grey-scale lightness L*"
    for vision in _CVD:
        delta, a, b = _closest(colours, lambda x, y: float(np.linalg.norm(_lab(x, vision) - _lab(y, vision))))
        assert delta >= 12, f"{a} and {b} are only {delta:.1f} apart (CIELAB) under {vision}"


def test_verdict_colours_and_line_colours_are_colour_blind_safe():
    """The verdict cells (filled, like the class strip) and the line colours of systems and sweep
    directions, which overlap in the comparison and continuation panels, differ in grey-scale and
    stay apart for colour-blind readers (the old System A/B lines were 4 apart in lightness)."""
    from replicate.figures._sweep_style import DIRECTION_COLOURS, SYSTEM_COLOURS
    from replicate.figures.claims_robustness import VERDICT_COLOURS

    for colours in (VERDICT_COLOURS, SYSTEM_COLOURS, DIRECTION_COLOURS):
        lightness, a, b = _closest(colours, lambda x, y: abs(_lab(x)[0] - _lab(y)[0]))
        assert lightness >= 15, f"{a} and {b}: {lightness:.1f} apart in grey-scale lightness"
        for vision in _CVD:
            delta, a, b = _closest(colours, lambda x, y: float(np.linalg.norm(_lab(x, vision) - _lab(y, vision))))
            assert delta >= 20, f"{a} and {b} are only {delta:.1f} apart under {vision}"


@pytest.mark.parametrize("plot", ["bifurcation", "lle"])
def test_failed_point_legend_entry_is_a_small_cross(tables, plot):
    """The legend's cross is the size of the marker, not drawn across the axes (it was 102 x 75
    pixels in the bifurcation figure)."""
    frame = sweep.read_sweep(tables[1]["A"])
    fig = bifurcation.plot_bifurcation(frame, "A") if plot == "bifurcation" else lle.plot_lle(frame, "A")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    found = 0
    for legend in [ax.get_legend() for ax in fig.axes] + list(fig.legends):
        if legend is None:
            continue
        for handle, text in zip(legend.legend_handles, legend.get_texts()):
            if text.get_text() == "failed point":
                box = handle.get_window_extent(renderer)
                found += 1
                assert box.height < 20 and box.width < 60, (box.width, box.height)
    assert found
