"""The compiled integrator against independent references: scipy's DOP853 at rtol 1e-12, closed
forms of a kinked (dead-zone) oscillator and of a forced linear oscillator, and convergence
orders. Also the failure statuses, argument validation, and that the kernels load from numba's
on-disk cache in a fresh process."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from replicate._numba import jit
from replicate.ode import (
    STATUS_MAX_STEPS,
    STATUS_MESSAGES,
    STATUS_NONFINITE,
    STATUS_STATE_BOUND,
    STATUS_STEP_UNDERFLOW,
    STATUS_SUCCESS,
    IntegratorOptions,
    VectorField,
    integrate_periods,
    integrate_rk4,
)
from replicate.physics.reference_systems import (
    forced_linear_oscillator,
    gear_oscillator,
    linear_oscillator_response,
    published_reference,
    reference_system,
)

TIGHT = IntegratorOptions(rtol=1e-11, atol=1e-13)
#: The Runge-Kutta pairs: the trajectory and kink tests run with each.
METHODS = pytest.mark.parametrize("method", ["dopri5", "dop853"])


def tight(method):
    return IntegratorOptions(rtol=TIGHT.rtol, atol=TIGHT.atol, method=method)


def dop853(fun, t_end, y0, t_eval):
    """scipy reference solution at rtol 1e-12 (pure-Python right-hand side)."""
    sol = solve_ivp(fun, (0.0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=t_eval)
    assert sol.success
    return sol.y.T


def lorenz_py(params):
    s, r, b = params

    def fun(t, y):
        return [s * (y[1] - y[0]), y[0] * (r - y[2]) - y[1], y[0] * y[1] - b * y[2]]

    return fun


def ueda_py(params):
    k, force = params

    def fun(t, y):
        return [y[1], -k * y[1] - y[0] ** 3 + force * math.cos(t)]

    return fun


# ---------------------------------------------------------------------------------------------
# caching: first, so that in a clean environment its subprocess fills the cache this process uses

_CACHE_PROBE = textwrap.dedent(
    """
    import json
    from replicate.ode import (field_functions, integrate_kernel, integrate_periods,
                               two_state_kernel)
    from replicate.physics.reference_systems import reference_system
    import replicate
    ueda = reference_system("ueda")
    ok = all(integrate_periods(ueda, [2.5, 0.0], n_record=2, specialise=s).ok
             for s in (False, True))
    out = {"ok": ok, "package": replicate.__file__}
    # the general kernel, and the 2-state kernel of ueda's functions (ode.two_state)
    for name, kernel in (("", integrate_kernel()),
                         ("two_state_", two_state_kernel(*field_functions(ueda)))):
        out[name + "hits"] = sum(kernel.stats.cache_hits.values())
        out[name + "misses"] = sum(kernel.stats.cache_misses.values())
    print(json.dumps(out))
    """
)


def test_kernels_load_from_cache_in_a_new_process(tmp_path, repo_root):
    # Behaviour, not wall time: a second fresh process must find the compiled kernel on disk.
    def probe(src, **env):
        out = subprocess.run([sys.executable, "-c", _CACHE_PROBE], capture_output=True,
                             text=True, check=True, cwd=tmp_path,
                             env=dict(os.environ, PYTHONPATH=str(src), **env))
        run = json.loads(out.stdout.strip().splitlines()[-1])
        assert Path(run.pop("package")).resolve().is_relative_to(src.resolve()), (src, run)
        return run

    loaded = {"ok": True, "hits": 1, "misses": 0, "two_state_hits": 1, "two_state_misses": 0}
    runs = [probe(repo_root / "src") for _ in range(2)]
    assert runs[1] == loaded, runs
    # With NUMBA_CACHE_DIR set, the kernels are cached under their path inside the package and
    # their sources' contents (ode.cache.PackageCacheLocator): a copy of the same sources at
    # another path (an installed package, .ci/check_install.sh) finds what this one compiled.
    # The copy here is checkout-shaped (what the package needs to find its data).
    import shutil

    copy = tmp_path / "elsewhere"
    for part in ("src", "data", "workflow", "pyproject.toml"):
        source = repo_root / part
        if source.is_dir():
            shutil.copytree(source, copy / part,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(source, copy / part)
    cache = os.environ.get("NUMBA_CACHE_DIR")
    if cache is None:  # the runs above used the in-tree caches: first fill a cache directory
        cache = str(tmp_path / "numba-cache")
        probe(repo_root / "src", NUMBA_CACHE_DIR=cache)
    assert probe(copy / "src", NUMBA_CACHE_DIR=cache) == loaded


def test_kernel_cache_is_keyed_on_every_file_of_the_engine(tmp_path):
    # numba checks only the file defining a kernel; the kernels inline code from every module of
    # replicate.ode, so each of them (and the compile flags in _numba.py) must be in the key
    from pathlib import Path

    import replicate._numba
    import replicate.ode
    from replicate.ode import CORE_FILES, DependencyAwareCache

    package = Path(replicate.ode.__file__).resolve().parent
    assert {str(p) for p in package.glob("*.py")} | {replicate._numba.__file__} == set(CORE_FILES)
    dependency = tmp_path / "callee.py"
    keys = []
    for text in ("x = 1\n", "x = 2\n"):
        dependency.write_text(text)
        cache = DependencyAwareCache(_cache_subject, [dependency])
        keys.append(cache._index_key(_SUBJECT_SIGNATURE, _Codegen()))
    assert keys[0] != keys[1]


def _cache_subject(x):
    return x


_SUBJECT_SIGNATURE = "(float64,)"


class _Codegen:
    """What numba's index key asks of the code generator."""

    def magic_tuple(self):
        return ("test",)


@jit
def _sign_of_first_state(t, y, p, g):
    g[0] = y[0]


def test_model_functions_are_converted_once_per_set_of_functions():
    # the kernels take a field's four functions converted once (function_values): every field
    # built from the same functions (a sweep's fields, one per Omega) shares the conversion, a
    # field with another function gets its own, and both integrate as the fields they are
    from dataclasses import replace

    from replicate.ode import function_values

    field = reference_system("ueda")
    scaled = replace(field, params=field.params * 1.01)
    with_event = replace(field, events=_sign_of_first_state, n_events=1)
    assert function_values(scaled) is function_values(field)
    assert function_values(with_event) is not function_values(field)
    plain = integrate_periods(field, [2.5, 0.0], n_record=20)
    evented = integrate_periods(with_event, [2.5, 0.0], n_record=20)
    assert plain.n_events == 0 and evented.n_events > 0
    assert np.allclose(plain.samples, evented.samples, rtol=0, atol=1e-6)


_ALLOCATION_PROBE = textwrap.dedent(
    """
    import json
    from numba.core.runtime import rtsys
    from replicate.ode import IntegratorOptions, integrate_periods, integrate_rk4
    from replicate.physics.reference_systems import reference_system
    field = reference_system("ueda")

    def allocations(run):
        run()
        before = rtsys.get_allocation_stats().alloc
        run()
        return rtsys.get_allocation_stats().alloc - before

    print(json.dumps([
        allocations(lambda: integrate_rk4(field, [2.5, 0.0], step=0.01, n_steps=n,
                                          steps_per_sample=n))
        for n in (10, 100_000)
    ] + [
        allocations(lambda: integrate_periods(field, [2.5, 0.0], n_record=1, period=period,
                                              extremum_component=0,
                                              options=IntegratorOptions(method=method)))
        for method in ("dopri5", "dop853") for period in (0.1, 1000.0)
    ]))
    """
)


def test_step_loops_do_not_allocate():
    # numba's allocation counter (enabled by NUMBA_NRT_STATS at start-up): the number of
    # allocations of a call must not grow with the number of steps it takes
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    out = subprocess.run([sys.executable, "-c", _ALLOCATION_PROBE], capture_output=True,
                         text=True, check=True, env=env)
    counts = json.loads(out.stdout.strip().splitlines()[-1])
    rk4_short, rk4_long, dopri_short, dopri_long, dop853_short, dop853_long = counts
    assert rk4_short == rk4_long > 0
    assert dopri_short == dopri_long > 0
    assert dop853_short == dop853_long > 0


# ---------------------------------------------------------------------------------------------
# trajectories against DOP853


@METHODS
def test_lorenz_matches_dop853_over_ten_time_units(method):
    field = reference_system("lorenz")
    y0 = [1.0, 1.0, 20.0]
    tr = integrate_periods(field, y0, n_record=100, period=0.1, options=tight(method))
    assert tr.ok, tr.message
    ref = dop853(lorenz_py(field.params), 10.0, y0, tr.sample_times)
    err = np.abs(tr.samples - ref).max(axis=1)
    # Errors grow like exp(0.9 t) from ~1e-11 local errors: ~1e-7 at t = 10 on an attractor of
    # size ~40; a wrong stage or weight would show up at t < 1 already.
    assert err[:10].max() < 1e-8
    assert err.max() < 1e-5


@METHODS
def test_ueda_matches_dop853_over_ten_forcing_periods(method):
    field = reference_system("ueda")
    y0 = [2.5, 0.0]
    tr = integrate_periods(field, y0, n_record=10, samples_per_period=8, options=tight(method))
    assert tr.ok, tr.message
    ref = dop853(ueda_py(field.params), 10 * field.period, y0, tr.sample_times)
    # chaotic (lambda ~ 0.1 per unit time): 10 periods amplify errors by ~e^6
    assert np.abs(tr.samples - ref).max() < 1e-6


@METHODS
def test_periodic_forced_oscillator_matches_closed_form_over_fifty_periods(method):
    zeta, force, omega = 0.05, 1.0, 1.3
    field = forced_linear_oscillator(zeta, force, omega)
    y0 = linear_oscillator_response(zeta, force, omega, 0.0)
    tr = integrate_periods(field, y0, n_record=50, samples_per_period=4, options=tight(method))
    assert tr.ok, tr.message
    exact = linear_oscillator_response(zeta, force, omega, tr.sample_times)
    assert np.abs(tr.samples - exact).max() < 1e-9
    # the samples land on the period multiples: every 4th sample is the stroboscopic one
    np.testing.assert_array_equal(tr.poincare, tr.samples[3::4])
    np.testing.assert_allclose(tr.sample_times[3::4], field.period * np.arange(1, 51),
                               rtol=1e-15)


def test_transient_is_discarded_and_window_starts_after_it():
    field = reference_system("ueda")
    full = integrate_periods(field, [2.5, 0.0], n_record=6, options=TIGHT)
    split = integrate_periods(field, [2.5, 0.0], n_transient=4, n_record=2, options=TIGHT)
    np.testing.assert_allclose(split.sample_times, full.sample_times[4:], rtol=1e-15)
    np.testing.assert_allclose(split.samples, full.samples[4:], rtol=0, atol=1e-12)


def observed_order(method, rtols):
    """``(order, proportionality)``: slopes of log error vs log steps and vs log rtol at the end
    of 5 periods of a forced linear oscillator (closed form), one run per tolerance."""
    zeta, force, omega = 0.05, 1.0, 1.3
    field = forced_linear_oscillator(zeta, force, omega)
    t_end = 5 * field.period
    y0 = linear_oscillator_response(zeta, force, omega, 0.0)
    exact = linear_oscillator_response(zeta, force, omega, t_end)
    steps, errors = [], []
    for rtol in rtols:
        tr = integrate_periods(field, y0, n_record=1, period=t_end,
                               options=IntegratorOptions(rtol=rtol, atol=rtol * 1e-3,
                                                         method=method))
        steps.append(tr.n_steps)
        errors.append(np.abs(tr.final_state - exact).max())
    order = -np.polyfit(np.log(steps), np.log(errors), 1)[0]
    proportionality = np.polyfit(np.log(rtols), np.log(errors), 1)[0]
    return order, proportionality, steps, errors


def test_observed_order_of_dop853():
    # the 8th-order pair on the same problem: error ~ steps^-8 (from rtol 1e-5 down to 1e-12,
    # before rounding errors take over)
    order, proportionality, steps, errors = observed_order(
        "dop853", (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12))
    assert 7.3 < order < 8.7, (order, steps, errors)
    assert 0.85 < proportionality < 1.15, (proportionality, errors)


def test_observed_order_of_dopri5_and_tolerance_proportionality():
    # A smooth non-chaotic problem with a closed form: the error is not scrambled by
    # sign cancellations as in a chaotic one (Lorenz gives scattered points around order ~4.3).
    order, proportionality, steps, errors = observed_order(
        "dopri5", (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11))
    # 5th-order method with local extrapolation: error ~ steps^-5 (measured 5.03)
    assert 4.6 < order < 5.4, (order, steps, errors)
    # the global error follows the tolerance (measured slope 1.02)
    assert 0.9 < proportionality < 1.1, (proportionality, errors)


def test_rk4_is_fourth_order():
    field = reference_system("ueda")
    period = field.period
    ref = dop853(ueda_py(field.params), 2 * period, [2.5, 0.0], [2 * period])[-1]
    errors = []
    for m in (400, 800, 1600):
        tr = integrate_rk4(field, [2.5, 0.0], step=period / m, n_steps=2 * m,
                           steps_per_sample=m)
        assert tr.ok, tr.message
        np.testing.assert_allclose(tr.sample_times, [period, 2 * period], rtol=1e-14)
        np.testing.assert_array_equal(tr.samples[-1], tr.final_state)
        errors.append(np.abs(tr.final_state - ref).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.7) & (orders < 4.3)), (orders, errors)


# ---------------------------------------------------------------------------------------------
# kinks: event location, extrema and time inside, against the dead-zone oscillator's closed form
#
# Undamped and unforced (x'' + f_PL(x) = 0, gap |x| < b), from x = 0 with speed v0 > 0: free
# flight to x = b at t = b / v0, a half oscillation of duration pi in contact (maximum b + v0 at
# its middle), free flight back across the gap (2 b / v0), a half oscillation at -b, and so on.

V0 = 0.7
B = 1.0


def dead_zone_crossings(count):
    times = [B / V0]
    while len(times) < count:
        times.append(times[-1] + (math.pi if len(times) % 2 == 1 else 2 * B / V0))
    return np.array(times)


def unforced_dead_zone():
    return gear_oscillator(0.0, 0.0, 0.0, 0.0, B)


@METHODS
def test_event_crossings_match_closed_form(method):
    field = unforced_dead_zone()
    crossings = dead_zone_crossings(40)
    tr = integrate_periods(field, [0.0, V0], n_record=40, period=1.0, max_events=100,
                           options=IntegratorOptions(rtol=1e-12, atol=1e-14, method=method))
    assert tr.ok, tr.message
    m = tr.n_logged_events
    assert m == np.searchsorted(crossings, 40.0) == tr.n_events
    assert tr.n_events_unconverged == 0
    # the first crossing ends an exact free flight: only the location error is left
    assert abs(tr.event_times[0] - crossings[0]) < 1e-13
    # later ones carry the integration error of the contact phases (rtol 1e-12)
    assert np.abs(tr.event_times - crossings[:m]).max() < 1e-9
    # codes: +1 = x - b became positive, -1 negative, -2 = x + b became negative, +2 positive
    np.testing.assert_array_equal(tr.event_codes, np.resize([1, -1, -2, 2], m))


@METHODS
def test_event_location_keeps_the_order_of_the_method(method):
    # The same kinked field without its event functions lets steps straddle the kinks.
    located = unforced_dead_zone()
    blind = VectorField(rhs=located.rhs, jac=located.jac, n_state=2, params=located.params)
    crossings = dead_zone_crossings(9)
    # in the gap after 8 crossings, in free flight upwards from x = -b left at crossings[7]
    t_end = 0.5 * (crossings[7] + crossings[8])
    exact_x = -B + V0 * (t_end - crossings[7])
    options = IntegratorOptions(rtol=1e-10, atol=1e-12, method=method)
    err = {}
    for name, field in (("located", located), ("blind", blind)):
        tr = integrate_periods(field, [0.0, V0], n_record=1, period=t_end, options=options)
        assert tr.ok, tr.message
        err[name] = abs(tr.final_state[0] - exact_x) + abs(tr.final_state[1] - V0)
    assert err["located"] < 1e-8
    assert err["blind"] > 10 * err["located"], err


@METHODS
def test_local_maxima_from_dense_output_match_closed_form(method):
    field = unforced_dead_zone()
    cycle = 2 * (math.pi + 2 * B / V0)
    for rtol, tol_value in ((1e-8, 1e-7), (1e-12, 1e-11)):
        tr = integrate_periods(field, [0.0, V0], n_record=60, period=1.0, extremum_component=0,
                               options=IntegratorOptions(rtol=rtol, atol=1e-14, method=method))
        assert tr.ok, tr.message
        expected_times = B / V0 + math.pi / 2 + cycle * np.arange(tr.n_maxima)
        assert tr.n_maxima == np.searchsorted(B / V0 + math.pi / 2 + cycle * np.arange(10), 60)
        assert np.abs(tr.maxima_values - (B + V0)).max() < tol_value
        # a maximum is flat: its time is known to about sqrt(value error)
        assert np.abs(tr.maxima_times - expected_times).max() < 30 * math.sqrt(tol_value)
        assert abs(tr.component_max - (B + V0)) < tol_value
        assert abs(tr.component_min + (B + V0)) < tol_value


@METHODS
def test_time_inside_the_gap_matches_closed_form(method):
    field = unforced_dead_zone()
    window = (10.0, 50.0)
    tr = integrate_periods(field, [0.0, V0], n_transient=10, n_record=40, period=1.0,
                           inside_signs=[-1, 1],
                           options=IntegratorOptions(rtol=1e-12, atol=1e-14, method=method))
    assert tr.ok, tr.message
    # inside intervals: [0, t1], [t2, t3], [t4, t5], ... from the closed-form crossings
    c = dead_zone_crossings(40)
    starts = np.concatenate([[0.0], c[1::2]])
    ends = c[0::2]
    inside = sum(max(0.0, min(e, window[1]) - max(s, window[0])) for s, e in zip(starts, ends))
    assert abs(tr.inside_fraction - inside / (window[1] - window[0])) < 1e-10


def test_observables_are_extremes_over_step_end_points():
    field = unforced_dead_zone()  # observable: contact force f_PL(x), maximum V0 exactly
    tr = integrate_periods(field, [0.0, V0], n_record=30, period=1.0,
                           options=IntegratorOptions(rtol=1e-10, atol=1e-13))
    assert tr.ok, tr.message
    # sampled at step ends (a step is ~0.02 here): below the true maximum, within ~h^2
    assert V0 - 1e-3 < tr.observable_max[0] <= V0 + 1e-9
    assert -V0 - 1e-9 <= tr.observable_min[0] < -V0 + 1e-3


# ---------------------------------------------------------------------------------------------
# failures end the trajectory with a status, never an exception


@jit
def _blow_up(t, y, p, dydt):
    dydt[0] = y[0] * y[0]


@jit
def _nan_after_one(t, y, p, dydt):
    dydt[0] = math.sqrt(1.0 - t)


@jit
def _relay(t, y, p, dydt):
    dydt[0] = -1.0 if y[0] > 0.0 else 1.0


@jit
def _scalar_jac(t, y, p, jac):
    jac[0, 0] = 0.0


def scalar_field(rhs):
    return VectorField(rhs=rhs, jac=_scalar_jac, n_state=1, params=np.zeros(1))


def test_state_bound_ends_the_trajectory_at_the_blow_up():
    tr = integrate_periods(scalar_field(_blow_up), [1.0], n_record=4, period=0.5,
                           options=IntegratorOptions(state_bound=1e6))
    assert tr.status == STATUS_STATE_BOUND
    assert STATUS_MESSAGES[STATUS_STATE_BOUND] in tr.message
    assert 1.0 - 1e-5 < tr.t_final < 1.0  # y = 1 / (1 - t) reaches 1e6 at t = 1 - 1e-6
    assert tr.n_samples == 1 and np.isnan(tr.samples[1:]).all()
    assert np.isfinite(tr.final_state).all() and abs(tr.final_state[0]) <= 1e6


def test_non_finite_field_ends_with_nonfinite_status():
    tr = integrate_periods(scalar_field(_nan_after_one), [0.0], n_record=2, period=1.0)
    assert tr.status == STATUS_NONFINITE
    assert abs(tr.t_final - 1.0) < 1e-6
    assert np.isfinite(tr.final_state).all()


def test_unresolvable_discontinuity_ends_with_step_underflow():
    tr = integrate_periods(scalar_field(_relay), [1.0], n_record=1, period=2.0,
                           options=IntegratorOptions(min_step=1e-10))
    assert tr.status == STATUS_STEP_UNDERFLOW
    assert abs(tr.t_final - 1.0) < 1e-6


def test_max_steps_ends_with_status():
    tr = integrate_periods(reference_system("lorenz"), [1.0, 1.0, 20.0], n_record=1,
                           period=10.0, options=IntegratorOptions(max_steps=5))
    assert tr.status == STATUS_MAX_STEPS and tr.n_steps == 5
    assert not tr.ok and tr.t_final < 10.0


def test_rk4_reports_state_bound():
    # the bound is checked at every sample (here every step)
    tr = integrate_rk4(scalar_field(_blow_up), [1.0], step=1e-3, n_steps=2000,
                       steps_per_sample=1, state_bound=1e6)
    assert tr.status == STATUS_STATE_BOUND
    assert tr.t_final < 1.0 + 1e-2
    assert tr.n_samples == tr.n_steps - 1 and np.isnan(tr.samples[tr.n_samples :]).all()


def test_status_messages_cover_every_status():
    codes = [STATUS_SUCCESS, STATUS_MAX_STEPS, STATUS_STEP_UNDERFLOW, STATUS_NONFINITE,
             STATUS_STATE_BOUND]
    assert sorted(STATUS_MESSAGES) == sorted(codes) and len(set(codes)) == len(codes)


# ---------------------------------------------------------------------------------------------
# bad input: ValueError naming the argument


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"n_record": -1}, "n_record"),
        ({"n_record": 1, "samples_per_period": 0}, "samples_per_period"),
        ({"n_record": 1, "extremum_component": 2}, "extremum_component"),
        ({"n_record": 1, "inside_signs": [1, 2]}, "inside_signs"),
        ({"n_record": 1, "period": -1.0}, "period"),
        ({"n_record": 1, "options": "tight"}, "options"),
    ],
)
def test_integrate_periods_rejects_bad_arguments(kwargs, name):
    field = gear_oscillator(0.05, 0.1, 0.1, 1.0, 1.0)
    with pytest.raises(ValueError, match=f"`{name}`"):
        integrate_periods(field, [0.0, 0.0], **kwargs)


def test_bad_state_options_and_fields_are_rejected():
    field = reference_system("ueda")
    with pytest.raises(ValueError, match="`y0`"):
        integrate_periods(field, [1.0, 2.0, 3.0], n_record=1)
    with pytest.raises(ValueError, match="`y0`"):
        integrate_periods(field, [math.nan, 0.0], n_record=1)
    with pytest.raises(ValueError, match="`period`"):
        integrate_periods(reference_system("lorenz"), [1.0, 1.0, 1.0], n_record=1)
    with pytest.raises(ValueError, match="`rtol`"):
        IntegratorOptions(rtol=0.0)
    with pytest.raises(ValueError, match="`max_steps`"):
        IntegratorOptions(max_steps=1.5)
    with pytest.raises(ValueError, match=r"`method` must be one of \('dopri5', 'dop853'\)"):
        IntegratorOptions(method="DOP853")
    with pytest.raises(ValueError, match="`rhs`"):
        VectorField(rhs=lambda t, y, p, d: None, jac=_scalar_jac, n_state=1, params=[0.0])
    with pytest.raises(ValueError, match="`n_state`"):
        VectorField(rhs=_relay, jac=_scalar_jac, n_state=0, params=[0.0])
    with pytest.raises(ValueError, match="`step`"):
        integrate_rk4(field, [2.5, 0.0], step=0.0, n_steps=1)


def test_published_reference_names_are_checked():
    with pytest.raises(ValueError, match="`name`"):
        published_reference("henon")
