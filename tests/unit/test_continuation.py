"""Continuation sweeps, the Lyapunov block averaging of a sweep point and the gather step.

* **Bookkeeping** of ``sweep.run_points`` / ``sweep.run_continuation`` with the point simulation
  replaced by a recorder: the order of the points (the down sweep runs from the top of the range
  down, and its table is sorted back), the state hand-off from point to point, the transients,
  and the restart from the last good state after a failed point.
* **Hysteresis against a known answer**, through the real machinery (``run_points``, the
  integrator, the classifier, the summary's jumps and coexistence): a hardening Duffing
  oscillator. With the stiffness fluctuation ``k = 0``, no mean force and System B's polynomial
  ``f(D) = D + gamma D^3`` the gear's relative mesh displacement obeys the closed equation
  (docs/model.md, section 5)

      D'' + 2 xi33 D' + k33 (D + gamma D^3) = e_a Omega^2 cos(Omega tau),

  a Duffing oscillator forced by the transmission error. Its first-harmonic balance
  ``D = A cos(Omega tau - theta)`` gives ``A^2 [(k33 - Omega^2 + 3/4 k33 gamma A^2)^2 +
  (2 xi33 Omega)^2] = (e_a Omega^2)^2``, a cubic in A^2 with three positive roots exactly in the
  band of coexisting branches [Omega_L, Omega_R]: sweeping up, the response stays on the upper
  branch up to Omega_R and drops; sweeping down, it stays on the lower branch down to Omega_L and
  rises. For the parameters below (xi33 = 0.02, gamma = 0.05, e_a = 0.1) the band is
  [1.0672, 1.1438] with an upper-branch amplitude 2.85 at Omega_R (gamma A^2 = 0.41: the
  neglected third harmonic moves the band edges by well under the grid spacing 0.02).
* **The S-shaped branch of that resonance**, traced by the gear analysis
  (:class:`~replicate.analysis.orbits.tracing.GearOrbitStudy`): its middle sheet unstable and its
  outer sheets stable (each point's sheet from its amplitude against the harmonic balance's three
  roots), its two folds at the band edges with the sides (stable, unstable) and (unstable,
  stable) in branch order.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from replicate import io
from replicate.analysis import sweep
from replicate.analysis.orbits.tracing import GearOrbitStudy, OrbitStudySettings, attractors_at
from replicate.ode import IntegratorOptions, integrate_periods
from replicate.physics.case_loading import load_case
from replicate.physics.reference_systems import forced_linear_oscillator
from replicate.results.summary import SummarySettings, lookup, summarize

CASE_FILE = "data/cases/paper.yaml"
TINY = sweep.SweepResolution.from_mapping(dict(
    points=6, chunks=1, modes=("continuation",), transient_periods=7,
    transient_min_time=0.0, continuation_transient_periods=3, continuation_transient_min_time=0.0,
    record_periods=4, record_min_periods=4, record_time=1.0, lyapunov_periods=3,
    lyapunov_min_time=0.0, lyapunov_periodic_time=0.0, lyapunov_periodic_blocks=3, lyapunov_blocks=3,
    rtol=1e-9, atol=1e-11,
))


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / CASE_FILE)


class Recorder:
    """Stands in for ``sweep.simulate_point``: records each call, fails at chosen Omegas, and
    ends every successful point in a state that names it (``final_state[0] = Omega``)."""

    def __init__(self, fail_at=()):
        self.calls, self.mesh_starts, self.fail_at = [], [], set(fail_at)

    def __call__(self, field, y0, n_transient, resolution, thresholds, mesh_initial_state=None,
                 continuation=False):
        omega = float(field.params[0])
        self.calls.append((omega, np.array(y0, dtype=float), n_transient))
        self.continuation = continuation
        self.mesh_starts.append(None if mesh_initial_state is None
                                else np.array(mesh_initial_state, dtype=float))
        if any(math.isclose(omega, w) for w in self.fail_at):
            return sweep.failed_record(3, "made to fail", y0)
        fields = point_fields(omega)
        if resolution.equations == "mesh":
            # the mesh path hands over its (D, D') as well; it names the point too
            fields["mesh_final_state"] = [omega, 0.5]
        return fields


def point_fields(omega: float, max_abs_d: float = 1.0) -> dict:
    """The fields of a successful period-1 point whose final state names it (X1 = Omega)."""
    final = np.full(6, 0.5)
    final[0] = omega
    return {
        "status": 0, "status_message": "", "poincare_x5": [1.0], "poincare_d": [1.0],
        "maxima_x5": [1.0], "final_state": final.tolist(), "lyapunov_spectrum": [-0.02] * 6,
        "largest_lyapunov": -0.02, "largest_lyapunov_err": 0.001, "max_abs_d": max_abs_d, "min_d": 1.0,
        "contact_loss_fraction": 0.0, "left_fit_domain": False, "motion_class": "periodic",
        "period": 1,
    }


def _run(monkeypatch, tmp_path, repo_root, direction, recorder, resolution=TINY):
    monkeypatch.setattr(sweep, "simulate_point", recorder)
    return sweep.run_continuation(repo_root / CASE_FILE, "A", direction, resolution,
                                  tmp_path / f"{direction}.parquet")


@pytest.mark.parametrize("equations", sweep.EQUATIONS)
@pytest.mark.parametrize("direction", ["up", "down"])
def test_continuation_order_hand_off_and_transients(monkeypatch, tmp_path, repo_root, case, direction,
                                                    equations):
    recorder = Recorder()
    frame = _run(monkeypatch, tmp_path, repo_root, direction, recorder,
                 replace(TINY, equations=equations))
    grid = sweep.case_grid(case, TINY)
    omegas = [c[0] for c in recorder.calls]
    expected = grid if direction == "up" else grid[::-1]
    np.testing.assert_array_equal(omegas, expected)
    # the first point from the case's initial state with the full transient ...
    start = sweep.initial_state(case, sweep.sweep_field(case, "A", grid[0]), "A")
    np.testing.assert_array_equal(recorder.calls[0][1], start)
    assert recorder.calls[0][2] == TINY.transient_periods
    # ... every other from the previous point's final state, with the continuation transient
    for (prev, _, _), (_, y0, n_tr) in zip(recorder.calls, recorder.calls[1:]):
        assert y0[0] == prev and n_tr == TINY.continuation_transient_periods
    # the mesh path: (D, D') from the case's initial state first, then the previous point's
    if equations == "mesh":
        template = sweep.sweep_field(case, "A", grid[0])
        np.testing.assert_array_equal(recorder.mesh_starts[0], sweep.mesh_start(case, template, "A"))
        for (prev, _, _), z0 in zip(recorder.calls, recorder.mesh_starts[1:]):
            assert z0[0] == prev
    else:
        assert all(z0 is None for z0 in recorder.mesh_starts)
    # the table is in point order whatever the direction, and says which sweep it is
    assert frame["point_index"].tolist() == list(range(TINY.points))
    assert set(frame["direction"]) == {direction} and set(frame["mode"]) == {"continuation"}
    np.testing.assert_array_equal(frame["omega"], grid)


def test_continuation_restarts_from_the_last_good_state_after_a_failure(monkeypatch, tmp_path, repo_root, case):
    grid = sweep.case_grid(case, TINY)
    recorder = Recorder(fail_at=(grid[2], grid[3]))
    frame = _run(monkeypatch, tmp_path, repo_root, "up", recorder)
    by_omega = {round(w, 12): (y0, n) for w, y0, n in recorder.calls}
    # points 2 and 3 fail; point 3 and point 4 start from point 1's final state
    assert by_omega[round(grid[3], 12)][0][0] == grid[1]
    assert by_omega[round(grid[4], 12)][0][0] == grid[1]
    assert by_omega[round(grid[5], 12)][0][0] == grid[4]
    assert frame["status"].tolist() == [0, 0, 3, 3, 0, 0]
    assert frame.loc[2, "motion_class"] == "failed"


def test_independent_points_all_start_from_the_initial_state(monkeypatch, case):
    recorder = Recorder()
    monkeypatch.setattr(sweep, "simulate_point", recorder)
    res = sweep.SweepResolution.from_mapping({**TINY.as_dict(), "modes": ("independent",)})
    sweep.run_points(case, "A", range(TINY.points), res)
    start = sweep.initial_state(case, sweep.sweep_field(case, "A", 1.0), "A")
    for _, y0, n_tr in recorder.calls:
        np.testing.assert_array_equal(y0, start)
        assert n_tr == TINY.transient_periods


# ---------------------------------------------------------------- hysteresis of a Duffing oscillator

XI33, GAMMA, E_A = 0.02, 0.05, 0.1
DUFFING_GRID = (0.8, 1.6, 41)  # spacing 0.02


def harmonic_balance_amplitudes(w, xi=XI33, gamma=GAMMA, e_a=E_A, k33=1.0):
    """The first-harmonic amplitudes A at Omega = ``w``, ascending (one or three)."""
    a, c = k33 - w**2, 0.75 * k33 * gamma
    roots = np.roots([c**2, 2 * a * c, a**2 + (2 * xi * w) ** 2, -(e_a * w**2) ** 2])
    return np.sort([math.sqrt(r.real) for r in roots if abs(r.imag) < 1e-9 and r.real > 0])


@functools.lru_cache(maxsize=None)
def harmonic_balance_band(xi, gamma, e_a, k33=1.0):
    """[Omega_L, Omega_R]: where the first-harmonic balance has three positive roots A^2."""
    ws = np.linspace(0.5, 3.0, 25001)
    band = ws[[harmonic_balance_amplitudes(w, xi, gamma, e_a, k33).size == 3 for w in ws]]
    return float(band.min()), float(band.max())


def duffing_case(repo_root):
    """The paper's case turned into the Duffing oscillator above (System B with the polynomial
    ``DUFFING_FIT``), on the Omega range ``DUFFING_GRID``."""
    data = load_case(repo_root / CASE_FILE).as_dict()
    data["published_overrides"] = {"k": 0.0, "f_m": 0.0, "xi33": XI33}
    data["unstated"]["e_a"]["value"] = E_A
    data["backlash"]["system_b"] = {"coefficients": "fitted", "order": 3}
    data["sweep"]["omega"] = {"start": DUFFING_GRID[0], "stop": DUFFING_GRID[1]}
    return load_case(repo_root / CASE_FILE, data=data, name="duffing")


DUFFING_FIT = {3: [1.0, GAMMA]}  # f(D) = D + gamma D^3


@pytest.fixture(scope="module")
def duffing_sweeps(repo_root):
    case = duffing_case(repo_root)
    # decay time 1/xi33 = 50: 600 time units of transient leave exp(-12) of the previous branch
    res = sweep.SweepResolution.from_mapping(dict(
        points=DUFFING_GRID[2], chunks=1, modes=("continuation",), transient_periods=10,
        transient_min_time=600.0, continuation_transient_periods=10,
        continuation_transient_min_time=600.0, record_periods=32, record_min_periods=32,
        record_time=1.0, lyapunov_periods=4, lyapunov_min_time=100.0, lyapunov_periodic_time=50.0,
        lyapunov_periodic_blocks=3, lyapunov_blocks=3, rtol=1e-9, atol=1e-11,
    ))
    fit = DUFFING_FIT
    n = res.points
    up = sweep.run_points(case, "B", range(n), res, mode="continuation", direction="up", fit_results=fit)
    down = sweep.run_points(case, "B", range(n)[::-1], res, mode="continuation", direction="down",
                            fit_results=fit)
    return sweep.sort_frame(up), sweep.sort_frame(down)


def test_harmonic_balance_band_of_the_chosen_parameters():
    low, high = harmonic_balance_band(XI33, GAMMA, E_A)
    assert low == pytest.approx(1.0672, abs=2e-4) and high == pytest.approx(1.1438, abs=2e-4)


def test_duffing_hysteresis_matches_the_harmonic_balance(duffing_sweeps):
    up, down = duffing_sweeps
    low, high = harmonic_balance_band(XI33, GAMMA, E_A)
    h = (DUFFING_GRID[1] - DUFFING_GRID[0]) / (DUFFING_GRID[2] - 1)
    assert (up["status"] == 0).all() and (down["status"] == 0).all()
    assert (up["motion_class"] == "periodic").all() and (up["period"] == 1).all()
    assert (down["motion_class"] == "periodic").all() and (down["period"] == 1).all()
    omega = up["omega"].to_numpy()
    a_up, a_down = up["max_abs_d"].to_numpy(), down["max_abs_d"].to_numpy()
    # one drop of the amplitude sweeping up (from the upper branch at omega[drop] to the lower
    # one at omega[drop + 1]), one rise sweeping down (from the lower branch at omega[rise + 1]
    # to the upper one at omega[rise]), each in the grid cell that holds the band edge (or its
    # neighbour: the upper edge is 0.004 from a grid point)
    drop = int(np.argmax(a_up[:-1] - a_up[1:]))
    rise = int(np.argmax(a_down[:-1] - a_down[1:]))
    assert a_up[drop] - a_up[drop + 1] > 1.0 and a_down[rise] - a_down[rise + 1] > 1.0
    assert omega[drop] - h <= high <= omega[drop + 1] + h, (omega[drop], high)
    assert omega[rise] - h <= low <= omega[rise + 1] + h, (omega[rise], low)
    # the two sweeps coexist (different amplitudes) exactly inside the band, agree outside it
    differ = np.abs(a_up - a_down) > 0.2
    inside = (omega > low + h) & (omega < high - h)
    outside = (omega < low - h) | (omega > high + h)
    assert differ[inside].all() and not differ[outside].any()
    # the upper branch's amplitude at the last point before the drop is the harmonic balance's
    assert a_up[drop] == pytest.approx(2.85, rel=0.03)


def test_summary_counts_the_two_jumps_and_the_coexistence_band(duffing_sweeps):
    up, down = duffing_sweeps
    low, high = harmonic_balance_band(XI33, GAMMA, E_A)
    points = pd.concat([up, down], ignore_index=True)
    summary = summarize(points, SummarySettings.from_mapping({}, b=1.0))
    table = summary.table
    assert lookup(table, "B", "up", "jumps") == 1
    assert lookup(table, "B", "down", "jumps") == 1
    assert lookup(table, "B", "continuation", "jumps") == 2
    assert lookup(table, "B", "continuation", "coexistence_intervals") == 1
    span = DUFFING_GRID[1] - DUFFING_GRID[0]
    h = span / (DUFFING_GRID[2] - 1)
    # the band covers (high - low) / span of the range, to a grid cell at each edge
    fraction = lookup(table, "B", "continuation", "fraction_coexistence")
    assert abs(fraction - (high - low) / span) <= 2 * h / span, (fraction, (high - low) / span)
    (jump_up,) = summary.details["B"]["up"]["jumps_at_omega"]
    (jump_down,) = summary.details["B"]["down"]["jumps_at_omega"]
    assert abs(jump_up - high) <= h and abs(jump_down - low) <= h


# ---------------------------------------------------------------- the resonance's S-shaped branch


@pytest.fixture(scope="module")
def duffing_branch(repo_root):
    """The gear analysis (:class:`GearOrbitStudy`, the code path of the workflow's continuation
    job) of the Duffing case: one period-1 branch from the low-Omega orbit, through both folds."""
    settings = OrbitStudySettings.from_mapping(dict(max_period=1, max_branches=1, ds=0.05,
                                                    max_omega_step=0.02))
    study = GearOrbitStudy(duffing_case(repo_root), "B", settings, omega_range=(0.9, 1.3),
                           fit_results=DUFFING_FIT)
    study.run(None)
    return study.branch_table(), study.bifurcation_table(), study


def harmonic_balance_sheet(omega: float, amplitude: float) -> int | None:
    """Which root of the harmonic balance ``amplitude`` is at ``omega``: 0 (lower), 1 (middle),
    2 (upper) inside the band, 0 outside it; None where that is not clear (the amplitude within
    2 % of no root, or less than three times nearer its nearest root than the next: beside a
    fold, where the neglected third harmonic moves the sheets)."""
    roots = harmonic_balance_amplitudes(omega)
    gaps = np.abs(roots - amplitude)
    order = np.argsort(gaps)
    if gaps[order[0]] > 0.02 * amplitude:
        return None
    if roots.size == 1:
        return 0
    if gaps[order[0]] > gaps[order[1]] / 3.0:
        return None
    return int(order[0])


def test_the_middle_sheet_of_the_resonance_is_unstable_the_outer_ones_stable(duffing_branch):
    """The middle root of the harmonic balance is a saddle, the outer roots are stable (the
    classical stability of the forced Duffing oscillator's response curve; Nayfeh & Mook,
    *Nonlinear Oscillations* 1979, section 4.1.6): each branch point's ``stable`` flag against the
    sheet its amplitude puts it on."""
    branches, _, _ = duffing_branch
    assert set(branches["branch"]) == {0}
    sheets = [harmonic_balance_sheet(r.omega, r.d_max) for r in branches.itertuples()]
    counted = {k: sum(s == k for s in sheets) for k in (0, 1, 2)}
    assert min(counted.values()) >= 5, counted  # every sheet is traced, not only one
    for row, sheet in zip(branches.itertuples(), sheets):
        if sheet is not None:
            assert row.stable == (sheet != 1), (row.point, row.omega, row.d_max, sheet, row.stable)
    # in branch order: the single sheet below the band, on into the band on the upper sheet,
    # back on the middle one, forward on the lower one and out of the band
    runs = [s for k, s in enumerate(c for c in sheets if c is not None)
            if k == 0 or s != [c for c in sheets if c is not None][k - 1]]
    assert runs == [0, 2, 1, 0], runs


def test_the_folds_of_the_resonance_are_at_the_band_edges_with_their_sides(duffing_branch):
    """Two folds where the harmonic balance puts the band edges (the third harmonic moves them
    by a few 1e-3), each with the sides the branch order gives: up to Omega_R on the stable
    upper sheet and back on the unstable middle one, then from it at Omega_L onto the stable
    lower sheet."""
    _, points, _ = duffing_branch
    low, high = harmonic_balance_band(XI33, GAMMA, E_A)
    folds = points[points["kind"] == "fold"]
    assert len(folds) == 2, points[["kind", "omega"]]
    top, bottom = folds.itertuples()
    assert abs(top.omega - high) < 5e-3, (top.omega, high)
    assert abs(bottom.omega - low) < 5e-3, (bottom.omega, low)
    assert (top.stable_before, top.stable_after) == (True, False)
    assert (bottom.stable_before, bottom.stable_after) == (False, True)
    # the critical multiplier of a fold is +1
    assert abs(top.multiplier_re - 1.0) < 1e-3 and abs(bottom.multiplier_re - 1.0) < 1e-3


@pytest.mark.parametrize("omega", [1.0, 1.1, 1.2])
def test_the_attractors_at_an_omega_are_the_outer_sheets(duffing_branch, omega):
    """Inside the band two stable orbits coexist, the harmonic balance's lower and upper roots;
    the middle one is traced but is no attractor. Outside it, the one root."""
    branches, _, study = duffing_branch
    roots = harmonic_balance_amplitudes(omega)
    expected = roots if roots.size == 1 else roots[[0, 2]]
    amplitudes = sorted(
        integrate_periods(study.mesh_field(omega), a["points"][0], n_record=1,
                          extremum_component=0, options=study.settings.options).component_max
        for a in attractors_at(study, branches, omega))
    assert len(amplitudes) == expected.size, (omega, amplitudes, roots)
    np.testing.assert_allclose(amplitudes, expected, rtol=0.02)


def test_a_sweep_sample_on_a_sheet_is_placed_there_with_its_stability(duffing_branch):
    """The membership's placement (:meth:`GearOrbitStudy.on_branch`) of an orbit on each sheet
    inside the band: stable on the outer sheets, unstable on the middle one."""
    branches, _, study = duffing_branch
    seen = set()
    for row in branches.itertuples():
        sheet = harmonic_balance_sheet(row.omega, row.d_max)
        if sheet is None or harmonic_balance_amplitudes(row.omega).size != 3:
            continue
        hit = study.on_branch(np.array([row.d, row.d_rate]), row.omega, 1)
        assert hit is not None and hit.distance < 1e-6, (row.omega, hit)
        assert hit.stable == (sheet != 1), (row.point, row.omega, sheet, hit)
        seen.add(sheet)
    assert seen == {0, 1, 2}


# ---------------------------------------------------------------- sweep._lyapunov


class FakeSpectrum:
    """The fields of `lyapunov.LyapunovSpectrum` that `sweep._lyapunov` reads."""

    def __init__(self, blocks, ok=True):
        self.block_exponents = blocks
        self.ok, self.status, self.message = ok, 0 if ok else 5, "" if ok else "boom"
        self.final_state = np.zeros(2)


def test_lyapunov_rounds_the_window_and_discards_the_first_block(monkeypatch):
    seen = {}
    blocks = np.array([[0.9, 0.0], [0.1, -1.0], [0.2, -1.0], [0.3, -1.0]])

    def fake(field, y, n_intervals, interval, n_blocks, t0, options):
        seen.update(n_intervals=n_intervals, n_blocks=n_blocks, interval=interval, t0=t0)
        return FakeSpectrum(blocks)

    monkeypatch.setattr(sweep, "lyapunov_spectrum", fake)
    field = forced_linear_oscillator(0.05, 1.0, 1.3)
    out = sweep._lyapunov(field, np.zeros(2), 12.5, n_periods=10, blocks=4, options=IntegratorOptions())
    # 10 periods rounded up to a multiple of 4 blocks; the renormalisation interval is the period
    assert seen == {"n_intervals": 12, "n_blocks": 4, "interval": field.period, "t0": 12.5}
    # the first block (0.9, the frame's alignment) is not in the mean ...
    assert out["largest"] == pytest.approx(0.2) and out["spectrum"] == pytest.approx([0.2, -1.0])
    # ... nor in the standard error: std of (0.1, 0.2, 0.3) over sqrt(3)
    assert out["largest_err"] == pytest.approx(0.1 / math.sqrt(3))
    # fewer periods than blocks, or fewer than 3 blocks, are raised to the minimum
    sweep._lyapunov(field, np.zeros(2), 0.0, n_periods=2, blocks=2, options=IntegratorOptions())
    assert seen["n_blocks"] == 3 and seen["n_intervals"] == 3


def test_lyapunov_failures_become_a_status(monkeypatch):
    field = forced_linear_oscillator(0.05, 1.0, 1.3)
    monkeypatch.setattr(sweep, "lyapunov_spectrum", lambda *a, **k: FakeSpectrum(None, ok=False))
    assert sweep._lyapunov(field, np.zeros(2), 0.0, 6, 3, IntegratorOptions())["status"] == 5
    nan_blocks = np.array([[0.0], [np.nan], [0.1]])
    monkeypatch.setattr(sweep, "lyapunov_spectrum", lambda *a, **k: FakeSpectrum(nan_blocks))
    out = sweep._lyapunov(field, np.zeros(2), 0.0, 6, 3, IntegratorOptions())
    assert out["status"] == sweep.STATUS_NONFINITE and "non-finite" in out["message"]


def test_lyapunov_of_a_damped_linear_oscillator_is_minus_zeta():
    # exact answer: both exponents -zeta; 300 periods in 10 blocks, the first one dropped
    zeta = 0.05
    field = forced_linear_oscillator(zeta, 1.0, 1.3)
    out = sweep._lyapunov(field, np.zeros(2), 0.0, 300, 10, IntegratorOptions(rtol=1e-10, atol=1e-12))
    assert out["status"] == 0
    np.testing.assert_allclose(out["spectrum"], [-zeta, -zeta], atol=2e-3)
    assert out["largest_err"] < 2e-3


# ---------------------------------------------------------------- gather_sweep: left_fit_domain


def test_gather_fills_left_fit_domain_for_system_b_only(tmp_path, repo_root):
    res = sweep.SweepResolution.from_mapping(dict(points=4, chunks=1, modes=("independent",)))
    fit_setup = tmp_path / "fit_setup.json"
    fit_setup.write_text(json.dumps({"best": {"method": "discrete", "half_width": 3.0, "n_intervals": 600}}))

    def part(system, max_abs_d, status):
        records = []
        for i, (d, s) in enumerate(zip(max_abs_d, status)):
            base = {"case": "paper", "system": system, "mode": "independent", "direction": "none",
                    "point_index": i, "omega": 0.5 + i}
            rec = sweep.failed_record(s, "failed", np.zeros(6)) if s else point_fields(0.5 + i, d)
            records.append({**base, **rec})
        path = tmp_path / f"{system}.parquet"
        io.write_parquet(path, sweep.records_frame(records))
        return path

    # the case's b is 1, so B = 3: 3.5 leaves, 3.0 (on the edge) and 2.9 do not, a failed point never
    b_part = part("B", [2.9, 3.0, 3.5, 9.0], [0, 0, 0, 3])
    frame = sweep.gather_sweep(repo_root / CASE_FILE, "B", [b_part], res, tmp_path / "sweep_B.parquet",
                               fit_setup=fit_setup)
    assert frame["left_fit_domain"].tolist() == [False, False, True, False]
    assert pd.read_parquet(tmp_path / "sweep_B.parquet")["left_fit_domain"].tolist() == [False, False, True, False]
    a_part = part("A", [2.9, 3.0, 3.5, 9.0], [0, 0, 0, 0])
    frame = sweep.gather_sweep(repo_root / CASE_FILE, "A", [a_part], res, tmp_path / "sweep_A.parquet")
    assert not frame["left_fit_domain"].any()  # System A has no fit domain
    with pytest.raises(ValueError, match="`fit_setup` is required for system .B."):
        sweep.gather_sweep(repo_root / CASE_FILE, "B", [b_part], res, tmp_path / "x.parquet")


def test_a_branch_whose_corrector_converges_only_for_tiny_steps_ends_stalled():
    """The corrector of a strongly unstable orbit converges only for steps near ds_min; the
    branch must end with status ``stalled`` after ``stall_steps`` such steps, not crawl on to
    ``max_points``. Here the corrector of a straight line u = Omega is made to fail for any
    step longer than 2e-5."""
    import numpy as np

    from replicate.analysis.orbits.continuation import (
        BranchPoint, Continuation, ContinuationSettings)
    from replicate.ode import IntegratorOptions, VectorField

    settings = ContinuationSettings(omega_min=0.5, omega_max=2.0, ds=0.02, ds_min=1e-5,
                                    max_omega_step=0.005, stall_steps=30, max_points=500,
                                    tol=1e-8, options=IntegratorOptions())
    cont = Continuation(lambda omega: None, 1, settings)
    tangent = np.array([1.0, 1.0]) / np.sqrt(2.0)

    def correct(x_pred, direction):
        step = float(np.linalg.norm(x_pred - cont._last))
        if step > 2e-5:
            return None, settings.max_corrector
        x = np.array([x_pred[-1], x_pred[-1]])
        cont._last = x
        return BranchPoint(float(x[-1]), x[:-1].copy(), np.eye(1) * 5e4, tangent, 2), 2

    first = BranchPoint(1.0, np.array([1.0]), np.eye(1) * 5e4, tangent, 1)
    cont._last = first.x
    cont.correct = correct
    branch = cont.run(first)
    assert branch.status == "stalled"
    assert len(branch.points) == 31
    assert "largest multiplier modulus 5e+04" in branch.message


@pytest.mark.parametrize("system", ["A", "B"])
def test_omega_derivative_from_the_variational_equations_is_the_central_difference(case, system):
    """The corrector's ``dG/dOmega`` from the third column of the variational equations of the
    mesh equation with Omega as a state (``model.mesh_omega_field``, one integration) against
    the central difference of two more maps (the general path), with ``G`` and ``M``, at stable
    and unstable period-1 orbits and period-2 ones, in and out of contact: on System A the
    orbits that cross the kinks D = -/+ b check that the Omega column passes them unchanged (the
    saltation of a continuous field is the identity). The central difference itself is good to
    about 1e-8 here (its step 1e-6, the maps' rtol 1e-10), so the tolerance is 1e-6."""
    from replicate.analysis.orbits.continuation import Continuation
    from replicate.analysis.orbits.shooting import find_periodic_orbit

    study = GearOrbitStudy(case, system, OrbitStudySettings.from_mapping({}),
                           omega_range=(0.1, 3.0))
    cs = study.settings.continuation_settings(*study.omega_range)
    crossed = 0
    for omega, n in ((0.4, 1), (0.9, 1), (1.6, 1), (2.5, 1), (0.6, 2)):
        field_ = study.mesh_field(omega)
        start = integrate_periods(field_, np.array([1.5, 0.0]), n_transient=300, n_record=1,
                                  options=study.settings.options).final_state
        orbit = find_periodic_orbit(field_, start, n, settings=study.shooting)
        assert orbit.ok
        crossed += integrate_periods(field_, orbit.state, n_record=n,
                                     options=study.settings.options).n_events > 0
        # a point off the orbit too: the corrector linearises at its iterates, not only at orbits
        for u in (orbit.state, orbit.state + np.array([0.01, -0.02])):
            x = np.append(u, omega)
            general = Continuation(study.mesh_field, n, cs).linearise(x)
            column = Continuation(study.mesh_field, n, cs,
                                  omega_field=study.mesh_omega_field).linearise(x)
            g_fd, m_fd, d_fd = general
            g, m, d = column
            assert np.max(np.abs(g - g_fd)) <= 1e-9
            assert np.max(np.abs(m - m_fd)) <= 1e-7 * np.max(np.abs(m_fd))
            assert np.max(np.abs(d - d_fd)) <= 1e-6 * np.max(np.abs(d_fd)), (omega, n, d, d_fd)
    assert crossed >= 4


def _curve_points(xs):
    """Branch points at the rows of ``xs`` (state, Omega), tangents along the curve."""
    from replicate.analysis.orbits.continuation import BranchPoint

    tangents = np.gradient(xs, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1)[:, None]
    return [BranchPoint(omega=float(x[-1]), state=x[:-1].copy(), monodromy=np.eye(2),
                        tangent=t, corrector_iterations=2) for x, t in zip(xs, tangents)]


def test_a_branch_that_runs_round_a_closed_curve_missing_its_first_point_ends_after_one_lap():
    """A tail from the first point into a circle (a "rho"): the lap is seen when the branch is
    back at the circle's first point (not at the tail's, which it never meets again); on a plain
    circle through the first point the isola test (_closed) ends the branch, at the point where
    the lap test would have."""
    from replicate.analysis.orbits.continuation import (_LAP_MARGIN, Branch, _closed,
                                                        _lapped)

    angle = np.linspace(0.0, 2.0 * np.pi, 200, endpoint=False)
    circle = np.c_[np.cos(angle), np.sin(angle), 1.2 + 0.1 * np.sin(angle)]
    tail = np.c_[np.linspace(3.0, 1.03, 40), np.zeros(40), np.full(40, 1.2)]
    rho = np.r_[tail, circle, circle[:5]]
    points = _curve_points(rho)
    found = []
    for m in range(2, len(points) + 1):
        branch = Branch(2, points[:m])
        positions = np.array([p.x for p in branch.points])
        lap = _lapped(branch, positions)
        if lap is not None or _closed(branch):
            found.append((m, lap, _closed(branch)))
            break
    assert found, "the lap was not seen"
    m, lap, closed = found[0]
    assert not closed and len(tail) <= lap <= len(tail) + 1  # back at the circle's start
    assert m == len(tail) + len(circle) + 1  # at the first point of the second lap

    points = _curve_points(np.r_[circle, circle[:3]])
    for m in range(2, len(points) + 1):
        branch = Branch(2, points[:m])
        lap = _lapped(branch, np.array([p.x for p in branch.points]))
        if _closed(branch):
            assert lap == 0, (m, lap)  # both at the same point
            break
        assert lap is None, m
    else:
        raise AssertionError("the isola was not closed")
    assert m == len(circle) + 1 and _LAP_MARGIN > 1
