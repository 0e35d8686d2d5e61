"""The adaptive integrator's Python entry point: :func:`integrate_periods` (transient, then a
recorded window with stroboscopic samples, extrema, observables, time inside an event-defined
region and an event log) and its result :class:`Trajectory`."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from replicate.ode.augmented import MODE_STATE
from replicate.ode.cache import compiled
from replicate.ode.contract import (
    F8,
    FUNCTION_VALUES_TYPE,
    I8,
    INDEX_VECTOR,
    MATRIX,
    STATUS_SUCCESS,
    VECTOR,
    IntegrationResult,
    VectorField,
    check_count,
    check_period,
    check_state,
    field_functions,
    function_values,
    require,
    status_message,
)
from replicate.ode.options import IntegratorOptions, check_options
from replicate.ode.output import FLT_T_FINAL, INT_SAMPLES, finish, float_size, int_size, unpack
from replicate.ode.recording import open_window
from replicate.ode.stepper import advance, start
from replicate.ode.two_state import N_STATE as N_TWO_STATE
from replicate.ode.two_state import kernel_for as two_state_kernel
from replicate.ode.workspace import (
    CNT_EVENTS,
    CNT_EVENTS_UNCONVERGED,
    CNT_LOGGED_EVENTS,
    CNT_MAXIMA,
    CNT_REJECTED,
    CNT_RHS,
    CNT_STEPS,
    TOT_COMPONENT_MAX,
    TOT_COMPONENT_MIN,
    TOT_TIME_INSIDE,
    TOT_TIME_RECORDED,
    new_recorder,
    new_workspace,
)

def _integrate_kernel(functions, n_events, n_observables, p, y0, t0, period,
                      samples_per_period, n_transient, n_record, options, component,
                      log_minima, inside_signs, out_samples, out_float, out_int, max_extrema,
                      max_events):
    rhs, jac, events, observables = functions[0]
    n = y0.shape[0]
    ws = new_workspace(MODE_STATE, n, n_events)
    rec = new_recorder(component, n_observables, max_extrema, inside_signs, max_events,
                       log_minima)
    ws.y[:] = y0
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
            out_samples[written, :] = ws.y
            written += 1
        elif j == n_skip and n_record > 0:
            open_window(observables, p, ws, rec)
    return finish(ws, rec, status, t0, period, samples_per_period, n_skip, out_samples,
                      written, out_float, out_int)


_INTEGRATE_SIGNATURE = I8(
    FUNCTION_VALUES_TYPE, I8, I8, VECTOR, VECTOR, F8, F8, I8, I8, I8, VECTOR, I8, I8, VECTOR,
    MATRIX, VECTOR, INDEX_VECTOR, I8, I8,
)
#: Getter of the compiled kernel behind :func:`integrate_periods` (its ``.stats`` report the
#: on-disk cache's hits and misses).
integrate_kernel = compiled(_integrate_kernel, _INTEGRATE_SIGNATURE)


@dataclass(frozen=True)
class Trajectory(IntegrationResult):
    """Result of :func:`integrate_periods`.

    ``samples[j]`` is the state at ``sample_times[j]`` (only the first ``n_samples`` rows are
    valid when ``status != 0``; the rest are NaN). ``poincare`` takes every
    ``samples_per_period``-th sample (the stroboscopic Poincare points at the period multiples).
    ``maxima_times/values``: local maxima (with ``log_minima``, every local extremum) of the chosen
    component in the recorded window (at most
    ``max_extrema`` kept, ``n_maxima`` found). ``component_max/min``: its extreme values over the
    window (located maxima and minima, window ends). ``observable_max/min``: running extremes of
    the model's observables at the step end points of the window. ``inside_fraction``: fraction
    of the recorded time during which every event ``k`` with ``inside_signs[k] != 0`` had that
    sign (exact: steps end on the crossings). ``event_times``/``event_codes``: the located
    crossings in the window (code ``+(k+1)``: event ``k`` became positive, ``-(k+1)``: negative;
    at most ``max_events`` kept, ``n_logged_events`` found); ``n_events`` counts all crossings.
    """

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
    def poincare(self) -> np.ndarray:
        s = self.samples_per_period
        return self.samples[s - 1 :: s]

    @property
    def maxima_truncated(self) -> bool:
        return self.n_maxima > self.maxima_times.size


_NO_SIGNS = np.zeros(0)
# Validated ``inside_signs`` by (n_events, the tuple given): a sweep passes the same tuple at
# every call, and np.isin alone costs several microseconds.
_SIGNS: dict = {}


def _inside_signs(field_: VectorField, inside_signs) -> np.ndarray:
    if inside_signs is None:
        return _NO_SIGNS
    key = (field_.n_events, inside_signs) if isinstance(inside_signs, tuple) else None
    try:
        return _SIGNS[key]
    except (KeyError, TypeError):
        pass
    signs = np.ascontiguousarray(np.asarray(inside_signs, dtype=np.float64).reshape(-1))
    if signs.size != field_.n_events or not np.all(np.isin(signs, (-1.0, 0.0, 1.0))):
        raise ValueError(
            f"`inside_signs` must have n_events = {field_.n_events} entries in "
            f"{{-1, 0, 1}}, got {inside_signs!r}"
        )
    if key is not None and len(_SIGNS) < 64:
        _SIGNS[key] = signs
    return signs


def _extremum_component(field_: VectorField, extremum_component) -> int:
    if extremum_component is None:
        return -1
    component = check_count(extremum_component, "extremum_component", 0)
    if component >= field_.n_state:
        raise ValueError(
            f"`extremum_component` must be in [0, {field_.n_state - 1}], "
            f"got {extremum_component!r}"
        )
    return component


# Packed options by the options object they came from (kept with it, so the id stays valid):
# a sweep hands the same object to every call.
_PACKED_OPTIONS: dict = {}


def _packed_options(opts: IntegratorOptions) -> np.ndarray:
    entry = _PACKED_OPTIONS.get(id(opts))
    if entry is None or entry[0] is not opts:
        if len(_PACKED_OPTIONS) >= 256:
            _PACKED_OPTIONS.clear()
        packed = opts.as_array()
        entry = _PACKED_OPTIONS[id(opts)] = (opts, packed)
    return entry[1]


def uses_two_state_path(field_: VectorField, options: IntegratorOptions | None = None) -> bool:
    """Whether :func:`integrate_periods` integrates ``field_`` with ``options`` on the
    specialised 2-state kernel (:mod:`replicate.ode.two_state`: a 2-state field that asks for
    it, ``VectorField.specialise``, with DOPRI5)."""
    return field_.specialise and _two_state(field_.n_state, check_options(options))


def _two_state(n_state: int, opts: IntegratorOptions) -> bool:
    return n_state == N_TWO_STATE and opts.method == "dopri5"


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
    log_minima: bool = False,
    inside_signs=None,
    max_events: int = 0,
    options: IntegratorOptions | None = None,
    specialise: bool | None = None,
) -> Trajectory:
    """Integrate ``n_transient`` periods (discarded), then record ``n_record`` periods.

    Samples are taken ``samples_per_period`` times per period, at ``t0 + j period /
    samples_per_period`` exactly, for the recorded periods; every ``samples_per_period``-th one
    is a stroboscopic (Poincare) sample. ``period`` defaults to the field's period (required for
    an autonomous field: it is then just the sampling interval times ``samples_per_period``).
    ``extremum_component``: the state index whose local maxima are located (dense output);
    ``max_extrema`` of them are kept (default ``64 (n_record + 1)``, at most 100000; more found
    are counted in ``n_maxima``). ``log_minima``: the component's local minima are logged too, in
    time order among its maxima (``maxima_times``/``maxima_values`` then hold every local
    extremum, ``n_maxima`` their number; a maximum is one above its neighbours).
    ``inside_signs``: one entry per event function, +1/-1 = "inside" requires that sign, 0 =
    ignored (System A, contact loss ``|D| < b``: ``(-1, +1)`` for ``g = (D - b, D + b)``).
    ``max_events``: how many located crossings of the window to log (times and codes).
    A 2-state field with DOPRI5 is integrated by the kernel specialised for it
    (:mod:`replicate.ode.two_state`, bitwise the same trajectory) if the field asks for one
    (``VectorField.specialise``; ``specialise`` True or False overrides it).
    Never raises on numerical failure: see ``Trajectory.status``/``message``.
    """
    opts = check_options(options)
    # the field's own period was checked when the field was made
    period = field_.period if period is None and field_.period is not None else check_period(
        field_, period)
    n_transient = check_count(n_transient, "n_transient", 0)
    n_record = check_count(n_record, "n_record", 0)
    spp = check_count(samples_per_period, "samples_per_period", 1)
    if max_extrema is None:
        max_extrema = min(100_000, 64 * (n_record + 1))
    max_extrema = check_count(max_extrema, "max_extrema", 0)
    max_events = check_count(max_events, "max_events", 0)
    if type(t0) is not float or not math.isfinite(t0):
        require(t0, "t0", math.isfinite, "finite")
        t0 = float(t0)
    y = check_state(field_, y0)
    n = field_.n_state
    n_observables = field_.n_observables
    component = _extremum_component(field_, extremum_component)
    if log_minima and component < 0:
        raise ValueError("`log_minima` needs an `extremum_component`, got None")
    signs = _inside_signs(field_, inside_signs)
    n_samples = n_record * spp
    samples = np.empty((n_samples, n))
    out_float = np.empty(float_size(n_samples, max_extrema, n_observables, max_events, n))
    out_int = np.empty(int_size(max_events), dtype=np.int64)
    arguments = (field_.n_events, n_observables, field_.params, y, t0, period, spp, n_transient,
                 n_record, _packed_options(opts), component, int(bool(log_minima)), signs, samples,
                 out_float, out_int, max_extrema, max_events)
    if specialise is None:
        specialise = field_.specialise
    if specialise and _two_state(n, opts):
        status = two_state_kernel(*field_functions(field_))(function_values(field_), *arguments)
    else:
        status = integrate_kernel()(function_values(field_), *arguments)
    ((sample_times, maxima_times, maxima_values, obs_max, obs_min, event_times, state,
      event_codes), (flt, stats)) = unpack(out_float, out_int, n_samples, max_extrema,
                                           n_observables, max_events)
    n_max = stats[CNT_MAXIMA]
    n_logged = stats[CNT_LOGGED_EVENTS]
    logged = min(n_logged, max_events)
    recorded = flt[TOT_TIME_RECORDED]
    t_final = flt[FLT_T_FINAL]
    return _trajectory(dict(
        status=status,
        message=status_message(status, t_final),
        t_final=t_final,
        final_state=state,
        sample_times=sample_times,
        samples=samples,
        samples_per_period=spp,
        n_samples=stats[INT_SAMPLES],
        maxima_times=maxima_times[: min(n_max, max_extrema)],
        maxima_values=maxima_values[: min(n_max, max_extrema)],
        n_maxima=n_max,
        component_max=flt[TOT_COMPONENT_MAX] if component >= 0 else math.nan,
        component_min=flt[TOT_COMPONENT_MIN] if component >= 0 else math.nan,
        observable_max=obs_max,
        observable_min=obs_min,
        inside_fraction=(
            flt[TOT_TIME_INSIDE] / recorded if signs.size and recorded > 0 else math.nan
        ),
        n_steps=stats[CNT_STEPS],
        n_rejected=stats[CNT_REJECTED],
        n_rhs=stats[CNT_RHS],
        n_events=stats[CNT_EVENTS],
        n_events_unconverged=stats[CNT_EVENTS_UNCONVERGED],
        event_times=event_times[:logged],
        event_codes=event_codes[:logged],
        n_logged_events=n_logged,
    ))


#: The fields :func:`_trajectory` must be given (all of them).
TRAJECTORY_FIELDS = frozenset(f.name for f in fields(Trajectory))


def _trajectory(values: dict) -> Trajectory:
    """A :class:`Trajectory` of ``values`` (every field: :data:`TRAJECTORY_FIELDS`) without the
    frozen dataclass's ``__init__``, which sets each of its 24 fields through
    ``object.__setattr__`` (a few microseconds per call of :func:`integrate_periods`)."""
    trajectory = object.__new__(Trajectory)
    object.__setattr__(trajectory, "__dict__", values)
    return trajectory
