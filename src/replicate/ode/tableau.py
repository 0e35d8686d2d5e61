"""The Dormand-Prince 5(4) pair: Butcher tableau, stage points and local error estimate.

Dormand & Prince, J. Comput. Appl. Math. 6, 19-26, 1980; Hairer, Norsett & Wanner, *Solving
Ordinary Differential Equations I*, 2nd ed. 1993, section II.5, Table 5.2, and the code DOPRI5.

* The tableau is data (:data:`DOPRI_C`, :data:`DOPRI_A`, :data:`DOPRI_B`, :data:`DOPRI_E`); the
  7th stage is evaluated at the new point and reused as the next first stage (FSAL: the last row
  of ``A`` equals the 5th-order weights ``B``).
* Local error ``e = h sum_j E_j k_j`` and its norm
  ``err = sqrt(mean((e_i / (atol + rtol max(|y_i|, |y_new_i|)))^2))``; a step is accepted if
  ``err <= 1`` (:mod:`replicate.ode.controller` chooses the next size).

The stage loop is written out stage by stage (as in Hairer's DOPRI5) with the coefficients as
scalar constants read from the arrays, which lets the compiler keep them in registers; a generic
loop over the tableau costs about twice as much per step.
"""

from __future__ import annotations

import math

import numpy as np

from replicate.ode.cache import engine_jit

DOPRI_C = np.array([0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0])
DOPRI_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0,
         0.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    ]
)
#: 5th-order weights (= last row of A: the FSAL property).
DOPRI_B = np.array([35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0,
                    11.0 / 84.0, 0.0])
#: Difference of the 5th- and 4th-order weights: local error estimate ``h sum_j E_j k_j``.
DOPRI_E = np.array([71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                    22.0 / 525.0, -1.0 / 40.0])
#: Number of stages (the last one at the new point, FSAL).
N_STAGES = 7

# the non-zero entries as scalar constants (see the module docstring)
_A21 = float(DOPRI_A[1, 0])
_A31, _A32 = (float(x) for x in DOPRI_A[2, :2])
_A41, _A42, _A43 = (float(x) for x in DOPRI_A[3, :3])
_A51, _A52, _A53, _A54 = (float(x) for x in DOPRI_A[4, :4])
_A61, _A62, _A63, _A64, _A65 = (float(x) for x in DOPRI_A[5, :5])
_A71, _A72, _A73, _A74, _A75, _A76 = (float(x) for x in DOPRI_A[6, :6])
_E1, _E2, _E3, _E4, _E5, _E6, _E7 = (float(x) for x in DOPRI_E)
assert _A72 == 0.0 and _E2 == 0.0 and DOPRI_C[5] == DOPRI_C[6] == 1.0
assert np.array_equal(DOPRI_A[6], DOPRI_B)


@engine_jit(inline="always")
def stage_point(stage, h, y, k, out):
    """Argument of stage ``stage`` (1..6; 6 = the 7th stage, i.e. the 5th-order solution)."""
    size = y.shape[0]
    if stage == 1:
        for i in range(size):
            out[i] = y[i] + h * (_A21 * k[0, i])
    elif stage == 2:
        for i in range(size):
            out[i] = y[i] + h * (_A31 * k[0, i] + _A32 * k[1, i])
    elif stage == 3:
        for i in range(size):
            out[i] = y[i] + h * (_A41 * k[0, i] + _A42 * k[1, i] + _A43 * k[2, i])
    elif stage == 4:
        for i in range(size):
            out[i] = y[i] + h * (_A51 * k[0, i] + _A52 * k[1, i] + _A53 * k[2, i]
                                 + _A54 * k[3, i])
    elif stage == 5:
        for i in range(size):
            out[i] = y[i] + h * (_A61 * k[0, i] + _A62 * k[1, i] + _A63 * k[2, i]
                                 + _A64 * k[3, i] + _A65 * k[4, i])
    else:
        for i in range(size):
            out[i] = y[i] + h * (_A71 * k[0, i] + _A73 * k[2, i] + _A74 * k[3, i]
                                 + _A75 * k[4, i] + _A76 * k[5, i])


@engine_jit(inline="always")
def store_stage(stage, f, k):
    """``k[stage] = f``."""
    for i in range(f.shape[0]):
        k[stage, i] = f[i]


@engine_jit(inline="always")
def error_norm(h, y, y_new, k, y_err, rtol, atol):
    """``err`` of the step ``y -> y_new`` of size ``h`` (writes the error estimate ``y_err``)."""
    size = y.shape[0]
    for i in range(size):
        y_err[i] = h * (_E1 * k[0, i] + _E3 * k[2, i] + _E4 * k[3, i] + _E5 * k[4, i]
                        + _E6 * k[5, i] + _E7 * k[6, i])
    total = 0.0
    for i in range(size):
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        r = y_err[i] / scale
        total += r * r
    return math.sqrt(total / size)

