"""The stepping core: :func:`start`, :func:`advance` (to an exact time), :func:`refresh`.

One step of :func:`advance` is Hairer, Norsett & Wanner's DOPRI5 or DOP853 (1993, II.5 and
II.10), the pair chosen by the workspace's method (``options[OPT_METHOD]`` at :func:`start`): the
stages of :mod:`replicate.ode.tableau` (the last one FSAL, at the new point), the error norm,
acceptance or rejection with the controller of :mod:`replicate.ode.controller`; in addition a
step that crosses an event surface is re-taken to end on the crossing, or, with ``event_mode =
"mark"``, kept and the crossing located on its dense output (:mod:`replicate.ode.events`), and
every accepted step of a recorded window feeds the recorder
(:mod:`replicate.ode.recording`). The integrated vector is that of the workspace's mode
(:mod:`replicate.ode.augmented`).

The step loop calls the model functions in its own body, never through a helper: handing a
function value to another compiled function costs ~20-40 ns each time
(:mod:`replicate.ode.contract`; measured again: the stages and event values of the augmented
modes through :func:`~replicate.ode.augmented.eval_rhs` and
:func:`~replicate.ode.augmented.eval_events` made a full-path sweep point of System A at
Omega = 1.5, chaotic, most of it the variational integration with kink events, 1.14-1.16x
slower). Its state-mode array loops are written out as well (the state check and the crossing
test as inlined helpers: 1-3 % slower per integration, near the noise of
``benchmarks/bench_engine_change.py``; not taken). What the recorder takes of an accepted step
is in this body for the same reason: as a function of its own (``record_step`` of 5e1a970,
handed the recorder's tuple and two function values at every accepted step) it made the
integrations 1.2-1.7x slower (in one process against the engine before it, ee4a00d).

Failures end the integration with a status and never raise: step size below
``max(min_step, 10 eps |t|)``, non-finite state or trial step, ``|y_i|`` above ``state_bound``,
more than ``max_steps`` steps. The workspace then keeps the last good point.
"""

from __future__ import annotations

import math

from replicate.ode.cache import engine_jit
from replicate.ode.augmented import (
    MODE_STATE,
    MODE_VARIATIONAL,
    clear,
    core_size,
    eval_events,
    eval_rhs,
    event_count,
    model_point,
    store_part,
    tangent_derivative,
    trajectories,
)
from replicate.ode.contract import (EPS, STATUS_MAX_STEPS, STATUS_NONFINITE, STATUS_STATE_BOUND,
                                    STATUS_SUCCESS)
from replicate.ode.controller import (
    LOG_ERR_FLOOR,
    initial_step,
    next_step,
    rejected_step,
    step_towards,
)
from replicate.ode.events import cross, first_crossing, mark_crossings, next_landing, sign
from replicate.ode.options import OPT_FIRST_STEP, OPT_METHOD, marks_events, step_settings
from replicate.ode.recording import locate_extremum
from replicate.ode.tableau import (STAGE_ROWS, local_error, stage_argument, stage_time,
                                   store_stage)
from replicate.ode.workspace import (CNT_REJECTED, CNT_RHS, CNT_STEPS, INFO_METHOD, S_ERR_OLD,
                                     S_H, S_REJECTED, S_T, SET_COMPONENT, SET_LOG_MINIMA,
                                     SET_RECORDING, TOT_COMPONENT_MAX, TOT_COMPONENT_MIN,
                                     TOT_TIME_INSIDE, TOT_TIME_RECORDED, sizes)


@engine_jit(inline="always")
def _evaluate_point(rhs, jac, events, p, ws, t):
    """First stage ``ws.k[0] = f(t, ws.y)`` and the event values ``ws.g_old`` there."""
    mode, n, n_events = sizes(ws.info)
    eval_rhs(rhs, jac, mode, n, t, ws.y, p, ws.f_out, ws.jac_matrix, ws.x_buf, ws.f_buf)
    store_stage(0, ws.f_out, ws.k)
    ws.counters[CNT_RHS] += 1
    eval_events(events, mode, n, n_events, t, ws.y, p, ws.g_old, ws.x_buf, ws.g_buf)


@engine_jit
def start(rhs, jac, events, p, options, ws, t, t_span):
    """Initialise ``ws`` at time ``t`` from the vector already in ``ws.y``: first stage, event
    sides, first step (``options[OPT_FIRST_STEP]`` or Hairer's estimate, at most ``t_span``), and
    the Runge-Kutta pair of ``options`` for every later step."""
    mode, n, n_events = sizes(ws.info)
    ws.info[INFO_METHOD] = int(options[OPT_METHOD])
    ws.scalars[S_T] = t
    _evaluate_point(rhs, jac, events, p, ws, t)
    for i in range(event_count(mode, n_events)):
        ws.side[i] = -1.0 if ws.g_old[i] < 0.0 else 1.0
    if options[OPT_FIRST_STEP] > 0.0:
        h = options[OPT_FIRST_STEP]
    else:
        h = initial_step(rhs, jac, mode, n, t, p, options, ws, t_span)
    ws.scalars[S_H] = h
    ws.scalars[S_ERR_OLD] = 1e-4
    ws.scalars[S_REJECTED] = 0.0


@engine_jit
def refresh(rhs, jac, events, p, ws, reset_sides_from):
    """After the caller changed ``ws.y`` in place (renormalisation): recompute the first stage and
    the event values; event sides from index ``reset_sides_from`` on are reset from the signs."""
    mode, n, n_events = sizes(ws.info)
    _evaluate_point(rhs, jac, events, p, ws, ws.scalars[S_T])
    for i in range(reset_sides_from, event_count(mode, n_events)):
        if ws.g_old[i] != 0.0:
            ws.side[i] = sign(ws.g_old[i])


@engine_jit
def advance(rhs, jac, events, observables, p, options, t_target, ws, rec):
    """Integrate the workspace from its time to exactly ``t_target``; returns a status.

    Once :func:`~replicate.ode.recording.open_window` has been called on ``rec`` (state mode
    only), each accepted step feeds it. On failure the workspace keeps the last good point.
    """
    # each array out of the tuples once (every extraction is a reference-count pair)
    y, y_new, y_err, y_stage, f_out, k = ws.y, ws.y_new, ws.y_err, ws.y_stage, ws.f_out, ws.k
    g_old, g_new, g_buf, side, counters = ws.g_old, ws.g_new, ws.g_buf, ws.side, ws.counters
    jac_matrix, x_buf, f_buf, scalars = ws.jac_matrix, ws.x_buf, ws.f_buf, ws.scalars
    dense, info = ws.dense, ws.info
    obs_values, obs_max, obs_min = rec.observable_buffer, rec.observable_max, rec.observable_min
    inside_signs, totals, event_times = rec.inside_signs, rec.totals, rec.event_times
    event_codes, maxima_times, maxima_values = rec.event_codes, rec.maxima_times, rec.maxima_values
    (mode, n, n_events), method = sizes(info), info[INFO_METHOD]
    fsal = STAGE_ROWS[method] - 1  # stages 1 ... fsal; the last is the derivative at the new point
    record, component = rec.settings[SET_RECORDING] != 0, rec.settings[SET_COMPONENT]
    log_minima = rec.settings[SET_LOG_MINIMA]
    rtol, atol, min_step, max_step, max_steps, event_tol, bound = step_settings(options)
    mark = marks_events(options)
    size, parts, core = y.shape[0], trajectories(mode), core_size(mode, n)
    t, h = scalars[S_T], scalars[S_H]
    log_err_old, rejected_last = math.log(scalars[S_ERR_OLD]), scalars[S_REJECTED] > 0.0
    status = STATUS_SUCCESS
    while t < t_target and status == STATUS_SUCCESS:
        if counters[CNT_STEPS] >= max_steps:
            status = STATUS_MAX_STEPS
            break
        h_planned = min(h, max_step)
        h_trial, lands = step_towards(h_planned, t_target - t)
        time_tol = max(event_tol, 4.0 * EPS * abs(t))
        h_cur, first, landings, accepted = h_trial, -1, 0, False
        while True:  # the trial step, then the re-taken steps that end on a crossing
            for stage in range(1, fsal + 1):  # the stages k_i = f(t + c_i h, y + h sum a_ij k_j)
                stage_argument(method, stage, h_cur, y, k, y_stage)
                ts = t + stage_time(method, stage) * h_cur
                if mode == MODE_STATE:
                    rhs(ts, y_stage, p, f_out)
                else:  # each trajectory in the model's own buffers (augmented.py)
                    for part in range(parts):
                        model_point(n, part, y_stage, x_buf)
                        rhs(ts, x_buf, p, f_buf)
                        store_part(part, n, f_buf, f_out)
                    if mode == MODE_VARIATIONAL:
                        clear(jac_matrix)
                        jac(ts, x_buf, p, jac_matrix)
                        tangent_derivative(n, y_stage, jac_matrix, f_out)
                for i in range(size):
                    k[stage, i] = f_out[i]
            for i in range(size):
                y_new[i] = y_stage[i]  # the last stage's argument is the new point (FSAL)
            counters[CNT_RHS] += fsal
            if g_new.shape[0] > 0:  # the event functions at the new point
                if mode == MODE_STATE:
                    events(t + h_cur, y_new, p, g_new)
                else:
                    for part in range(parts):
                        model_point(n, part, y_new, x_buf)
                        events(t + h_cur, x_buf, p, g_buf)
                        store_part(part, n_events, g_buf, g_new)
            err = local_error(method, h_cur, y, y_new, k, y_err, rtol, atol, first >= 0)
            # Crossings first: a kink inside the step inflates its error estimate, and rejecting
            # such a step would only shrink it until the kink is resolved by brute force.
            crossing = False
            for i in range(g_new.shape[0]):
                crossing = crossing or (g_new[i] != 0.0 and sign(g_new[i]) != side[i])
            if first < 0 and math.isfinite(err) and crossing and not mark:
                first, theta = first_crossing(rhs, events, p, method, mode, n, n_events, t,
                                              h_trial, event_tol, y, y_new, k, dense, y_stage,
                                              x_buf, f_buf, counters, g_old, g_new,
                                              ws.g_probe, g_buf, side)
                if theta * h_trial <= time_tol:  # at the start point: switch side, try again
                    cross(side, counters, event_times, event_codes, record, t, first)
                    h = h_planned
                    break
                lands, h_cur = False, theta * h_trial
                continue
            if not (err <= 1.0):  # reject (a NaN error too)
                counters[CNT_REJECTED] += 1
                h, status = rejected_step(method, h_cur, err, t, min_step)
                rejected_last = True
                break
            log_err = math.log(err)
            h_next = next_step(method, h_cur, log_err, log_err_old,
                               h_planned if first < 0 else h_cur, rejected_last)
            if first >= 0:
                # a re-taken step ending (nearly) on the crossing: the step size that was fine
                # but for the kink is a good next size
                h_next = h_next if rejected_last else max(h_next, h_trial)
                landings += 1
                h_land = next_landing(rhs, events, p, method, mode, n, n_events, t, h_cur,
                                      h_trial, first, time_tol, landings, y, y_new, k, dense,
                                      y_stage, x_buf, f_buf, counters, g_old, g_new,
                                      ws.g_probe, g_buf, side)
                if h_land > 0.0:
                    h_cur = h_land
                    continue
            accepted = True
            break
        if not accepted:
            continue
        # accept the step [t, t + h_cur]
        big, finite = 0.0, True
        for i in range(size):
            finite = finite and math.isfinite(y_new[i])
            big = max(big, abs(y_new[i])) if i < core else big
        if not finite or big > bound:
            status = STATUS_STATE_BOUND if finite else STATUS_NONFINITE
            break
        # crossings inside the kept step, located where a window records them (outside one the
        # loop at the step's end only switches sides and counts them, as in landing mode)
        marked = mark and crossing and record
        if record:  # what the recorder takes of the step (state mode)
            if component >= 0:
                s0, s1 = k[0, component], k[fsal, component]
                if (s0 > 0.0 and s1 <= 0.0) or (s0 < 0.0 and s1 >= 0.0):
                    locate_extremum(rhs, p, method, mode, n, t, h_cur, component, y, y_new, k,
                                    dense, y_stage, x_buf, f_buf, counters, maxima_times,
                                    maxima_values, totals, log_minima)
                totals[TOT_COMPONENT_MAX] = max(totals[TOT_COMPONENT_MAX], y_new[component])
                totals[TOT_COMPONENT_MIN] = min(totals[TOT_COMPONENT_MIN], y_new[component])
            if obs_values.shape[0] > 0:
                observables(t + h_cur, y_new, p, obs_values)
                for i in range(obs_values.shape[0]):
                    obs_max[i] = max(obs_max[i], obs_values[i])
                    obs_min[i] = min(obs_min[i], obs_values[i])
            inside = inside_signs.shape[0] > 0
            for i in range(inside_signs.shape[0]):
                inside = inside and (inside_signs[i] == 0.0 or side[i] == inside_signs[i])
            totals[TOT_TIME_INSIDE] += h_cur if inside and not marked else 0.0
            totals[TOT_TIME_RECORDED] += h_cur
        if marked:
            mark_crossings(rhs, events, p, method, mode, n, n_events, t, h_cur, event_tol, y,
                           y_new, k, dense, y_stage, x_buf, f_buf, counters, g_old, g_new,
                           ws.g_probe, g_buf, side, record, inside_signs, totals, event_times,
                           event_codes)
        for i in range(g_new.shape[0]):  # (none left to cross after mark_crossings)
            if g_new[i] != 0.0 and sign(g_new[i]) != side[i]:
                cross(side, counters, event_times, event_codes, record, t + h_cur, i)
            g_old[i] = g_new[i]
        for i in range(size):
            y[i] = y_new[i]
            k[0, i] = k[fsal, i]
        counters[CNT_STEPS] += 1
        t = t_target if lands else t + h_cur
        log_err_old, rejected_last, h = max(log_err, LOG_ERR_FLOOR), False, h_next
    scalars[S_T], scalars[S_H], scalars[S_ERR_OLD] = t, h, math.exp(log_err_old)
    scalars[S_REJECTED] = 1.0 if rejected_last else 0.0
    return status
