"""The 2-state mesh equation on the engine against a plain numba DOPRI5 loop, per forcing period.

Problem: the reduced mesh equation ``z = (D, D')`` of the paper case's parameters
(``replicate.physics.model.mesh_model``, ``data/cases/decomposition.yaml``), Systems A (kinked), B
(smooth polynomial) and C (smoothed dead zone), at several Omega, from ``z = (0.1, 0)``,
``N_TRANSIENT`` periods then ``N_RECORD`` recorded, DOPRI5 at the sweeps' tolerances (rtol 1e-6,
atol 1e-8, state bound 1e6).

Runs, all in this process, each the smallest CPU time (``time.process_time``) of ``--repeats``:

* ``plain``: a plain numba DOPRI5 loop (below): the field's ``rhs`` called directly (compiled
  into the loop), the state length 2 fixed, Hairer's PI controller as the engine's, steps landing
  on the period multiples, the stroboscopic samples stored; no events, no extrema, nothing
  recorded. Its final state is checked bitwise against the engine's run without events (same
  tableau, controller and arithmetic: the same steps), so both are at the same accuracy.
* ``fast``/``general`` x ``bare``/``instrumented``: :func:`replicate.ode.integrate_periods` on
  the specialised 2-state kernel (the default) or the general one (``specialise=False``);
  ``bare`` = the mesh field without events, extrema or time inside; ``instrumented`` = as the
  sweep's ``mesh_outcome`` calls it (events D = -/+ b, extrema of D on the dense output, the
  time inside the gap), its crossings landed on (``event_mode = "land"``); ``marked`` = the
  same with the crossings marked on the dense output (``"mark"``), on every system. The fast
  and general runs are checked bitwise equal, and the marked run's samples bitwise the bare
  run's (the same steps).
  ``mark_where_smooth_over_plain``: the instrumented run of a sweep with ``contact_crossings:
  mark_where_smooth`` (marked for B, landed for A and C; the default, ``land``, is
  ``fast_instrumented``).
* Python cost per call: ``integrate_periods`` as ``mesh_outcome`` calls it but for one
  recorded period (``call``), the kernel it calls, called directly with arguments prepared
  once (``kernel``), and their difference (``python``: the wrapper's validation, allocation,
  unpacking and the result; per call, on either path).

Ratios are per forcing period against ``plain`` and against today's engine (``general``).
Writes ``benchmarks/results/bench_mesh_engine.json`` (machine, load average at start and end).

    python benchmarks/bench_mesh_engine.py [--repeats 7] [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
import warnings
from dataclasses import fields, replace
from pathlib import Path

import numpy as np

from replicate._numba import jit
from replicate.io import write_json
from replicate.ode import (IntegratorOptions, Trajectory, VectorField, integrate_periods,
                           no_events)
from replicate.ode.tableau import DOPRI_A, DOPRI_C, DOPRI_E
from replicate.physics.case_loading import load_case
from replicate.physics.model import (CONTACT_LOSS_SIGNS, mesh_model, mesh_rhs_piecewise_linear,
                                     mesh_rhs_polynomial, mesh_rhs_smoothed_dead_zone)

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
RESULTS = HERE / "results" / "bench_mesh_engine.json"
#: the sweeps' tolerances; a fixed first step, so that the plain loop starts as the engine does
OPTIONS = IntegratorOptions(rtol=1e-6, atol=1e-8, state_bound=1e6, first_step=1e-2)
Z0 = (0.1, 0.0)
N_TRANSIENT, N_RECORD = 2000, 50
OMEGAS = (0.5, 1.0, 1.5, 2.0, 2.5)
SYSTEMS = ("A", "B", "C")

warnings.filterwarnings("ignore", message="First-class function type feature is experimental")

# the DOPRI5 tableau and Hairer's controller (DOPRI5 code defaults), as plain scalars
A = [[float(a) for a in row] for row in DOPRI_A]
C = [float(c) for c in DOPRI_C]
E = [float(e) for e in DOPRI_E]
(A21,), (A31, A32), (A41, A42, A43) = A[1][:1], A[2][:2], A[3][:3]
A51, A52, A53, A54 = A[4][:4]
A61, A62, A63, A64, A65 = A[5][:5]
A71, _, A73, A74, A75, A76 = A[6][:6]
E1, _, E3, E4, E5, E6, E7 = E
C2, C3, C4, C5, C6, C7 = C[1:]
EXPO, BETA, SAFETY = 0.2 - 0.75 * 0.04, 0.04, 0.9
LOG_FLOOR = math.log(1e-4)


def plain_loop(rhs):
    """A plain DOPRI5 loop for one 2-state ``rhs`` (compiled into it)."""

    @jit(cache=False)
    def loop(p, z0, period, n_periods, rtol, atol, h, out):
        y = np.empty(2)
        y[0], y[1] = z0[0], z0[1]
        ys = np.empty(2)
        yn = np.empty(2)
        f = np.empty(2)
        k = np.empty((7, 2))
        t = 0.0
        rhs(t, y, p, f)
        k[0, 0], k[0, 1] = f[0], f[1]
        log_old, rejected, steps = LOG_FLOOR, False, 0
        for j in range(1, n_periods + 1):
            target = j * period
            while t < target:
                lands = h >= target - t
                hc = target - t if lands else (0.5 * (target - t) if 2.0 * h > target - t else h)
                for i in range(2):
                    ys[i] = y[i] + hc * (A21 * k[0, i])
                rhs(t + C2 * hc, ys, p, f)
                k[1, 0], k[1, 1] = f[0], f[1]
                for i in range(2):
                    ys[i] = y[i] + hc * (A31 * k[0, i] + A32 * k[1, i])
                rhs(t + C3 * hc, ys, p, f)
                k[2, 0], k[2, 1] = f[0], f[1]
                for i in range(2):
                    ys[i] = y[i] + hc * (A41 * k[0, i] + A42 * k[1, i] + A43 * k[2, i])
                rhs(t + C4 * hc, ys, p, f)
                k[3, 0], k[3, 1] = f[0], f[1]
                for i in range(2):
                    ys[i] = y[i] + hc * (A51 * k[0, i] + A52 * k[1, i] + A53 * k[2, i]
                                         + A54 * k[3, i])
                rhs(t + C5 * hc, ys, p, f)
                k[4, 0], k[4, 1] = f[0], f[1]
                for i in range(2):
                    ys[i] = y[i] + hc * (A61 * k[0, i] + A62 * k[1, i] + A63 * k[2, i]
                                         + A64 * k[3, i] + A65 * k[4, i])
                rhs(t + C6 * hc, ys, p, f)
                k[5, 0], k[5, 1] = f[0], f[1]
                for i in range(2):
                    yn[i] = y[i] + hc * (A71 * k[0, i] + A73 * k[2, i] + A74 * k[3, i]
                                         + A75 * k[4, i] + A76 * k[5, i])
                rhs(t + C7 * hc, yn, p, f)
                k[6, 0], k[6, 1] = f[0], f[1]
                total = 0.0
                for i in range(2):
                    e = hc * (E1 * k[0, i] + E3 * k[2, i] + E4 * k[3, i] + E5 * k[4, i]
                              + E6 * k[5, i] + E7 * k[6, i])
                    r = e / (atol + rtol * max(abs(y[i]), abs(yn[i])))
                    total += r * r
                err = math.sqrt(total / 2)
                if not (err <= 1.0):
                    h = hc / min(5.0, err ** 0.2 / SAFETY)
                    rejected = True
                    continue
                log_err = math.log(err)
                fac = math.exp(EXPO * log_err - BETA * log_old) / SAFETY
                h_next = hc / max(0.1, min(5.0, fac))
                if rejected:
                    h_next = min(h_next, hc)
                elif hc < h:
                    h_next = max(h_next, h)
                for i in range(2):
                    y[i] = yn[i]
                    k[0, i] = k[6, i]
                t = target if lands else t + hc
                log_old, rejected, h = max(log_err, LOG_FLOOR), False, h_next
                steps += 1
            log_old = math.log(math.exp(log_old))  # as the engine between sample times
            out[j - 1, 0], out[j - 1, 1] = y[0], y[1]
        return steps

    return loop


def _cpu(func, repeats):
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        func()
        best = min(best, time.process_time() - start)
    return best


def _same(a: Trajectory, b: Trajectory) -> bool:
    for f in fields(Trajectory):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            if x.shape != y.shape or not np.array_equal(x, y, equal_nan=True):
                return False
        elif not (x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))):
            return False
    return True


def bare(mesh: VectorField) -> VectorField:
    """The mesh field without its events (what the plain loop integrates)."""
    return replace(mesh, events=no_events, n_events=0)


def measure(case, system, omega, repeats, n_transient, plain_loops):
    mesh = mesh_model(case, system, omega)
    n_periods = n_transient + N_RECORD

    def run(field_, instrumented, specialise, options=OPTIONS):
        extra = (dict(extremum_component=0, max_extrema=16 * N_RECORD,
                      inside_signs=CONTACT_LOSS_SIGNS) if instrumented else {})
        return integrate_periods(field_, Z0, n_transient=n_transient, n_record=N_RECORD,
                                 options=options, specialise=specialise, **extra)

    row = {"system": system, "omega": omega, "periods": n_periods}
    runs = {}
    marking = replace(OPTIONS, event_mode="mark")
    for name, field_, instrumented, options in (("bare", bare(mesh), False, OPTIONS),
                                                ("instrumented", mesh, True, OPTIONS),
                                                ("marked", mesh, True, marking)):
        for path, specialise in (("fast", True), ("general", False)):
            runs[path, name] = run(field_, instrumented, specialise, options)
            row[f"{path}_{name}_s"] = _cpu(
                lambda: run(field_, instrumented, specialise, options), repeats)
        row[f"{name}_bitwise_fast_general"] = _same(runs["fast", name], runs["general", name])
    row["marked_samples_bitwise_bare"] = bool(np.array_equal(runs["fast", "marked"].poincare,
                                                             runs["fast", "bare"].poincare))
    row["events_marked"] = runs["fast", "marked"].n_events
    row["rhs_marked_over_bare"] = runs["fast", "marked"].n_rhs / runs["fast", "bare"].n_rhs
    row["steps_bare"] = runs["fast", "bare"].n_steps
    row["steps_instrumented"] = runs["fast", "instrumented"].n_steps
    row["events_instrumented"] = runs["fast", "instrumented"].n_events
    # field evaluations: the bare run's are the plain loop's (the same steps); what the
    # instrumented run adds is the event landings' re-taken steps
    row["rhs_bare"] = runs["fast", "bare"].n_rhs
    row["rhs_instrumented"] = runs["fast", "instrumented"].n_rhs
    row["rhs_instrumented_over_bare"] = row["rhs_instrumented"] / row["rhs_bare"]
    loop = plain_loops.get(mesh.rhs)
    if loop is not None:
        out = np.empty((n_periods, 2))
        z0 = np.array(Z0)
        h0 = runs["general", "bare"]  # the engine's first step, for the same steps
        args = (mesh.params, z0, mesh.period, n_periods, OPTIONS.rtol, OPTIONS.atol,
                OPTIONS.first_step, out)
        row["plain_steps"] = int(loop(*args))
        row["plain_bitwise_engine_bare"] = bool(np.array_equal(out[-1], h0.final_state))
        row["plain_s"] = _cpu(lambda: loop(*args), repeats)
        for key in [k for k in row if k.endswith("_s") and k != "plain_s"]:
            row[key.replace("_s", "_over_plain")] = row[key] / row["plain_s"]
        # what a sweep with `contact_crossings: mark_where_smooth` runs: marked on B, landed on
        # A's kinks and C's corner bands (the default, `land`, runs `instrumented` on all)
        row["mark_where_smooth_over_plain"] = row["fast_marked_over_plain" if system == "B"
                                                  else "fast_instrumented_over_plain"]
    for name in ("bare", "instrumented", "marked"):
        row[f"general_over_fast_{name}"] = row[f"general_{name}_s"] / row[f"fast_{name}_s"]
    for key in [k for k in row if k.endswith("_s")]:
        row[key.replace("_s", "_us_per_period")] = row[key] / n_periods * 1e6
    return row


def python_cost(case, repeats, calls):
    """CPU microseconds per call of ``integrate_periods`` as ``mesh_outcome`` makes it (one
    recorded period, System B, Omega = 2), and per call of its kernel alone with the
    arguments prepared once; the difference is the Python side of a call."""
    mesh = mesh_model(case, "B", 2.0)
    z0 = np.array(Z0)
    out = {}
    for path, specialise in (("fast", True), ("general", False)):
        def whole():
            for _ in range(calls):
                integrate_periods(mesh, z0, n_record=1, extremum_component=0, max_extrema=16,
                                  inside_signs=CONTACT_LOSS_SIGNS, options=OPTIONS,
                                  specialise=specialise)

        kernel, arguments = _prepared(mesh, z0, specialise)

        def bare_kernel():
            for _ in range(calls):
                kernel(*arguments)

        out[f"{path}_call_us"] = _cpu(whole, repeats) / calls * 1e6
        out[f"{path}_kernel_us"] = _cpu(bare_kernel, repeats) / calls * 1e6
        out[f"{path}_python_us"] = out[f"{path}_call_us"] - out[f"{path}_kernel_us"]
    return out


def _prepared(mesh, z0, specialise):
    """The kernel ``integrate_periods`` calls for the call of :func:`python_cost`, and its
    arguments (built as ``integrate_periods`` builds them; private names of the engine)."""
    from replicate.ode import api, output
    from replicate.ode.contract import field_functions, function_values

    samples = np.full((1, 2), np.nan)
    out_float = np.empty(output.float_size(1, 16, mesh.n_observables, 0, 2))
    out_int = np.empty(output.int_size(0), dtype=np.int64)
    arguments = (mesh.n_events, mesh.n_observables, mesh.params, z0.copy(), 0.0, mesh.period,
                 1, 0, 1, OPTIONS.as_array(), 0, 0, np.array(CONTACT_LOSS_SIGNS), samples,
                 out_float, out_int, 16, 0)
    kernel = (api.two_state_kernel(*field_functions(mesh)) if specialise
              else api.integrate_kernel())
    # both kernels take the field's functions as values first (the 2-state one for its rare
    # paths, see replicate.ode.two_state)
    return kernel, (function_values(mesh), *arguments)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    # the decomposition case: the paper case's parameters, its A and B, and C
    case = load_case(REPO / "data" / "cases" / "decomposition.yaml")
    load_start = os.getloadavg()
    n_transient = 200 if args.quick else N_TRANSIENT
    omegas = OMEGAS[::2] if args.quick else OMEGAS
    plain_loops = {rhs: plain_loop(rhs)
                   for rhs in (mesh_rhs_piecewise_linear, mesh_rhs_polynomial,
                               mesh_rhs_smoothed_dead_zone)}
    rows = []
    for system in SYSTEMS:
        for omega in omegas:
            row = measure(case, system, omega, args.repeats, n_transient, plain_loops)
            rows.append(row)
            print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()
                   if not k.endswith("_s")})
    calls = python_cost(case, args.repeats, 2000)
    print(calls)
    write_json(RESULTS, {
        "machine": {"platform": platform.platform(), "processor": platform.processor(),
                    "cpus": os.cpu_count(), "python": platform.python_version()},
        "load_average_start": load_start, "load_average_end": os.getloadavg(),
        "options": {"rtol": OPTIONS.rtol, "atol": OPTIONS.atol, "method": OPTIONS.method},
        "z0": list(Z0), "n_transient": n_transient, "n_record": N_RECORD, "rows": rows,
        "python_call": calls,
    })


if __name__ == "__main__":
    main()
