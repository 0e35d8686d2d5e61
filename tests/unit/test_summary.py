"""Summary metrics on constructed sweep tables; every expected number is worked out by hand."""

import math

import numpy as np
import pandas as pd
import pytest
from synthetic_points import points

from replicate import io
from replicate.analysis.orbits.metrics import runs
from replicate.results import summary as S

GRID = np.round(np.linspace(0.0, 1.0, 11), 12)  # cells: 0.05, 0.1 x 9, 0.05


def metrics(frame, system="A", **kw):
    return S.sweep_metrics(frame, S.SummarySettings.from_mapping({k: v for k, v in kw.items() if k != "b"}, b=kw.get("b", 1.0)), system)


def test_cell_widths_tile_the_range():
    w = S.cell_widths(GRID)
    assert w[0] == pytest.approx(0.05) and w[-1] == pytest.approx(0.05)
    assert np.allclose(w[1:-1], 0.1)
    assert w.sum() == pytest.approx(1.0)
    # non-uniform grid: points 0, 0.1, 0.5 -> cells 0.05, 0.25, 0.2
    assert np.allclose(S.cell_widths([0.0, 0.1, 0.5]), [0.05, 0.25, 0.2])


def test_class_label():
    assert S.class_label("periodic", 5) == "period-5"
    assert S.class_label("chaotic", 0) == "chaotic"


def test_runs():
    assert runs([0, 1, 1, 0, 1]) == [(1, 2), (4, 4)]
    assert runs([]) == []
    assert runs([1, 1]) == [(0, 1)]


def test_class_fractions_and_intervals():
    cls = ["p1"] * 5 + ["ch"] * 3 + ["p1"] * 3
    m, det = metrics(points(GRID, cls))
    # chaotic points 0.5, 0.6, 0.7: three full cells
    assert m["fraction_chaotic"] == pytest.approx(0.3)
    assert m["fraction_period1"] == pytest.approx(0.7)
    assert m["fraction_periodic"] == pytest.approx(0.7)
    assert m["chaotic_intervals"] == 1
    assert m["chaotic_width_max"] == pytest.approx(0.3)
    assert det["chaotic_intervals"][0]["omega_first"] == 0.5
    assert det["chaotic_intervals"][0]["omega_last"] == 0.7
    assert m["first_omega_period1_lost"] == 0.5
    assert m["first_omega_complex"] == 0.5
    assert m["period1_never_lost"] == 0
    # lowest third: Omega <= 1/3 -> points 0..0.3, all period-1; highest third: 0.7..1.0
    assert m["fraction_period1_low"] == pytest.approx(1.0)
    # highest third cells: 0.7 (0.1, chaotic), 0.8, 0.9 (0.1 each), 1.0 (0.05) -> 0.25 / 0.35
    assert m["fraction_period1_high"] == pytest.approx(0.25 / 0.35)
    assert m["class_changes"] == 2


def test_isolated_point_does_not_end_period1():
    cls = ["p1", "p1", "ch", "p1", "p1", "qp", "qp", "qp", "p1", "p1", "p1"]
    m, _ = metrics(points(GRID, cls))
    assert m["first_omega_period1_lost"] == 0.5
    assert m["chaotic_intervals"] == 1 and m["chaotic_width_mean"] == pytest.approx(0.1)
    assert m["complex_intervals"] == 2
    assert m["complex_width_mean"] == pytest.approx(0.2)
    assert m["complex_width_max"] == pytest.approx(0.3)


def test_period1_never_lost_is_censored_at_the_top():
    m, _ = metrics(points(GRID, ["p1"] * 11))
    assert m["period1_never_lost"] == 1
    assert m["first_omega_period1_lost"] == 1.0
    assert m["chaotic_intervals"] == 0 and m["chaotic_width_mean"] == 0.0
    assert m["jumps"] == 0


def test_jumps_need_a_periodic_point_and_a_large_envelope_change():
    cls = ["p1", "p1", "p1", "p1", "ch", "ch", "ch", "p1", "p1", "p1", "p1"]
    env = [2.0, 2.1, 2.1, 3.0, 3.1, 2.5, 3.4, 3.3, 3.35, 2.0, 2.05]
    # steps: 0.1, 0, 0.9 (p-p) jump; 0.1 (p-ch); ch-ch 0.6 and 0.9 never compared; -0.1 (ch-p);
    # 0.05; -1.35 (p-p) jump; 0.05
    m, det = metrics(points(GRID, cls, envelope=env))
    assert m["jumps"] == 2
    assert det["jumps_at_omega"] == [0.2, 0.8]
    # threshold in units of b: with b = 5 the limit is 1.0, so only 1.35 exceeds it
    m, _ = metrics(points(GRID, cls, envelope=env), b=5.0)
    assert m["jumps"] == 1


def test_a_steep_flank_is_not_a_row_of_jumps_but_an_excursion_is_two():
    cls = ["p1"] * 11
    flank = [2.0, 2.0, 2.0, 2.3, 2.65, 3.0, 3.3, 3.3, 3.3, 3.3, 3.3]  # steps 0.3-0.35, all alike
    assert metrics(points(GRID, cls, envelope=flank))[0]["jumps"] == 0
    # isolation factor 1: a step counts if no same-sign neighbour is larger; here the two middle
    # steps of 0.5 beat their neighbours of 0.25 (and tie with each other)
    flank = [2.0, 2.0, 2.0, 2.25, 2.75, 3.25, 3.5, 3.5, 3.5, 3.5, 3.5]  # steps 0.25, 0.5, 0.5, 0.25
    assert metrics(points(GRID, cls, envelope=flank), jump_isolation=1.0)[0]["jumps"] == 2
    excursion = [2.0] * 5 + [3.0] + [2.0] * 5  # one point on another attractor: out and back
    m, det = metrics(points(GRID, cls, envelope=excursion))
    assert m["jumps"] == 2 and det["jumps_at_omega"] == [0.4, 0.5]
    step = [2.0, 2.05, 2.1, 2.15, 2.2, 3.2, 3.25, 3.3, 3.35, 3.4, 3.45]  # 1.0 among steps of 0.05
    assert metrics(points(GRID, cls, envelope=step))[0]["jumps"] == 1


def test_failed_points_are_skipped_between_neighbours():
    cls = ["p1", "p1", "fail", "p1"] + ["p1"] * 7
    env = [2.0, 2.0, 9.0, 2.05] + [2.0] * 7
    m, _ = metrics(points(GRID, cls, envelope=env))
    assert m["jumps"] == 0
    assert m["fraction_failed"] == pytest.approx(0.1)
    assert m["fraction_unclassified"] == pytest.approx(0.1)
    assert math.isnan(m["fit_domain_points"])  # System A has no fit domain


def test_grazing_jumps():
    cls = ["p1"] * 11
    env = [2, 2, 2, 2, 2, 3, 3, 3, 3, 3, 4.0]
    loss = [0, 0, 0, 0, 0.2, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]
    # jumps after points 0.4 and 0.9; contact-loss onset between 0.3 and 0.4
    # onset between 0.3 and 0.4, jumps at 0.4 and 0.9; a window of 0.1 in Omega reaches 0.4 only
    m, det = metrics(points(GRID, cls, envelope=env, contact_loss=loss), grazing_window=0.1)
    assert m["jumps"] == 2 and m["onsets_front"] == 1
    assert m["grazing_jumps_front"] == 1 and det["grazing_jumps_at_omega"] == [0.4]
    assert math.isnan(m["grazing_jumps"]) and math.isnan(m["onsets_back"])  # no min_d column
    m, _ = metrics(points(GRID, cls, envelope=env, contact_loss=loss), grazing_window=0.6)
    assert m["grazing_jumps_front"] == 2
    # a window below the grid step reaches only a jump in the onset's own step: none here
    m, _ = metrics(points(GRID, cls, envelope=env, contact_loss=loss), grazing_window=0.05)
    assert m["grazing_jumps_front"] == 0
    # points 0.4 .. 1.0 lose contact: cells 0.1 x 6 + 0.05
    assert m["fraction_contact_loss"] == pytest.approx(0.65)


def test_period5_window_with_intermittent_chaos():
    cls = ["p1", "p5", "p5", "ch", "p5", "p10", "ch", "p5", "p1", "p5", "p1"]
    m, det = metrics(points(GRID, cls))
    assert m["period5_points"] == 5
    assert m["period5_windows"] == 4
    assert m["period5_intermittent_windows"] == 1
    w = det["period5_intermittent_windows"][0]
    assert (w["omega_first"], w["omega_last"]) == (0.1, 0.7)
    # no chaos between two period-5 points -> no intermittent window
    m, _ = metrics(points(GRID, ["p1", "p5", "p5", "p5", "ch", "ch", "p1", "p1", "p1", "p1", "p1"]))
    assert m["period5_intermittent_windows"] == 0


def test_widest_period_n_window_and_max_period():
    cls = ["p1", "p2", "p2", "p1", "p3", "p3", "p3", "p6", "p1", "p1", "p1"]
    m, _ = metrics(points(GRID, cls))
    assert m["widest_period_n"] == 3
    assert m["widest_period_n_width"] == pytest.approx(0.3)
    assert m["widest_period_n_omega"] == pytest.approx(0.5)
    assert m["max_period"] == 6


def test_hopf_route():
    omega = np.round(np.linspace(0, 2, 21), 12)  # cells 0.1, ends 0.05, span 2
    cls = ["p1"] * 5 + ["qp"] * 4 + ["ch"] * 2 + ["qp"] * 2 + ["p1"] * 8
    m, det = metrics(points(omega, cls, system="B"))
    assert m["hopf_routes"] == 1
    assert m["hopf_route_omega"] == 0.5
    assert m["hopf_route_window_fraction"] == pytest.approx(0.2 / 2)
    # one isolated chaotic point is below min_run_points: no window, no route
    cls = ["p1"] * 5 + ["qp"] * 4 + ["ch"] + ["qp"] * 3 + ["p1"] * 8
    m, _ = metrics(points(omega, cls, system="B"))
    assert m["hopf_routes"] == 0 and math.isnan(m["hopf_route_window_fraction"])
    # quasi-periodic then straight back to period-1: no complex window, no route
    cls = ["p1"] * 5 + ["qp"] * 4 + ["p1"] * 12
    assert metrics(points(omega, cls, system="B"))[0]["hopf_routes"] == 0
    # period-1 -> chaos directly (no quasi-periodic onset): no route
    cls = ["p1"] * 5 + ["ch"] * 4 + ["p1"] * 12
    assert metrics(points(omega, cls, system="B"))[0]["hopf_routes"] == 0


def test_fit_domain_of_system_b():
    left = [False] * 6 + [True] * 3 + [False] * 2
    m, det = metrics(points(GRID, ["p1"] * 11, system="B", left_fit_domain=left), system="B")
    assert m["fit_domain_points"] == 3
    assert m["fraction_fit_domain_left"] == pytest.approx(0.3)
    assert det["fit_domain_left_intervals"][0]["omega_first"] == 0.6


def test_largest_exponent_and_where():
    lle = [-0.02] * 11
    lle[7] = 0.3
    m, _ = metrics(points(GRID, ["p1"] * 7 + ["ch"] + ["p1"] * 3, lle=lle))
    assert m["largest_lyapunov_max"] == 0.3 and m["omega_largest_lyapunov_max"] == 0.7


def test_continuation_coexistence_and_summed_jumps():
    up_cls = ["p1"] * 11
    down_cls = ["p1"] * 3 + ["p2"] * 2 + ["p1"] * 6
    up_env = [2.0] * 6 + [4.0] * 2 + [2.0] * 3  # up sweep rides a high branch at 0.6, 0.7
    down_env = [2.0] * 11
    up = points(GRID, up_cls, mode="continuation", direction="up", envelope=up_env)
    down = points(GRID[::-1], down_cls[::-1], mode="continuation", direction="down", envelope=down_env[::-1])
    s = S.summarize(pd.concat([up, down]))
    # disagreement: 0.3, 0.4 (period 2 vs 1) and 0.6, 0.7 (envelopes 4 vs 2): two intervals
    assert s.value("A", "continuation", "coexistence_points") == 4
    assert s.value("A", "continuation", "coexistence_intervals") == 2
    assert s.value("A", "continuation", "fraction_coexistence") == pytest.approx(0.4)
    # up: jumps 0.5->0.6 and 0.7->0.8; down (same envelope everywhere): none
    assert s.value("A", "up", "jumps") == 2 and s.value("A", "down", "jumps") == 0
    assert s.value("A", "continuation", "jumps") == 2


def test_cross_disagreement_and_wide_table_round_trip(tmp_path):
    a = points(GRID, ["p1"] * 5 + ["ch"] * 6, system="A")
    b = points(GRID, ["p1"] * 8 + ["p2"] * 3, system="B")
    s = S.summarize(pd.concat([a, b]))
    # differ at 0.5 .. 1.0: cells 0.1 x 5 + 0.05
    assert s.value("AB", "independent", "class_disagreement_fraction") == pytest.approx(0.55)
    wide = S.wide_table(s.table)
    assert set(wide.columns) == {"branch", "metric", "A", "B", "A_vs_B", "unit", "description"}
    path = tmp_path / "summary.csv"
    wide.to_csv(path, index=False, float_format="%.17g")
    back = S.read_summary(path)
    merged = s.table.dropna().merge(back, on=["system", "branch", "metric"], suffixes=("", "_back"))
    assert len(merged) == len(s.table.dropna())
    assert np.array_equal(merged["value"].to_numpy(), merged["value_back"].to_numpy())
    text = S.markdown(s, "test")
    assert "class_disagreement_fraction" in text and "| `fraction_chaotic` |" in text


def test_write_summary_files(tmp_path):
    frame = points(GRID, ["p1"] * 5 + ["ch"] * 6)
    io.write_parquet(tmp_path / "a.parquet", frame)
    S.write_summary(
        [tmp_path / "a.parquet"], tmp_path / "s.csv", tmp_path / "s.md", tmp_path / "s.json", S.SummarySettings.from_mapping({}, b=1.0), "t"
    )
    assert S.read_summary(tmp_path / "s.csv").shape[0] > 20
    assert "chaotic intervals" in (tmp_path / "s.md").read_text()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"jump_threshold": 0.0}, "`jump_threshold` must be > 0, got 0.0"),
        ({"jump_isolation": 0.5}, "`jump_isolation` must be >= 1, got 0.5"),
        ({"min_run_points": 0}, "`min_run_points` must be >= 1, got 0"),
        ({"contact_loss_threshold": 1.5}, "`contact_loss_threshold` must be in [0, 1), got 1.5"),
        ({"grazing_window": -1.0}, "`grazing_window` must be >= 0, got -1.0"),
        ({"b": -1.0}, "`b` must be > 0, got -1.0"),
    ],
)
def test_bad_settings(kwargs, message):
    with pytest.raises(ValueError) as err:
        S.SummarySettings.from_mapping({k: v for k, v in kwargs.items() if k != "b"},
                                       b=kwargs.get("b", 1.0))
    assert str(err.value) == message


def test_bad_tables():
    frame = points(GRID, ["p1"] * 11)
    with pytest.raises(ValueError, match="`points` must have the sweep-table columns motion_class"):
        S.summarize(frame.drop(columns="motion_class"))
    with pytest.raises(ValueError, match="`system` must be a system's name .*got \\['AB'\\]"):
        S.summarize(frame.assign(system="AB"))
    # any other name is a system of its own (a case may have more than the paper's two)
    assert set(S.summarize(frame.assign(system="C")).table["system"]) == {"C"}
    with pytest.raises(ValueError, match="`mode`/`direction` must be"):
        S.summarize(frame.assign(mode="sideways"))
    with pytest.raises(ValueError, match="`motion_class` must be one of"):
        S.summarize(frame.assign(motion_class="weird"))
    with pytest.raises(ValueError, match="`omega` must be strictly increasing"):
        S.summarize(pd.concat([frame, frame]))


def test_slim_points_keep_the_summary():
    cls = ["p1"] * 3 + ["ch"] * 4 + ["p2"] * 2 + ["qp"] * 2
    env = np.linspace(2, 3, 11)
    full = pd.concat(
        [points(GRID, cls, envelope=env), points(GRID, cls[::-1], system="B", left_fit_domain=[True] * 11)]
    )
    slim = S.slim_points(full)
    assert list(slim.columns) == list(S.REQUIRED_COLUMNS)
    assert all(len(m) == 1 for m in slim["maxima_x5"])
    a, b = S.summarize(full).table, S.summarize(slim).table
    pd.testing.assert_frame_equal(a, b)


def test_grazing_of_the_back_flank_needs_min_d():
    cls = ["p1"] * 11
    env = [2, 2, 2, 2, 2, 2, 3, 3, 3, 3, 3.0]
    loss = [0.3] * 11  # always leaves contact: no onset at D = b
    frame = points(GRID, cls, envelope=env, contact_loss=loss)
    m, _ = metrics(frame)
    assert m["jumps"] == 1 and m["onsets_front"] == 0 and m["grazing_jumps_front"] == 0
    assert math.isnan(m["grazing_jumps"])  # unknown: the back flank is not observed
    # the attractor reaches D < -b from Omega = 0.6 on: the jump at 0.5 -> 0.6 is grazing-related
    frame["min_d"] = [0.5] * 6 + [-1.2] * 5
    m, det = metrics(frame)
    assert m["onsets_back"] == 1 and m["grazing_jumps"] == 1 and det["grazing_jumps_at_omega"] == [0.5]
    assert m["grazing_jumps_front"] == 0
    assert "min_d" in S.slim_points(frame).columns


def test_metric_scopes_are_exactly_what_summarize_reports():
    """METRIC_SCOPES (the declaration the claims loader checks predicates against) against the
    rows summarize() produces for both systems and every branch: each row with a value is
    declared, and each declared (system, branch, metric) has a row. A metric added to the
    summary without its scope fails here."""
    frames = [
        points(GRID, ["p1"] * 5 + ["ch"] * 3 + ["p1"] * 3, system=system, mode=mode, direction=direction)
        for system in ("A", "B")
        for mode, direction in (("independent", "none"), ("continuation", "up"), ("continuation", "down"))
    ]
    table = S.summarize(pd.concat(frames, ignore_index=True)).table
    produced = {
        (r.system, r.branch, r.metric) for r in table.itertuples() if not math.isnan(r.value)
    }
    rows = {(r.system, r.branch, r.metric) for r in table.itertuples()}
    declared = {
        (system, branch, metric)
        for metric in S.METRICS
        for system in S.metric_scope(metric)[0]
        for branch in S.metric_scope(metric)[1]
    }
    assert produced <= declared, sorted(produced - declared)
    # the bifurcation analysis (branch `orbits`) needs its own tables, not built here: its
    # metrics are declared for it alone
    sweeps = {(s_, b, m) for s_, b, m in declared if b != S.ORBITS}
    assert sweeps <= rows, sorted(sweeps - rows)
    assert {m for _, b, m in declared if b == S.ORBITS} == set(S.ORBIT_METRICS)
    assert set(S.METRIC_SCOPES) <= set(S.METRICS)
