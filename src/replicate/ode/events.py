"""Event location: no step straddles a kink of the vector field.

After every trial step the event functions are evaluated at the new point, *before* the error
test (a kink inside a step inflates its error estimate; rejecting it would only shrink the step
until the kink is resolved by brute force: measured 7.8 rejections per crossing instead of 0.1).
If any ``g_k`` has changed sign relative to the side the trajectory is on, the earliest crossing
is found on the dense output (:func:`first_crossing`, Illinois regula falsi), the step is
**re-taken** with the shortened size so that it ends on the crossing (with its own error test),
and the landing is refined with the dense output of the re-taken step (which is on the smooth
side of the kink) until the crossing time is known to ``max(event_tol, 4 eps |t|)``
(:func:`next_landing`). No step therefore straddles a kink by more than that, and the order of
the method is kept for fields that are only piecewise smooth. The side of each event is tracked
explicitly (it flips at a located crossing, :func:`cross`), so a landing a rounding error
short of the surface is not found again. Limitation: a surface crossed twice inside one step (a
graze shorter than a step) is not seen, as in any sign-change event detector.

Where the field is smooth across the surfaces (``event_mode = "mark"``, e.g. the contact
boundaries ``D = -/+ b`` of a polynomial backlash, which only measure contact loss), landing
buys nothing: the method's order is not at stake, and each landing costs about three re-taken
steps. There the accepted step is kept and each crossing inside it is located on its dense
output (:func:`mark_crossings`, the same root solver), in time order, with the time inside
split at the crossings. The steps are then those of a run without events, and a crossing time
is as accurate as the dense output (order 4 for DOPRI5, 7 for DOP853) instead of to
``event_tol``.
"""

from __future__ import annotations

from replicate.ode.cache import engine_jit
from replicate.ode.augmented import event_count
from replicate.ode.contract import EPS
from replicate.ode.dense import prepare_dense
from replicate.ode.roots import event_root, secant_beyond
from replicate.ode.workspace import (CNT_EVENTS, CNT_EVENTS_UNCONVERGED, CNT_LOGGED_EVENTS,
                                     TOT_TIME_INSIDE)

#: Re-taken steps per crossing before the landing is accepted as it is (counted as unconverged).
MAX_LANDING_ITERATIONS = 8


@engine_jit
def sign(x):
    """+1, -1 or 0."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@engine_jit(inline="always")  # so that a kernel can hand it bound functions (two_state.py)
def first_crossing(rhs, events, p, method, mode, n, n_events, t, h, event_tol, y, y_new, k,
                   dense, y_stage, x_buf, f_buf, counters, g_old, g_new, g_probe, g_buf, side):
    """``(index, theta)`` of the earliest crossing inside the trial step ``[t, t + h]`` (``theta
    = 0``: the trajectory was already on that surface at ``t``); call when some event changed
    side. The arguments are the workspace's sizes and arrays (see
    :func:`replicate.ode.dense.prepare_dense`)."""
    prepare_dense(rhs, p, method, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf, f_buf,
                  counters)
    tol_theta = max(event_tol, 4.0 * EPS * abs(t + h)) / h
    return _earliest_crossing(events, p, method, mode, n, n_events, t, h, tol_theta, dense,
                              y_stage, x_buf, g_old, g_new, g_probe, g_buf, side)


@engine_jit(inline="always")
def _earliest_crossing(events, p, method, mode, n, n_events, t, h, tol_theta, dense, y_stage,
                       x_buf, g_old, g_new, g_probe, g_buf, side):
    """``(index, theta)`` of the earliest crossing on the prepared dense output of the step
    ``[t, t + h]`` among the events whose value at its end is on the other side than ``side``
    (``-1, 2.0`` if there is none); ``theta = 0``: already on that surface at ``t``."""
    theta_first = 2.0
    first = -1
    for i in range(event_count(mode, n_events)):
        gi = g_new[i]
        if gi != 0.0 and sign(gi) != side[i]:
            fa = g_old[i]
            if fa * side[i] <= 0.0:
                theta = 0.0  # already on the surface at the start of the step
            else:
                theta = event_root(events, p, mode, n, n_events, method, t, h, i, fa, gi,
                                   tol_theta, dense, y_stage, g_probe, x_buf, g_buf)
            if theta < theta_first:
                theta_first = theta
                first = i
    return first, theta_first


@engine_jit(inline="always")  # so that a kernel can hand it bound functions (two_state.py)
def next_landing(rhs, events, p, method, mode, n, n_events, t, h, h_trial, index, time_tol,
                 landings, y, y_new, k, dense, y_stage, x_buf, f_buf, counters, g_old, g_new,
                 g_probe, g_buf, side):
    """After the accepted re-taken step ``[t, t + h]`` meant to end on the crossing of event
    ``index``: the size of the next attempt, or 0 if this step ends close enough (within
    ``time_tol``) or the landing gives up (after ``landings`` attempts, or an attempt outside
    ``(time_tol, 1.5 h_trial]``; counted in ``CNT_EVENTS_UNCONVERGED``). The other arguments
    as in :func:`first_crossing`."""
    g_end = g_new[index]
    if g_end == 0.0:
        return 0.0
    prepare_dense(rhs, p, method, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf, f_buf,
                  counters)
    tol_theta = time_tol / h
    if sign(g_end) != side[index]:
        theta = event_root(events, p, mode, n, n_events, method, t, h, index, g_old[index],
                           g_end, tol_theta, dense, y_stage, g_probe, x_buf, g_buf)
    else:
        theta = secant_beyond(events, p, mode, n, n_events, method, t, h, index, g_end,
                              tol_theta, dense, y_stage, g_probe, x_buf, g_buf)
    h_new = theta * h
    if abs(theta - 1.0) * h <= time_tol:
        return 0.0
    if landings >= MAX_LANDING_ITERATIONS or not (time_tol < h_new <= 1.5 * h_trial):
        counters[CNT_EVENTS_UNCONVERGED] += 1
        return 0.0
    return h_new


@engine_jit
def cross(side, counters, event_times, event_codes, record, t, index):
    """The trajectory crosses surface ``index`` at ``t``: switch its side, count the crossing
    and, in a recorded window, log it (code ``+(index + 1)`` upwards, ``-(index + 1)``
    downwards)."""
    side[index] = -side[index]
    counters[CNT_EVENTS] += 1
    if record:
        count = counters[CNT_LOGGED_EVENTS]
        if count < event_times.shape[0]:
            event_times[count] = t
            event_codes[count] = (index + 1) if side[index] > 0.0 else -(index + 1)
        counters[CNT_LOGGED_EVENTS] = count + 1


@engine_jit(inline="always")
def _inside(side, inside_signs):
    """Whether the sides are those of ``inside_signs`` (0: either side); False without signs."""
    inside = inside_signs.shape[0] > 0
    for i in range(inside_signs.shape[0]):
        inside = inside and (inside_signs[i] == 0.0 or side[i] == inside_signs[i])
    return inside


# Not inlined, unlike the landing's helpers: inlined into every kernel that steps (the general
# step loop is in most of them), it made numba's compilation of the package's kernels 1.5x as
# long (the warm-up of a fresh-clone .ci/run: 149 against 94-101 CPU s). The 2-state kernel
# hands it the field's functions as values, as it does to start() (two_state.py).
@engine_jit
def mark_crossings(rhs, events, p, method, mode, n, n_events, t, h, event_tol, y, y_new, k,
                   dense, y_stage, x_buf, f_buf, counters, g_old, g_new, g_probe, g_buf, side,
                   record, inside_signs, totals, event_times, event_codes):
    """The crossings inside the accepted step ``[t, t + h]`` (``event_mode = "mark"``), which
    is kept: each event that changed side is located on the step's dense output and crossed
    (:func:`cross`) in time order; in a recorded window the time inside is added piece by
    piece between the crossings. Call once the step is accepted, before ``g_old`` takes the
    new values; the other arguments as in :func:`first_crossing`."""
    prepare_dense(rhs, p, method, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf, f_buf,
                  counters)
    tol_theta = max(event_tol, 4.0 * EPS * abs(t + h)) / h
    theta_done = 0.0
    while True:
        # an event crossed drops out of the search: cross() flips its side
        first, theta_first = _earliest_crossing(events, p, method, mode, n, n_events, t, h,
                                                tol_theta, dense, y_stage, x_buf, g_old, g_new,
                                                g_probe, g_buf, side)
        if first < 0:
            break
        theta_first = max(theta_first, theta_done)
        if record and _inside(side, inside_signs):
            totals[TOT_TIME_INSIDE] += (theta_first - theta_done) * h
        cross(side, counters, event_times, event_codes, record, t + theta_first * h, first)
        theta_done = theta_first
    if record and _inside(side, inside_signs):
        totals[TOT_TIME_INSIDE] += (1.0 - theta_done) * h
