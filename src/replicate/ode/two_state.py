"""The 2-state path of :func:`~replicate.ode.integrate_periods`: DOPRI5 specialised for one
field of two states (the mesh equation ``z = (D, D')``), its functions bound at compile time.

On a 2-state field the general kernel's cost is per step, not per state component: the model
functions called through first-class function values (not inlined), loops over a state length
and an event count read at run time, the Runge-Kutta pair chosen at run time, and one call of
:func:`~replicate.ode.stepper.advance` per sample with its workspace arrays taken out of their
tuples (``benchmarks/bench_mesh_engine.py`` measures each). Here a kernel is built per set of
model functions (a closure over their dispatchers, so numba compiles them into the step loop),
for DOPRI5 only, with the state length fixed at 2 and the stepping of every sample interval and
the recording fused into one loop.

The arithmetic is that of the general path in the same order (Hairer, Norsett & Wanner 1993,
II.4-II.6: the tableau of :mod:`replicate.ode.tableau`, the controller of
:mod:`replicate.ode.controller`; the rare paths, start, event location, dense output and
extremum location, *are* the general path's functions, called with the workspace's arrays), so
a trajectory is bitwise that of the general kernel, event log, extrema, time inside and failure
statuses included (``tests/reference/test_two_state.py`` holds the two together). The step loop
below is :func:`~replicate.ode.stepper.advance` with ``mode = MODE_STATE``, ``n = 2``, ``method
= METHOD_DOPRI5``; a change there must be made here too (that test fails otherwise). One detail
of ``advance`` is kept on purpose: it stores the controller's previous error as ``exp`` of its
logarithm between sample times and takes the logarithm again, which is not always the identity
in floating point, so the fused loop does the same round trip at every sample time.

Caching: numba keys a closure's cache entry on the pickled closure cells, and a dispatcher
pickles with a per-process id, so the entry would never be found again (see
:mod:`replicate.ode.contract`). The cells are keyed here instead by the bound functions' module
and name and by a digest of every source file of the (sub)package that defines them (their code
and whatever it calls or reads there), besides the engine's own files (:class:`_BoundCache`).
A kernel that hands a bound dispatcher as an argument to a compiled function that is not
inlined embeds the dispatcher's address (numba's first-class function support lowers it as a
dynamic global), and numba then refuses to cache it. So the functions called once per
integration (:func:`~replicate.ode.stepper.start`, :func:`~replicate.ode.recording.open_window`)
and the marking of crossings (:func:`~replicate.ode.events.mark_crossings`, not inlined so that
it is compiled once, not into every kernel) get the field's functions as values (the kernel's
first argument, as the general kernel's), and those called per landing or extremum (event
location, root solving, extremum location) are inlined (``inline="always"``) and get the bound
ones. The disk cache is checked in
``tests/reference/test_integrate.py::test_kernels_load_from_cache_in_a_new_process``.

Compilation: one kernel per set of model functions, 15-20 CPU s on a cold cache (measured on
the mesh equation of System A), then loaded from disk in a fraction of a second.
"""

from __future__ import annotations

import functools
import hashlib
import math
import sys
from pathlib import Path

from replicate._numba import jit
from replicate.ode.augmented import MODE_STATE
from replicate.ode.cache import CORE_FILES, DependencyAwareCache, engine_jit
from replicate.ode.contract import EPS, STATUS_MAX_STEPS, STATUS_NONFINITE, STATUS_STATE_BOUND
from replicate.ode.contract import STATUS_SUCCESS
from replicate.ode.controller import LOG_ERR_FLOOR, next_step, rejected_step, step_towards
from replicate.ode.events import cross, first_crossing, mark_crossings, next_landing, sign
from replicate.ode.options import marks_events, step_settings
from replicate.ode.output import finish
from replicate.ode.recording import locate_extremum, open_window
from replicate.ode.stepper import start
from replicate.ode.tableau import (_A21, _A31, _A32, _A41, _A42, _A43, _A51, _A52, _A53, _A54,
                                   _A61, _A62, _A63, _A64, _A65, _A71, _A73, _A74, _A75, _A76,
                                   _E1, _E3, _E4, _E5, _E6, _E7, DOPRI_C, METHOD_DOPRI5)
from replicate.ode.workspace import (CNT_REJECTED, CNT_RHS, CNT_STEPS, S_ERR_OLD, S_H,
                                     S_REJECTED, S_T, TOT_COMPONENT_MAX, TOT_COMPONENT_MIN,
                                     TOT_TIME_INSIDE, TOT_TIME_RECORDED, new_recorder,
                                     new_workspace)

N_STATE = 2
#: The DOPRI5 stage times ``c_2 .. c_7``.
_C2, _C3, _C4, _C5, _C6, _C7 = (float(c) for c in DOPRI_C[1:])
_FSAL = 6  # DOPRI5's last stage: the derivative at the new point


@engine_jit(inline="always")  # the kernel hands it its bound rhs (see the module docstring)
def _dopri5_stages(rhs, p, t, h_cur, y, k, y_stage, f_out, y_new):
    """Stages 2-7 of a DOPRI5 step ``[t, t + h_cur]`` of the 2-state field from ``y`` (stage 1 in
    ``k[0]``) into ``k[1..6]``, the new point (the last stage's argument, FSAL) into ``y_new``:
    :func:`~replicate.ode.tableau.stage_argument` with the tableau's coefficients written out."""
    for i in range(N_STATE):
        y_stage[i] = y[i] + h_cur * (_A21 * k[0, i])
    rhs(t + _C2 * h_cur, y_stage, p, f_out)
    for i in range(N_STATE):
        k[1, i] = f_out[i]
    for i in range(N_STATE):
        y_stage[i] = y[i] + h_cur * (_A31 * k[0, i] + _A32 * k[1, i])
    rhs(t + _C3 * h_cur, y_stage, p, f_out)
    for i in range(N_STATE):
        k[2, i] = f_out[i]
    for i in range(N_STATE):
        y_stage[i] = y[i] + h_cur * (_A41 * k[0, i] + _A42 * k[1, i]
                                     + _A43 * k[2, i])
    rhs(t + _C4 * h_cur, y_stage, p, f_out)
    for i in range(N_STATE):
        k[3, i] = f_out[i]
    for i in range(N_STATE):
        y_stage[i] = y[i] + h_cur * (_A51 * k[0, i] + _A52 * k[1, i]
                                     + _A53 * k[2, i] + _A54 * k[3, i])
    rhs(t + _C5 * h_cur, y_stage, p, f_out)
    for i in range(N_STATE):
        k[4, i] = f_out[i]
    for i in range(N_STATE):
        y_stage[i] = y[i] + h_cur * (_A61 * k[0, i] + _A62 * k[1, i]
                                     + _A63 * k[2, i] + _A64 * k[3, i]
                                     + _A65 * k[4, i])
    rhs(t + _C6 * h_cur, y_stage, p, f_out)
    for i in range(N_STATE):
        k[5, i] = f_out[i]
    for i in range(N_STATE):
        y_stage[i] = y[i] + h_cur * (_A71 * k[0, i] + _A73 * k[2, i]
                                     + _A74 * k[3, i] + _A75 * k[4, i]
                                     + _A76 * k[5, i])
    rhs(t + _C7 * h_cur, y_stage, p, f_out)
    for i in range(N_STATE):
        k[6, i] = f_out[i]
        y_new[i] = y_stage[i]  # the last stage's argument is the new point


def _make_kernel(rhs, jac, events, observables):
    """The kernel of one field's functions (see :func:`kernel_for`); its arguments and output
    layout are those of :func:`replicate.ode.api._integrate_kernel` (``functions``: the same
    functions as values, :func:`~replicate.ode.contract.function_values`)."""

    def kernel(functions, n_events, n_observables, p, y0, t0, period, samples_per_period,
               n_transient, n_record, options, component, log_minima, inside_signs, out_samples,
               out_float, out_int, max_extrema, max_events):
        # the same functions as values, for the rare paths (see the module docstring)
        rhs_value, jac_value, events_value, observables_value = functions[0]
        ws = new_workspace(MODE_STATE, N_STATE, n_events)
        rec = new_recorder(component, n_observables, max_extrema, inside_signs, max_events,
                           log_minima)
        y, y_new, y_err, y_stage, f_out, k = ws.y, ws.y_new, ws.y_err, ws.y_stage, ws.f_out, ws.k
        g_old, g_new, g_buf, side, counters = ws.g_old, ws.g_new, ws.g_buf, ws.side, ws.counters
        g_probe, x_buf, f_buf, scalars, dense = ws.g_probe, ws.x_buf, ws.f_buf, ws.scalars, ws.dense
        obs_values, obs_max, obs_min = (rec.observable_buffer, rec.observable_max,
                                        rec.observable_min)
        totals, event_times, event_codes = rec.totals, rec.event_times, rec.event_codes
        maxima_times, maxima_values = rec.maxima_times, rec.maxima_values
        y[0] = y0[0]
        y[1] = y0[1]
        start(rhs_value, jac_value, events_value, p, options, ws, t0,
              period / samples_per_period)
        rtol, atol, min_step, max_step, max_steps, event_tol, bound = step_settings(options)
        mark = marks_events(options)
        n_ev = g_new.shape[0]
        n_inside = inside_signs.shape[0]
        t, h = scalars[S_T], scalars[S_H]
        log_err_old, rejected_last = math.log(scalars[S_ERR_OLD]), scalars[S_REJECTED] > 0.0
        log_err = 0.0
        h_next = h
        status = STATUS_SUCCESS
        n_total = (n_transient + n_record) * samples_per_period
        n_skip = n_transient * samples_per_period
        written = 0
        record = False
        if n_record > 0 and n_skip == 0:
            open_window(observables_value, p, ws, rec)
            record = True
        for j in range(1, n_total + 1):
            t_target = t0 + (j * period) / samples_per_period
            while t < t_target and status == STATUS_SUCCESS:  # advance(), fused
                if counters[CNT_STEPS] >= max_steps:
                    status = STATUS_MAX_STEPS
                    break
                h_planned = min(h, max_step)
                h_trial, lands = step_towards(h_planned, t_target - t)
                time_tol = max(event_tol, 4.0 * EPS * abs(t))
                h_cur, first, landings, accepted = h_trial, -1, 0, False
                while True:  # the trial step, then the re-taken steps that end on a crossing
                    _dopri5_stages(rhs, p, t, h_cur, y, k, y_stage, f_out, y_new)
                    counters[CNT_RHS] += _FSAL
                    if n_ev > 0:
                        events(t + h_cur, y_new, p, g_new)
                    total = 0.0
                    for i in range(N_STATE):
                        y_err[i] = h_cur * (_E1 * k[0, i] + _E3 * k[2, i] + _E4 * k[3, i]
                                            + _E5 * k[4, i] + _E6 * k[5, i] + _E7 * k[6, i])
                        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
                        r = y_err[i] / scale
                        total += r * r
                    err = math.sqrt(total / N_STATE)
                    crossing = False
                    for i in range(n_ev):
                        crossing = crossing or (g_new[i] != 0.0 and sign(g_new[i]) != side[i])
                    if first < 0 and math.isfinite(err) and crossing and not mark:
                        first, theta = first_crossing(
                            rhs, events, p, METHOD_DOPRI5, MODE_STATE, N_STATE,
                            n_events, t, h_trial, event_tol, y, y_new, k, dense, y_stage,
                            x_buf, f_buf, counters, g_old, g_new, g_probe, g_buf, side)
                        if theta * h_trial <= time_tol:  # at the start point: switch side
                            cross(side, counters, event_times, event_codes, record, t, first)
                            h = h_planned
                            break
                        lands, h_cur = False, theta * h_trial
                        continue
                    if not (err <= 1.0):  # reject (a NaN error too)
                        counters[CNT_REJECTED] += 1
                        h, status = rejected_step(METHOD_DOPRI5, h_cur, err, t, min_step)
                        rejected_last = True
                        break
                    log_err = math.log(err)
                    h_next = next_step(METHOD_DOPRI5, h_cur, log_err, log_err_old,
                                       h_planned if first < 0 else h_cur, rejected_last)
                    if first >= 0:
                        h_next = h_next if rejected_last else max(h_next, h_trial)
                        landings += 1
                        h_land = next_landing(
                            rhs, events, p, METHOD_DOPRI5, MODE_STATE, N_STATE,
                            n_events, t, h_cur, h_trial, first, time_tol, landings, y, y_new,
                            k, dense, y_stage, x_buf, f_buf, counters, g_old, g_new, g_probe,
                            g_buf, side)
                        if h_land > 0.0:
                            h_cur = h_land
                            continue
                    accepted = True
                    break
                if not accepted:
                    continue
                big, finite = 0.0, True
                for i in range(N_STATE):
                    finite = finite and math.isfinite(y_new[i])
                    big = max(big, abs(y_new[i]))
                if not finite or big > bound:
                    status = STATUS_STATE_BOUND if finite else STATUS_NONFINITE
                    break
                # crossings inside the kept step, located where a window records them (outside
                # one the loop at the step's end only switches sides and counts them)
                marked = mark and crossing and record
                if record:
                    if component >= 0:
                        s0, s1 = k[0, component], k[_FSAL, component]
                        if (s0 > 0.0 and s1 <= 0.0) or (s0 < 0.0 and s1 >= 0.0):
                            locate_extremum(rhs, p, METHOD_DOPRI5, MODE_STATE, N_STATE, t,
                                            h_cur, component, y, y_new, k, dense, y_stage,
                                            x_buf, f_buf, counters, maxima_times,
                                            maxima_values, totals, log_minima)
                        totals[TOT_COMPONENT_MAX] = max(totals[TOT_COMPONENT_MAX],
                                                        y_new[component])
                        totals[TOT_COMPONENT_MIN] = min(totals[TOT_COMPONENT_MIN],
                                                        y_new[component])
                    if n_observables > 0:
                        observables(t + h_cur, y_new, p, obs_values)
                        for i in range(n_observables):
                            obs_max[i] = max(obs_max[i], obs_values[i])
                            obs_min[i] = min(obs_min[i], obs_values[i])
                    inside = n_inside > 0
                    for i in range(n_inside):
                        inside = inside and (inside_signs[i] == 0.0
                                             or side[i] == inside_signs[i])
                    totals[TOT_TIME_INSIDE] += h_cur if inside and not marked else 0.0
                    totals[TOT_TIME_RECORDED] += h_cur
                if marked:
                    mark_crossings(rhs_value, events_value, p, METHOD_DOPRI5, MODE_STATE,
                                   N_STATE, n_events, t, h_cur, event_tol, y, y_new, k, dense,
                                   y_stage, x_buf, f_buf, counters, g_old, g_new, g_probe, g_buf,
                                   side, record, inside_signs, totals, event_times, event_codes)
                for i in range(n_ev):
                    if g_new[i] != 0.0 and sign(g_new[i]) != side[i]:
                        cross(side, counters, event_times, event_codes, record, t + h_cur, i)
                    g_old[i] = g_new[i]
                for i in range(N_STATE):
                    y[i] = y_new[i]
                    k[0, i] = k[_FSAL, i]
                counters[CNT_STEPS] += 1
                t = t_target if lands else t + h_cur
                log_err_old, rejected_last, h = max(log_err, LOG_ERR_FLOOR), False, h_next
            # what advance() leaves in the workspace between two sample times
            scalars[S_T], scalars[S_H] = t, h
            log_err_old = math.log(math.exp(log_err_old))
            if status != STATUS_SUCCESS:
                break
            if j > n_skip:
                out_samples[written, 0] = y[0]
                out_samples[written, 1] = y[1]
                written += 1
            elif j == n_skip and n_record > 0:
                open_window(observables_value, p, ws, rec)
                record = True
        return finish(ws, rec, status, t0, period, samples_per_period, n_skip, out_samples,
                      written, out_float, out_int)

    return kernel


def _cell_sources(functions) -> tuple[list[str], list[str]]:
    """The bound functions' ``module.qualname`` and the source files :func:`_stable_cells`
    digests for them."""
    names, paths = [], set()
    for func in functions:
        py_func = func.py_func
        if py_func.__closure__ is not None:  # its captured values would not be in the key
            raise ValueError(f"a model function bound into a 2-state kernel must be defined at "
                             f"module level, got the closure {py_func.__qualname__!r}")
        names.append(f"{py_func.__module__}.{py_func.__qualname__}")
        package = py_func.__module__.rpartition(".")[0]
        init = getattr(sys.modules.get(package), "__file__", None) if package else None
        if init is not None:
            paths.update(str(p) for p in Path(init).resolve().parent.rglob("*.py"))
        else:
            paths.add(str(Path(py_func.__code__.co_filename).resolve()))
    return names, sorted(paths)


def _inside_package(path: str) -> str:
    """``path`` relative to the directory that holds the top-level package it lies in (the
    outermost directory with an ``__init__.py`` above it: the same for a checkout and an
    installed copy); ``path`` itself where no package holds it."""
    resolved = Path(path).resolve()
    for parent in resolved.parents:
        init = parent / "__init__.py"
        if not init.is_file() or (parent.parent / "__init__.py").is_file():
            continue
        return resolved.relative_to(parent.parent).as_posix()
    return path


def _stable_cells(functions) -> tuple:
    """What identifies the bound functions across processes: module and name of each, and a
    digest of every source file of the package that defines it (for ``replicate.physics.model``,
    every file of ``replicate.physics``: what a model function calls or reads is there, or in
    the engine files and flags the kernel's cache digests anyway; ``tests/unit/
    test_numba_cache_keys.py`` checks that the physics package imports nothing else of
    ``replicate``). Narrower than the whole top-level package, so an edit of the analysis or the
    workflow code does not recompile every 2-state kernel (10-20 CPU s each)."""
    names, paths = _cell_sources(functions)
    digest = hashlib.sha256()
    for path in paths:
        # the path inside the package, not the absolute one: a checkout and an installed copy
        # of the same sources share the cache (ode.cache.PackageCacheLocator)
        content = Path(path).read_bytes()
        digest.update(f"{_inside_package(path)}:{len(content)}:".encode())
        digest.update(content)
    return tuple(names), digest.hexdigest()


class _BoundCache(DependencyAwareCache):
    """The engine's cache for a kernel closed over model functions: its closure cells keyed by
    :func:`_stable_cells` instead of their pickled form (see the module docstring)."""

    def __init__(self, py_func, dependencies, functions):
        cells = _stable_cells(functions)
        super().__init__(py_func, dependencies, key_parts=cells)
        self._cells = cells

    def _index_key(self, sig, codegen):
        codebytes = self._py_func.__code__.co_code
        return (sig, codegen.magic_tuple(), hashlib.sha256(codebytes).hexdigest(), self._cells,
                self._dependency_digest)


@functools.cache
def kernel_for(rhs, jac, events, observables):
    """The compiled 2-state DOPRI5 kernel of one set of model functions (compiled on first use,
    then loaded from the disk cache; kept per set)."""
    functions = (rhs, jac, events, observables)
    py_func = _make_kernel(*functions)
    dispatcher = jit(py_func)
    dispatcher._cache = _BoundCache(py_func, CORE_FILES, functions)
    return dispatcher
