"""The workspace of one integration and the recorder of a window, with named accessors.

Both are named tuples of arrays allocated once (:func:`new_workspace`, :func:`new_recorder`) and
reused by every step, so the step loop allocates nothing. Scalars that change during the
integration (time, step size, controller memory) live in small arrays indexed by the ``S_*``,
``CNT_*`` and ``TOT_*`` constants; code outside the stepper reads and writes them through the
accessors below (:func:`current_time`, :func:`continue_from`, ...), never through bare indices.

The mode and sizes live in an array (``info``), not in arguments, so that every caller reaches
the same compiled specialisation of :func:`replicate.ode.stepper.advance` (numba specialises on
literal constant arguments, and each specialisation of the stepping core costs seconds of
compilation).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from replicate.ode.cache import engine_jit
from replicate.ode.augmented import event_count, state_size
from replicate.ode.tableau import MAX_STAGE_ROWS

#: Rows of a step's dense-output coefficients (DOP853's 7th-order extension; DOPRI5 uses 5).
DENSE_ROWS = 8

#: The buffers of one integration. ``y``: the integrated vector at the current time; ``y_new``,
#: ``y_err``: the trial step's result and error estimate; ``y_stage``, ``f_out``: a stage's
#: argument and derivative (also the probe buffer of root solving); ``k``: the 7 stages;
#: ``dense``: the dense-output coefficients of a step; ``g_old``/``g_new``: event values at the
#: ends of the step, ``g_probe`` inside it; ``side``: the side (+1/-1) of every event surface the
#: trajectory is on; ``jac_matrix``, ``x_buf``, ``f_buf``, ``g_buf``: the model's own buffers
#: (:mod:`replicate.ode.augmented`); ``scalars`` (``S_*``), ``counters`` (``CNT_*``), ``info``.
Workspace = namedtuple(
    "Workspace",
    ["y", "y_new", "y_err", "y_stage", "f_out", "k", "dense", "g_old", "g_new", "g_probe", "side",
     "jac_matrix", "x_buf", "f_buf", "g_buf", "scalars", "counters", "info"],
)
#: What a window records (see :func:`new_recorder`).
Recorder = namedtuple(
    "Recorder",
    ["settings", "inside_signs", "maxima_times", "maxima_values", "observable_max",
     "observable_min", "observable_buffer", "totals", "event_times", "event_codes"],
)

# ``scalars`` of a workspace: the stepper's state between calls.
S_T = 0  # current time
S_H = 1  # next step size
S_ERR_OLD = 2  # error of the last accepted step (PI controller memory)
S_REJECTED = 3  # 1 if the last attempt was rejected (the next step may not grow)
N_SCALARS = 4
# ``counters`` of a workspace.
CNT_STEPS = 0
CNT_REJECTED = 1
CNT_RHS = 2
CNT_EVENTS = 3
CNT_EVENTS_UNCONVERGED = 4
CNT_MAXIMA = 5
CNT_LOGGED_EVENTS = 6
N_COUNTERS = 7
# ``info`` of a workspace.
INFO_MODE = 0
INFO_N = 1
INFO_N_EVENTS = 2
INFO_METHOD = 3  # the Runge-Kutta pair (``METHOD_*`` of replicate.ode.tableau), set by start()
N_INFO = 4
# ``settings`` and ``totals`` of a recorder.
SET_COMPONENT = 0
SET_RECORDING = 1
SET_LOG_MINIMA = 2  # 1: the component's local minima are logged too, among its maxima
TOT_TIME_INSIDE = 0
TOT_TIME_RECORDED = 1
TOT_COMPONENT_MAX = 2
TOT_COMPONENT_MIN = 3
N_TOTALS = 4


@engine_jit
def new_workspace(mode, n, n_events):
    """Buffers of one integration in ``mode`` (allocated once, reused by every step)."""
    size = state_size(mode, n)
    n_ev = event_count(mode, n_events)
    info = np.zeros(N_INFO, dtype=np.int64)
    info[INFO_MODE] = mode
    info[INFO_N] = n
    info[INFO_N_EVENTS] = n_events
    return Workspace(
        np.zeros(size), np.zeros(size), np.zeros(size), np.zeros(size), np.zeros(size),
        np.zeros((MAX_STAGE_ROWS, size)), np.zeros((DENSE_ROWS, size)),
        np.zeros(n_ev), np.zeros(n_ev), np.zeros(n_ev), np.ones(n_ev),
        np.zeros((n, n)), np.zeros(n), np.zeros(n), np.zeros(n_events), np.zeros(N_SCALARS),
        np.zeros(N_COUNTERS, dtype=np.int64), info,
    )


@engine_jit
def new_recorder(component, n_observables, max_extrema, inside_signs, max_events,
                 log_minima=0):
    """Buffers of what is recorded inside a window (extrema, observables, time inside, event
    log: crossing times and codes ``+(k + 1)`` for event ``k`` crossed upwards, ``-(k + 1)``
    downwards). ``log_minima`` 1: the component's local minima are logged with its maxima, in
    time order (``maxima_times``/``maxima_values`` then hold every local extremum)."""
    settings = np.zeros(3, dtype=np.int64)
    settings[SET_COMPONENT] = component
    settings[SET_LOG_MINIMA] = log_minima
    rec = Recorder(
        settings, inside_signs, np.full(max_extrema, np.nan), np.full(max_extrema, np.nan),
        np.full(n_observables, -np.inf), np.full(n_observables, np.inf), np.zeros(n_observables),
        np.zeros(N_TOTALS), np.full(max_events, np.nan), np.zeros(max_events, dtype=np.int64),
    )
    rec.totals[TOT_COMPONENT_MAX] = -np.inf
    rec.totals[TOT_COMPONENT_MIN] = np.inf
    return rec


@engine_jit
def sizes(info):
    """``(mode, n, n_events)`` of a workspace from its ``info`` (callers pass ``ws.info``, not
    the workspace: a compiled function handed the whole tuple receives all of its arrays, and an
    inlined one binds them to new names, a reference-count pair for each array)."""
    return info[INFO_MODE], info[INFO_N], info[INFO_N_EVENTS]


@engine_jit
def method_of(info):
    """The Runge-Kutta pair a workspace steps with (``METHOD_*``; set by ``start``), from its
    ``info`` (see :func:`sizes`)."""
    return info[INFO_METHOD]


@engine_jit
def current_time(ws):
    """The time the workspace's vector ``ws.y`` belongs to."""
    return ws.scalars[S_T]


@engine_jit
def step_size(ws):
    """The size of the next step the workspace will try."""
    return ws.scalars[S_H]


@engine_jit
def continue_from(ws, other, n_sides):
    """Let ``ws`` (just started at ``other``'s point, in another mode) go on where ``other``
    stopped: its next step size, and the sides of the first ``n_sides`` event surfaces (the
    crossings located before, which the signs at a point on a surface would not tell)."""
    for i in range(n_sides):
        ws.side[i] = other.side[i]
    ws.scalars[S_H] = other.scalars[S_H]
