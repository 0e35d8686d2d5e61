"""The explicit Runge-Kutta pairs of the engine, as data: Dormand-Prince 5(4) and 8(5,3).

* **DOPRI5** -- Dormand & Prince, J. Comput. Appl. Math. 6, 19-26, 1980; Hairer, Norsett &
  Wanner, *Solving Ordinary Differential Equations I*, 2nd ed. 1993, section II.5, Table 5.2,
  and the code DOPRI5. 7 stages, the 7th at the new point and reused as the next first stage
  (FSAL: the last row of ``A`` equals the 5th-order weights ``B``). Local error
  ``e = h sum_j E_j k_j`` and ``err = sqrt(mean((e_i / sc_i)^2))``,
  ``sc_i = atol + rtol max(|y_i|, |y_new_i|)``.
* **DOP853** -- Dormand & Prince's 8th-order method with the error estimators of orders 5 and 3
  (Hairer, Norsett & Wanner 1993, section II.10, and the code DOP853 of Hairer and Wanner,
  ``dop853.f``; the same coefficients are in SciPy's ``dop853_coefficients.py``): 12 stages, the
  8th-order solution, and its derivative ``f(t + h, y_new)`` as a 13th (FSAL) stage, written
  here as row 12 of :data:`DOP853_A` (``= B``, at ``c = 1``) so that the step loop of both pairs
  is the same: the last stage's argument is the new point. Combined error
  ``err = |h| E5^2 / sqrt(n (E5^2 + 0.01 E3^2))`` with ``E5^2 = sum_i (sum_j E5_j k_ij / sc_i)^2``
  and likewise ``E3`` (Hairer's DOP853). Rows 13-15 are the three extra stages of its
  7th-order dense output (:mod:`replicate.ode.dense`). The coefficients are transcribed from the
  30-digit decimals of ``dop853.f``; ``tests/test_tableau.py`` checks the order conditions.

A step of a pair is accepted if ``err <= 1``; :mod:`replicate.ode.controller` chooses the next
size from the method's order and controller constants (:data:`CONTROL`).

DOPRI5's stage loop is written out stage by stage (as in Hairer's DOPRI5) with the coefficients
as scalar constants read from the arrays, which lets the compiler keep them in registers; a
generic loop over the tableau cost about twice as much per step. DOP853's stages are written
out the same way, over the non-zero entries of each row (:func:`stage_point_dop853`).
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

# ---------------------------------------------------------------------------------------------
# Dormand-Prince 8(5,3) (DOP853)

#: Stage rows of a DOP853 step (12 stages and the FSAL derivative at the new point).
DOP853_STAGES = 13
#: Rows of the tableau including the three extra stages of the dense output.
DOP853_EXTENDED = 16

#: Non-zero entries ``{row: ((column, a), ...)}`` of DOP853's ``A`` (``dop853.f``; row 12 is
#: the weights ``B`` of the 8th-order solution, rows 13-15 the dense-output stages).
_DOP853_ROWS = {
    1: ((0, 5.26001519587677318785587544488e-2),),
    2: ((0, 1.97250569845378994544595329183e-2), (1, 5.91751709536136983633785987549e-2)),
    3: ((0, 2.95875854768068491816892993775e-2), (2, 8.87627564304205475450678981324e-2)),
    4: ((0, 2.41365134159266685502369798665e-1), (2, -8.84549479328286085344864962717e-1),
        (3, 9.24834003261792003115737966543e-1)),
    5: ((0, 3.7037037037037037037037037037e-2), (3, 1.70828608729473871279604482173e-1),
        (4, 1.25467687566822425016691814123e-1)),
    6: ((0, 3.7109375e-2), (3, 1.70252211019544039314978060272e-1),
        (4, 6.02165389804559606850219397283e-2), (5, -1.7578125e-2)),
    7: ((0, 3.70920001185047927108779319836e-2), (3, 1.70383925712239993810214054705e-1),
        (4, 1.07262030446373284651809199168e-1), (5, -1.53194377486244017527936158236e-2),
        (6, 8.27378916381402288758473766002e-3)),
    8: ((0, 6.24110958716075717114429577812e-1), (3, -3.36089262944694129406857109825),
        (4, -8.68219346841726006818189891453e-1), (5, 2.75920996994467083049415600797e1),
        (6, 2.01540675504778934086186788979e1), (7, -4.34898841810699588477366255144e1)),
    9: ((0, 4.77662536438264365890433908527e-1), (3, -2.48811461997166764192642586468),
        (4, -5.90290826836842996371446475743e-1), (5, 2.12300514481811942347288949897e1),
        (6, 1.52792336328824235832596922938e1), (7, -3.32882109689848629194453265587e1),
        (8, -2.03312017085086261358222928593e-2)),
    10: ((0, -9.3714243008598732571704021658e-1), (3, 5.18637242884406370830023853209),
         (4, 1.09143734899672957818500254654), (5, -8.14978701074692612513997267357),
         (6, -1.85200656599969598641566180701e1), (7, 2.27394870993505042818970056734e1),
         (8, 2.49360555267965238987089396762), (9, -3.0467644718982195003823669022)),
    11: ((0, 2.27331014751653820792359768449), (3, -1.05344954667372501984066689879e1),
         (4, -2.00087205822486249909675718444), (5, -1.79589318631187989172765950534e1),
         (6, 2.79488845294199600508499808837e1), (7, -2.85899827713502369474065508674),
         (8, -8.87285693353062954433549289258), (9, 1.23605671757943030647266201528e1),
         (10, 6.43392746015763530355970484046e-1)),
    12: ((0, 5.42937341165687622380535766363e-2), (5, 4.45031289275240888144113950566),
         (6, 1.89151789931450038304281599044), (7, -5.8012039600105847814672114227),
         (8, 3.1116436695781989440891606237e-1), (9, -1.52160949662516078556178806805e-1),
         (10, 2.01365400804030348374776537501e-1), (11, 4.47106157277725905176885569043e-2)),
    13: ((0, 5.61675022830479523392909219681e-2), (6, 2.53500210216624811088794765333e-1),
         (7, -2.46239037470802489917441475441e-1), (8, -1.24191423263816360469010140626e-1),
         (9, 1.5329179827876569731206322685e-1), (10, 8.20105229563468988491666602057e-3),
         (11, 7.56789766054569976138603589584e-3), (12, -8.298e-3)),
    14: ((0, 3.18346481635021405060768473261e-2), (5, 2.83009096723667755288322961402e-2),
         (6, 5.35419883074385676223797384372e-2), (7, -5.49237485713909884646569340306e-2),
         (10, -1.08347328697249322858509316994e-4), (11, 3.82571090835658412954920192323e-4),
         (12, -3.40465008687404560802977114492e-4), (13, 1.41312443674632500278074618366e-1)),
    15: ((0, -4.28896301583791923408573538692e-1), (5, -4.69762141536116384314449447206),
         (6, 7.68342119606259904184240953878), (7, 4.06898981839711007970213554331),
         (8, 3.56727187455281109270669543021e-1), (12, -1.39902416515901462129418009734e-3),
         (13, 2.9475147891527723389556272149), (14, -9.15095847217987001081870187138)),
}
DOP853_A = np.zeros((DOP853_EXTENDED, DOP853_EXTENDED))
for _row, _entries in _DOP853_ROWS.items():
    for _col, _value in _entries:
        DOP853_A[_row, _col] = _value
#: 8th-order weights (row 12 of A).
DOP853_B = DOP853_A[DOP853_STAGES - 1, : DOP853_STAGES - 1].copy()
#: Stage points: ``c_i`` of the 12 stages, 1 for the FSAL row, then the dense-output stages.
DOP853_C = np.array([
    0.0, 0.526001519587677318785587544488e-01, 0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510, 0.281649658092772603273242802490,
    0.333333333333333333333333333333, 0.25, 0.307692307692307692307692307692,
    0.651282051282051282051282051282, 0.6, 0.857142857142857142857142857142, 1.0, 1.0,
    0.1, 0.2, 0.777777777777777777777777777778,
])
#: 5th-order error estimate ``sum_j E5_j k_j`` (stages 1-12; ``dop853.f``: ``er1 .. er12``).
DOP853_E5 = np.zeros(DOP853_STAGES - 1)
for _col, _value in ((0, 0.1312004499419488073250102996e-1),
                     (5, -0.1225156446376204440720569753e+1),
                     (6, -0.4957589496572501915214079952),
                     (7, 0.1664377182454986536961530415e+1),
                     (8, -0.3503288487499736816886487290),
                     (9, 0.3341791187130174790297318841),
                     (10, 0.8192320648511571246570742613e-1),
                     (11, -0.2235530786388629525884427845e-1)):
    DOP853_E5[_col] = _value
#: 3rd-order error estimate: the 8th-order weights minus those of a 3rd-order solution
#: (``dop853.f``: ``bhh1 .. bhh3`` on stages 1, 9, 12).
DOP853_E3 = DOP853_B.copy()
DOP853_E3[0] -= 0.244094488188976377952755905512
DOP853_E3[8] -= 0.733846688281611857341361741547
DOP853_E3[11] -= 0.220588235294117647058823529412e-1

# ---------------------------------------------------------------------------------------------
# the methods as data

METHOD_DOPRI5 = 0
METHOD_DOP853 = 1
#: Setting names of the methods (``IntegratorOptions.method``), indexed by method id.
METHOD_NAMES = ("dopri5", "dop853")
#: Stage rows of a step per method (the last one is the FSAL derivative at the new point).
STAGE_ROWS = np.array([N_STAGES, DOP853_STAGES], dtype=np.int64)
#: Rows of ``k`` a workspace needs (DOP853 with its dense-output stages).
MAX_STAGE_ROWS = DOP853_EXTENDED

# Controller constants per method (columns ``CTL_*``), Hairer's defaults for each code: the
# error exponent ``1/(q+1) - 0.75 beta`` of the step-size factor ``fac = h / h_new`` and the PI
# weight ``beta`` of the previous error; the bounds of ``fac`` (DOPRI5: a step shrinks at most 5x
# and grows at most 10x; DOP853: fac1 = 0.333, fac2 = 6); the error exponent after a rejection
# (DOPRI5 here: 0.2); and the exponent ``1/(q+1)`` of the starting-step estimate.
CTL_EXPO = 0
CTL_BETA = 1
CTL_FAC_MAX = 2  # largest h / h_new (the most a step shrinks)
CTL_FAC_MIN = 3  # smallest h / h_new (one over the most a step grows)
CTL_REJECT_EXPO = 4
CTL_START_EXPO = 5
_DOPRI5_BETA = 0.04
CONTROL = np.array([
    [0.2 - 0.75 * _DOPRI5_BETA, _DOPRI5_BETA, 1.0 / 0.2, 1.0 / 10.0, 0.2, 0.2],
    [1.0 / 8.0, 0.0, 1.0 / 0.333, 1.0 / 6.0, 1.0 / 8.0, 1.0 / 8.0],
])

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



# ---------------------------------------------------------------------------------------------
# DOP853's stages and error estimate, written out like DOPRI5's

# DOP853's non-zero entries as scalar constants (see the module docstring)


def _row_entries(row):
    """The non-zero entries of row ``row`` of DOP853's ``A``, in column order."""
    return tuple(float(a) for a in DOP853_A[row] if a != 0.0)


_D1_0, = _row_entries(1)
_D2_0, _D2_1 = _row_entries(2)
_D3_0, _D3_2 = _row_entries(3)
_D4_0, _D4_2, _D4_3 = _row_entries(4)
_D5_0, _D5_3, _D5_4 = _row_entries(5)
_D6_0, _D6_3, _D6_4, _D6_5 = _row_entries(6)
_D7_0, _D7_3, _D7_4, _D7_5, _D7_6 = _row_entries(7)
_D8_0, _D8_3, _D8_4, _D8_5, _D8_6, _D8_7 = _row_entries(8)
_D9_0, _D9_3, _D9_4, _D9_5, _D9_6, _D9_7, _D9_8 = _row_entries(9)
_D10_0, _D10_3, _D10_4, _D10_5, _D10_6, _D10_7, _D10_8, _D10_9 = _row_entries(10)
_D11_0, _D11_3, _D11_4, _D11_5, _D11_6, _D11_7, _D11_8, _D11_9, _D11_10 = _row_entries(11)
_D12_0, _D12_5, _D12_6, _D12_7, _D12_8, _D12_9, _D12_10, _D12_11 = _row_entries(12)
_D13_0, _D13_6, _D13_7, _D13_8, _D13_9, _D13_10, _D13_11, _D13_12 = _row_entries(13)
_D14_0, _D14_5, _D14_6, _D14_7, _D14_10, _D14_11, _D14_12, _D14_13 = _row_entries(14)
_D15_0, _D15_5, _D15_6, _D15_7, _D15_8, _D15_12, _D15_13, _D15_14 = _row_entries(15)


@engine_jit(inline="always")
def stage_point_dop853(stage, h, y, k, out, size):
    """Argument ``y + h sum_j A[stage, j] k_j`` of DOP853's row ``stage`` (1..15; 12 = the
    8th-order solution) for the first ``size`` components."""
    if stage == 1:
        for i in range(size):
            out[i] = y[i] + h * (_D1_0 * k[0, i])
    elif stage == 2:
        for i in range(size):
            out[i] = y[i] + h * (_D2_0 * k[0, i] + _D2_1 * k[1, i])
    elif stage == 3:
        for i in range(size):
            out[i] = y[i] + h * (_D3_0 * k[0, i] + _D3_2 * k[2, i])
    elif stage == 4:
        for i in range(size):
            out[i] = y[i] + h * (_D4_0 * k[0, i] + _D4_2 * k[2, i] + _D4_3 * k[3, i])
    elif stage == 5:
        for i in range(size):
            out[i] = y[i] + h * (_D5_0 * k[0, i] + _D5_3 * k[3, i] + _D5_4 * k[4, i])
    elif stage == 6:
        for i in range(size):
            out[i] = y[i] + h * (_D6_0 * k[0, i] + _D6_3 * k[3, i] + _D6_4 * k[4, i]
                                 + _D6_5 * k[5, i])
    elif stage == 7:
        for i in range(size):
            out[i] = y[i] + h * (_D7_0 * k[0, i] + _D7_3 * k[3, i] + _D7_4 * k[4, i]
                                 + _D7_5 * k[5, i] + _D7_6 * k[6, i])
    elif stage == 8:
        for i in range(size):
            out[i] = y[i] + h * (_D8_0 * k[0, i] + _D8_3 * k[3, i] + _D8_4 * k[4, i]
                                 + _D8_5 * k[5, i] + _D8_6 * k[6, i] + _D8_7 * k[7, i])
    elif stage == 9:
        for i in range(size):
            out[i] = y[i] + h * (_D9_0 * k[0, i] + _D9_3 * k[3, i] + _D9_4 * k[4, i]
                                 + _D9_5 * k[5, i] + _D9_6 * k[6, i] + _D9_7 * k[7, i]
                                 + _D9_8 * k[8, i])
    elif stage == 10:
        for i in range(size):
            out[i] = y[i] + h * (_D10_0 * k[0, i] + _D10_3 * k[3, i] + _D10_4 * k[4, i]
                                 + _D10_5 * k[5, i] + _D10_6 * k[6, i] + _D10_7 * k[7, i]
                                 + _D10_8 * k[8, i] + _D10_9 * k[9, i])
    elif stage == 11:
        for i in range(size):
            out[i] = y[i] + h * (_D11_0 * k[0, i] + _D11_3 * k[3, i] + _D11_4 * k[4, i]
                                 + _D11_5 * k[5, i] + _D11_6 * k[6, i] + _D11_7 * k[7, i]
                                 + _D11_8 * k[8, i] + _D11_9 * k[9, i] + _D11_10 * k[10, i])
    elif stage == 12:
        for i in range(size):
            out[i] = y[i] + h * (_D12_0 * k[0, i] + _D12_5 * k[5, i] + _D12_6 * k[6, i]
                                 + _D12_7 * k[7, i] + _D12_8 * k[8, i] + _D12_9 * k[9, i]
                                 + _D12_10 * k[10, i] + _D12_11 * k[11, i])
    elif stage == 13:
        for i in range(size):
            out[i] = y[i] + h * (_D13_0 * k[0, i] + _D13_6 * k[6, i] + _D13_7 * k[7, i]
                                 + _D13_8 * k[8, i] + _D13_9 * k[9, i] + _D13_10 * k[10, i]
                                 + _D13_11 * k[11, i] + _D13_12 * k[12, i])
    elif stage == 14:
        for i in range(size):
            out[i] = y[i] + h * (_D14_0 * k[0, i] + _D14_5 * k[5, i] + _D14_6 * k[6, i]
                                 + _D14_7 * k[7, i] + _D14_10 * k[10, i] + _D14_11 * k[11, i]
                                 + _D14_12 * k[12, i] + _D14_13 * k[13, i])
    else:
        for i in range(size):
            out[i] = y[i] + h * (_D15_0 * k[0, i] + _D15_5 * k[5, i] + _D15_6 * k[6, i]
                                 + _D15_7 * k[7, i] + _D15_8 * k[8, i] + _D15_12 * k[12, i]
                                 + _D15_13 * k[13, i] + _D15_14 * k[14, i])


_E5_0, _E5_5, _E5_6, _E5_7, _E5_8, _E5_9, _E5_10, _E5_11 = (
    float(DOP853_E5[c]) for c in (0, 5, 6, 7, 8, 9, 10, 11))
_E3_0, _E3_5, _E3_6, _E3_7, _E3_8, _E3_9, _E3_10, _E3_11 = (
    float(DOP853_E3[c]) for c in (0, 5, 6, 7, 8, 9, 10, 11))
# both estimators vanish on stages 2-5
assert not np.any(DOP853_E5[1:5]) and not np.any(DOP853_E3[1:5])


@engine_jit(inline="always")
def error_norm_dop853(h, y, y_new, k, y_err, rtol, atol, ends_on_kink):
    """DOP853's ``err`` of the step ``y -> y_new`` of size ``h``: the 5th-order estimate,
    corrected by the 3rd-order one as in Hairer's code, or, for a step that ends on a kink of
    the field, the 5th-order estimate alone (see :func:`local_error`). Writes ``h E5 k`` into
    ``y_err``."""
    size = y.shape[0]
    sum5 = 0.0
    sum3 = 0.0
    for i in range(size):
        e5 = (_E5_0 * k[0, i] + _E5_5 * k[5, i] + _E5_6 * k[6, i] + _E5_7 * k[7, i]
              + _E5_8 * k[8, i] + _E5_9 * k[9, i] + _E5_10 * k[10, i] + _E5_11 * k[11, i])
        e3 = (_E3_0 * k[0, i] + _E3_5 * k[5, i] + _E3_6 * k[6, i] + _E3_7 * k[7, i]
              + _E3_8 * k[8, i] + _E3_9 * k[9, i] + _E3_10 * k[10, i] + _E3_11 * k[11, i])
        y_err[i] = h * e5
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        r5 = e5 / scale
        r3 = e3 / scale
        sum5 += r5 * r5
        sum3 += r3 * r3
    if ends_on_kink:
        return abs(h) * math.sqrt(sum5 / size)
    if sum5 == 0.0 and sum3 == 0.0:
        return 0.0
    return abs(h) * sum5 / math.sqrt(size * (sum5 + 0.01 * sum3))


@engine_jit(inline="always")
def stage_argument(method, stage, h, y, k, out):
    """Argument of stage ``stage`` of a step of ``method`` (the last stage's is the new point)."""
    if method == METHOD_DOP853:
        stage_point_dop853(stage, h, y, k, out, y.shape[0])
    else:
        stage_point(stage, h, y, k, out)


@engine_jit(inline="always")
def stage_time(method, stage):
    """``c`` of stage ``stage`` of ``method``."""
    if method == METHOD_DOP853:
        return DOP853_C[stage]
    return DOPRI_C[stage]


@engine_jit(inline="always")
def local_error(method, h, y, y_new, k, y_err, rtol, atol, ends_on_kink):
    """``err`` of the step just computed with ``method``; ``ends_on_kink``: the step was re-taken
    to end on an event surface.

    DOP853's combined estimate scales the 5th-order one down by
    ``sqrt(E5^2 / (E5^2 + 0.01 E3^2))``, on the premise of a smooth solution, over which the
    8th-order error is far below the 5th-order estimate. A step that ends on a kink has its last
    stage arguments (``c = 1``, of low order) on either side of the surface, and its error is of
    the order of the 5th-order estimate itself (measured on the dead-zone oscillator, a step of
    0.186 ending where contact is lost: error 1.2e-10, 5th-order estimate 3.2e-10, combined
    estimate 2e-13, so the step passed at rtol 1e-12); such a step is held to the 5th-order
    estimate. DOPRI5's estimate is used as it is."""
    if method == METHOD_DOP853:
        return error_norm_dop853(h, y, y_new, k, y_err, rtol, atol, ends_on_kink)
    return error_norm(h, y, y_new, k, y_err, rtol, atol)
