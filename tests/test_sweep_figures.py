"""The sweep figures build from a constructed sweep table, failed points included (their measurements
null), and draw no value of a failed point."""

import numpy as np
import pytest

from replicate import sweep
from replicate.classify import classify_motion
from replicate.figures import bifurcation, comparison, lle
from replicate.io import write_parquet


def logistic_table(system, points=60, failed=(5, 31)):
    """Sweep-table rows whose 'maxima' are logistic-map iterates (a period-doubling cascade)."""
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
            rows.append({**base, "status": 0, "status_message": "", "poincare_x5": seq,
                         "poincare_d": seq - 0.5, "maxima_x5": 1 + 3 * seq,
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


def test_bifurcation_figure(tables):
    root, paths = tables
    png, pdf = root / "bif.png", root / "bif.pdf"
    bifurcation.make(paths["A"], png, pdf, "A")
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 5_000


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


def test_lle_and_comparison_figures(tables):
    root, paths = tables
    lle.make(paths["A"], root / "lle.png", root / "lle.pdf", "A", axial_level=-0.02)
    comparison.make(paths["A"], paths["B"], root / "cmp.png", root / "cmp.pdf", axial_level=-0.02)
    for name in ("lle.png", "lle.pdf", "cmp.png", "cmp.pdf"):
        assert (root / name).stat().st_size > 5_000


def test_figures_are_byte_reproducible(tables):
    root, paths = tables
    bifurcation.make(paths["B"], root / "b1.png", root / "b1.pdf", "B")
    bifurcation.make(paths["B"], root / "b2.png", root / "b2.pdf", "B")
    assert (root / "b1.png").read_bytes() == (root / "b2.png").read_bytes()
    assert (root / "b1.pdf").read_bytes() == (root / "b2.pdf").read_bytes()


def test_failed_points_are_missing_in_the_lle_figure_and_the_summary(tables):
    """A failed point's exponent is null: no line, band or maximum is drawn or computed from it."""
    from replicate.summary import lookup, summarize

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
