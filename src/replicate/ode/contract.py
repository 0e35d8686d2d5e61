"""The integration contract: what a model hands the engine, and what the engine hands back.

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
sizes and parameter vector in a :class:`VectorField`; the integrator and
:mod:`replicate.analysis.lyapunov` take that object, so a new model needs no change in the engine.

Why the functions are passed as first-class function pointers
------------------------------------------------------------
numba's ``cache=True`` does not work for a kernel that receives a jitted function as an ordinary
argument (its type is the specific dispatcher, whose pickled form carries a per-process UUID), nor
for a kernel built as a closure over it: measured in a fresh process, the kernel is recompiled on
every run and a new cache entry is written each time. The kernels are therefore compiled with an
explicit signature whose function arguments have the *type* ``numba.types.FunctionType`` of the
contract signature (:data:`RHS_TYPE`, ...). Any conforming model function converts to that type
at call time; the kernel is compiled **once for all models**, cached on disk
(:mod:`replicate.ode.cache`), and a new process loads it. A call through the function pointer
costs 0-3 ns more than an inlined call (an RK4 step of the gear model, four calls: the kernel
142-155 ns, the same loop with the model inlined 141-142 ns; ``benchmarks/README.md``), but
*handing* a function value to another compiled function costs ~20-40 ns
each time, even to a helper inlined at the IR level (measured: the array arguments of an inlined
helper keep their reference-count pairs), so the stepping loop
(:func:`replicate.ode.stepper.advance`) calls the model functions in its own body.

Converting a dispatcher to a function value is done by numba in Python, at every call of a
kernel that takes it as an argument (two address look-ups per function: ~0.13 ms for the four
functions of a field, measured, more than a whole short integration). The kernels of this
package therefore take the four values already converted, in one typed list
(:data:`FUNCTION_VALUES_TYPE`, :func:`function_values`: converted once per set of functions and
kept), which numba hands over as one pointer (a kernel call then costs ~1 us).

Failures end a trajectory with a status (:data:`STATUS_MESSAGES`); the kernels never raise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import typed, types

from replicate._numba import jit
from replicate.ode.cache import compiled

# ---------------------------------------------------------------------------------------------
# the contract as numba types

F8 = types.float64
I8 = types.int64
VECTOR = types.float64[::1]
MATRIX = types.float64[:, ::1]
INDEX_VECTOR = types.int64[::1]

#: ``rhs(t, y, p, dydt)``; ``events`` and ``observables`` have the same signature.
RHS_SIGNATURE = types.void(F8, VECTOR, VECTOR, VECTOR)
#: ``jac(t, y, p, J)``.
JAC_SIGNATURE = types.void(F8, VECTOR, VECTOR, MATRIX)
RHS_TYPE = types.FunctionType(RHS_SIGNATURE)
JAC_TYPE = types.FunctionType(JAC_SIGNATURE)
EVENTS_TYPE = RHS_TYPE
OBSERVABLES_TYPE = RHS_TYPE
#: ``(rhs, jac, events, observables)`` of one field as function values.
FUNCTIONS_TUPLE = types.Tuple((RHS_TYPE, JAC_TYPE, EVENTS_TYPE, OBSERVABLES_TYPE))
#: What a kernel receives instead of the four functions: a typed list holding their tuple
#: (:func:`function_values`; the kernel unpacks ``values[0]``).
FUNCTION_VALUES_TYPE = types.ListType(FUNCTIONS_TUPLE)

#: Machine epsilon of float64.
EPS = 2.220446049250313e-16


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


@dataclass(frozen=True)
class IntegrationResult:
    """What every integration returns: ``status`` (``STATUS_*``) and its ``message``, the time
    ``t_final`` reached and the state there, the sample times and the samples (NaN rows past a
    failure)."""

    status: int
    message: str
    t_final: float
    final_state: np.ndarray
    sample_times: np.ndarray
    samples: np.ndarray

    @property
    def ok(self) -> bool:
        return self.status == STATUS_SUCCESS


def status_message(status: int, t: float) -> str:
    """Human-readable message of a kernel status at time ``t``."""
    text = STATUS_MESSAGES.get(int(status), f"unknown status {status}")
    return text if status == STATUS_SUCCESS else f"{text} (at t = {t:.17g})"


# ---------------------------------------------------------------------------------------------
# argument checks shared by every entry point


def require(value, name, ok, allowed):
    """``ValueError`` naming ``name``, ``allowed`` and ``value`` unless ``ok(float(value))``."""
    try:
        good = bool(ok(float(value)))
    except (TypeError, ValueError):
        good = False
    if not good:
        raise ValueError(f"`{name}` must be {allowed}, got {value!r}")


def check_count(value, name, low):
    """``value`` as an ``int >= low``; ``ValueError`` naming ``name`` otherwise."""
    if type(value) is int and value >= low:  # the common case first (called per integration)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"`{name}` must be an integer >= {low}, got {value!r}")
    return int(value)


def _is_dispatcher(func) -> bool:
    return hasattr(func, "py_func") and hasattr(func, "compile")


@dataclass(frozen=True, kw_only=True)
class VectorField:
    """A model for the integrator: compiled functions (see the module docstring) plus sizes.

    ``params`` is the flat float64 parameter vector handed to every function; ``period`` the
    forcing period (``None`` for an autonomous field; then callers give the sampling interval).
    ``specialise``: a 2-state field integrated with DOPRI5 gets a kernel of its own
    (:mod:`replicate.ode.two_state`, bitwise the general kernel's trajectory, at 0.4-0.6x its
    time): worth its 15-20 CPU s of compilation (once, then cached on disk) for a field that is
    integrated many times, such as the model's mesh equations; not for a field integrated a few
    times (the reference fields of the tests).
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
    specialise: bool = False

    def __post_init__(self):
        for name in ("rhs", "jac", "events", "observables"):
            func = getattr(self, name)
            if not _is_dispatcher(func):
                raise ValueError(
                    f"`{name}` must be a numba-compiled function (replicate._numba.jit), "
                    f"got {func!r}"
                )
        for name, low in (("n_state", 1), ("n_events", 0), ("n_observables", 0)):
            check_count(getattr(self, name), name, low)
        params = np.ascontiguousarray(np.asarray(self.params, dtype=np.float64))
        if params.ndim != 1:
            raise ValueError(f"`params` must be a 1-D array, got shape {params.shape}")
        if not np.all(np.isfinite(params)):
            raise ValueError(f"`params` must be finite, got {params!r}")
        object.__setattr__(self, "params", params)
        if self.period is not None:
            require(self.period, "period", lambda v: 0.0 < v < math.inf, "> 0 and finite or None")
            object.__setattr__(self, "period", float(self.period))
        if self.state_names and len(self.state_names) != self.n_state:
            raise ValueError(
                f"`state_names` must have n_state = {self.n_state} entries, "
                f"got {self.state_names!r}"
            )


def field_functions(field_: VectorField) -> tuple:
    """``(rhs, jac, events, observables)`` of ``field_`` as numba dispatchers: the key of
    :func:`function_values`, which every kernel of the project takes instead.

    Passed to a kernel as they are, numba would convert each to the contract's function type
    on every kernel call (a fixed cost: ~0.13 ms for the four, measured); the converted value
    calls the compiled function directly. An object implementing numba's wrapper-address
    protocol converts faster but is then called through its C wrapper, which made a RK4 step
    of the gear model ~2x slower (measured).
    """
    return field_.rhs, field_.jac, field_.events, field_.observables


def _pack_function_values(rhs, jac, events, observables):
    values = typed.List.empty_list(FUNCTIONS_TUPLE)
    values.append((rhs, jac, events, observables))
    return values


_pack_kernel = compiled(_pack_function_values,
                        FUNCTION_VALUES_TYPE(RHS_TYPE, JAC_TYPE, EVENTS_TYPE, OBSERVABLES_TYPE))
# Converted values by the functions they came from. The values are raw addresses of the
# functions' compiled code, which lives as long as their dispatchers: the keys hold those.
_FUNCTION_VALUES: dict = {}


def function_values(field_: VectorField):
    """The four model functions of ``field_`` converted once to the contract's function values
    and packed for the kernels (:data:`FUNCTION_VALUES_TYPE`; see the module docstring). Kept
    per set of functions, so every field built from the same ones (a sweep's fields, one per
    Omega) shares them."""
    key = field_functions(field_)
    values = _FUNCTION_VALUES.get(key)
    if values is None:
        values = _FUNCTION_VALUES[key] = _pack_kernel()(*key)
    return values


_FEW = 8


def check_state(field_: VectorField, y0, name: str = "y0") -> np.ndarray:
    """``y0`` as a C-contiguous float64 copy of length ``n_state``; ``ValueError`` otherwise."""
    if (type(y0) is np.ndarray and y0.dtype == np.float64 and y0.shape == (field_.n_state,)
            and field_.n_state <= _FEW and all(map(math.isfinite, y0.tolist()))):
        return y0.copy()  # the common case, without numpy's reductions on a tiny vector
    y = np.array(y0, dtype=np.float64, copy=True).reshape(-1) if np.ndim(y0) <= 1 else None
    if y is None or y.size != field_.n_state:
        raise ValueError(
            f"`{name}` must be a vector of length n_state = {field_.n_state}, got {y0!r}"
        )
    if not np.all(np.isfinite(y)):
        raise ValueError(f"`{name}` must be finite, got {y0!r}")
    return np.ascontiguousarray(y)


def check_period(field_: VectorField, period, name: str = "period") -> float:
    """``period``, or the field's own period when ``None``; ``ValueError`` for an autonomous
    field without one, or for a value that is not positive and finite."""
    if period is None:
        period = field_.period
    if period is None:
        raise ValueError(
            f"`{name}` must be given for the autonomous field {field_.name!r} (it has no period)"
        )
    require(period, name, lambda v: 0.0 < v < math.inf, "> 0 and finite")
    return float(period)
