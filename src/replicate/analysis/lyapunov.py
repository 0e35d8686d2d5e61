"""Lyapunov exponents: full spectrum from the variational equations (Benettin et al. 1980), and an
independent two-trajectory estimate of the largest exponent.

Spectrum (Benettin, Galgani, Giorgilli & Strelcyn, Meccanica 15, 9-20 and 21-30, 1980)
-------------------------------------------------------------------------------------
Along the trajectory ``x(t)`` of ``x' = f(t, x)`` the tangent matrix obeys the variational
equation ``Phi' = J(t, x) Phi``, ``J = df/dx``; it is integrated together with ``x`` by the same
adaptive Dormand-Prince integrator (:mod:`replicate.ode`, ``MODE_VARIATIONAL``: state,
``n x n`` tangent matrix and the integral of ``trace J``, all under the same error control).
Every renormalisation interval ``Delta`` (for a forced system: the forcing period, so the
orthonormalisation times are stroboscopic), ``Phi = Q R`` (modified Gram-Schmidt applied twice,
"twice is enough", so ``Q`` stays orthogonal to rounding even when the exponents differ by
``|lambda_1 - lambda_n| Delta >> 1``) and ``Phi <- Q``. After ``N`` intervals

    lambda_i = (1 / (N Delta)) sum_{m=1..N} log R_ii^(m),

in the order of the columns (descending in the long-time limit). Before the first interval a
transient of ``n_transient`` intervals is integrated without the tangent matrix.

Uncertainty: the ``N`` intervals are cut into ``n_blocks`` consecutive blocks; each block gives
its own estimate ``lambda_i^(b)``, and the reported standard error is
``std_b(lambda_i^(b)) / sqrt(n_blocks)`` (sample standard deviation, ``ddof = 1``). This treats the
blocks as independent, which holds when a block is much longer than the correlation time of the
local expansion rates.

Liouville check: ``sum_i lambda_i`` equals the time average of ``trace J`` (the divergence of
``f``) over the same window; ``mean_divergence`` is that average, integrated as an extra
component, so the two can be compared.

Kinks (System A)
----------------
The piecewise-linear backlash force is continuous in the state; only its derivative jumps on the
switching surfaces ``g(x) = D -/+ b = 0``. For a trajectory crossing a surface transversally, the
tangent map across the crossing is the saltation matrix
``S = I + (f+ - f-) n^T / (n^T f- + dg/dt)``, with ``n = grad_x g``, ``dg/dt`` the explicit time
derivative of a moving surface (System A: through ``E(t)``), and ``f-/+`` the field just before
and after the crossing (Aizerman & Gantmakher 1958; Leine & Nijmeijer 2004). A continuous field has
``f+ = f-`` on the surface, so ``S = I``: the tangent matrix passes unchanged and only the
Jacobian in ``Phi' = J Phi`` switches. The integrator still stops every step exactly on the
crossing (event location), so the tangent integration never straddles the jump of ``J``.
A grazing (tangential) contact is where the first-order map is singular; those instants have
measure zero and are not treated specially.

Two-trajectory estimate (Benettin et al. 1976; Wolf et al., Physica D 16, 285, 1985)
-------------------------------------------------------------------------------------
A second trajectory starts at distance ``d0`` (default ``1e-8``) from the reference one; both are
integrated as one ``2n`` system (same steps, the event functions of both located), and after
every interval the separation ``d`` is measured (Euclidean norm of the state difference),
``log(d / d0)`` accumulated and the second trajectory pulled back to distance ``d0`` along the
same direction. ``lambda_1 = sum log(d / d0) / (N Delta)`` after ``n_align`` intervals that let the
separation turn into the most expanding direction. It uses no Jacobian, so it cross-checks the
variational result, including the claim that the kinks need no saltation correction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from replicate.ode import (CNT_EVENTS, CNT_REJECTED, CNT_RHS, CNT_STEPS, CORE_FILES, F8,
                           FUNCTION_VALUES_TYPE, I8, INDEX_VECTOR, MATRIX, MODE_PAIR, MODE_STATE,
                           MODE_VARIATIONAL, STATUS_NONFINITE, STATUS_SUCCESS, VECTOR,
                           IntegratorOptions, VectorField, advance, check_count, check_options,
                           check_period, check_state, compiled, continue_from, current_time,
                           engine_jit, function_values, new_recorder, new_workspace, refresh,
                           require, start, status_message)

# Indices of the kernels' statistics vectors.
_INT_STATUS = 0
_INT_STEPS = 1
_INT_REJECTED = 2
_INT_RHS = 3
_INT_EVENTS = 4
_INT_INTERVALS = 5
_N_INT = 6
_FLT_T_FINAL = 0
_FLT_TRACE_INTEGRAL = 1
_FLT_TIME = 2
_N_FLT = 3


@engine_jit
def orthonormalise(phi, n, log_r, r):
    """``Phi = Q R`` in place (``Phi`` = rows ``n x n`` stored flat, columns = vectors): modified
    Gram-Schmidt applied twice; writes ``R`` into ``r`` and ``log_r[i] = log R_ii``. Returns False
    if a column vanished."""
    for j in range(n):
        for q in range(n):
            r[q, j] = 0.0
        for _ in range(2):
            for q in range(j):
                dot = 0.0
                for i in range(n):
                    dot += phi[i * n + q] * phi[i * n + j]
                r[q, j] += dot
                for i in range(n):
                    phi[i * n + j] -= dot * phi[i * n + q]
        norm = 0.0
        for i in range(n):
            norm += phi[i * n + j] * phi[i * n + j]
        norm = math.sqrt(norm)
        if not (norm > 0.0 and math.isfinite(norm)):
            return False
        r[j, j] = norm
        log_r[j] = math.log(norm)
        for i in range(n):
            phi[i * n + j] /= norm
    return True


@engine_jit
def _transient(rhs, jac, events, observables, n_events, p, y0, t0, interval, n_transient,
               options, ws, rec):
    n = y0.shape[0]
    for i in range(n):
        ws.y[i] = y0[i]
    start(rhs, jac, events, p, options, ws, t0, interval)
    for j in range(1, n_transient + 1):
        status = advance(rhs, jac, events, observables, p, options, t0 + j * interval, ws, rec)
        if status != STATUS_SUCCESS:
            return status
    return STATUS_SUCCESS


@engine_jit
def _add_counters(out_int, ws):
    out_int[_INT_STEPS] += ws.counters[CNT_STEPS]
    out_int[_INT_REJECTED] += ws.counters[CNT_REJECTED]
    out_int[_INT_RHS] += ws.counters[CNT_RHS]
    out_int[_INT_EVENTS] += ws.counters[CNT_EVENTS]


def _spectrum_kernel(functions, n_events, p, y0, t0, interval, n_transient, n_intervals,
                     n_blocks, options, out_sums, out_block_sums, out_block_time, out_q, out_r,
                     out_state, out_int, out_float):
    rhs, jac, events, observables = functions[0]
    n = y0.shape[0]
    ws = new_workspace(MODE_STATE, n, n_events)
    rec = new_recorder(-1, 0, 0, np.zeros(0), 0)
    status = _transient(rhs, jac, events, observables, n_events, p, y0, t0, interval,
                        n_transient, options, ws, rec)
    t_start = current_time(ws)
    wv = new_workspace(MODE_VARIATIONAL, n, n_events)
    for i in range(n):
        wv.y[i] = ws.y[i]
        wv.y[n + i * n + i] = 1.0
    log_r = np.zeros(n)
    done = 0
    if status == STATUS_SUCCESS:
        start(rhs, jac, events, p, options, wv, t_start, interval)
        continue_from(wv, ws, n_events)  # the step size, and the sides of located crossings
        block_length = n_intervals // n_blocks
        for j in range(1, n_intervals + 1):
            status = advance(rhs, jac, events, observables, p, options, t_start + j * interval,
                             wv, rec)
            if status != STATUS_SUCCESS:
                break
            if not orthonormalise(wv.y[n : n + n * n], n, log_r, out_r):
                status = STATUS_NONFINITE
                break
            block = min((j - 1) // block_length, n_blocks - 1)
            for i in range(n):
                out_sums[i] += log_r[i]
                out_block_sums[block, i] += log_r[i]
            out_block_time[block] += interval
            done = j
            refresh(rhs, jac, events, p, wv, n_events)
    final = wv if done > 0 else ws
    for i in range(n):
        out_state[i] = final.y[i]
        for j in range(n):
            out_q[i, j] = wv.y[n + i * n + j]
    _add_counters(out_int, ws)
    _add_counters(out_int, wv)
    out_int[_INT_STATUS] = status
    out_int[_INT_INTERVALS] = done
    out_float[_FLT_T_FINAL] = current_time(final)
    out_float[_FLT_TRACE_INTEGRAL] = wv.y[n + n * n]
    out_float[_FLT_TIME] = done * interval
    return status


_SPECTRUM_SIGNATURE = I8(
    FUNCTION_VALUES_TYPE, I8, VECTOR, VECTOR, F8, F8, I8, I8, I8, VECTOR, VECTOR, MATRIX, VECTOR,
    MATRIX, MATRIX, VECTOR, INDEX_VECTOR, VECTOR,
)
spectrum_kernel = compiled(_spectrum_kernel, _SPECTRUM_SIGNATURE, (__file__, *CORE_FILES))


def _pair_kernel(functions, n_events, p, y0, direction, separation, t0, interval, n_transient,
                 n_align, n_intervals, n_blocks, options, out_block_sums, out_block_time,
                 out_state, out_int, out_float):
    rhs, jac, events, observables = functions[0]
    n = y0.shape[0]
    ws = new_workspace(MODE_STATE, n, n_events)
    rec = new_recorder(-1, 0, 0, np.zeros(0), 0)
    status = _transient(rhs, jac, events, observables, n_events, p, y0, t0, interval,
                        n_transient, options, ws, rec)
    t_start = current_time(ws)
    wp = new_workspace(MODE_PAIR, n, n_events)
    norm = 0.0
    for i in range(n):
        norm += direction[i] * direction[i]
    norm = math.sqrt(norm)
    for i in range(n):
        wp.y[i] = ws.y[i]
        wp.y[n + i] = ws.y[i] + separation * direction[i] / norm
    done = 0
    total = 0.0
    if status == STATUS_SUCCESS:
        start(rhs, jac, events, p, options, wp, t_start, interval)
        continue_from(wp, ws, n_events)
        block_length = n_intervals // n_blocks
        for j in range(1, n_align + n_intervals + 1):
            status = advance(rhs, jac, events, observables, p, options, t_start + j * interval,
                             wp, rec)
            if status != STATUS_SUCCESS:
                break
            d = 0.0
            for i in range(n):
                diff = wp.y[n + i] - wp.y[i]
                d += diff * diff
            d = math.sqrt(d)
            if not (d > 0.0 and math.isfinite(d)):
                status = STATUS_NONFINITE
                break
            if j > n_align:
                m = j - n_align
                block = min((m - 1) // block_length, n_blocks - 1)
                out_block_sums[block] += math.log(d / separation)
                out_block_time[block] += interval
                total += interval
                done = m
            scale = separation / d
            for i in range(n):
                wp.y[n + i] = wp.y[i] + scale * (wp.y[n + i] - wp.y[i])
            refresh(rhs, jac, events, p, wp, n_events)
    final = wp if current_time(wp) > t_start else ws
    for i in range(n):
        out_state[i] = final.y[i]
    _add_counters(out_int, ws)
    _add_counters(out_int, wp)
    out_int[_INT_STATUS] = status
    out_int[_INT_INTERVALS] = done
    out_float[_FLT_T_FINAL] = current_time(final)
    out_float[_FLT_TIME] = total
    return status


_PAIR_SIGNATURE = I8(
    FUNCTION_VALUES_TYPE, I8, VECTOR, VECTOR, VECTOR, F8, F8, F8, I8, I8, I8, I8, VECTOR, VECTOR,
    VECTOR, VECTOR, INDEX_VECTOR, VECTOR,
)
pair_kernel = compiled(_pair_kernel, _PAIR_SIGNATURE, (__file__, *CORE_FILES))


# ---------------------------------------------------------------------------------------------
# Python API


@dataclass(frozen=True)
class LyapunovSpectrum:
    """Result of :func:`lyapunov_spectrum`.

    ``exponents`` in QR column order (descending in the long-time limit); ``stderr`` per exponent
    from ``n_blocks`` block averages (``block_exponents``, shape ``(n_blocks, n)``);
    ``largest = exponents[0]``. ``last_tangent``: the tangent matrix at the end of the last
    interval before its renormalisation, ``Q R`` (from ``Phi = I`` when ``n_intervals = 1``: the
    derivative of the flow map over the interval, see :func:`tangent_map`).
    ``mean_divergence``: time average of ``trace J`` over the same
    window (Liouville: equals ``exponents.sum()``). ``time``: averaging time. On failure
    (``status != 0``) the values cover the intervals completed before it (NaN if none).
    """

    exponents: np.ndarray
    stderr: np.ndarray
    block_exponents: np.ndarray
    last_tangent: np.ndarray
    mean_divergence: float
    time: float
    interval: float
    n_intervals: int
    final_state: np.ndarray
    t_final: float
    status: int
    message: str
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_events: int

    @property
    def ok(self) -> bool:
        return self.status == STATUS_SUCCESS

    @property
    def largest(self) -> float:
        return float(self.exponents[0])

    @property
    def largest_stderr(self) -> float:
        return float(self.stderr[0])


@dataclass(frozen=True)
class LargestExponent:
    """Result of :func:`largest_lyapunov_two_trajectory` (fields as in
    :class:`LyapunovSpectrum`)."""

    value: float
    stderr: float
    block_values: np.ndarray
    time: float
    interval: float
    separation: float
    n_intervals: int
    final_state: np.ndarray
    t_final: float
    status: int
    message: str
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_events: int

    @property
    def ok(self) -> bool:
        return self.status == STATUS_SUCCESS


def _block_statistics(block_sums, block_time):
    """Per-block exponents and the standard error of their mean (``ddof = 1``)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        values = block_sums / (block_time if block_sums.ndim == 1 else block_time[:, None])
    filled = block_time > 0
    values = values[filled]
    if values.shape[0] >= 2:
        stderr = np.std(values, axis=0, ddof=1) / math.sqrt(values.shape[0])
    else:
        stderr = np.full(values.shape[1:], np.nan) if values.ndim > 1 else np.nan
    return values, stderr


def _common_arguments(field_, y0, interval, n_transient, n_intervals, n_blocks, t0, options):
    opts = check_options(options)
    interval = check_period(field_, interval, "interval")
    n_transient = check_count(n_transient, "n_transient", 0)
    n_intervals = check_count(n_intervals, "n_intervals", 1)
    n_blocks = check_count(n_blocks, "n_blocks", 1)
    if n_blocks > n_intervals:
        raise ValueError(f"`n_blocks` must be <= n_intervals = {n_intervals}, got {n_blocks!r}")
    require(t0, "t0", math.isfinite, "finite")
    y = check_state(field_, y0)
    return opts, interval, n_transient, n_intervals, n_blocks, float(t0), y


def lyapunov_spectrum(
    field_: VectorField,
    y0,
    *,
    n_intervals: int,
    interval: float | None = None,
    n_transient: int = 0,
    n_blocks: int = 10,
    t0: float = 0.0,
    options: IntegratorOptions | None = None,
) -> LyapunovSpectrum:
    """Full Lyapunov spectrum of ``field_`` from ``(t0, y0)`` (Benettin et al. 1980).

    ``n_transient`` intervals without the tangent matrix, then ``n_intervals`` renormalisation
    intervals of length ``interval`` (default: the field's period; required for an autonomous
    field), cut into ``n_blocks`` blocks for the standard errors. Never raises on numerical
    failure: see ``status``/``message``.
    """
    opts, interval, n_transient, n_intervals, n_blocks, t0, y = _common_arguments(
        field_, y0, interval, n_transient, n_intervals, n_blocks, t0, options
    )
    n = field_.n_state
    sums = np.zeros(n)
    block_sums = np.zeros((n_blocks, n))
    block_time = np.zeros(n_blocks)
    q = np.zeros((n, n))
    r = np.zeros((n, n))
    state = np.empty(n)
    out_int = np.zeros(_N_INT, dtype=np.int64)
    out_float = np.zeros(_N_FLT)
    status = spectrum_kernel()(
        function_values(field_), field_.n_events,
        field_.params, y, t0, interval, n_transient, n_intervals, n_blocks, opts.as_array(),
        sums, block_sums, block_time, q, r, state, out_int, out_float,
    )
    time = float(out_float[_FLT_TIME])
    exponents = sums / time if time > 0 else np.full(n, np.nan)
    block_values, stderr = _block_statistics(block_sums, block_time)
    return LyapunovSpectrum(
        exponents=exponents,
        stderr=np.asarray(stderr, dtype=np.float64),
        block_exponents=block_values,
        last_tangent=q @ r if out_int[_INT_INTERVALS] > 0 else np.full((n, n), np.nan),
        mean_divergence=float(out_float[_FLT_TRACE_INTEGRAL] / time) if time > 0 else math.nan,
        time=time,
        interval=interval,
        n_intervals=int(out_int[_INT_INTERVALS]),
        final_state=state,
        t_final=float(out_float[_FLT_T_FINAL]),
        status=int(status),
        message=status_message(status, out_float[_FLT_T_FINAL]),
        n_steps=int(out_int[_INT_STEPS]),
        n_rejected=int(out_int[_INT_REJECTED]),
        n_rhs=int(out_int[_INT_RHS]),
        n_events=int(out_int[_INT_EVENTS]),
    )


def largest_lyapunov_two_trajectory(
    field_: VectorField,
    y0,
    *,
    n_intervals: int,
    interval: float | None = None,
    n_transient: int = 0,
    n_align: int = 10,
    n_blocks: int = 10,
    separation: float = 1e-8,
    direction=None,
    t0: float = 0.0,
    options: IntegratorOptions | None = None,
) -> LargestExponent:
    """Largest Lyapunov exponent from the renormalised separation of two nearby trajectories.

    ``separation`` ``d0``: initial and renormalised distance; ``direction``: initial offset
    direction (default: all components equal); ``n_align`` intervals are integrated before
    averaging starts. Other arguments as in :func:`lyapunov_spectrum`.
    """
    opts, interval, n_transient, n_intervals, n_blocks, t0, y = _common_arguments(
        field_, y0, interval, n_transient, n_intervals, n_blocks, t0, options
    )
    n_align = check_count(n_align, "n_align", 0)
    require(separation, "separation", lambda v: 0.0 < v < math.inf, "> 0 and finite")
    n = field_.n_state
    if direction is None:
        direction = np.ones(n)
    direction = np.ascontiguousarray(np.asarray(direction, dtype=np.float64).reshape(-1))
    if direction.size != n or not np.all(np.isfinite(direction)) or not np.any(direction != 0):
        raise ValueError(
            f"`direction` must be a finite non-zero vector of length {n}, got {direction!r}"
        )
    block_sums = np.zeros(n_blocks)
    block_time = np.zeros(n_blocks)
    state = np.empty(n)
    out_int = np.zeros(_N_INT, dtype=np.int64)
    out_float = np.zeros(_N_FLT)
    status = pair_kernel()(
        function_values(field_), field_.n_events,
        field_.params, y, direction, float(separation), t0, interval, n_transient, n_align,
        n_intervals, n_blocks, opts.as_array(), block_sums, block_time, state, out_int,
        out_float,
    )
    time = float(out_float[_FLT_TIME])
    block_values, stderr = _block_statistics(block_sums, block_time)
    return LargestExponent(
        value=float(block_sums.sum() / time) if time > 0 else math.nan,
        stderr=float(stderr),
        block_values=block_values,
        time=time,
        interval=interval,
        separation=float(separation),
        n_intervals=int(out_int[_INT_INTERVALS]),
        final_state=state,
        t_final=float(out_float[_FLT_T_FINAL]),
        status=int(status),
        message=status_message(status, out_float[_FLT_T_FINAL]),
        n_steps=int(out_int[_INT_STEPS]),
        n_rejected=int(out_int[_INT_REJECTED]),
        n_rhs=int(out_int[_INT_RHS]),
        n_events=int(out_int[_INT_EVENTS]),
    )


@dataclass(frozen=True)
class TangentMap:
    """Result of :func:`tangent_map`: ``matrix`` (NaN when ``status != 0``), the end state."""

    matrix: np.ndarray
    final_state: np.ndarray
    t_final: float
    status: int
    message: str

    @property
    def ok(self) -> bool:
        return self.status == STATUS_SUCCESS


def tangent_map(
    field_: VectorField,
    y0,
    *,
    duration: float,
    t0: float = 0.0,
    options: IntegratorOptions | None = None,
) -> TangentMap:
    """Derivative ``dx(t0 + duration) / dx(t0)`` of the flow map: the tangent matrix ``Phi``
    integrated from ``Phi = I`` (over one forcing period of a periodic orbit, its monodromy
    matrix). Numerical failure: see ``status``/``message``."""
    result = lyapunov_spectrum(field_, y0, n_intervals=1, interval=duration, n_blocks=1, t0=t0,
                               options=options)
    return TangentMap(matrix=result.last_tangent, final_state=result.final_state,
                      t_final=result.t_final, status=result.status, message=result.message)
