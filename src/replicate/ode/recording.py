"""A recorded window (state mode): :func:`open_window` starts it, and every accepted step of
:func:`replicate.ode.stepper.advance` then folds into the recorder the end value of one state
component, the model's observables, the time inside an event-defined region and the time
recorded (those few lines live in the step loop itself: see :mod:`replicate.ode.stepper`); the
event log is written by :func:`replicate.ode.events.cross`.

Local extrema of the chosen component are located as the roots of the derivative of the dense
output (the end slopes of a step are exact, so a sign change between them brackets one; the
Illinois solver :func:`replicate.ode.roots.slope_root`), their values taken from the dense output
(:func:`locate_extremum`).
"""

from __future__ import annotations

from replicate.ode.cache import engine_jit
from replicate.ode.dense import dense_value, prepare_dense
from replicate.ode.roots import slope_root
from replicate.ode.tableau import STAGE_ROWS
from replicate.ode.workspace import (
    CNT_MAXIMA,
    S_T,
    SET_COMPONENT,
    SET_RECORDING,
    TOT_COMPONENT_MAX,
    TOT_COMPONENT_MIN,
)

#: Tolerance (in units of the step) on the time of a located extremum.
EXTREMUM_TOL = 1e-15


@engine_jit(inline="always")
def _fold_component(totals, value):
    totals[TOT_COMPONENT_MAX] = max(totals[TOT_COMPONENT_MAX], value)
    totals[TOT_COMPONENT_MIN] = min(totals[TOT_COMPONENT_MIN], value)


@engine_jit(inline="always")
def _fold_observables(values, observable_max, observable_min):
    for i in range(values.shape[0]):
        v = values[i]
        observable_max[i] = max(observable_max[i], v)
        observable_min[i] = min(observable_min[i], v)


@engine_jit
def open_window(observables, p, ws, rec):
    """Start recording into ``rec`` from the current point (its value counts for max/min)."""
    rec.settings[SET_RECORDING] = 1
    c = rec.settings[SET_COMPONENT]
    if c >= 0:
        _fold_component(rec.totals, ws.y[c])
    if rec.observable_max.shape[0] > 0:
        observables(ws.scalars[S_T], ws.y, p, rec.observable_buffer)
        _fold_observables(rec.observable_buffer, rec.observable_max, rec.observable_min)


@engine_jit(inline="always")  # so that a kernel can hand it bound functions (two_state.py)
def locate_extremum(rhs, p, method, mode, n, t, h, component, y, y_new, k, dense, y_stage,
                    x_buf, f_buf, counters, maxima_times, maxima_values, totals, log_minima):
    """The extremum of ``component`` inside the accepted step ``[t, t + h]`` (call when the
    component's slope changes sign between the step's ends): a maximum is logged in
    ``maxima_times``/``maxima_values`` (a minimum too if ``log_minima``), both kinds fold into
    the component's range in ``totals``. The arguments are the workspace's and the recorder's
    sizes and arrays (see :func:`replicate.ode.dense.prepare_dense`)."""
    slope0 = k[0, component]
    prepare_dense(rhs, p, method, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf, f_buf,
                  counters)
    theta = slope_root(method, dense, component, h * slope0,
                       h * k[STAGE_ROWS[method] - 1, component], EXTREMUM_TOL)
    value = dense_value(method, dense, theta, component)
    if slope0 > 0.0 or log_minima:
        count = counters[CNT_MAXIMA]
        if count < maxima_times.shape[0]:
            maxima_times[count] = t + theta * h
            maxima_values[count] = value
        counters[CNT_MAXIMA] = count + 1
    if slope0 > 0.0:
        totals[TOT_COMPONENT_MAX] = max(totals[TOT_COMPONENT_MAX], value)
    else:
        totals[TOT_COMPONENT_MIN] = min(totals[TOT_COMPONENT_MIN], value)
