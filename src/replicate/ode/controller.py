"""Step-size control of the Dormand-Prince pairs (Hairer, Norsett & Wanner 1993, II.4, II.5
and II.10, the codes DOPRI5 and DOP853 and their defaults). The constants of each method are
data (:data:`replicate.ode.tableau.CONTROL`); below, DOPRI5's values, DOP853's in brackets.

* Starting step: Hairer's estimate from ``f(t0, y0)`` and one more evaluation, with the
  exponent ``1/(q+1)`` = 1/5 [1/8] (:func:`initial_step`).
* After an accepted step (error ``err <= 1``), the PI controller
  ``h_new = h / clip(err^0.17 / err_old^0.04 / 0.9, 1/10, 5)``
  [``h / clip(err^(1/8) / 0.9, 1/6, 1/0.333)``] (``err_old`` floored at 1e-4); a step that
  follows a rejection may not grow (:func:`next_step`).
* After a rejected step, ``h_new = h / min(5, err^0.2 / 0.9)`` [``min(1/0.333, err^(1/8) /
  0.9)``], or ``h / 10`` when the trial step was not finite; below ``max(min_step, 10 eps |t|)``
  the integration fails (:func:`rejected_step`).
* Steps land exactly on the sample times: a step is clipped to the next sample time, and halved
  when one more full step would leave a sliver (:func:`step_towards`).
"""

from __future__ import annotations

import math

from replicate.ode.cache import engine_jit
from replicate.ode.augmented import eval_rhs
from replicate.ode.contract import EPS, STATUS_NONFINITE, STATUS_STEP_UNDERFLOW, STATUS_SUCCESS
from replicate.ode.options import OPT_ATOL, OPT_MAX_STEP, OPT_RTOL
from replicate.ode.tableau import (CONTROL, CTL_BETA, CTL_EXPO, CTL_FAC_MAX, CTL_FAC_MIN,
                                   CTL_REJECT_EXPO, CTL_START_EXPO)
from replicate.ode.workspace import CNT_RHS, method_of

SAFETY = 0.9
#: Hairer's floor on the previous error in the PI controller, as a logarithm.
LOG_ERR_FLOOR = math.log(1e-4)


@engine_jit(inline="always")
def step_towards(h_planned, remaining):
    """``(h, lands)``: the step to try with ``remaining`` time to the next sample time, and
    whether it ends there."""
    if h_planned >= remaining:
        return remaining, True
    if 2.0 * h_planned > remaining:
        return 0.5 * remaining, False
    return h_planned, False


@engine_jit(inline="always")
def next_step(method, h, log_err, log_err_old, h_planned, rejected_last):
    """Hairer's PI step-size controller of ``method`` after an accepted step of size ``h`` with
    error ``err`` (``h_planned``: the size before clipping to a sample time, which the clipping
    says nothing against). Errors enter as logarithms (the previous one is kept from the last
    step)."""
    # err^0.17 / err_old^0.04 as one exp (two pow calls cost ~3x more); err = 0 gives
    # log_err = -inf and fac = 0, clipped below
    fac = math.exp(CONTROL[method, CTL_EXPO] * log_err
                   - CONTROL[method, CTL_BETA] * log_err_old) / SAFETY
    fac = max(CONTROL[method, CTL_FAC_MIN], min(CONTROL[method, CTL_FAC_MAX], fac))
    h_next = h / fac
    if rejected_last:
        return min(h_next, h)
    if h < h_planned:
        return max(h_next, h_planned)
    return h_next


@engine_jit(inline="always")
def rejected_step(method, h, err, t, min_step):
    """``(h_new, status)`` after the step ``h`` of ``method`` was rejected with error ``err`` at
    time ``t``: the shorter step to try, and a failure status if it fell below the smallest
    step."""
    if math.isfinite(err):
        h_new = h / min(CONTROL[method, CTL_FAC_MAX],
                        err ** CONTROL[method, CTL_REJECT_EXPO] / SAFETY)
        failure = STATUS_STEP_UNDERFLOW
    else:
        h_new = 0.1 * h
        failure = STATUS_NONFINITE
    if h_new < max(min_step, 10.0 * EPS * abs(t)):
        return h_new, failure
    return h_new, STATUS_SUCCESS


@engine_jit
def _rms(v, scale_base, rtol, atol, size):
    total = 0.0
    for i in range(size):
        r = v[i] / (atol + rtol * abs(scale_base[i]))
        total += r * r
    return math.sqrt(total / size)


@engine_jit
def initial_step(rhs, jac, mode, n, t, p, options, ws, t_span):
    """Hairer's starting step (Hairer et al. 1993, II.4), from ``ws.k[0] = f(t, y)``."""
    rtol = options[OPT_RTOL]
    atol = options[OPT_ATOL]
    y = ws.y
    k = ws.k
    f_out = ws.f_out
    y_stage = ws.y_stage
    size = y.shape[0]
    d0 = _rms(y, y, rtol, atol, size)
    d1 = _rms(k[0], y, rtol, atol, size)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_span)
    for i in range(size):
        y_stage[i] = y[i] + h0 * k[0, i]
    eval_rhs(rhs, jac, mode, n, t + h0, y_stage, p, f_out, ws.jac_matrix, ws.x_buf, ws.f_buf)
    ws.counters[CNT_RHS] += 1
    for i in range(size):
        f_out[i] = (f_out[i] - k[0, i]) / h0
    d2 = _rms(f_out, y, rtol, atol, size)
    if max(d1, d2) <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** CONTROL[method_of(ws.info), CTL_START_EXPO]
    h = min(100.0 * h0, h1)
    if not (h > 0.0 and math.isfinite(h)):
        h = 1e-6
    return min(h, options[OPT_MAX_STEP])
