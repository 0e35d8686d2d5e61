"""What a kernel of :func:`~replicate.ode.integrate_periods` hands back, packed into one float
and one integer vector besides the samples: two allocations and a few views on the Python side
of a call instead of a dozen arrays, each allocated, filled and converted to a Python number
there (that side of a call cost 23 us before, more than a short integration).

Float vector, in this order: the sample times (``n_samples``; the kernel computes them anyway,
as its step targets), the kept maxima times and values (``max_extrema`` each), the observables'
maxima and minima (``n_observables`` each), the logged event times (``max_events``), the final
state (``n_state``), then the statistics (:data:`N_FLT_STATS`: the recorder totals ``TOT_*``,
the end time, the last step size). Integer vector: the logged event codes (``max_events``),
then the statistics (:data:`N_INT_STATS`: the workspace counters ``CNT_*``, the status, the
samples written). The samples' rows past the last one written are set to NaN by the kernel
too (the Python side allocates them uninitialised).
"""

from __future__ import annotations

import math

from replicate.ode.cache import engine_jit
from replicate.ode.workspace import N_COUNTERS, N_TOTALS, S_H, S_T

INT_STATUS = N_COUNTERS
INT_SAMPLES = N_COUNTERS + 1
N_INT_STATS = N_COUNTERS + 2
FLT_T_FINAL = N_TOTALS
FLT_LAST_STEP = N_TOTALS + 1
N_FLT_STATS = N_TOTALS + 2


def float_size(n_samples: int, max_extrema: int, n_observables: int, max_events: int,
               n_state: int) -> int:
    """Length of the float vector."""
    return n_samples + 2 * max_extrema + 2 * n_observables + max_events + n_state + N_FLT_STATS


def int_size(max_events: int) -> int:
    """Length of the integer vector."""
    return max_events + N_INT_STATS


def unpack(out_float, out_int, n_samples: int, max_extrema: int, n_observables: int,
           max_events: int):
    """``(sample_times, maxima_times, maxima_values, observable_max, observable_min,
    event_times, state, event_codes)`` (views of the two vectors) and the statistics as lists
    ``(float_stats, int_stats)``."""
    a = n_samples
    b = a + max_extrema
    c = b + max_extrema
    d = c + n_observables
    e = d + n_observables
    f = e + max_events
    g = out_float.shape[0] - N_FLT_STATS
    return ((out_float[:a], out_float[a:b], out_float[b:c], out_float[c:d], out_float[d:e],
             out_float[e:f], out_float[f:g], out_int[:max_events]),
            (out_float[g:].tolist(), out_int[max_events:].tolist()))


@engine_jit
def _put(source, target, offset):
    for i in range(source.shape[0]):
        target[offset + i] = source[i]
    return offset + source.shape[0]


@engine_jit
def finish(ws, rec, status, t0, period, samples_per_period, n_skip, out_samples, written,
           out_float, out_int):
    """Pack the end of an integration (workspace ``ws``, recorder ``rec``; ``written`` of the
    ``out_samples`` rows, the first at the step target ``n_skip + 1``) into the two vectors;
    returns ``status``."""
    for row in range(written, out_samples.shape[0]):
        for i in range(out_samples.shape[1]):
            out_samples[row, i] = math.nan
    n_samples = out_samples.shape[0]
    for row in range(n_samples):  # the step targets' formula (kernels of api and two_state)
        out_float[row] = t0 + ((n_skip + 1 + row) * period) / samples_per_period
    at = _put(rec.maxima_times, out_float, n_samples)
    at = _put(rec.maxima_values, out_float, at)
    at = _put(rec.observable_max, out_float, at)
    at = _put(rec.observable_min, out_float, at)
    at = _put(rec.event_times, out_float, at)
    at = _put(ws.y, out_float, at)
    at = _put(rec.totals, out_float, at)
    out_float[at + FLT_T_FINAL - N_TOTALS] = ws.scalars[S_T]
    out_float[at + FLT_LAST_STEP - N_TOTALS] = ws.scalars[S_H]
    at = _put(rec.event_codes, out_int, 0)
    at = _put(ws.counters, out_int, at)
    out_int[at + INT_STATUS - N_COUNTERS] = status
    out_int[at + INT_SAMPLES - N_COUNTERS] = written
    return status
