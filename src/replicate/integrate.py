"""Compiled ODE integration: adaptive Dormand-Prince 5(4) with event location, and fixed-step RK4.

Vector-field contract
---------------------
A model is three (optionally four) numba-compiled functions on flat float64 arrays,

* ``rhs(t, y, p, dydt)``   writes ``dydt = f(t, y; p)`` (``y``, ``p``, ``dydt``: 1-D float64);
* ``jac(t, y, p, J)``      writes every entry of the ``n x n`` Jacobian ``J[i, j] = d f_i / d y_j``
  (2-D float64, C order; the integrator zeroes ``J`` before the call, so a sparse Jacobian may
  write only its non-zero entries);
* ``events(t, y, p, g)``   writes the ``n_events`` event functions ``g`` (may be 0 of them) whose
  sign changes mark the kinks of the vector field (System A: ``D - b`` and ``D + b``);
* ``observables(t, y, p, out)`` (optional) writes ``n_observables`` scalars whose running maximum
  and minimum over the recorded window are reported.

All arrays are C-contiguous; the functions return nothing, must not allocate (they run inside the
step loop) and must not raise. Decorate them with ``replicate._numba.jit`` (plain ``@jit`` is
enough: the kernels compile the contract signature on first use). They are bundled with their
sizes and parameter vector in a :class:`VectorField`; the integrator and :mod:`replicate.lyapunov`
take that object, so a new model needs no change here.

Why the functions are passed as first-class function pointers
------------------------------------------------------------
numba's ``cache=True`` does not work for a kernel that receives a jitted function as an ordinary
argument (its type is the specific dispatcher, whose pickled form carries a per-process UUID), nor
for a kernel built as a closure over it: measured in a fresh process, the kernel is recompiled on
every run and a new cache entry is written each time. The kernels here are therefore compiled
with an explicit signature whose function arguments have the *type* ``numba.types.FunctionType``
of the contract signature (:data:`RHS_TYPE`, ...). Any conforming model function converts to that
type at call time; the kernel is compiled **once for all models**, cached on disk, and a new
process loads it (measured: first call about 1 ms instead of 10-30 s of compilation; see
``tests/test_integrate.py::test_kernels_load_from_cache_in_a_new_process``). A call through the
function pointer costs ~2 ns more than an inlined call (RK4 step of the gear model: 131 ns vs
122 ns, ``benchmarks/``), but *handing* a function value to another compiled function costs
~30-40 ns each time (even to one inlined at the IR level), so the stepping loop
(:func:`advance`) calls the model functions in its own body and helpers on the hot path take
only arrays. The on-disk cache is also keyed on the contents of ``_numba.py`` and of this file
(for the Lyapunov kernels, which call this module's stepping core), since numba itself only
checks the file that defines a kernel.

API
---
* :func:`integrate_periods` -- transient then recorded window, stroboscopic samples, extrema,
  observables, time inside an event-defined region, event log: a :class:`Trajectory`.
* :func:`integrate_rk4` -- fixed-step RK4: a :class:`FixedStepTrajectory`.
* Low level, for other kernels (:mod:`replicate.lyapunov`): :func:`new_workspace`,
  :func:`new_recorder`, :func:`start`, :func:`advance` (to an exact time), :func:`refresh` (after
  changing the state in place), :func:`open_window`; modes ``MODE_STATE``,
  ``MODE_VARIATIONAL`` (state + tangent matrix + integral of ``trace J``), ``MODE_PAIR``.

Method (Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed. 1993,
section II.5 and the code DOPRI5; Dormand & Prince, J. Comput. Appl. Math. 6, 19-26, 1980)
------------------------------------------------------------------------------------------
* The Butcher tableau is data (:data:`DOPRI_C`, :data:`DOPRI_A`, :data:`DOPRI_B`,
  :data:`DOPRI_E`); the 7th stage is evaluated at the new point and reused as the next first stage
  (FSAL).
* Error ``err = sqrt(mean((e_i / (atol + rtol max(|y_i|, |y_new_i|)))^2))`` with
  ``e = h sum_j E_j k_j``; accept if ``err <= 1``. Step control is Hairer's PI controller:
  ``h_new = h / clip(err^0.17 / err_old^0.04 / 0.9, 1/10, 5)``; after a rejection
  ``h_new = h / min(5, err^0.2 / 0.9)`` and the following step may not grow.
* Dense output is DOPRI5's continuous extension of order 4 (coefficients :data:`DOPRI_DENSE`),
  ``y(t + theta h) = r0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta) r4)))``.
  It matches ``y`` and ``f`` at both ends of the step, so the derivative of a component changes
  sign inside a step iff the first-stage and FSAL slopes have opposite signs.
* Steps land exactly on the sample times ``t0 + j T / s`` (stroboscopic Poincare samples every
  ``s`` samples): the step is clipped to the sample time, and halved when one more full step would
  leave a sliver.
* Events: after every trial step the event functions are evaluated at the new point, *before*
  the error test (a kink inside a step inflates its error estimate; rejecting it would only shrink
  the step until the kink is resolved by brute force: measured 7.8 rejections per crossing
  instead of 0.1). If any ``g_k`` has changed sign relative to the side the trajectory is on, the
  earliest crossing is found on the dense output (Illinois regula falsi), the step is
  **re-taken** with the shortened size so that it ends on the crossing (with its own error test),
  and the landing is refined with the dense output of the re-taken step (which is on the smooth
  side of the kink) until the crossing time is known to ``max(event_tol, 4 eps |t|)``. No step
  therefore straddles a kink by more than that, and the order of the method is kept for fields
  that are only piecewise smooth. The side of each event is tracked explicitly (it flips at a
  located crossing), so a landing a rounding error short of the surface is not found again. Limitation: a surface crossed twice inside one step (a graze shorter
  than a step) is not seen, as in any sign-change event detector.
* Local extrema of a chosen state component in the recorded window are located as the roots of
  the derivative of the dense output (Illinois), their values taken from the dense output.
* Failures end the trajectory with a status (:data:`STATUS_MESSAGES`) and never raise from the
  kernel: step size below ``max(min_step, 10 eps |t|)``, non-finite state or trial step, ``|y_i|``
  above ``state_bound``, more than ``max_steps`` steps.

Fixed-step RK4 (:func:`integrate_rk4`) is the classical 4-stage method on a uniform grid, with no
event location (its order drops to 2 at kinks); it exists for comparison and benchmarks. Its step
loop works only in buffers allocated before the loop (no heap allocation per step).
"""

from __future__ import annotations

import functools
import hashlib
import math
from collections import namedtuple
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numba import types
from numba.core.caching import FunctionCache

from replicate import _numba as _numba_module
from replicate._numba import jit

# ---------------------------------------------------------------------------------------------
# the contract as numba types

_F8 = types.float64
_I8 = types.int64
VECTOR = types.float64[::1]
MATRIX = types.float64[:, ::1]
INDEX_VECTOR = types.int64[::1]

#: ``rhs(t, y, p, dydt)``; ``events`` and ``observables`` have the same signature.
RHS_SIGNATURE = types.void(_F8, VECTOR, VECTOR, VECTOR)
#: ``jac(t, y, p, J)``.
JAC_SIGNATURE = types.void(_F8, VECTOR, VECTOR, MATRIX)
RHS_TYPE = types.FunctionType(RHS_SIGNATURE)
JAC_TYPE = types.FunctionType(JAC_SIGNATURE)
EVENTS_TYPE = RHS_TYPE
OBSERVABLES_TYPE = RHS_TYPE


@jit
def no_events(t, y, p, g):
    """Event function of a smooth field: writes nothing (use with ``n_events = 0``)."""
    return


@jit
def no_observables(t, y, p, out):
    """Observables of a field that reports none (``n_observables = 0``)."""
    return


# ---------------------------------------------------------------------------------------------
# status codes

STATUS_SUCCESS = 0
STATUS_MAX_STEPS = 1
STATUS_STEP_UNDERFLOW = 2
STATUS_NONFINITE = 3
STATUS_STATE_BOUND = 4

STATUS_MESSAGES = {
    STATUS_SUCCESS: "success",
    STATUS_MAX_STEPS: "maximum number of steps reached",
    STATUS_STEP_UNDERFLOW: "step size fell below the minimum step",
    STATUS_NONFINITE: "the state or a trial step became non-finite",
    STATUS_STATE_BOUND: "a state component exceeded the state bound",
}

# ---------------------------------------------------------------------------------------------
# Dormand-Prince 5(4) tableau (Dormand & Prince 1980; Hairer et al. 1993, Table II.5.2)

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
#: Coefficients ``d_j`` of the 4th-order continuous extension (Hairer's DOPRI5, ``rcont5``).
DOPRI_DENSE = np.array([-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
                        -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                        -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0])

# Step-size controller (Hairer's DOPRI5 defaults).
_SAFETY = 0.9
_FAC_MIN = 0.2  # the step shrinks by at most 5x per attempt
_FAC_MAX = 10.0
_BETA = 0.04
_EXPO = 0.2 - 0.75 * _BETA

_EPS = 2.220446049250313e-16
_LOG_ERR_FLOOR = math.log(1e-4)  # Hairer's floor on the previous error in the PI controller
_MAX_LANDING_ITERATIONS = 8
_MAX_ROOT_ITERATIONS = 200

# Integration modes: what the integrated vector is.
MODE_STATE = 0  # y (n)
MODE_VARIATIONAL = 1  # y (n), tangent matrix Phi (n*n, row-major), integral of trace(J) (1)
MODE_PAIR = 2  # reference y (n) and a second trajectory (n), for two-trajectory estimates

# Layout of the packed options vector.
OPT_RTOL = 0
OPT_ATOL = 1
OPT_FIRST_STEP = 2
OPT_MAX_STEP = 3
OPT_MIN_STEP = 4
OPT_STATE_BOUND = 5
OPT_MAX_STEPS = 6
OPT_EVENT_TOL = 7
N_OPTIONS = 8

# Workspace scalars and counters.
_S_T = 0
_S_H = 1
_S_ERR_OLD = 2
_S_REJECTED = 3
N_SCALARS = 4
CNT_STEPS = 0
CNT_REJECTED = 1
CNT_RHS = 2
CNT_EVENTS = 3
CNT_EVENTS_UNCONVERGED = 4
CNT_MAXIMA = 5
CNT_LOGGED_EVENTS = 6
N_COUNTERS = 7

# Recorder totals.
_R_TIME_INSIDE = 0
_R_TIME_RECORDED = 1
_R_COMPONENT_MAX = 2
_R_COMPONENT_MIN = 3
N_TOTALS = 4


@dataclass(frozen=True)
class IntegratorOptions:
    """Settings of the adaptive integrator.

    ``rtol``/``atol``: relative/absolute tolerance of the local error; ``first_step``: initial
    step (0 = automatic, Hairer's estimate); ``max_step``: largest step; ``min_step``: smallest
    step the error control may force (below it: ``STATUS_STEP_UNDERFLOW``); ``state_bound``: a
    state component beyond it ends the run (``STATUS_STATE_BOUND``); ``max_steps``: accepted
    steps per call; ``event_tol``: tolerance on a located crossing time (absolute; at least
    4 eps |t| is used).
    """

    rtol: float = 1e-9
    atol: float = 1e-12
    first_step: float = 0.0
    max_step: float = math.inf
    min_step: float = 1e-12
    state_bound: float = 1e8
    max_steps: int = 50_000_000
    event_tol: float = 1e-13

    def __post_init__(self):
        _require(self.rtol, "rtol", lambda v: 100 * _EPS <= v < 1.0, f"in [{100 * _EPS:.3g}, 1)")
        _require(self.atol, "atol", lambda v: 0.0 <= v < math.inf, ">= 0 and finite")
        _require(self.first_step, "first_step", lambda v: 0.0 <= v < math.inf, ">= 0 and finite")
        _require(self.max_step, "max_step", lambda v: v > 0.0, "> 0")
        _require(self.min_step, "min_step", lambda v: 0.0 <= v < math.inf, ">= 0 and finite")
        _require(self.state_bound, "state_bound", lambda v: v > 0.0, "> 0")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, (int, np.integer)):
            raise ValueError(f"`max_steps` must be an integer >= 1, got {self.max_steps!r}")
        _require(self.max_steps, "max_steps", lambda v: 1 <= v <= 2**53, "in [1, 2**53]")
        _require(self.event_tol, "event_tol", lambda v: 0.0 < v < math.inf, "> 0 and finite")

    def as_array(self) -> np.ndarray:
        """The options packed for the kernels (layout: the ``OPT_*`` indices)."""
        out = np.empty(N_OPTIONS)
        out[OPT_RTOL] = self.rtol
        out[OPT_ATOL] = self.atol
        out[OPT_FIRST_STEP] = self.first_step
        out[OPT_MAX_STEP] = self.max_step
        out[OPT_MIN_STEP] = self.min_step
        out[OPT_STATE_BOUND] = self.state_bound
        out[OPT_MAX_STEPS] = float(self.max_steps)
        out[OPT_EVENT_TOL] = self.event_tol
        return out


def _require(value, name, ok, allowed):
    try:
        good = bool(ok(float(value)))
    except (TypeError, ValueError):
        good = False
    if not good:
        raise ValueError(f"`{name}` must be {allowed}, got {value!r}")


def _is_dispatcher(func) -> bool:
    return hasattr(func, "py_func") and hasattr(func, "compile")


@dataclass(frozen=True, kw_only=True)
class VectorField:
    """A model for the integrator: compiled functions (see the module docstring) plus sizes.

    ``params`` is the flat float64 parameter vector handed to every function; ``period`` the
    forcing period (``None`` for an autonomous field; then callers give the sampling interval).
    """

    rhs: Any
    jac: Any
    n_state: int
    params: np.ndarray
    events: Any = no_events
    n_events: int = 0
    observables: Any = no_observables
    n_observables: int = 0
    period: float | None = None
    name: str = ""
    state_names: tuple = field(default=())

    def __post_init__(self):
        for name in ("rhs", "jac", "events", "observables"):
            func = getattr(self, name)
            if not _is_dispatcher(func):
                raise ValueError(
                    f"`{name}` must be a numba-compiled function (replicate._numba.jit), "
                    f"got {func!r}"
                )
        for name, low in (("n_state", 1), ("n_events", 0), ("n_observables", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ValueError(f"`{name}` must be an integer >= {low}, got {value!r}")
        params = np.ascontiguousarray(np.asarray(self.params, dtype=np.float64))
        if params.ndim != 1:
            raise ValueError(f"`params` must be a 1-D array, got shape {params.shape}")
        if not np.all(np.isfinite(params)):
            raise ValueError(f"`params` must be finite, got {params!r}")
        object.__setattr__(self, "params", params)
        if self.period is not None:
            _require(self.period, "period", lambda v: 0.0 < v < math.inf, "> 0 and finite or None")
            object.__setattr__(self, "period", float(self.period))
        if self.state_names and len(self.state_names) != self.n_state:
            raise ValueError(
                f"`state_names` must have n_state = {self.n_state} entries, "
                f"got {self.state_names!r}"
            )


def field_functions(field_: VectorField) -> tuple:
    """``(rhs, jac, events, observables)`` of ``field_`` as arguments for the kernels.

    They are passed as numba dispatchers: numba converts each to the contract's function type
    on every kernel call (a fixed cost: a whole ``integrate_periods`` call with no step costs
    ~0.15 ms, measured), and the converted value calls the compiled function directly. An
    object implementing numba's wrapper-address protocol converts faster but is then called
    through its C wrapper, which made a RK4 step of the gear model ~2x slower (measured).
    """
    return field_.rhs, field_.jac, field_.events, field_.observables


def check_state(field_: VectorField, y0, name: str = "y0") -> np.ndarray:
    """``y0`` as a C-contiguous float64 copy of length ``n_state``; ``ValueError`` otherwise."""
    y = np.array(y0, dtype=np.float64, copy=True).reshape(-1) if np.ndim(y0) <= 1 else None
    if y is None or y.size != field_.n_state:
        raise ValueError(
            f"`{name}` must be a vector of length n_state = {field_.n_state}, got {y0!r}"
        )
    if not np.all(np.isfinite(y)):
        raise ValueError(f"`{name}` must be finite, got {y0!r}")
    return np.ascontiguousarray(y)


def _check_count(value, name, low):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"`{name}` must be an integer >= {low}, got {value!r}")
    return int(value)


# ---------------------------------------------------------------------------------------------
# kernels: evaluation of the (augmented) vector field and the event functions
#
# Helpers that receive the model functions are inlined into their callers (numba IR inlining):
# handing a first-class function value across a compiled call boundary costs ~50 ns each time
# (measured), which in the step loop would be most of the cost of a step.

_Workspace = namedtuple(
    "_Workspace",
    ["y", "y_new", "y_err", "y_stage", "f_out", "k", "dense", "g_old", "g_new", "g_probe", "side",
     "jac_matrix", "x_buf", "f_buf", "g_buf", "scalars", "counters", "info"],
)
_Recorder = namedtuple(
    "_Recorder",
    ["settings", "inside_signs", "maxima_times", "maxima_values", "observable_max",
     "observable_min", "observable_buffer", "totals", "event_times", "event_codes"],
)


@jit
def state_size(mode, n):
    """Length of the integrated vector in ``mode`` for an ``n``-state field."""
    if mode == MODE_VARIATIONAL:
        return n + n * n + 1
    if mode == MODE_PAIR:
        return 2 * n
    return n


@jit
def _event_count(mode, n_events):
    return 2 * n_events if mode == MODE_PAIR else n_events


@jit
def _core_size(mode, n):
    """Leading components that are model states (what events and bounds look at)."""
    return 2 * n if mode == MODE_PAIR else n


# ``info`` of a workspace, ``settings`` of a recorder. The mode and sizes live in arrays, not
# in arguments, so that every caller reaches the same compiled specialisation of ``advance``
# (numba specialises on literal constant arguments, and each specialisation of the stepping core
# costs seconds of compilation).
_INFO_MODE = 0
_INFO_N = 1
_INFO_N_EVENTS = 2
_SET_COMPONENT = 0
_SET_RECORDING = 1


@jit
def new_workspace(mode, n, n_events):
    """Buffers of one integration in ``mode`` (allocated once, reused by every step)."""
    size = state_size(mode, n)
    n_ev = _event_count(mode, n_events)
    info = np.zeros(3, dtype=np.int64)
    info[_INFO_MODE] = mode
    info[_INFO_N] = n
    info[_INFO_N_EVENTS] = n_events
    return _Workspace(
        np.zeros(size), np.zeros(size), np.zeros(size), np.zeros(size), np.zeros(size),
        np.zeros((7, size)), np.zeros((5, size)),
        np.zeros(n_ev), np.zeros(n_ev), np.zeros(n_ev), np.ones(n_ev),
        np.zeros((n, n)), np.zeros(n), np.zeros(n), np.zeros(n_events), np.zeros(N_SCALARS),
        np.zeros(N_COUNTERS, dtype=np.int64), info,
    )


@jit
def new_recorder(component, n_observables, max_extrema, inside_signs, max_events):
    """Buffers of what is recorded inside a window (extrema, observables, time inside, event
    log: crossing times and codes ``+(k + 1)`` for event ``k`` crossed upwards, ``-(k + 1)``
    downwards)."""
    settings = np.zeros(2, dtype=np.int64)
    settings[_SET_COMPONENT] = component
    rec = _Recorder(
        settings, inside_signs, np.full(max_extrema, np.nan), np.full(max_extrema, np.nan),
        np.full(n_observables, -np.inf), np.full(n_observables, np.inf), np.zeros(n_observables),
        np.zeros(N_TOTALS), np.full(max_events, np.nan), np.zeros(max_events, dtype=np.int64),
    )
    rec.totals[_R_COMPONENT_MAX] = -np.inf
    rec.totals[_R_COMPONENT_MIN] = np.inf
    return rec


@jit(inline="always")
def eval_rhs(rhs, jac, mode, n, t, y, p, dydt, jac_matrix, x_buf, f_buf):
    """``dydt`` of the integrated vector: the field, or field + variational part, or a pair.

    Variational mode: ``dPhi/dt = J(t, x) Phi`` with ``Phi`` stored row-major after ``x``
    (columns of ``Phi`` are the tangent vectors), and the last entry integrates ``trace J``
    (its time average is the divergence that Liouville's formula compares with the spectrum sum).
    The model sees whole buffers ``x_buf``/``f_buf``, not slices: a slice is a view whose
    reference counting costs more than copying ``n`` numbers.
    """
    if mode == MODE_STATE:
        rhs(t, y, p, dydt)
    elif mode == MODE_VARIATIONAL:
        for i in range(n):
            x_buf[i] = y[i]
        rhs(t, x_buf, p, f_buf)
        for i in range(n):
            dydt[i] = f_buf[i]
            for j in range(n):
                jac_matrix[i, j] = 0.0
        jac(t, x_buf, p, jac_matrix)
        trace = 0.0
        for i in range(n):
            trace += jac_matrix[i, i]
            for j in range(n):
                acc = 0.0
                for m in range(n):
                    acc += jac_matrix[i, m] * y[n + m * n + j]
                dydt[n + i * n + j] = acc
        dydt[n + n * n] = trace
    else:
        for half in range(2):
            for i in range(n):
                x_buf[i] = y[half * n + i]
            rhs(t, x_buf, p, f_buf)
            for i in range(n):
                dydt[half * n + i] = f_buf[i]


@jit(inline="always")
def eval_events(events, mode, n, n_events, t, y, p, g, x_buf, g_buf):
    """Event functions of the integrated vector (a pair has two sets, one per trajectory)."""
    if n_events == 0:
        return
    if mode == MODE_STATE:
        events(t, y, p, g)
    elif mode == MODE_VARIATIONAL:
        for i in range(n):
            x_buf[i] = y[i]
        events(t, x_buf, p, g)
    else:
        for half in range(2):
            for i in range(n):
                x_buf[i] = y[half * n + i]
            events(t, x_buf, p, g_buf)
            for i in range(n_events):
                g[half * n_events + i] = g_buf[i]


@jit
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


# ---------------------------------------------------------------------------------------------
# kernels: one Dormand-Prince step, error norm, dense output


# The tableau's non-zero entries as scalar constants, read from the arrays above: the stage loop
# is written out stage by stage (as in Hairer's DOPRI5), which lets the compiler keep the
# coefficients in registers; a generic loop over the tableau costs about twice as much per step.
_C2, _C3, _C4, _C5 = (float(DOPRI_C[i]) for i in range(1, 5))
_A21 = float(DOPRI_A[1, 0])
_A31, _A32 = (float(x) for x in DOPRI_A[2, :2])
_A41, _A42, _A43 = (float(x) for x in DOPRI_A[3, :3])
_A51, _A52, _A53, _A54 = (float(x) for x in DOPRI_A[4, :4])
_A61, _A62, _A63, _A64, _A65 = (float(x) for x in DOPRI_A[5, :5])
_A71, _A72, _A73, _A74, _A75, _A76 = (float(x) for x in DOPRI_A[6, :6])
_E1, _E2, _E3, _E4, _E5, _E6, _E7 = (float(x) for x in DOPRI_E)
assert _A72 == 0.0 and _E2 == 0.0 and DOPRI_C[5] == DOPRI_C[6] == 1.0


@jit(inline="always")
def _stage_point(stage, h, y, k, out):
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


@jit(inline="always")
def _next_step(h, log_err, log_err_old, h_planned, rejected_last):
    """Hairer's PI step-size controller after an accepted step of size ``h`` with error ``err``
    (``h_planned``: the size before clipping to a sample time, which the clipping says nothing
    against). Errors enter as logarithms (the previous one is kept from the last step)."""
    # err^0.17 / err_old^0.04 as one exp (two pow calls cost ~3x more); err = 0 gives
    # log_err = -inf and fac = 0, clipped below
    fac = math.exp(_EXPO * log_err - _BETA * log_err_old) / _SAFETY
    fac = max(1.0 / _FAC_MAX, min(1.0 / _FAC_MIN, fac))
    h_next = h / fac
    if rejected_last:
        return min(h_next, h)
    if h < h_planned:
        return max(h_next, h_planned)
    return h_next


@jit(inline="always")
def _error_estimate(h, k, y_err):
    for i in range(y_err.shape[0]):
        y_err[i] = h * (_E1 * k[0, i] + _E3 * k[2, i] + _E4 * k[3, i] + _E5 * k[4, i]
                        + _E6 * k[5, i] + _E7 * k[6, i])


@jit
def _error_norm(y, y_new, y_err, rtol, atol):
    size = y.shape[0]
    total = 0.0
    for i in range(size):
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        r = y_err[i] / scale
        total += r * r
    return math.sqrt(total / size)


@jit
def _dense_coefficients(y, y_new, k, dense, h, size):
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


@jit
def dense_value(dense, theta, i):
    """Component ``i`` of the dense output at ``t + theta h``."""
    th1 = 1.0 - theta
    return dense[0, i] + theta * (
        dense[1, i] + th1 * (dense[2, i] + theta * (dense[3, i] + th1 * dense[4, i]))
    )


@jit
def dense_slope(dense, theta, i):
    """``d/dtheta`` of component ``i`` of the dense output (= ``h dy_i/dt``)."""
    th1 = 1.0 - theta
    inner = dense[2, i] + theta * (dense[3, i] + th1 * dense[4, i])
    inner_slope = dense[3, i] + (1.0 - 2.0 * theta) * dense[4, i]
    return dense[1, i] + (th1 - theta) * inner + theta * th1 * inner_slope


@jit(inline="always")
def _probe_event(events, mode, n, n_events, t, h, theta, p, dense, y_probe, g_probe, index, x_buf,
                 g_buf):
    """Event function ``index`` on the dense output at ``t + theta h``."""
    for i in range(_core_size(mode, n)):
        y_probe[i] = dense_value(dense, theta, i)
    eval_events(events, mode, n, n_events, t + theta * h, y_probe, p, g_probe, x_buf, g_buf)
    return g_probe[index]


@jit
def _event_root(events, mode, n, n_events, t, h, p, dense, y_probe, g_probe, index, fa, fb,
                tol_theta, x_buf, g_buf):
    """Crossing of event ``index`` in ``(0, 1]`` given ``g(0) = fa``, ``g(1) = fb`` of opposite
    signs; Illinois regula falsi, returns the end of the final bracket on the crossed side."""
    a = 0.0
    b = 1.0
    last = 0
    for _ in range(_MAX_ROOT_ITERATIONS):
        if b - a <= tol_theta:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc = _probe_event(events, mode, n, n_events, t, h, c, p, dense, y_probe, g_probe, index,
                          x_buf, g_buf)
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
    return b


@jit
def _event_root_beyond(events, mode, n, n_events, t, h, p, dense, y_probe, g_probe, index, f1,
                       tol_theta, x_buf, g_buf):
    """Crossing of event ``index`` just after the end of the step (``g(1) = f1`` not crossed
    yet): secant iterations on the dense output, extrapolated slightly past ``theta = 1``."""
    x0 = 1.0
    f0 = f1
    x1 = 1.0 - 1e-3
    fx1 = _probe_event(events, mode, n, n_events, t, h, x1, p, dense, y_probe, g_probe, index,
                       x_buf, g_buf)
    for _ in range(30):
        if fx1 == f0:
            break
        x2 = x1 - fx1 * (x1 - x0) / (fx1 - f0)
        x2 = min(max(x2, 0.0), 2.0)
        x0 = x1
        f0 = fx1
        x1 = x2
        fx1 = _probe_event(events, mode, n, n_events, t, h, x1, p, dense, y_probe, g_probe,
                           index, x_buf, g_buf)
        if abs(x1 - x0) <= tol_theta or fx1 == 0.0:
            break
    return x1


@jit
def _extremum_root(dense, i, fa, fb, tol_theta):
    """Root in ``[0, 1]`` of the dense slope of component ``i`` (``fa``, ``fb`` end slopes)."""
    a = 0.0
    b = 1.0
    last = 0
    for _ in range(_MAX_ROOT_ITERATIONS):
        if b - a <= tol_theta:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc = dense_slope(dense, c, i)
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
    return 0.5 * (a + b)


@jit
def _rms(v, scale_base, rtol, atol, size):
    total = 0.0
    for i in range(size):
        r = v[i] / (atol + rtol * abs(scale_base[i]))
        total += r * r
    return math.sqrt(total / size)


@jit
def _initial_step(rhs, jac, mode, n, t, p, options, ws, t_span):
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
        h1 = (0.01 / max(d1, d2)) ** 0.2
    h = min(100.0 * h0, h1)
    if not (h > 0.0 and math.isfinite(h)):
        h = 1e-6
    return min(h, options[OPT_MAX_STEP])


@jit
def _first_stage(rhs, jac, mode, n, t, p, ws):
    """``ws.k[0] = f(t, ws.y)``."""
    eval_rhs(rhs, jac, mode, n, t, ws.y, p, ws.f_out, ws.jac_matrix, ws.x_buf, ws.f_buf)
    k = ws.k
    f_out = ws.f_out
    for i in range(f_out.shape[0]):
        k[0, i] = f_out[i]
    ws.counters[CNT_RHS] += 1


@jit
def start(rhs, jac, events, p, options, ws, t, t_span):
    """Initialise ``ws`` at time ``t`` from the vector already in ``ws.y``: first stage, event
    sides, first step (``options[OPT_FIRST_STEP]`` or Hairer's estimate, at most ``t_span``)."""
    mode = ws.info[_INFO_MODE]
    n = ws.info[_INFO_N]
    n_events = ws.info[_INFO_N_EVENTS]
    ws.scalars[_S_T] = t
    _first_stage(rhs, jac, mode, n, t, p, ws)
    n_ev = _event_count(mode, n_events)
    if n_ev > 0:
        eval_events(events, mode, n, n_events, t, ws.y, p, ws.g_old, ws.x_buf, ws.g_buf)
        for i in range(n_ev):
            ws.side[i] = -1.0 if ws.g_old[i] < 0.0 else 1.0
    if options[OPT_FIRST_STEP] > 0.0:
        h = options[OPT_FIRST_STEP]
    else:
        h = _initial_step(rhs, jac, mode, n, t, p, options, ws, t_span)
    ws.scalars[_S_H] = h
    ws.scalars[_S_ERR_OLD] = 1e-4
    ws.scalars[_S_REJECTED] = 0.0


@jit
def refresh(rhs, jac, events, p, ws, reset_sides_from):
    """After the caller changed ``ws.y`` in place (renormalisation): recompute the first stage and
    the event values; event sides from index ``reset_sides_from`` on are reset from the signs."""
    mode = ws.info[_INFO_MODE]
    n = ws.info[_INFO_N]
    n_events = ws.info[_INFO_N_EVENTS]
    t = ws.scalars[_S_T]
    _first_stage(rhs, jac, mode, n, t, p, ws)
    n_ev = _event_count(mode, n_events)
    if n_ev > 0:
        eval_events(events, mode, n, n_events, t, ws.y, p, ws.g_old, ws.x_buf, ws.g_buf)
        for i in range(reset_sides_from, n_ev):
            if ws.g_old[i] != 0.0:
                ws.side[i] = _sign(ws.g_old[i])


@jit
def open_window(observables, p, ws, rec):
    """Start recording into ``rec`` from the current point (its value counts for max/min)."""
    rec.settings[_SET_RECORDING] = 1
    n_observables = rec.observable_max.shape[0]
    c = rec.settings[_SET_COMPONENT]
    if c >= 0:
        v = ws.y[c]
        rec.totals[_R_COMPONENT_MAX] = max(rec.totals[_R_COMPONENT_MAX], v)
        rec.totals[_R_COMPONENT_MIN] = min(rec.totals[_R_COMPONENT_MIN], v)
    if n_observables > 0:
        observables(ws.scalars[_S_T], ws.y, p, rec.observable_buffer)
        for i in range(n_observables):
            v = rec.observable_buffer[i]
            rec.observable_max[i] = max(rec.observable_max[i], v)
            rec.observable_min[i] = min(rec.observable_min[i], v)


@jit
def _log_event(event_times, event_codes, counters, side, t, index):
    """Log a crossing of event ``index`` at ``t`` (after its side has been switched)."""
    count = counters[CNT_LOGGED_EVENTS]
    if count < event_times.shape[0]:
        event_times[count] = t
        event_codes[count] = (index + 1) if side[index] > 0.0 else -(index + 1)
    counters[CNT_LOGGED_EVENTS] = count + 1


@jit
def advance(rhs, jac, events, observables, p, options, t_target, ws, rec):
    """Integrate the workspace from its time to exactly ``t_target``; returns a status.

    Once :func:`open_window` has been called on ``rec`` (state mode only), each accepted step
    feeds it. On failure the workspace keeps the last good point.

    The model functions are called in this body, not through helpers: handing a first-class
    function value to another compiled function, even one inlined at the IR level, costs
    ~30-40 ns per hand-over (measured), more than a whole evaluation of the gear model. The same
    stage loop therefore serves the trial step and the re-taken steps of an event landing.
    """
    # Every array is taken out of the workspace tuples once, here: each extraction is an atomic
    # reference-count pair, which inside the step loop would cost more than the arithmetic.
    y = ws.y
    y_new = ws.y_new
    y_err = ws.y_err
    y_stage = ws.y_stage
    f_out = ws.f_out
    k = ws.k
    dense = ws.dense
    g_old = ws.g_old
    g_new = ws.g_new
    g_probe = ws.g_probe
    side = ws.side
    jac_matrix = ws.jac_matrix
    x_buf = ws.x_buf
    f_buf = ws.f_buf
    g_buf = ws.g_buf
    scalars = ws.scalars
    counters = ws.counters
    info = ws.info
    settings = rec.settings
    inside_signs = rec.inside_signs
    maxima_times = rec.maxima_times
    maxima_values = rec.maxima_values
    observable_max = rec.observable_max
    observable_min = rec.observable_min
    observable_buffer = rec.observable_buffer
    totals = rec.totals
    event_times = rec.event_times
    event_codes = rec.event_codes

    mode = info[_INFO_MODE]
    n = info[_INFO_N]
    n_events = info[_INFO_N_EVENTS]
    record = settings[_SET_RECORDING] != 0
    component = settings[_SET_COMPONENT]
    n_observables = observable_max.shape[0]
    n_inside = inside_signs.shape[0]
    max_maxima = maxima_times.shape[0]
    rtol = options[OPT_RTOL]
    atol = options[OPT_ATOL]
    max_step = options[OPT_MAX_STEP]
    min_step = options[OPT_MIN_STEP]
    bound = options[OPT_STATE_BOUND]
    max_steps = options[OPT_MAX_STEPS]
    event_tol = options[OPT_EVENT_TOL]
    size = y.shape[0]
    core = _core_size(mode, n)
    n_ev = _event_count(mode, n_events)
    t = scalars[_S_T]
    h = scalars[_S_H]
    log_err_old = math.log(scalars[_S_ERR_OLD])
    rejected_last = scalars[_S_REJECTED] > 0.0
    status = STATUS_SUCCESS
    while t < t_target:
        if counters[CNT_STEPS] >= max_steps:
            status = STATUS_MAX_STEPS
            break
        h_planned = min(h, max_step)
        remaining = t_target - t
        lands = False
        if h_planned >= remaining:
            h_try = remaining
            lands = True
        elif 2.0 * h_planned > remaining:
            h_try = 0.5 * remaining
        else:
            h_try = h_planned
        # One pass per set of stages: the trial step, then (after a located crossing) the
        # re-taken steps that end on it.
        landing = False
        h_cur = h_try
        first = -1
        time_tol = max(event_tol, 4.0 * _EPS * abs(t))
        landing_iterations = 0
        accepted = False
        retry = False
        err = 0.0
        h_next = h_try
        while True:
            for stage in range(1, 7):
                # (one buffer for every stage: binding an array to a new name per stage would
                # cost a reference-count pair each time)
                _stage_point(stage, h_cur, y, k, y_stage)
                ts = t + DOPRI_C[stage] * h_cur
                if mode == MODE_STATE:
                    rhs(ts, y_stage, p, f_out)
                elif mode == MODE_VARIATIONAL:
                    for i in range(n):
                        x_buf[i] = y_stage[i]
                    rhs(ts, x_buf, p, f_buf)
                    for i in range(n):
                        f_out[i] = f_buf[i]
                        for j in range(n):
                            jac_matrix[i, j] = 0.0
                    jac(ts, x_buf, p, jac_matrix)
                    trace = 0.0
                    for i in range(n):
                        trace += jac_matrix[i, i]
                        for j in range(n):
                            acc = 0.0
                            for m in range(n):
                                acc += jac_matrix[i, m] * y_stage[n + m * n + j]
                            f_out[n + i * n + j] = acc
                    f_out[n + n * n] = trace
                else:
                    for half in range(2):
                        for i in range(n):
                            x_buf[i] = y_stage[half * n + i]
                        rhs(ts, x_buf, p, f_buf)
                        for i in range(n):
                            f_out[half * n + i] = f_buf[i]
                for i in range(size):
                    k[stage, i] = f_out[i]
            for i in range(size):
                y_new[i] = y_stage[i]  # the 7th stage point is the 5th-order solution (FSAL)
            counters[CNT_RHS] += 6
            if n_ev > 0:
                t_end = t + h_cur
                if mode == MODE_STATE:
                    events(t_end, y_new, p, g_new)
                elif mode == MODE_VARIATIONAL:
                    for i in range(n):
                        x_buf[i] = y_new[i]
                    events(t_end, x_buf, p, g_new)
                else:
                    for half in range(2):
                        for i in range(n):
                            x_buf[i] = y_new[half * n + i]
                        events(t_end, x_buf, p, g_buf)
                        for i in range(n_events):
                            g_new[half * n_events + i] = g_buf[i]
            _error_estimate(h_cur, k, y_err)
            err_cur = _error_norm(y, y_new, y_err, rtol, atol)
            if not landing:
                err = err_cur
                # Crossings first: a kink inside the step inflates its error estimate, and
                # rejecting such a step would only shrink it until the kink is resolved by brute
                # force. A straddling step is instead re-taken to end on the crossing.
                theta_first = 2.0
                if n_ev > 0 and math.isfinite(err):
                    tol_theta = max(event_tol, 4.0 * _EPS * abs(t + h_try)) / h_try
                    computed_dense = False
                    for i in range(n_ev):
                        gi = g_new[i]
                        if gi != 0.0 and _sign(gi) != side[i]:
                            if not computed_dense:
                                _dense_coefficients(y, y_new, k, dense, h_try, core)
                                computed_dense = True
                            fa = g_old[i]
                            if fa * side[i] <= 0.0:
                                theta = 0.0  # already on the surface at the start of the step
                            else:
                                theta = _event_root(events, mode, n, n_events, t, h_try, p,
                                                    dense, y_stage, g_probe, i, fa, gi,
                                                    tol_theta, x_buf, g_buf)
                            if theta < theta_first:
                                theta_first = theta
                                first = i
                if first >= 0:
                    if theta_first * h_try <= time_tol:
                        # the crossing is at the start point: switch side, re-try the step
                        side[first] = -side[first]
                        counters[CNT_EVENTS] += 1
                        if record:
                            _log_event(event_times, event_codes, counters, side, t, first)
                        h = h_planned
                        retry = True
                        break
                    lands = False
                    landing = True
                    h_cur = theta_first * h_try
                    continue
                if not (err <= 1.0):
                    counters[CNT_REJECTED] += 1
                    if math.isfinite(err):
                        nonfinite_trial = False
                        h = h_try / min(1.0 / _FAC_MIN, err**0.2 / _SAFETY)
                    else:
                        nonfinite_trial = True
                        h = 0.1 * h_try
                    rejected_last = True
                    if h < max(min_step, 10.0 * _EPS * abs(t)):
                        status = STATUS_NONFINITE if nonfinite_trial else STATUS_STEP_UNDERFLOW
                    retry = True
                    break
                log_err = math.log(err)
                h_next = _next_step(h_try, log_err, log_err_old, h_planned, rejected_last)
                accepted = True
                break
            # a re-taken step ending (nearly) on the crossing of event ``first``
            if not (err_cur <= 1.0):
                # the smooth part alone is too long for the tolerance: an ordinary rejection
                counters[CNT_REJECTED] += 1
                if math.isfinite(err_cur):
                    h = h_cur / min(1.0 / _FAC_MIN, err_cur**0.2 / _SAFETY)
                else:
                    h = 0.1 * h_cur
                rejected_last = True
                if h < max(min_step, 10.0 * _EPS * abs(t)):
                    status = STATUS_STEP_UNDERFLOW
                retry = True
                break
            err = err_cur
            # the step size that was fine but for the kink is a good next size
            log_err = math.log(err)
            h_next = _next_step(h_cur, log_err, log_err_old, h_cur, rejected_last)
            h_next = h_next if rejected_last else max(h_next, h_try)
            landing_iterations += 1
            gk = g_new[first]
            if gk == 0.0:
                accepted = True
                break
            _dense_coefficients(y, y_new, k, dense, h_cur, core)
            tol_land = time_tol / h_cur
            if _sign(gk) != side[first]:
                theta = _event_root(events, mode, n, n_events, t, h_cur, p, dense, y_stage,
                                    g_probe, first, g_old[first], gk, tol_land, x_buf, g_buf)
            else:
                theta = _event_root_beyond(events, mode, n, n_events, t, h_cur, p, dense,
                                           y_stage, g_probe, first, gk, tol_land, x_buf, g_buf)
            h_new_land = theta * h_cur
            if abs(theta - 1.0) * h_cur <= time_tol:
                accepted = True
                break
            if landing_iterations >= _MAX_LANDING_ITERATIONS or not (
                time_tol < h_new_land <= 1.5 * h_try
            ):
                counters[CNT_EVENTS_UNCONVERGED] += 1
                accepted = True
                break
            h_cur = h_new_land
        if retry:
            if status != STATUS_SUCCESS:
                break
            continue
        if not accepted:
            continue
        h_step = h_cur
        # accept the step [t, t + h_step]
        big = 0.0
        finite = True
        for i in range(size):
            v = y_new[i]
            if not math.isfinite(v):
                finite = False
            elif i < core and abs(v) > big:
                big = abs(v)
        if not finite:
            status = STATUS_NONFINITE
            break
        if big > bound:
            status = STATUS_STATE_BOUND
            break
        if record:
            # extremum of the chosen component: the end slopes are exact, so a sign change
            # between them brackets a root of the dense output's derivative
            if component >= 0:
                slope0 = k[0, component]
                slope1 = k[6, component]
                if (slope0 > 0.0 and slope1 <= 0.0) or (slope0 < 0.0 and slope1 >= 0.0):
                    _dense_coefficients(y, y_new, k, dense, h_step, n)
                    theta = _extremum_root(dense, component, h_step * slope0, h_step * slope1,
                                           1e-15)
                    value = dense_value(dense, theta, component)
                    if slope0 > 0.0:
                        count = counters[CNT_MAXIMA]
                        if count < max_maxima:
                            maxima_times[count] = t + theta * h_step
                            maxima_values[count] = value
                        counters[CNT_MAXIMA] = count + 1
                        totals[_R_COMPONENT_MAX] = max(totals[_R_COMPONENT_MAX], value)
                    else:
                        totals[_R_COMPONENT_MIN] = min(totals[_R_COMPONENT_MIN], value)
                end = y_new[component]
                totals[_R_COMPONENT_MAX] = max(totals[_R_COMPONENT_MAX], end)
                totals[_R_COMPONENT_MIN] = min(totals[_R_COMPONENT_MIN], end)
            if n_observables > 0:
                observables(t + h_step, y_new, p, observable_buffer)
                for i in range(n_observables):
                    v = observable_buffer[i]
                    observable_max[i] = max(observable_max[i], v)
                    observable_min[i] = min(observable_min[i], v)
            if n_inside > 0:
                inside = True
                for i in range(n_inside):
                    want = inside_signs[i]
                    if want != 0.0 and side[i] != want:
                        inside = False
                if inside:
                    totals[_R_TIME_INSIDE] += h_step
            totals[_R_TIME_RECORDED] += h_step
        if n_ev > 0:
            for i in range(n_ev):
                gi = g_new[i]
                if gi != 0.0 and _sign(gi) != side[i]:
                    side[i] = -side[i]
                    counters[CNT_EVENTS] += 1
                    if record:
                        _log_event(event_times, event_codes, counters, side, t + h_step, i)
                g_old[i] = gi
        for i in range(size):
            y[i] = y_new[i]
            k[0, i] = k[6, i]
        counters[CNT_STEPS] += 1
        t = t_target if lands else t + h_step
        log_err_old = max(log_err, _LOG_ERR_FLOOR)
        rejected_last = False
        h = h_next
    scalars[_S_T] = t
    scalars[_S_H] = h
    scalars[_S_ERR_OLD] = math.exp(log_err_old)
    scalars[_S_REJECTED] = 1.0 if rejected_last else 0.0
    return status


# ---------------------------------------------------------------------------------------------
# kernel: transient + recorded window with stroboscopic samples

INT_STATUS = 0
INT_STEPS = 1
INT_REJECTED = 2
INT_RHS = 3
INT_EVENTS = 4
INT_EVENTS_UNCONVERGED = 5
INT_MAXIMA = 6
INT_SAMPLES = 7
INT_LOGGED_EVENTS = 8
N_INT_STATS = 9
FLT_T_FINAL = 0
FLT_TIME_INSIDE = 1
FLT_TIME_RECORDED = 2
FLT_COMPONENT_MAX = 3
FLT_COMPONENT_MIN = 4
FLT_LAST_STEP = 5
N_FLT_STATS = 6


def _integrate_kernel(rhs, jac, events, observables, n_events, n_observables, p, y0, t0, period,
                      samples_per_period, n_transient, n_record, options, component,
                      inside_signs, out_samples, out_maxima_times, out_maxima_values,
                      out_observable_max, out_observable_min, out_event_times, out_event_codes,
                      out_state, out_int, out_float):
    n = y0.shape[0]
    ws = new_workspace(MODE_STATE, n, n_events)
    rec = new_recorder(component, n_observables, out_maxima_times.shape[0], inside_signs,
                       out_event_times.shape[0])
    for i in range(n):
        ws.y[i] = y0[i]
    start(rhs, jac, events, p, options, ws, t0, period / samples_per_period)
    status = STATUS_SUCCESS
    n_total = (n_transient + n_record) * samples_per_period
    n_skip = n_transient * samples_per_period
    written = 0
    if n_record > 0 and n_skip == 0:
        open_window(observables, p, ws, rec)
    for j in range(1, n_total + 1):
        t_target = t0 + (j * period) / samples_per_period
        status = advance(rhs, jac, events, observables, p, options, t_target, ws, rec)
        if status != STATUS_SUCCESS:
            break
        if j > n_skip:
            for i in range(n):
                out_samples[written, i] = ws.y[i]
            written += 1
        elif j == n_skip and n_record > 0:
            open_window(observables, p, ws, rec)
    for i in range(n):
        out_state[i] = ws.y[i]
    n_max = min(ws.counters[CNT_MAXIMA], out_maxima_times.shape[0])
    for i in range(n_max):
        out_maxima_times[i] = rec.maxima_times[i]
        out_maxima_values[i] = rec.maxima_values[i]
    for i in range(n_observables):
        out_observable_max[i] = rec.observable_max[i]
        out_observable_min[i] = rec.observable_min[i]
    n_log = min(ws.counters[CNT_LOGGED_EVENTS], out_event_times.shape[0])
    for i in range(n_log):
        out_event_times[i] = rec.event_times[i]
        out_event_codes[i] = rec.event_codes[i]
    out_int[INT_LOGGED_EVENTS] = ws.counters[CNT_LOGGED_EVENTS]
    out_int[INT_STATUS] = status
    out_int[INT_STEPS] = ws.counters[CNT_STEPS]
    out_int[INT_REJECTED] = ws.counters[CNT_REJECTED]
    out_int[INT_RHS] = ws.counters[CNT_RHS]
    out_int[INT_EVENTS] = ws.counters[CNT_EVENTS]
    out_int[INT_EVENTS_UNCONVERGED] = ws.counters[CNT_EVENTS_UNCONVERGED]
    out_int[INT_MAXIMA] = ws.counters[CNT_MAXIMA]
    out_int[INT_SAMPLES] = written
    out_float[FLT_T_FINAL] = ws.scalars[_S_T]
    out_float[FLT_TIME_INSIDE] = rec.totals[_R_TIME_INSIDE]
    out_float[FLT_TIME_RECORDED] = rec.totals[_R_TIME_RECORDED]
    out_float[FLT_COMPONENT_MAX] = rec.totals[_R_COMPONENT_MAX]
    out_float[FLT_COMPONENT_MIN] = rec.totals[_R_COMPONENT_MIN]
    out_float[FLT_LAST_STEP] = ws.scalars[_S_H]
    return status


_INTEGRATE_SIGNATURE = _I8(
    RHS_TYPE, JAC_TYPE, EVENTS_TYPE, OBSERVABLES_TYPE, _I8, _I8, VECTOR, VECTOR, _F8, _F8, _I8,
    _I8, _I8, VECTOR, _I8, VECTOR, MATRIX, VECTOR, VECTOR, VECTOR, VECTOR, VECTOR, INDEX_VECTOR,
    VECTOR, INDEX_VECTOR, VECTOR,
)


class _DependencyAwareCache(FunctionCache):
    """numba's on-disk cache, invalidated also when one of ``dependencies`` changes.

    numba checks only the timestamp of the file that defines the kernel, so a kernel whose
    callees live in another file (the Lyapunov kernels call this module's stepping core; every
    kernel depends on the flags in ``_numba.py``) would load stale machine code after an edit of
    that file. The index key here carries a digest of the dependencies' contents.
    """

    def __init__(self, py_func, dependencies):
        super().__init__(py_func)
        digest = hashlib.sha256()
        for path in dependencies:
            digest.update(Path(path).read_bytes())
        self._dependency_digest = digest.hexdigest()

    def _index_key(self, sig, codegen):
        return super()._index_key(sig, codegen) + (self._dependency_digest,)


_CORE_FILES = (__file__, _numba_module.__file__)


def compiled(py_func, signature, dependencies=_CORE_FILES):
    """``py_func`` compiled for ``signature`` only, on first use, cached on disk.

    Returns a getter (compilation is deferred so that importing the module compiles nothing).
    The dispatcher accepts no other signature: a model function passed as an argument is
    converted to the first-class function type of the contract instead of specialising the
    kernel (that is what makes the cache work across processes; see the module docstring).
    """

    @functools.cache
    def get():
        dispatcher = jit(py_func)
        dispatcher._cache = _DependencyAwareCache(py_func, dependencies)
        dispatcher.compile(signature)
        dispatcher.disable_compile()
        return dispatcher

    return get


integrate_kernel = compiled(_integrate_kernel, _INTEGRATE_SIGNATURE)


@dataclass(frozen=True)
class Trajectory:
    """Result of :func:`integrate_periods`.

    ``samples[j]`` is the state at ``sample_times[j]`` (only the first ``n_samples`` rows are
    valid when ``status != 0``; the rest are NaN). ``poincare`` takes every
    ``samples_per_period``-th sample (the stroboscopic Poincare points at the period multiples).
    ``maxima_times/values``: local maxima of the chosen component in the recorded window (at most
    ``max_extrema`` kept, ``n_maxima`` found). ``component_max/min``: its extreme values over the
    window (located maxima and minima, window ends). ``observable_max/min``: running extremes of
    the model's observables at the step end points of the window. ``inside_fraction``: fraction
    of the recorded time during which every event ``k`` with ``inside_signs[k] != 0`` had that
    sign (exact: steps end on the crossings). ``event_times``/``event_codes``: the located
    crossings in the window (code ``+(k+1)``: event ``k`` became positive, ``-(k+1)``: negative;
    at most ``max_events`` kept, ``n_logged_events`` found); ``n_events`` counts all crossings.
    """

    status: int
    message: str
    t_final: float
    final_state: np.ndarray
    sample_times: np.ndarray
    samples: np.ndarray
    samples_per_period: int
    n_samples: int
    maxima_times: np.ndarray
    maxima_values: np.ndarray
    n_maxima: int
    component_max: float
    component_min: float
    observable_max: np.ndarray
    observable_min: np.ndarray
    inside_fraction: float
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_events: int
    n_events_unconverged: int
    event_times: np.ndarray
    event_codes: np.ndarray
    n_logged_events: int

    @property
    def ok(self) -> bool:
        return self.status == STATUS_SUCCESS

    @property
    def poincare(self) -> np.ndarray:
        s = self.samples_per_period
        return self.samples[s - 1 :: s]

    @property
    def maxima_truncated(self) -> bool:
        return self.n_maxima > self.maxima_times.size


def status_message(status: int, t: float) -> str:
    """Human-readable message of a kernel status at time ``t``."""
    text = STATUS_MESSAGES.get(int(status), f"unknown status {status}")
    return text if status == STATUS_SUCCESS else f"{text} (at t = {t:.17g})"


def _options(options) -> IntegratorOptions:
    if options is None:
        return IntegratorOptions()
    if not isinstance(options, IntegratorOptions):
        raise ValueError(f"`options` must be an IntegratorOptions or None, got {options!r}")
    return options


def _period(field_: VectorField, period, name: str = "period") -> float:
    if period is None:
        period = field_.period
    if period is None:
        raise ValueError(
            f"`{name}` must be given for the autonomous field {field_.name!r} (it has no period)"
        )
    _require(period, name, lambda v: 0.0 < v < math.inf, "> 0 and finite")
    return float(period)


def integrate_periods(
    field_: VectorField,
    y0,
    *,
    n_transient: int = 0,
    n_record: int,
    samples_per_period: int = 1,
    period: float | None = None,
    t0: float = 0.0,
    extremum_component: int | None = None,
    max_extrema: int | None = None,
    inside_signs=None,
    max_events: int = 0,
    options: IntegratorOptions | None = None,
) -> Trajectory:
    """Integrate ``n_transient`` periods (discarded), then record ``n_record`` periods.

    Samples are taken ``samples_per_period`` times per period, at ``t0 + j period /
    samples_per_period`` exactly, for the recorded periods; every ``samples_per_period``-th one
    is a stroboscopic (Poincare) sample. ``period`` defaults to the field's period (required for
    an autonomous field: it is then just the sampling interval times ``samples_per_period``).
    ``extremum_component``: the state index whose local maxima are located (dense output);
    ``max_extrema`` of them are kept (default ``64 (n_record + 1)``, at most 100000; more found
    are counted in ``n_maxima``).
    ``inside_signs``: one entry per event function, +1/-1 = "inside" requires that sign, 0 =
    ignored (System A, contact loss ``|D| < b``: ``(-1, +1)`` for ``g = (D - b, D + b)``).
    ``max_events``: how many located crossings of the window to log (times and codes).
    Never raises on numerical failure: see ``Trajectory.status``/``message``.
    """
    opts = _options(options)
    period = _period(field_, period)
    n_transient = _check_count(n_transient, "n_transient", 0)
    n_record = _check_count(n_record, "n_record", 0)
    spp = _check_count(samples_per_period, "samples_per_period", 1)
    if max_extrema is None:
        max_extrema = min(100_000, 64 * (n_record + 1))
    max_extrema = _check_count(max_extrema, "max_extrema", 0)
    max_events = _check_count(max_events, "max_events", 0)
    _require(t0, "t0", math.isfinite, "finite")
    y = check_state(field_, y0)
    n = field_.n_state
    if extremum_component is None:
        component = -1
    else:
        component = _check_count(extremum_component, "extremum_component", 0)
        if component >= n:
            raise ValueError(
                f"`extremum_component` must be in [0, {n - 1}], got {extremum_component!r}"
            )
    if inside_signs is None:
        signs = np.zeros(0)
    else:
        signs = np.ascontiguousarray(np.asarray(inside_signs, dtype=np.float64).reshape(-1))
        if signs.size != field_.n_events or not np.all(np.isin(signs, (-1.0, 0.0, 1.0))):
            raise ValueError(
                f"`inside_signs` must have n_events = {field_.n_events} entries in "
                f"{{-1, 0, 1}}, got {inside_signs!r}"
            )
    n_samples = n_record * spp
    samples = np.full((n_samples, n), np.nan)
    maxima_times = np.full(max_extrema, np.nan)
    maxima_values = np.full(max_extrema, np.nan)
    obs_max = np.full(field_.n_observables, np.nan)
    obs_min = np.full(field_.n_observables, np.nan)
    event_times = np.full(max_events, np.nan)
    event_codes = np.zeros(max_events, dtype=np.int64)
    state = np.empty(n)
    out_int = np.zeros(N_INT_STATS, dtype=np.int64)
    out_float = np.zeros(N_FLT_STATS)
    status = integrate_kernel()(
        *field_functions(field_), field_.n_events,
        field_.n_observables, field_.params, y, float(t0), period, spp, n_transient, n_record,
        opts.as_array(), component, signs, samples, maxima_times, maxima_values, obs_max,
        obs_min, event_times, event_codes, state, out_int, out_float,
    )
    j = np.arange(n_transient * spp + 1, (n_transient + n_record) * spp + 1, dtype=np.float64)
    sample_times = float(t0) + (j * period) / spp
    n_max = int(out_int[INT_MAXIMA])
    kept = min(n_max, max_extrema)
    recorded = out_float[FLT_TIME_RECORDED]
    return Trajectory(
        status=int(status),
        message=status_message(status, out_float[FLT_T_FINAL]),
        t_final=float(out_float[FLT_T_FINAL]),
        final_state=state,
        sample_times=sample_times,
        samples=samples,
        samples_per_period=spp,
        n_samples=int(out_int[INT_SAMPLES]),
        maxima_times=maxima_times[:kept].copy(),
        maxima_values=maxima_values[:kept].copy(),
        n_maxima=n_max,
        component_max=float(out_float[FLT_COMPONENT_MAX]) if component >= 0 else math.nan,
        component_min=float(out_float[FLT_COMPONENT_MIN]) if component >= 0 else math.nan,
        observable_max=obs_max,
        observable_min=obs_min,
        inside_fraction=(
            float(out_float[FLT_TIME_INSIDE] / recorded)
            if signs.size and recorded > 0 else math.nan
        ),
        n_steps=int(out_int[INT_STEPS]),
        n_rejected=int(out_int[INT_REJECTED]),
        n_rhs=int(out_int[INT_RHS]),
        n_events=int(out_int[INT_EVENTS]),
        n_events_unconverged=int(out_int[INT_EVENTS_UNCONVERGED]),
        event_times=event_times[: min(int(out_int[INT_LOGGED_EVENTS]), max_events)].copy(),
        event_codes=event_codes[: min(int(out_int[INT_LOGGED_EVENTS]), max_events)].copy(),
        n_logged_events=int(out_int[INT_LOGGED_EVENTS]),
    )


# ---------------------------------------------------------------------------------------------
# fixed-step RK4


def _rk4_kernel(rhs, p, y0, t0, step, n_steps, steps_per_sample, bound, out_samples, out_state,
                out_int):
    n = y0.shape[0]
    y = y0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    half = 0.5 * step
    sixth = step / 6.0
    countdown = steps_per_sample
    written = 0
    status = STATUS_SUCCESS
    done = 0
    for i in range(n_steps):
        t = t0 + i * step
        rhs(t, y, p, k1)
        for j in range(n):
            tmp[j] = y[j] + half * k1[j]
        rhs(t + half, tmp, p, k2)
        for j in range(n):
            tmp[j] = y[j] + half * k2[j]
        rhs(t + half, tmp, p, k3)
        for j in range(n):
            tmp[j] = y[j] + step * k3[j]
        rhs(t + step, tmp, p, k4)
        for j in range(n):
            y[j] += sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        done = i + 1
        countdown -= 1
        if countdown == 0:
            countdown = steps_per_sample
            # non-finite values propagate, so checking at the samples is enough
            bad = False
            for j in range(n):
                if not math.isfinite(y[j]):
                    status = STATUS_NONFINITE
                    bad = True
                elif abs(y[j]) > bound:
                    status = STATUS_STATE_BOUND
                    bad = True
            if bad:
                break
            if written < out_samples.shape[0]:
                for j in range(n):
                    out_samples[written, j] = y[j]
                written += 1
    if status == STATUS_SUCCESS:
        for j in range(n):
            if not math.isfinite(y[j]):
                status = STATUS_NONFINITE
    for j in range(n):
        out_state[j] = y[j]
    out_int[0] = status
    out_int[1] = done
    out_int[2] = written
    return status


_RK4_SIGNATURE = _I8(RHS_TYPE, VECTOR, VECTOR, _F8, _F8, _I8, _I8, _F8, MATRIX, VECTOR,
                     INDEX_VECTOR)
rk4_kernel = compiled(_rk4_kernel, _RK4_SIGNATURE)


@dataclass(frozen=True)
class FixedStepTrajectory:
    """Result of :func:`integrate_rk4`: samples every ``steps_per_sample`` steps."""

    status: int
    message: str
    t_final: float
    final_state: np.ndarray
    sample_times: np.ndarray
    samples: np.ndarray
    n_samples: int
    n_steps: int

    @property
    def ok(self) -> bool:
        return self.status == STATUS_SUCCESS


def integrate_rk4(
    field_: VectorField,
    y0,
    *,
    step: float,
    n_steps: int,
    steps_per_sample: int = 1,
    t0: float = 0.0,
    state_bound: float = 1e8,
) -> FixedStepTrajectory:
    """Classical RK4 with a fixed ``step`` for ``n_steps`` steps from ``t0`` (no events).

    The state is sampled after every ``steps_per_sample`` steps, at ``t0 + i step`` (i the step
    count). Choose ``step = period / m`` to land on the period multiples.
    """
    _require(step, "step", lambda v: 0.0 < v < math.inf, "> 0 and finite")
    n_steps = _check_count(n_steps, "n_steps", 0)
    every = _check_count(steps_per_sample, "steps_per_sample", 1)
    _require(t0, "t0", math.isfinite, "finite")
    _require(state_bound, "state_bound", lambda v: v > 0.0, "> 0")
    y = check_state(field_, y0)
    n_samples = n_steps // every
    samples = np.full((n_samples, field_.n_state), np.nan)
    state = np.empty(field_.n_state)
    out_int = np.zeros(3, dtype=np.int64)
    status = rk4_kernel()(field_functions(field_)[0], field_.params, y, float(t0), float(step),
                          n_steps, every,
                          float(state_bound), samples, state, out_int)
    done = int(out_int[1])
    t_final = float(t0) + done * float(step)
    idx = np.arange(1, n_samples + 1, dtype=np.float64) * every
    return FixedStepTrajectory(
        status=int(status),
        message=status_message(status, t_final),
        t_final=t_final,
        final_state=state,
        sample_times=float(t0) + idx * float(step),
        samples=samples,
        n_samples=int(out_int[2]),
        n_steps=done,
    )
