"""Dense output: the continuous extension of a step, DOPRI5's of order 4 and DOP853's of order 7
(Hairer, Norsett & Wanner 1993, II.6; the codes DOPRI5, ``rcont1..5``, and DOP853,
``rcont1..8``).

Both have the same nested form in ``theta`` and ``theta1 = 1 - theta``,

``y(t + theta h) = d0 + theta (d1 + theta1 (d2 + theta (d3 + theta1 (d4 + ...))))``

with 5 coefficients for DOPRI5 (from the 7 stages of the step: :func:`dense_coefficients`) and 8
for DOP853 (from its 12 stages, the FSAL stage and three more evaluations of the field, made only
when a step's dense output is needed: :func:`dense_coefficients_dop853`). Each matches ``y`` and
``f`` at both ends of the step, so the derivative of a component changes sign inside a step iff
the first-stage and FSAL slopes have opposite signs (how extrema are bracketed). An event
landing only needs the extension near the end of a re-taken step, where any of them is exact to
rounding; the 7th order of DOP853's makes located extrema as accurate as its steps.
"""

from __future__ import annotations

import numpy as np

from replicate.ode.augmented import core_size, trajectories
from replicate.ode.cache import engine_jit
from replicate.ode.tableau import (DOP853_C, DOP853_EXTENDED, DOP853_STAGES, METHOD_DOP853,
                                   stage_point_dop853)
from replicate.ode.workspace import CNT_RHS

#: Coefficients ``d_j`` of the 4th-order continuous extension (Hairer's DOPRI5, ``rcont5``).
DOPRI_DENSE = np.array([-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
                        -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                        -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0])

#: DOP853's coefficients ``d4 .. d7 = h sum_j D[r, j] k_j`` over its 16 stages (``dop853.f``,
#: ``d41 .. d716``; stages 2-5 do not enter).
DOP853_DENSE = np.zeros((4, DOP853_EXTENDED))
_DENSE_COLUMNS = (0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
for _row, _values in enumerate((
    (-0.84289382761090128651353491142e+1, 0.56671495351937776962531783590,
     -0.30689499459498916912797304727e+1, 0.23846676565120698287728149680e+1,
     0.21170345824450282767155149946e+1, -0.87139158377797299206789907490,
     0.22404374302607882758541771650e+1, 0.63157877876946881815570249290,
     -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e+2,
     -0.91946323924783554000451984436e+1, -0.44360363875948939664310572000e+1),
    (0.10427508642579134603413151009e+2, 0.24228349177525818288430175319e+3,
     0.16520045171727028198505394887e+3, -0.37454675472269020279518312152e+3,
     -0.22113666853125306036270938578e+2, 0.77334326684722638389603898808e+1,
     -0.30674084731089398182061213626e+2, -0.93321305264302278729567221706e+1,
     0.15697238121770843886131091075e+2, -0.31139403219565177677282850411e+2,
     -0.93529243588444783865713862664e+1, 0.35816841486394083752465898540e+2),
    (0.19985053242002433820987653617e+2, -0.38703730874935176555105901742e+3,
     -0.18917813819516756882830838328e+3, 0.52780815920542364900561016686e+3,
     -0.11573902539959630126141871134e+2, 0.68812326946963000169666922661e+1,
     -0.10006050966910838403183860980e+1, 0.77771377980534432092869265740,
     -0.27782057523535084065932004339e+1, -0.60196695231264120758267380846e+2,
     0.84320405506677161018159903784e+2, 0.11992291136182789328035130030e+2),
    (-0.25693933462703749003312586129e+2, -0.15418974869023643374053993627e+3,
     -0.23152937917604549567536039109e+3, 0.35763911791061412378285349910e+3,
     0.93405324183624310003907691704e+2, -0.37458323136451633156875139351e+2,
     0.10409964950896230045147246184e+3, 0.29840293426660503123344363579e+2,
     -0.43533456590011143754432175058e+2, 0.96324553959188282948394950600e+2,
     -0.39177261675615439165231486172e+2, -0.14972683625798562581422125276e+3),
)):
    DOP853_DENSE[_row, list(_DENSE_COLUMNS)] = _values
_DENSE_AT = DOP853_DENSE[:, list(_DENSE_COLUMNS)].copy()
_DENSE_COLUMN_INDEX = np.array(_DENSE_COLUMNS, dtype=np.int64)
#: The FSAL row of a DOP853 step (``f(t + h, y_new)``).
_FSAL = DOP853_STAGES - 1


@engine_jit
def _end_point_coefficients(y, y_new, k, dense, h, size, fsal):
    """The first four coefficients, common to both methods: they make the extension match ``y``
    and ``f`` at both ends of the step (``k[fsal]``: the derivative at the new point)."""
    for i in range(size):
        diff = y_new[i] - y[i]
        bspl = h * k[0, i] - diff
        dense[0, i] = y[i]
        dense[1, i] = diff
        dense[2, i] = bspl
        dense[3, i] = diff - h * k[fsal, i] - bspl


@engine_jit
def dense_coefficients(y, y_new, k, dense, h, size):
    """Hairer's ``rcont`` (DOPRI5) for the first ``size`` components of the step just computed."""
    _end_point_coefficients(y, y_new, k, dense, h, size, 6)
    for i in range(size):
        acc = 0.0
        for j in range(7):
            acc += DOPRI_DENSE[j] * k[j, i]
        dense[4, i] = h * acc


@engine_jit
def dense_coefficients_dop853(rhs, p, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf, f_buf,
                              counters):
    """Hairer's ``rcont1..8`` (DOP853) of the model states of the step ``[t, t + h]`` just
    computed: the three extra stages first (rows 13-15 of ``k``, model states only; the field's
    ``rhs`` is evaluated on each trajectory of the integrated vector, in ``x_buf``/``f_buf``, the
    stage arguments in ``y_stage``; counted in ``counters``)."""
    core = core_size(mode, n)
    parts = trajectories(mode)
    for stage in range(DOP853_STAGES, DOP853_EXTENDED):
        stage_point_dop853(stage, h, y, k, y_stage, core)
        ts = t + DOP853_C[stage] * h
        for part in range(parts):
            for i in range(n):
                x_buf[i] = y_stage[part * n + i]
            rhs(ts, x_buf, p, f_buf)
            for i in range(n):
                k[stage, part * n + i] = f_buf[i]
    counters[CNT_RHS] += (DOP853_EXTENDED - DOP853_STAGES) * parts
    _end_point_coefficients(y, y_new, k, dense, h, core, _FSAL)
    for i in range(core):
        for r in range(4):
            acc = 0.0
            for m in range(_DENSE_COLUMN_INDEX.shape[0]):
                acc += _DENSE_AT[r, m] * k[_DENSE_COLUMN_INDEX[m], i]
            dense[4 + r, i] = h * acc


@engine_jit(inline="always")
def prepare_dense(rhs, p, method, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf, f_buf,
                  counters):
    """The dense output of ``method`` for the model states of the step ``[t, t + h]`` just
    computed (its stages in ``k``, its end point in ``y_new``) into ``dense``. The arrays are
    the workspace's, handed over one by one: a rare-path helper handed the whole workspace pays
    a reference-count pair for each of its 18 arrays."""
    if method == METHOD_DOP853:
        dense_coefficients_dop853(rhs, p, mode, n, t, h, y, y_new, k, dense, y_stage, x_buf,
                                  f_buf, counters)
    else:
        dense_coefficients(y, y_new, k, dense, h, core_size(mode, n))


@engine_jit
def dense_value(method, dense, theta, i):
    """Component ``i`` of the dense output of ``method`` at ``t + theta h``."""
    th1 = 1.0 - theta
    if method == METHOD_DOP853:
        inner = dense[4, i] + theta * (dense[5, i] + th1 * (dense[6, i] + theta * dense[7, i]))
        return dense[0, i] + theta * (dense[1, i] + th1 * (
            dense[2, i] + theta * (dense[3, i] + th1 * inner)))
    return dense[0, i] + theta * (
        dense[1, i] + th1 * (dense[2, i] + theta * (dense[3, i] + th1 * dense[4, i]))
    )


@engine_jit
def dense_slope(method, dense, theta, i):
    """``d/dtheta`` of component ``i`` of the dense output of ``method`` (= ``h dy_i/dt``)."""
    th1 = 1.0 - theta
    if method == METHOD_DOP853:
        # the nested form from the inside out, value and derivative together (d th1 = -d theta)
        u = dense[6, i] + theta * dense[7, i]
        du = dense[7, i]
        for j in range(5, 0, -1):
            if j % 2 == 1:
                du = -u + th1 * du
                u = dense[j, i] + th1 * u
            else:
                du = u + theta * du
                u = dense[j, i] + theta * u
        return u + theta * du
    inner = dense[2, i] + theta * (dense[3, i] + th1 * dense[4, i])
    inner_slope = dense[3, i] + (1.0 - 2.0 * theta) * dense[4, i]
    return dense[1, i] + (th1 - theta) * inner + theta * th1 * inner_slope
