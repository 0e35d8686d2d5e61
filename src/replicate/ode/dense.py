"""Dense output: DOPRI5's continuous extension of order 4 (Hairer, Norsett & Wanner 1993,
II.6; the code DOPRI5, ``rcont1..5``).

``y(t + theta h) = r0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta) r4)))``, with the
coefficients of :func:`dense_coefficients`. It matches ``y`` and ``f`` at both ends of the step,
so the derivative of a component changes sign inside a step iff the first-stage and FSAL slopes
have opposite signs (how extrema are bracketed).
"""

from __future__ import annotations

import numpy as np

from replicate.ode.cache import engine_jit

#: Coefficients ``d_j`` of the 4th-order continuous extension (Hairer's DOPRI5, ``rcont5``).
DOPRI_DENSE = np.array([-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
                        -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                        -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0])


@engine_jit
def dense_coefficients(y, y_new, k, dense, h, size):
    """Hairer's ``rcont`` for the first ``size`` components of the step just computed."""
    for i in range(size):
        diff = y_new[i] - y[i]
        bspl = h * k[0, i] - diff
        dense[0, i] = y[i]
        dense[1, i] = diff
        dense[2, i] = bspl
        dense[3, i] = diff - h * k[6, i] - bspl
        acc = 0.0
        for j in range(7):
            acc += DOPRI_DENSE[j] * k[j, i]
        dense[4, i] = h * acc


@engine_jit
def dense_value(dense, theta, i):
    """Component ``i`` of the dense output at ``t + theta h``."""
    th1 = 1.0 - theta
    return dense[0, i] + theta * (
        dense[1, i] + th1 * (dense[2, i] + theta * (dense[3, i] + th1 * dense[4, i]))
    )


@engine_jit
def dense_slope(dense, theta, i):
    """``d/dtheta`` of component ``i`` of the dense output (= ``h dy_i/dt``)."""
    th1 = 1.0 - theta
    inner = dense[2, i] + theta * (dense[3, i] + th1 * dense[4, i])
    inner_slope = dense[3, i] + (1.0 - 2.0 * theta) * dense[4, i]
    return dense[1, i] + (th1 - theta) * inner + theta * th1 * inner_slope
