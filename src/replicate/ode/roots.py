"""Root solving on the dense output of a step: one Illinois solver for event crossings and
extrema, and the secant extrapolation that finishes an event landing just short of a surface.

Both work in the step's normalised time ``theta`` (``t + theta h``) on the dense output of
:mod:`replicate.ode.dense`, whose coefficients the caller has just computed into ``ws.dense``.
The objective is either an event function at the dense-output point (``ROOT_EVENT``; the probe
point is built in ``ws.y_stage``, free once a step's stages are done) or the slope of one state
component (``ROOT_SLOPE``: a local extremum).
"""

from __future__ import annotations

from replicate.ode.cache import engine_jit
from replicate.ode.augmented import core_size, eval_events
from replicate.ode.dense import dense_slope, dense_value
from replicate.ode.workspace import method_of, sizes

ROOT_EVENT = 0
ROOT_SLOPE = 1
MAX_ROOT_ITERATIONS = 200
MAX_SECANT_ITERATIONS = 30


@engine_jit
def probe_buffers(ws):
    """What the root solvers work in, taken out of the workspace once per located root (a
    solver handed the whole workspace would pay a reference-count pair per array per call):
    sizes, method, dense output, probe point, event values and the model's buffers."""
    mode, n, n_events = sizes(ws.info)
    return (mode, n, n_events, method_of(ws.info), ws.dense, ws.y_stage, ws.g_probe, ws.x_buf,
            ws.g_buf)


@engine_jit(inline="always")
def _objective(kind, events, mode, n, n_events, method, t, h, theta, p, dense, y_probe, g_probe,
               index, x_buf, g_buf):
    """Event function ``index`` on the dense output at ``t + theta h``, or the dense slope of
    component ``index`` at ``theta``."""
    if kind == ROOT_SLOPE:
        return dense_slope(method, dense, theta, index)
    for i in range(core_size(mode, n)):
        y_probe[i] = dense_value(method, dense, theta, i)
    eval_events(events, mode, n, n_events, t + theta * h, y_probe, p, g_probe, x_buf, g_buf)
    return g_probe[index]


@engine_jit
def illinois(kind, events, p, probe, t, h, index, fa, fb, tol_theta):
    """Root in ``(0, 1]`` of the objective ``kind``/``index`` given its values ``fa`` at 0 and
    ``fb`` at 1, of opposite signs: Illinois regula falsi down to a bracket ``<= tol_theta``.

    Returns, for an event, the end of the final bracket on the crossed side (a step landing
    there has crossed, so the crossing is not found again), and for an extremum the bracket's
    midpoint (or, either way, a point where the objective is exactly zero). ``probe``: see
    :func:`probe_buffers`."""
    mode, n, n_events, method, dense, y_probe, g_probe, x_buf, g_buf = probe
    a = 0.0
    b = 1.0
    last = 0
    for _ in range(MAX_ROOT_ITERATIONS):
        if b - a <= tol_theta:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc = _objective(kind, events, mode, n, n_events, method, t, h, c, p, dense, y_probe,
                        g_probe, index, x_buf, g_buf)
        if fc == 0.0:
            return c
        if (fc > 0.0) == (fb > 0.0):
            b = c
            fb = fc
            if last == -1:
                fa *= 0.5
            last = -1
        else:
            a = c
            fa = fc
            if last == 1:
                fb *= 0.5
            last = 1
    return b if kind == ROOT_EVENT else 0.5 * (a + b)


@engine_jit
def secant_beyond(events, p, probe, t, h, index, f1, tol_theta):
    """Crossing of event ``index`` just after the end of the step (``g(1) = f1`` not crossed
    yet): secant iterations on the dense output, extrapolated slightly past ``theta = 1`` (at
    most to ``theta = 2``)."""
    mode, n, n_events, method, dense, y_probe, g_probe, x_buf, g_buf = probe
    x0 = 1.0
    f0 = f1
    x1 = 1.0 - 1e-3
    fx1 = _objective(ROOT_EVENT, events, mode, n, n_events, method, t, h, x1, p, dense,
                     y_probe, g_probe, index, x_buf, g_buf)
    for _ in range(MAX_SECANT_ITERATIONS):
        if fx1 == f0:
            break
        x2 = x1 - fx1 * (x1 - x0) / (fx1 - f0)
        x2 = min(max(x2, 0.0), 2.0)
        x0 = x1
        f0 = fx1
        x1 = x2
        fx1 = _objective(ROOT_EVENT, events, mode, n, n_events, method, t, h, x1, p, dense,
                         y_probe, g_probe, index, x_buf, g_buf)
        if abs(x1 - x0) <= tol_theta or fx1 == 0.0:
            break
    return x1
