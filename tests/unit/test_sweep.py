"""Sweep bookkeeping (grid, chunks, tables, settings) and single points against a scipy reference."""

import math

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.integrate import solve_ivp

from replicate import io
from replicate.analysis import sweep
from replicate.ode import METHOD_NAMES, IntegratorOptions
from replicate.physics.case_loading import load_case
from replicate.physics.model import relative_displacement
from replicate.study import plan

CASE_FILE = "data/cases/paper.yaml"


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / CASE_FILE)


# --- grid and chunks -------------------------------------------------------------------------


@pytest.mark.parametrize("points, chunks", [(10, 1), (10, 3), (7, 7), (200, 8), (5, 8)])
def test_chunks_tile_the_grid_in_order(points, chunks):
    bounds = [sweep.chunk_bounds(points, chunks, k) for k in range(chunks)]
    flat = [i for lo, hi in bounds for i in range(lo, hi)]
    assert flat == list(range(points))
    sizes = [hi - lo for lo, hi in bounds]
    assert max(sizes) - min(sizes) <= 1


def test_chunk_and_grid_bad_input():
    with pytest.raises(ValueError, match=r"`chunk` must be an integer in \[0, 3\), got 3"):
        sweep.chunk_bounds(10, 3, 3)
    with pytest.raises(ValueError, match="`omega.stop` must be a finite number > omega.start"):
        sweep.omega_grid(2.0, 1.0, 10)
    with pytest.raises(ValueError, match="`omega.start` must be a finite number > 0, got -1"):
        sweep.omega_grid(-1, 1.0, 10)


def test_grid_is_linspace_of_the_case_range(case):
    res = sweep.SweepResolution.from_mapping(dict(points=11))
    grid = sweep.case_grid(case, res)
    omega = case.settings["sweep"]["omega"]
    assert grid[0] == omega["start"] and grid[-1] == omega["stop"] and grid.size == 11


def test_resolution_validation_names_the_key():
    with pytest.raises(ValueError, match="unknown key"):
        sweep.SweepResolution.from_mapping({"pionts": 10})
    # the ranges are the schema's (one bound per setting), its messages name key and value
    with pytest.raises(ValueError, match="key `points` has bad value 1: must be >= 2"):
        sweep.SweepResolution.from_mapping(dict(points=1))
    with pytest.raises(ValueError, match="`record_min_periods` must be <= record_periods"):
        sweep.SweepResolution.from_mapping(dict(record_periods=16, record_min_periods=32))
    with pytest.raises(ValueError, match="key `modes.0` has bad value 'sideways': must be one of"):
        sweep.SweepResolution.from_mapping(dict(modes=("sideways",)))
    with pytest.raises(ValueError, match=r"key `method` has bad value 'rk45': must be one of "
                                         r"'dopri5', 'dop853'"):
        sweep.SweepResolution.from_mapping(dict(method="rk45"))
    with pytest.raises(ValueError, match=r"key `rtol` has bad value 0.01: must be <= 0.001"):
        sweep.SweepResolution.from_mapping(dict(rtol=1e-2))


def test_integrator_method_setting_defaults_to_the_engine_default(repo_root):
    # the workflow schema's default (what a resolution without the key gets) and the engine's
    schema = yaml.safe_load((repo_root / "workflow/schemas/config.schema.yaml").read_text())
    entry = schema["$defs"]["sweep_resolution"]["properties"]["method"]
    assert entry["default"] == IntegratorOptions().method == sweep.SweepResolution.from_mapping({}).method
    assert entry["enum"] == list(METHOD_NAMES)


def test_record_length_is_clipped_by_time():
    res = sweep.SweepResolution.from_mapping(dict(record_periods=128, record_min_periods=32, record_time=1000.0))
    assert sweep.record_periods(3.0, res) == 128  # 1000 / T = 478 periods > 128
    assert sweep.record_periods(0.1, res) == 32  # 1000 / T = 16 periods < 32
    assert sweep.record_periods(0.5, res) == math.ceil(1000 / (2 * math.pi / 0.5))


# --- tables ----------------------------------------------------------------------------------


def _record(index, mode="independent", direction="none", status=0):
    base = {"case": "c", "system": "A", "mode": mode, "direction": direction,
            "point_index": index, "omega": 0.1 * (index + 1)}
    if status:
        return {**base, **sweep.failed_record(status, "boom", [0, 0, 0, 0, 1.1, 0])}
    return {
        **base, "status": 0, "status_message": "", "poincare_x5": [1.0, 1.0],
        "poincare_d": [0.5, 0.5], "maxima_x5": [2.0], "final_state": [0.0] * 6,
        "lyapunov_spectrum": [-0.02] * 6, "largest_lyapunov": -0.02, "largest_lyapunov_err": 1e-3,
        "max_abs_d": 1.2, "min_d": 0.8, "contact_loss_fraction": 0.0, "left_fit_domain": False,
        "motion_class": "periodic", "period": 1,
    }


def test_failed_record_stores_nulls_not_placeholder_numbers(tmp_path):
    """What a failed point did not measure is null in the table (a 0.0 exponent would read as
    quasi-periodic motion); the schema's columns and dtypes are kept."""
    import pyarrow.parquet as pq

    frame = sweep.records_frame([_record(0), _record(1, status=3)])
    assert list(frame.columns) == list(sweep.COLUMNS)
    failed = frame.iloc[1]
    assert failed["motion_class"] == "failed" and failed["period"] == 0
    assert failed["final_state"] == [0, 0, 0, 0, 1.1, 0]
    missing = ["largest_lyapunov", "largest_lyapunov_err", "max_abs_d", "min_d", "contact_loss_fraction"]
    numeric = frame.select_dtypes("number")
    assert numeric.columns[numeric.isna().any()].tolist() == missing
    assert not frame.iloc[0][missing].isna().any()
    path = tmp_path / "t.parquet"
    io.write_parquet(path, frame)
    stored = pq.read_table(path)
    assert {c: stored.column(c).null_count for c in missing} == dict.fromkeys(missing, 1)
    back = sweep.read_sweep(path)
    pd.testing.assert_frame_equal(back, frame)


def test_gather_sorts_and_rejects_repeats():
    up = sweep.records_frame([_record(1, "continuation", "up"), _record(0, "continuation", "up")])
    ind = sweep.records_frame([_record(1), _record(0)])
    frame = sweep.gather([up, ind])
    assert list(zip(frame["mode"], frame["point_index"])) == [
        ("independent", 0), ("independent", 1), ("continuation", 0), ("continuation", 1)]
    sweep.check_complete(frame, 2, ["independent"])
    with pytest.raises(ValueError, match="incomplete"):
        sweep.check_complete(frame, 3, ["independent"])
    with pytest.raises(ValueError, match="repeat point"):
        sweep.gather([ind, ind])


def test_read_sweep_rejects_a_foreign_table(tmp_path):
    path = tmp_path / "x.parquet"
    io.write_parquet(path, pd.DataFrame({"omega": [1.0]}))
    with pytest.raises(ValueError, match="not a sweep table"):
        sweep.read_sweep(path)


def test_job_settings_follow_only_what_the_sweep_depends_on(case):
    res = sweep.SweepResolution.from_mapping(dict(points=10))
    a = plan.job_settings(case, "A", res)
    b = plan.job_settings(case, "B", res)
    # each job carries its own system's function only: A's sweeps do not rerun when B's changes
    assert [e["name"] for e in a["systems"]] == ["A"] and [e["name"] for e in b["systems"]] == ["B"]
    assert a["systems"][0]["backlash"] == {"kind": "piecewise_linear", "k": 1.0}
    assert b["systems"][0]["backlash"]["coefficients"] == "published"
    assert a["parameters"]["e_a"] == case.parameters["e_a"]
    assert "fit" not in a and "fit" not in b  # the fit search space does not change a sweep


# --- single points against an independent reference ------------------------------------------


def _scipy_poincare(field, y0, n_periods):
    """Stroboscopic samples by scipy's DOP853 (rtol 1e-12) on the same compiled vector field."""
    p = field.params
    dydt = np.empty(6)

    def f(t, y):
        field.rhs(t, np.ascontiguousarray(y), p, dydt)
        return dydt.copy()

    period = field.period
    times = period * np.arange(1, n_periods + 1)
    sol = solve_ivp(f, (0.0, times[-1]), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=times)
    assert sol.success
    return sol.y.T


@pytest.mark.parametrize("method", METHOD_NAMES)
@pytest.mark.parametrize("system, omega", [("A", 0.6), ("A", 2.0), ("B", 0.9)])
def test_poincare_samples_match_scipy_dop853(case, system, omega, method):
    """The sweep's stroboscopic samples of X5 and D equal a DOP853 rtol 1e-12 solution, with
    either integrator setting, on the general 6-state path (the mesh path's X5 of a periodic
    point is its axial periodic steady state, tests/unit/test_sweep_mesh.py)."""
    res = sweep.SweepResolution.from_mapping(dict(points=2, record_periods=8, record_min_periods=8,
                                record_time=1.0, lyapunov_periods=4, lyapunov_min_time=0.0,
                                lyapunov_blocks=3, lyapunov_periodic_blocks=3, rtol=1e-10, atol=1e-12,
                                method=method, equations="full"))
    field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
    y0 = sweep.initial_state(case, field, system)
    n_tr = 40
    rec = sweep.simulate_point(field, y0, n_tr, res,
                                sweep.ClassificationThresholds.from_mapping({}))
    assert rec["status"] == 0
    ref = _scipy_poincare(field, y0, n_tr + 8)[n_tr:]
    times = field.period * np.arange(n_tr + 1, n_tr + 9)
    np.testing.assert_allclose(rec["poincare_x5"], ref[:, 4], rtol=0, atol=1e-6)
    np.testing.assert_allclose(rec["poincare_d"], relative_displacement(times, ref, field.params),
                               rtol=0, atol=1e-6)


# --- a truncated maxima buffer and unconverged event landings are failed points --------------


def _small_resolution():
    # the 6-state path, whose recorded trajectory fills the maxima buffer (the mesh path takes a
    # periodic point's X5 maxima from its axial steady state, one orbit's worth)
    return sweep.SweepResolution.from_mapping(dict(
        points=2, record_periods=16, record_min_periods=16, record_time=1.0, lyapunov_periods=6,
        lyapunov_min_time=0.0, lyapunov_blocks=3, lyapunov_periodic_blocks=3, rtol=1e-8,
        atol=1e-10, equations="full"))


def _assert_failed_row(rec, status):
    """A failed point: the status, a message, empty lists and nulls, class ``failed``, and a
    row that the table schema accepts."""
    assert rec["status"] == status and rec["status_message"]
    assert rec["motion_class"] == "failed" and rec["period"] == 0
    assert rec["poincare_x5"] == [] and rec["maxima_x5"] == [] and rec["lyapunov_spectrum"] == []
    for name in ("largest_lyapunov", "largest_lyapunov_err", "max_abs_d", "min_d",
                 "contact_loss_fraction"):
        assert math.isnan(rec[name])
    row = {"case": "paper", "system": "A", "mode": "independent", "direction": "none",
           "point_index": 0, "omega": 1.0, **rec}
    frame = sweep.records_frame([row])
    assert frame["largest_lyapunov"].isna().all() and frame["status"].iloc[0] == status


def test_a_truncated_maxima_buffer_is_a_failed_point(case, monkeypatch):
    """At Omega = 0.3 the response rings at the natural frequency, several X5 maxima per mesh
    period: with room for one per period the buffer overflows, and the point must not report
    the first maxima as if they were all of them."""
    field = sweep._at_omega(sweep.sweep_field(case, "A", 1.0), 0.3)
    y0 = sweep.initial_state(case, field, "A")
    res = _small_resolution()
    rec = sweep.simulate_point(field, y0, 4, res, sweep.ClassificationThresholds.from_mapping({}))
    assert rec["status"] == 0 and len(rec["maxima_x5"]) > 16  # more than one per period
    monkeypatch.setattr(sweep, "MAX_MAXIMA_PER_PERIOD", 1)
    rec = sweep.simulate_point(field, y0, 4, res, sweep.ClassificationThresholds.from_mapping({}))
    _assert_failed_row(rec, sweep.STATUS_MAXIMA_TRUNCATED)
    assert "16 kept" in rec["status_message"]


def _with_unconverged_landings(monkeypatch, count=3):
    """Every trajectory reports ``count`` event landings the engine gave up on (the counter is
    set on the real trajectory: no small case provokes a failed landing reliably)."""
    from dataclasses import replace

    real = sweep.integrate_periods
    monkeypatch.setattr(sweep, "integrate_periods",
                        lambda *a, **k: replace(real(*a, **k), n_events_unconverged=count))


def test_unconverged_event_landings_are_a_failed_point_of_system_a(case, monkeypatch):
    """System A: a landing that gave up stepped across a kink of the piecewise field, so the
    point is failed."""
    _with_unconverged_landings(monkeypatch)
    field = sweep._at_omega(sweep.sweep_field(case, "A", 1.0), 2.0)
    y0 = sweep.initial_state(case, field, "A")
    rec = sweep.simulate_point(field, y0, 4, _small_resolution(), sweep.ClassificationThresholds.from_mapping({}))
    _assert_failed_row(rec, sweep.STATUS_EVENTS_UNCONVERGED)
    assert "3 of" in rec["status_message"]


def test_unconverged_event_landings_leave_a_system_b_point_as_it_is(case, monkeypatch):
    """System B's field is smooth; its events only mark contact loss, so a landing that gave up
    changes nothing the point reports: the row equals the one without it."""
    field = sweep._at_omega(sweep.sweep_field(case, "B", 1.0), 2.0)
    y0 = sweep.initial_state(case, field, "B")
    args = (field, y0, 4, _small_resolution(), sweep.ClassificationThresholds.from_mapping({}))
    clean = sweep.simulate_point(*args)
    _with_unconverged_landings(monkeypatch)
    assert sweep.simulate_point(*args) == clean and clean["status"] == 0


def test_sweep_status_codes_are_failures_for_the_summary():
    """The summary counts a sweep-level failure (not an engine code) as a failed point: on a
    grid of 10 equal cells with the two failed points inside, 2 of 10 cell widths (0.2)."""
    from replicate.results import summary

    rows = []
    for i in range(10):
        if i in (3, 7):
            status = sweep.STATUS_MAXIMA_TRUNCATED if i == 3 else sweep.STATUS_EVENTS_UNCONVERGED
            rows.append({**_record(i), **sweep.failed_record(status, "sweep-level", [0] * 6)})
        else:
            rows.append(_record(i))
    frame = sweep.records_frame(rows)
    frame["omega"] = np.arange(10) * 0.1 + 0.05  # cells of 0.1 each but the two end halves
    m, _ = summary.sweep_metrics(frame, summary.SummarySettings.from_mapping({}, 1.0), "A")
    assert m["fraction_failed"] == pytest.approx(0.2 / 0.9)
