"""Events marked on the dense output (``IntegratorOptions(event_mode="mark")``) against the
closed form of the undamped linear oscillator ``x'' + x = 0`` from ``(x, v) = (0, 1)``:
``x = sin t``, which is smooth across the surfaces ``x = -/+ b``. It crosses ``x = b`` at
``asin b`` and ``pi - asin b`` and ``x = -b`` at ``pi + asin b`` and ``2 pi - asin b`` (every
period ``2 pi``), and spends ``4 asin b`` of each period inside ``|x| < b``.

A marked crossing keeps the step that contains it, so the steps must be those of the same field
without events; the crossing times, the event codes and the time inside must still match the
closed form to the accuracy of the dense output. The 2-state kernel against the general one in
this mode is in ``test_two_state.py``; the sweeps' use of it on the smooth backlash fields in
``tests/unit/test_sweep_mesh.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from replicate._numba import jit
from replicate.ode import IntegratorOptions, VectorField, integrate_periods
from replicate.physics.reference_systems import linear_oscillator_jac, linear_oscillator_rhs

METHODS = pytest.mark.parametrize("method", ["dopri5", "dop853"])
PERIOD = 2.0 * math.pi


@jit
def band_events(t, y, p, g):
    g[0] = y[0] - p[3]
    g[1] = y[0] + p[3]


def oscillator(b: float, events: bool = True) -> VectorField:
    """``x'' + x = 0`` (the forced linear oscillator's field with no damping and no force) with
    the events ``x - b`` and ``x + b`` (or none)."""
    extra = {"events": band_events, "n_events": 2} if events else {}
    return VectorField(rhs=linear_oscillator_rhs, jac=linear_oscillator_jac, n_state=2,
                       params=np.array([0.0, 0.0, 1.0, b]), period=PERIOD, **extra)


def closed_form_crossings(b: float, periods: int) -> tuple[np.ndarray, np.ndarray]:
    """Crossing times of ``x = sin t`` and their codes (+1: ``x - b`` became positive, -1
    negative, -2: ``x + b`` became negative, +2 positive) over ``periods`` periods."""
    a = math.asin(b)
    one = np.array([a, math.pi - a, math.pi + a, PERIOD - a])
    times = (one[None, :] + PERIOD * np.arange(periods)[:, None]).ravel()
    return times, np.resize([1, -1, -2, 2], times.size)


def run(b, method, rtol, mode="mark", **kw):
    settings = dict(n_record=20, max_events=200, inside_signs=[-1, 1],
                    options=IntegratorOptions(rtol=rtol, atol=1e-3 * rtol, method=method,
                                              event_mode=mode))
    return integrate_periods(oscillator(b), [0.0, 1.0], **{**settings, **kw})


@METHODS
@pytest.mark.parametrize("rtol, tol_time", [(1e-7, 3e-6), (1e-10, 1e-8)])
def test_marked_crossings_match_closed_form(method, rtol, tol_time):
    tr = run(0.5, method, rtol)
    assert tr.ok, tr.message
    times, codes = closed_form_crossings(0.5, 20)
    assert tr.n_events == tr.n_logged_events == times.size
    np.testing.assert_array_equal(tr.event_codes, codes)
    assert np.abs(tr.event_times - times).max() < tol_time
    assert tr.n_events_unconverged == 0
    assert abs(tr.inside_fraction - 4.0 * math.asin(0.5) / PERIOD) < tol_time


@METHODS
def test_marking_keeps_the_steps_of_a_run_without_events(method):
    options = IntegratorOptions(rtol=1e-8, atol=1e-11, method=method, event_mode="mark")
    marked = integrate_periods(oscillator(0.5), [0.0, 1.0], n_record=20, inside_signs=[-1, 1],
                               extremum_component=0, options=options)
    blind = integrate_periods(oscillator(0.5, events=False), [0.0, 1.0], n_record=20,
                              extremum_component=0, options=options)
    landed = run(0.5, method, 1e-8, mode="land", extremum_component=0)
    assert marked.ok and blind.ok and landed.ok
    np.testing.assert_array_equal(marked.poincare, blind.poincare)
    np.testing.assert_array_equal(marked.maxima_times, blind.maxima_times)
    assert marked.n_steps == blind.n_steps and marked.n_rejected == blind.n_rejected
    assert marked.n_events == landed.n_events == 80
    # marking costs at most DOP853's three dense-output evaluations per crossing (DOPRI5's
    # dense output is free); landing re-takes at least one step of 6 or 12 stages per crossing
    extra = 0 if method == "dopri5" else 3
    assert marked.n_rhs - blind.n_rhs <= extra * 80
    assert landed.n_rhs - blind.n_rhs >= 6 * 80


@METHODS
def test_only_the_recorded_window_logs_its_marked_crossings(method):
    # 3 periods of transient, then 5 recorded: the window [6 pi, 16 pi] holds 20 crossings
    tr = run(0.5, method, 1e-10, n_transient=3, n_record=5)
    assert tr.ok, tr.message
    times, codes = closed_form_crossings(0.5, 8)
    window = times > 3 * PERIOD
    assert tr.n_logged_events == 20 and tr.n_events == 32
    np.testing.assert_array_equal(tr.event_codes, codes[window])
    assert np.abs(tr.event_times - times[window]).max() < 1e-8
    assert abs(tr.inside_fraction - 1.0 / 3.0) < 1e-8  # 4 asin(1/2) / (2 pi)


@METHODS
def test_a_start_on_a_surface_is_marked_at_the_start(method):
    # x = sin(t + 5 pi / 6): on x = b = 1/2 at t = 0, moving down into the band
    start = integrate_periods(oscillator(0.5), [0.5, -math.sqrt(0.75)], n_record=2,
                              max_events=20, inside_signs=[-1, 1],
                              options=IntegratorOptions(rtol=1e-10, atol=1e-13, method=method,
                                                        event_mode="mark"))
    assert start.ok, start.message
    assert start.event_times[0] == 0.0 and start.event_codes[0] == -1
    shift = 5.0 * math.pi / 6.0  # the same orbit as from (0, 1), shifted in time
    times, codes = closed_form_crossings(0.5, 3)
    # the crossings strictly inside (0, 4 pi); the last one is at the end of the run
    inner = (times > shift + 1e-6) & (times < shift + 2 * PERIOD - 1e-6)
    later = times[inner] - shift
    assert start.n_logged_events in (later.size + 1, later.size + 2)
    np.testing.assert_allclose(start.event_times[1:1 + later.size], later, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(start.event_codes[1:1 + later.size], codes[inner])
    assert abs(start.inside_fraction - 1.0 / 3.0) < 1e-8


@METHODS
def test_two_crossings_inside_one_step_are_marked_in_time_order(method):
    # |x| < 1e-4 is crossed in 2e-4 time units, far less than a step at rtol 1e-5 (~0.1-0.3)
    b = 1e-4
    tr = run(b, method, 1e-5)
    blind = integrate_periods(oscillator(b, events=False), [0.0, 1.0], n_record=20,
                              options=IntegratorOptions(rtol=1e-5, atol=1e-8, method=method))
    assert tr.ok, tr.message
    # the steps of the run without events (0.1-0.3 long): a passage of 2e-4 lies inside one of
    # them unless a step ends in it, a chance of about 1e-3 per passage
    assert tr.n_steps == blind.n_steps
    times, codes = closed_form_crossings(b, 20)
    assert tr.n_events == times.size
    # x = sin t crosses 0 upwards (-b, then +b), then downwards (+b, then -b)
    np.testing.assert_array_equal(tr.event_codes, codes)
    assert np.all(np.diff(tr.event_times) > 0.0)
    # each time to within the integration's own phase error at rtol 1e-5 (6-7e-5 after 20
    # periods), each passage through the band (codes -1 then -2, or +2 then +1) to 1e-3 of it
    assert np.abs(tr.event_times - times).max() < 2e-4
    passages = np.diff(tr.event_times)[1::2]
    np.testing.assert_allclose(passages, 2.0 * math.asin(b), rtol=1e-3)
    # the time inside is added piece by piece between the marked crossings: [0, t_1], then
    # [t_2, t_3], [t_4, t_5], ... and [t_80, end], where t_80 is a crossing into the band
    t_end = 20 * PERIOD
    c = tr.event_times
    inside = c[0] + np.sum(c[2::2] - c[1:-1:2]) + (t_end - c[-1])
    assert tr.inside_fraction == pytest.approx(inside / t_end, rel=1e-9)
    assert tr.inside_fraction == pytest.approx(4.0 * math.asin(b) / PERIOD, rel=2e-2)


def test_event_mode_is_checked():
    with pytest.raises(ValueError, match="event_mode.*'land', 'mark'.*'snap'"):
        IntegratorOptions(event_mode="snap")
