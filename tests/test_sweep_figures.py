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
                         "largest_lyapunov": lam, "largest_lyapunov_err": 1e-3, "max_abs_d": 2.0,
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
