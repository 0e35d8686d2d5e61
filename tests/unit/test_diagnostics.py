"""Diagnostics: point picking on constructed sweep tables, the amplitude spectrum against closed
forms, the recorded window against scipy's DOP853, and the figure itself."""

import math

import matplotlib
import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp
from conftest import REPO
from synthetic_points import points

from replicate.analysis import diagnostics as W
from replicate.figures import diagnostics as D
from replicate.figures.diagnostic_keys import figure_keys

matplotlib.use("Agg")

GRID = np.round(np.linspace(1.0, 2.0, 21), 12)  # spacing 0.05


def sweep():
    cls = (["p1"] * 3 + ["p2"] * 2 + ["p1"] * 2 + ["p3"] * 4 + ["qp"] * 3 + ["ch"] * 2 + ["p1"] + ["ch"] * 3 + ["p1"])
    indep = points(GRID, cls, system="A")
    up = points(GRID, ["p1"] * 21, system="A", mode="continuation", direction="up")
    return pd.concat([up, indep])


def test_pick_points_one_per_class_from_the_independent_sweep():
    picks = {p.key: p for p in D.pick_points(sweep(), "A", listed_omegas=[1.26])}
    assert list(picks) == ["period1", "period_n", "quasi_periodic", "chaotic", "omega1.26"]
    # widest period-1 run: the first three points (1.0 has a half cell: 0.025 + 0.05 + 0.05 = 0.125
    # beats 1.25..1.30 with 0.1): centre index 1 -> Omega 1.05
    assert picks["period1"].omega == pytest.approx(1.05)
    # widest period-n window: period 3 at 1.35 .. 1.50 (4 points), not period 2; centre index 8
    assert picks["period_n"].omega == pytest.approx(1.40)
    assert int(picks["period_n"].row["period"]) == 3
    assert picks["quasi_periodic"].omega == pytest.approx(1.60)
    # chaotic runs 1.70-1.75 (0.1) and 1.85-1.95 (0.15): the second, centre 1.90
    assert picks["chaotic"].omega == pytest.approx(1.90)
    # listed frequency: exactly as listed, the nearest grid point's row for its state
    assert picks["omega1.26"].omega == 1.26 and picks["omega1.26"].row["omega"] == pytest.approx(1.25)
    assert all(p.row["mode"] == "independent" for p in picks.values())


def test_absent_class_gives_a_reason_and_continuation_is_used_without_independent():
    frame = points(GRID, ["p1"] * 21, system="B", mode="continuation", direction="up")
    picks = {p.key: p for p in D.pick_points(frame, "B")}
    assert picks["period1"].omega == pytest.approx(1.5)
    assert picks["chaotic"].row is None and "no chaotic point" in picks["chaotic"].reason
    fig = D.plot_diagnostics(None, picks["chaotic"])
    assert "no chaotic point" in " ".join(t.get_text() for t in fig.texts)


def test_figure_keys():
    assert figure_keys([0.5, 1.25]) == ["period1", "period_n", "quasi_periodic", "chaotic", "omega0.5", "omega1.25"]


def test_amplitude_spectrum_of_a_cosine_and_its_subharmonic():
    spp, periods = 64, 256
    t = np.arange(spp * periods) / spp  # time in mesh periods
    x = 3.0 + 0.7 * np.cos(2 * np.pi * t) + 0.2 * np.cos(2 * np.pi * t / 2 + 0.3)
    freq, amp = W.amplitude_spectrum(x, spp)
    k1 = int(np.argmin(np.abs(freq - 1.0)))
    kh = int(np.argmin(np.abs(freq - 0.5)))
    assert freq[k1] == pytest.approx(1.0) and freq[kh] == pytest.approx(0.5)
    assert amp[k1] == pytest.approx(0.7, rel=1e-9)
    assert amp[kh] == pytest.approx(0.2, rel=1e-9)
    assert amp[0] < 1e-12  # mean removed
    with pytest.raises(ValueError, match="`x` must have at least 4 samples, got 2"):
        W.amplitude_spectrum([1.0, 2.0], 64)


def test_window_matches_scipy_dop853():
    from replicate.physics.case_loading import load_case
    from replicate.physics.model import gear_model, rest_state

    case = load_case(REPO / "data" / "cases" / "paper.yaml")
    omega = 1.3
    field_ = gear_model(case, "B", omega)
    y0 = rest_state(field_.params, "B")
    traj, msg = W.simulate_window(case, "B", omega, y0, section_periods=5, samples_per_period=16,
                                 integrator={"rtol": 1e-11, "atol": 1e-13, "method": "dopri5",
                                             "state_bound": 1e8})
    assert msg == "" and traj.x5.size == 5 * 16 and traj.section_x5.size == 5

    def rhs(t, y):
        out = np.empty(6)
        field_.rhs(t, np.ascontiguousarray(y), field_.params, out)
        return out

    period = 2 * np.pi / omega
    ref = solve_ivp(rhs, (0, 5 * period), y0, method="DOP853", rtol=1e-12, atol=1e-14,
                    t_eval=period * np.arange(1, 6))
    assert np.allclose(traj.section_x5, ref.y[4], rtol=0, atol=1e-8)
    assert np.allclose(traj.section_x6, ref.y[5], rtol=0, atol=1e-8)
    assert traj.tau[-1] == pytest.approx(5 * period)


def test_figure_has_four_panels_and_a_complete_title():
    spp, periods = 32, 300
    tau = 2 * np.pi / 1.5 * np.arange(1, spp * periods + 1) / spp
    phase = 2 * np.pi * np.arange(1, spp * periods + 1) / spp
    x5 = 1.2 + 0.3 * np.cos(phase) + 0.1 * np.cos(phase * (math.sqrt(5) - 1) / 2)
    x6 = np.gradient(x5, tau)
    traj = W.Trajectory(tau, x5, x6, x5[spp - 1 :: spp], x6[spp - 1 :: spp], spp)
    point = D.DiagnosticPoint("quasi_periodic", "B", 1.5)
    fig = D.plot_diagnostics(traj, point, "quasi-periodic", 0, 0.0004, 0.0002)
    assert len(fig.axes) == 4
    title = fig._suptitle.get_text()
    for part in ("System B", "1.5", "quasi-periodic", "no period", "0.0004"):
        assert part in title
    labels = [t.get_text() for t in fig.axes[3].get_legend().get_texts()]
    assert any("Omega/n" in s for s in labels) and any("k\\Omega" in s for s in labels)
