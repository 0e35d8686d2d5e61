"""Root solving on the dense output of a step: Illinois regula falsi for event crossings
(:func:`event_root`) and for extrema (:func:`slope_root`), and the secant extrapolation that
finishes an event landing just short of a surface (:func:`secant_beyond`).

All work in the step's normalised time ``theta`` (``t + theta h``) on the dense output of
:mod:`replicate.ode.dense`, whose coefficients the caller has just computed into ``dense``.
The objective is either an event function at the dense-output point (the probe point is built
in ``y_probe``, the workspace's stage buffer, free once a step's stages are done) or the slope
of one state component (a local extremum). The two Illinois solvers share their bracket
update (:func:`_illinois_update`); the extremum's takes only the dense output, not the event
function and the probe buffers it does not use (handing a function value or an array to a
compiled function costs a reference-count pair or a conversion each time).
"""

from __future__ import annotations

from replicate.ode.augmented import core_size, eval_events
from replicate.ode.cache import engine_jit
from replicate.ode.dense import dense_slope, dense_value

MAX_ROOT_ITERATIONS = 200
MAX_SECANT_ITERATIONS = 30


@engine_jit(inline="always")
def _event_at(events, p, mode, n, n_events, method, t, h, theta, index, dense, y_probe, g_probe,
              x_buf, g_buf):
    """Event function ``index`` on the dense output at ``t + theta h``."""
    for i in range(core_size(mode, n)):
        y_probe[i] = dense_value(method, dense, theta, i)
    eval_events(events, mode, n, n_events, t + theta * h, y_probe, p, g_probe, x_buf, g_buf)
    return g_probe[index]


@engine_jit(inline="always")
def _regula_falsi_point(a, b, fa, fb):
    """The secant point of the bracket ``[a, b]``, or its midpoint if that falls outside."""
    c = (a * fb - b * fa) / (fb - fa)
    if not (a < c < b):
        c = 0.5 * (a + b)
    return c


@engine_jit(inline="always")
def _illinois_update(a, b, fa, fb, last, c, fc):
    """The bracket after the objective took the value ``fc`` (non-zero) at ``c``: ``(a, b, fa,
    fb, last)``, the end value kept twice in a row halved (Illinois)."""
    if (fc > 0.0) == (fb > 0.0):
        if last == -1:
            fa *= 0.5
        return a, c, fa, fc, -1
    if last == 1:
        fb *= 0.5
    return c, b, fc, fb, 1


@engine_jit(inline="always")  # so that a kernel can hand it bound functions (two_state.py)
def event_root(events, p, mode, n, n_events, method, t, h, index, fa, fb, tol_theta, dense,
               y_probe, g_probe, x_buf, g_buf):
    """Crossing in ``(0, 1]`` of event ``index`` given its values ``fa`` at 0 and ``fb`` at 1, of
    opposite signs, down to a bracket ``<= tol_theta``: the end of the final bracket on the
    crossed side (a step landing there has crossed, so the crossing is not found again), or a
    point where the event function is exactly zero."""
    a, b, last = 0.0, 1.0, 0
    for _ in range(MAX_ROOT_ITERATIONS):
        if b - a <= tol_theta:
            break
        c = _regula_falsi_point(a, b, fa, fb)
        fc = _event_at(events, p, mode, n, n_events, method, t, h, c, index, dense, y_probe,
                       g_probe, x_buf, g_buf)
        if fc == 0.0:
            return c
        a, b, fa, fb, last = _illinois_update(a, b, fa, fb, last, c, fc)
    return b


@engine_jit
def slope_root(method, dense, index, fa, fb, tol_theta):
    """Extremum in ``(0, 1)`` of component ``index`` given its dense slopes ``fa`` at 0 and
    ``fb`` at 1, of opposite signs, down to a bracket ``<= tol_theta``: the final bracket's
    midpoint, or a point where the slope is exactly zero."""
    a, b, last = 0.0, 1.0, 0
    for _ in range(MAX_ROOT_ITERATIONS):
        if b - a <= tol_theta:
            break
        c = _regula_falsi_point(a, b, fa, fb)
        fc = dense_slope(method, dense, c, index)
        if fc == 0.0:
            return c
        a, b, fa, fb, last = _illinois_update(a, b, fa, fb, last, c, fc)
    return 0.5 * (a + b)


@engine_jit(inline="always")  # so that a kernel can hand it bound functions (two_state.py)
def secant_beyond(events, p, mode, n, n_events, method, t, h, index, f1, tol_theta, dense,
                  y_probe, g_probe, x_buf, g_buf):
    """Crossing of event ``index`` just after the end of the step (``g(1) = f1`` not crossed
    yet): secant iterations on the dense output, extrapolated slightly past ``theta = 1`` (at
    most to ``theta = 2``)."""
    x0 = 1.0
    f0 = f1
    x1 = 1.0 - 1e-3
    fx1 = _event_at(events, p, mode, n, n_events, method, t, h, x1, index, dense, y_probe,
                    g_probe, x_buf, g_buf)
    for _ in range(MAX_SECANT_ITERATIONS):
        if fx1 == f0:
            break
        x2 = x1 - fx1 * (x1 - x0) / (fx1 - f0)
        x2 = min(max(x2, 0.0), 2.0)
        x0 = x1
        f0 = fx1
        x1 = x2
        fx1 = _event_at(events, p, mode, n, n_events, method, t, h, x1, index, dense, y_probe,
                        g_probe, x_buf, g_buf)
        if abs(x1 - x0) <= tol_theta or fx1 == 0.0:
            break
    return x1
