"""The adaptive transient (``replicate.analysis.adaptive_transient``,
``sweep_resolution.transient``) against answers known without it.

* The stop test on sequences whose behaviour is written down: a settled period-2 section stops
  at 2; a section creeping by half the tolerance per period, one converging to period 1 through
  a multiplier near -1 (where it repeats after 2 periods long before it does after 1) and an
  irregular one do not stop, unless, for the converging one, it stays period-2 at the classifier's
  tolerance until the full length (the geometric decay, computed here in closed form).
* On reference fields with closed-form answers (``replicate.physics.reference_systems``): the forced
  linear oscillator stops at period 1 on its closed-form steady state, long before the full
  length; the linear system with a Floquet multiplier -0.998 converges to its unique period-1
  orbit with a period-2 repeat far ahead of the period-1 one, and must not stop at period 2.
* On System A and B points covering period 1, 2, 5 and chaos: the adaptive and the fixed
  transient give the same class and period; the period-2 point's record lies on the orbit that
  shooting (Newton on the stroboscopic map) finds, and ``fixed`` is the path as it was (the
  point of a transient too short to adapt is bitwise the fixed one); a continuation sweep is
  the fixed one bit for bit but for the unresolved points it extends.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from helpers import CI_SWEEP_SETTINGS

from replicate.analysis import sweep
from replicate.analysis.adaptive_transient import adaptive_transient, settled_period, window_periods
from replicate.analysis.classify import detect_period
from replicate.analysis.orbits.shooting import ShootingSettings, find_periodic_orbit
from replicate.ode import IntegratorOptions, integrate_periods
from replicate.physics.case_loading import load_case
from replicate.physics.model import mesh_field_from
from replicate.physics.reference_systems import (floquet_normal_form, forced_linear_oscillator,
                                                 linear_oscillator_response)

STOP_RTOL, PERIOD_RTOL = 1e-5, 1e-3
OPTIONS = IntegratorOptions(rtol=1e-9, atol=1e-11)


def test_a_settled_period_two_section_stops_at_two():
    i = np.arange(16)
    s = 1.0 + 0.3 * (-1.0) ** i + 1e-8 * np.sin(i)
    assert settled_period(s, 1.3, 64, STOP_RTOL, PERIOD_RTOL, windows_left=100) == 2


def test_a_creeping_section_does_not_stop():
    # repeats after one period to half of eps, but moves by 4 eps per window of 8
    s = 1.0 + 0.5 * STOP_RTOL * np.arange(16)
    assert np.max(np.abs(np.diff(s))) < STOP_RTOL
    assert settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, windows_left=1) == 0


def test_a_drift_below_eps_per_window_stops_only_if_it_stays_below_eps_to_the_full_length():
    # moves by eps / 10 per window of 8: 10 windows more would move it by eps
    s = 1.0 + STOP_RTOL / 80 * np.arange(16)
    assert settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, windows_left=5) == 1
    assert settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, windows_left=20) == 0


def test_convergence_through_a_multiplier_near_minus_one_stops_only_where_the_class_holds():
    """s_i = 1 + a mu^i with mu = -0.9999: after 2 periods it repeats to a (1 - mu^2) =
    2e-4 a, after 1 to 2 a. Period 2 is the classifier's answer after k more periods as long as
    2 a |mu|^k > PERIOD_RTOL: the stop must be consistent with that, whatever windows_left."""
    mu, a, w = -0.9999, 0.01, 8
    s = 1.0 + a * mu ** np.arange(2 * w)
    assert np.max(np.abs(s[2:] - s[:-2])) < STOP_RTOL  # a strict period-2 repeat ...
    for windows_left in (1, 10, 100, 1000, 3000, 10000):
        later = 2 * a * abs(mu) ** (2 * w + windows_left * w)  # r_1 at the full length
        n = settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, windows_left)
        if n:
            assert n == 2 and later > PERIOD_RTOL, windows_left
    # ... which settles with one window left, and not with many
    assert settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, 1) == 2
    assert settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, 10000) == 0


def test_an_irregular_section_does_not_stop():
    s = np.random.default_rng(1).uniform(-1.0, 1.0, 64)
    assert settled_period(s, 1.0, 64, STOP_RTOL, PERIOD_RTOL, 1) == 0


def test_stop_test_bad_input():
    with pytest.raises(ValueError, match="2 W samples"):
        settled_period(np.zeros(5), 1.0, 4, STOP_RTOL, PERIOD_RTOL, 1)
    with pytest.raises(ValueError, match=r"`stop_rtol` must be in \(0, period_rtol"):
        settled_period(np.zeros(4), 1.0, 4, PERIOD_RTOL, PERIOD_RTOL, 1)


def run(field_, z0, full, window=8):
    return adaptive_transient(field_, z0, 0.0, max_periods=full, window=window, max_period=64,
                              stop_rtol=STOP_RTOL, period_rtol=PERIOD_RTOL, full_periods=full,
                              options=OPTIONS)


def test_the_forced_linear_oscillator_stops_at_period_one_on_its_closed_form_response():
    zeta, forcing, omega = 0.05, 1.0, 0.8
    field_ = forced_linear_oscillator(zeta, forcing, omega)
    settled = run(field_, np.array([2.0, 0.0]), full=2000)
    # the free motion decays like exp(-zeta t): to 1e-5 of the response after about 230 units
    assert settled.ok and settled.period == 1
    assert settled.periods * field_.period < 600.0
    exact = linear_oscillator_response(zeta, forcing, omega, settled.t)
    amplitude = np.max(np.abs(linear_oscillator_response(zeta, forcing, omega,
                                                         np.linspace(0, field_.period, 50))))
    assert np.max(np.abs(settled.z - exact)) <= 2 * STOP_RTOL * amplitude


def record_period(field_, z, t, n_transient=0):
    record = integrate_periods(field_, z, n_transient=n_transient, n_record=128, t0=t,
                               extremum_component=0, options=OPTIONS)
    amplitude = max(abs(record.component_max), abs(record.component_min))
    return detect_period(record.poincare[:, 0], amplitude, 64, PERIOD_RTOL)


@pytest.mark.parametrize("full", [3000, 8000])
def test_a_multiplier_near_minus_one_is_classified_as_after_the_full_transient(full):
    """x' = A(t) x + forcing with monodromy diag(-exp(l1 T), -exp(l2 T)), exp(l1 T) = 0.998:
    one period-1 orbit (closed form: a linear system), approached with alternating sign. Its
    samples repeat after 2 periods (residual a |mu|^i (1 - mu^2)) long before they do after 1
    (2 a |mu|^i): a record after 3000 periods still reads period 2, after 8000 period 1. The
    adaptive transient must give the full transient's answer in both cases."""
    omega, omega_c = 1.0, 1.2
    period = 2 * math.pi / omega
    growth = math.log(0.998) / period / (omega - omega_c)
    field_ = floquet_normal_form(growth, omega_c, -0.5, 0.0, 1, 1.0, omega)
    z0 = np.array([0.5, 0.0])
    fixed = record_period(field_, z0, 0.0, n_transient=full)
    assert fixed == {3000: 2, 8000: 1}[full]
    settled = run(field_, z0, full=full)
    assert settled.ok
    assert record_period(field_, settled.z, settled.t) == fixed


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / "data/cases/paper.yaml")


RESOLUTION = sweep.SweepResolution.from_mapping(CI_SWEEP_SETTINGS)
#: System A period 1, 2, 8 (in the doubling cascade), chaotic and period 5 (its window); System
#: B period 1 and near its doubling (tests/unit/test_sweep_mesh.py)
POINTS = [("A", 0.5), ("A", 0.8), ("A", 0.9), ("A", 1.0), ("A", 1.11), ("B", 1.11), ("B", 2.0)]


@pytest.fixture(scope="module")
def both(case):
    return {pt: {mode: sweep.independent_point(case, *pt, replace(RESOLUTION, transient=mode))
                 for mode in ("fixed", "adaptive")} for pt in POINTS}


@pytest.mark.parametrize("system, omega", POINTS)
def test_the_adaptive_transient_gives_the_fixed_ones_class_and_period(both, system, omega):
    fixed, adaptive = both[system, omega]["fixed"], both[system, omega]["adaptive"]
    assert fixed["status"] == adaptive["status"] == 0
    assert (adaptive["motion_class"], adaptive["period"]) == (fixed["motion_class"],
                                                              fixed["period"])
    err = math.hypot(fixed["largest_lyapunov_err"], adaptive["largest_lyapunov_err"])
    assert abs(fixed["largest_lyapunov"] - adaptive["largest_lyapunov"]) <= max(err, 1e-4)


def test_periodic_points_end_their_transient_early(case, both):
    """All but the period-8 point in System A's doubling cascade (Omega 0.9), whose multipliers
    are close to the unit circle: it settles too slowly to stop before the full length."""
    for (system, omega), results in both.items():
        if results["fixed"]["motion_class"] != "periodic" or (system, omega) == ("A", 0.9):
            continue
        field_ = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
        full = sweep.point_transient_periods(omega, RESOLUTION, handed_over=False)
        outcome = sweep.mesh_outcome(field_, sweep.initial_state(case, field_, system), full,
                                     RESOLUTION, sweep.ClassificationThresholds.from_mapping({}),
                                     mesh_initial_state=sweep.mesh_start(case, field_, system))
        assert outcome["transient_periods"] < full, (system, omega)
        assert outcome["d_samples"] == results["adaptive"]["poincare_d"]


def test_the_period_two_record_lies_on_the_orbit_shooting_finds(case, both):
    adaptive = both["A", 0.8]["adaptive"]
    assert (adaptive["motion_class"], adaptive["period"]) == ("periodic", 2)
    field_ = sweep._at_omega(sweep.sweep_field(case, "A", 1.0), 0.8)
    mesh = mesh_field_from(field_)
    z_end = np.asarray(adaptive["mesh_final_state"])
    orbit = find_periodic_orbit(mesh, z_end, 2, settings=ShootingSettings(tol=1e-10,
                                                                          options=OPTIONS))
    assert orbit.ok
    on_orbit = integrate_periods(mesh, orbit.state, n_record=2, options=OPTIONS).poincare[:, 0]
    # the record's last two samples (the orbit's two phases, the last one at the end state)
    d = np.asarray(adaptive["poincare_d"])
    assert np.max(np.abs(d[-2:] - on_orbit)) <= 10 * STOP_RTOL * adaptive["max_abs_d"]
    # and a true period 2: its two phases are apart by far more than the classifier's tolerance
    assert abs(on_orbit[1] - on_orbit[0]) > PERIOD_RTOL * adaptive["max_abs_d"]


def test_a_point_whose_transient_cannot_adapt_is_the_fixed_point_bitwise(case):
    """A transient shorter than two windows runs the fixed path: a point it resolves is the
    fixed point bit for bit (an unresolved one would be extended)."""
    thresholds = sweep.ClassificationThresholds.from_mapping({})
    for system, omega in (("A", 0.5), ("B", 2.0)):
        field_ = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
        window = window_periods(field_.period, RESOLUTION.transient_window_periods,
                                RESOLUTION.transient_window_time)
        y0 = sweep.initial_state(case, field_, system)
        z0 = sweep.mesh_start(case, field_, system)
        short = [sweep.simulate_point(field_, y0, 2 * window - 1,
                                      replace(RESOLUTION, transient=m), thresholds,
                                      mesh_initial_state=z0) for m in ("fixed", "adaptive")]
        assert short[0]["motion_class"] == "periodic", (system, omega)
        assert short[0] == short[1], (system, omega)


def test_transient_settings_are_validated_and_their_defaults_are_the_schemas(repo_root, case):
    import yaml

    with pytest.raises(ValueError, match=r"key `transient` has bad value 'short': must be one of 'adaptive', 'fixed'"):
        sweep.SweepResolution.from_mapping(dict(transient="short"))
    with pytest.raises(ValueError, match="key `transient_stop_rtol` has bad value 0.0: must be > 0"):
        sweep.SweepResolution.from_mapping(dict(transient_stop_rtol=0.0))
    with pytest.raises(ValueError, match="key `transient_window_periods` has bad value 1: must be >= 2"):
        sweep.SweepResolution.from_mapping(dict(transient_window_periods=1))
    with pytest.raises(ValueError, match="key `transient_stop_continuation` has bad value 'no': must be true or false"):
        sweep.SweepResolution.from_mapping(dict(transient_stop_continuation="no"))
    with pytest.raises(ValueError, match="key `transient_stop_rtol`.*period_rtol"):
        sweep.check_sweep_settings(case, dict(transient_stop_rtol=1e-3))
    schema = yaml.safe_load((repo_root / "workflow/schemas/config.schema.yaml").read_text())
    properties = schema["$defs"]["sweep_resolution"]["properties"]
    resolution = sweep.SweepResolution.from_mapping({})
    for key in ("transient", "transient_window_periods", "transient_window_time",
                "transient_stop_rtol", "transient_cap_time", "transient_stop_continuation"):
        assert getattr(resolution, key) == properties[key]["default"], key
    assert resolution.transient == "adaptive"


def test_a_continuation_sweep_is_the_fixed_ones_but_for_its_extended_unresolved_points(case):
    """transient_stop_continuation off (the default): a continuation sweep's transients end no
    earlier, and an extended point hands on the state of its full-length record, so every
    point the fixed transient resolves is bitwise the fixed sweep's."""
    resolution = replace(RESOLUTION, points=40)
    rows = {mode: sweep.run_points(case, "A", list(range(40)), replace(resolution, transient=mode),
                                   mode="continuation", direction="up")
            for mode in ("fixed", "adaptive")}
    fixed, adaptive = rows["fixed"], rows["adaptive"]
    resolved = fixed["motion_class"] != "unresolved"
    for column in ("poincare_d", "motion_class", "period", "largest_lyapunov", "max_abs_d",
                   "contact_loss_fraction"):
        assert fixed.loc[resolved, column].tolist() == adaptive.loc[resolved, column].tolist()
    assert (adaptive["motion_class"] == "unresolved").sum() <= (~resolved).sum()
