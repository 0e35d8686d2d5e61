"""The project's DOPRI5 and DOP853 against numbalsoda's DOP853, every run interleaved.

``bench_integrators.py`` scans each method over its tolerances one method after the other; on a
shared machine a burst of load then hits one method's whole scan and not another's (two runs a
minute apart at load average ~6 gave numbalsoda / best 0.45x and 2.2x on System B). Here every
(method, rtol) pair is run once per round, in turn, and each keeps its smallest CPU time over
the rounds; errors are against the project's DOP853 at rtol 1e-13 (its distance to solve_ivp's
at 1e-12 is 3.3e-12 on B; on A solve_ivp is only good to 4.7e-10, see README.md). The problem,
the error and the equal-error interpolation are those of ``bench_integrators.py``.

Counts, to tell the number of evaluations from their cost: ours are the engine's counters;
numbalsoda reports none, so a second cfunc, given the parameters with five more slots after
them (the field reads only its own ``n_params``), counts its calls there, outside the timed runs
(its output is checked bitwise against the uncounted one's). numbalsoda 0.3.4's ``dop853`` runs
Hairer's DOP853 (Jacob Williams' Fortran edition) once over the whole span with dense output at
the sample times (``iout = 3``). Its accepted steps are the calls at the same time as the call
before (stage 12 has c = 1, and the FSAL evaluation at the new point follows only on
acceptance); its dense-output blocks (3 evaluations at c = 0.1, 0.2, 0.78, on an accepted step
holding a sample time) are the calls right after such a pair whose time is earlier; its
rejected steps (11 evaluations each) follow from ``evaluations = 2 (f(t0) and the starting-step
estimate) + 12 accepted + 3 dense blocks + 11 rejected``, which must come out whole. Per
point: ns per evaluation (CPU time / evaluations); per method: a least-squares line ``seconds =
fixed + marginal * evaluations`` over its points; and the bare model call, timed in a numba
loop, as the floor of any integrator's cost per evaluation.

    python benchmarks/bench_numbalsoda.py [--rounds 15]   # needs numbalsoda (requirements.txt)

Output: ``results/bench_numbalsoda.json`` and a printed summary.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_integrators import (N_PERIODS, OMEGA, REPO, TARGETS, machine_info,  # noqa: E402
                               time_at_error)

from replicate.io import write_json  # noqa: E402
from replicate.ode import IntegratorOptions, integrate_periods  # noqa: E402
from replicate.physics.case_loading import load_case  # noqa: E402
from replicate.physics.model import gear_model, rest_state  # noqa: E402

NUMBALSODA = "numbalsoda_dop853"
#: Slots after the field's parameters used by the counting cfunc: calls, time of the last call,
#: whether the last call repeated the time of the one before, accepted steps, dense-output blocks.
SLOT_CALLS, SLOT_LAST_T, SLOT_REPEATED, SLOT_ACCEPTED, SLOT_DENSE = range(5)
N_SLOTS = 5

RESULTS = Path(__file__).resolve().parent / "results" / "bench_numbalsoda.json"
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)


def numbalsoda_rhs(field):
    """``(plain, counting)``: cfuncs of the field in numbalsoda's signature; the second counts its
    calls in the slots after the parameters (``SLOT_*``)."""
    from numba import carray, cfunc
    from numbalsoda import lsoda_sig

    n_params = field.params.size
    rhs = field.rhs

    @cfunc(lsoda_sig)
    def rhs_c(t, u, du, p):
        rhs(t, carray(u, (6,)), carray(p, (n_params,)), carray(du, (6,)))

    @cfunc(lsoda_sig)
    def rhs_counting(t, u, du, p):
        rhs(t, carray(u, (6,)), carray(p, (n_params,)), carray(du, (6,)))
        slots = carray(p, (n_params + N_SLOTS,))[n_params:]
        slots[SLOT_CALLS] += 1.0
        repeated = t == slots[SLOT_LAST_T] and slots[SLOT_REPEATED] == 0.0
        dense = slots[SLOT_REPEATED] != 0.0 and t < slots[SLOT_LAST_T]
        slots[SLOT_ACCEPTED] += 1.0 if repeated else 0.0
        slots[SLOT_DENSE] += 1.0 if dense else 0.0
        slots[SLOT_REPEATED] = 1.0 if repeated else 0.0
        slots[SLOT_LAST_T] = t

    return rhs_c, rhs_counting


def numbalsoda_run(address, u0, t_eval, params, rtol):
    from numbalsoda import dop853

    usol, success = dop853(address, u0, t_eval, data=params, rtol=rtol, atol=rtol * 1e-3,
                           mxstep=10_000_000)
    if not success:
        raise RuntimeError(f"numbalsoda's dop853 failed at rtol {rtol:g}")
    return usol[1:]


def numbalsoda_counts(rhs_c, rhs_counting, params, u0, t_eval, rtol):
    """``{n_rhs, n_steps, n_rejected, n_dense_blocks}`` of numbalsoda's run at ``rtol`` (module
    docstring)."""
    slots = np.zeros(N_SLOTS)
    slots[SLOT_LAST_T] = np.nan
    counting = np.concatenate([params, slots])
    counted = numbalsoda_run(rhs_counting.address, u0, t_eval, counting, rtol)
    plain = numbalsoda_run(rhs_c.address, u0, t_eval, params.copy(), rtol)
    if not np.array_equal(counted, plain):
        raise RuntimeError(f"the counting cfunc changed numbalsoda's output at rtol {rtol:g}")
    n_rhs, n_accepted, n_dense = (int(counting[params.size + s])
                                  for s in (SLOT_CALLS, SLOT_ACCEPTED, SLOT_DENSE))
    n_rejected, rest = divmod(n_rhs - 2 - 12 * n_accepted - 3 * n_dense, 11)
    if rest or n_rejected < 0:
        raise RuntimeError(f"numbalsoda at rtol {rtol:g}: {n_rhs} evaluations are not 2 + "
                           f"12 x {n_accepted} accepted + 3 x {n_dense} dense + 11 per rejected")
    return dict(n_rhs=n_rhs, n_steps=n_accepted, n_rejected=n_rejected, n_dense_blocks=n_dense)


def runs_of(field, y0, t_eval):
    """``({(method, rtol): run}, {(method, rtol): counts})``; each run returns the samples at the
    period multiples 1..N."""
    rhs_c, rhs_counting = numbalsoda_rhs(field)
    address, params = rhs_c.address, field.params.copy()
    u0 = np.ascontiguousarray(y0, dtype=np.float64)
    runs, counts = {}, {}
    for rtol in RTOLS:
        for method in ("dopri5", "dop853"):
            opts = IntegratorOptions(rtol=rtol, atol=rtol * 1e-3, method=method)
            tr = integrate_periods(field, y0, n_record=N_PERIODS, options=opts)
            counts[method, rtol] = dict(n_rhs=tr.n_rhs, n_steps=tr.n_steps,
                                        n_rejected=tr.n_rejected)
            runs[method, rtol] = (lambda o=opts: integrate_periods(
                field, y0, n_record=N_PERIODS, options=o).samples)
        counts[NUMBALSODA, rtol] = numbalsoda_counts(rhs_c, rhs_counting, field.params, u0,
                                                     t_eval, rtol)
        runs[NUMBALSODA, rtol] = (lambda r=rtol: numbalsoda_run(address, u0, t_eval, params, r))
    return runs, counts


def bare_rhs_ns(field, y0, n_calls=200_000, rounds=5):
    """CPU ns of one call of the field's right-hand side in a numba loop (the best of
    ``rounds``): what every integrator pays per evaluation at least."""
    from numba import njit

    rhs = field.rhs

    @njit
    def loop(y, p, out, n, dt):
        total = 0.0
        for i in range(n):
            rhs(i * dt, y, p, out)
            total += out[1]  # keeps the calls from being optimised away
        return total

    y, p, out = np.array(y0, dtype=np.float64) + 0.01, field.params.copy(), np.empty(6)
    loop(y, p, out, 10, 1e-3)
    best = float("inf")
    for _ in range(rounds):
        start = time.process_time()
        loop(y, p, out, n_calls, 1e-3)
        best = min(best, time.process_time() - start)
    return best / n_calls * 1e9


def cost_line(points):
    """``(fixed seconds, marginal ns per evaluation)``: least squares of the CPU time on the
    evaluations over ``points``."""
    n_rhs = np.array([pt["n_rhs"] for pt in points], dtype=float)
    seconds = np.array([pt["seconds"] for pt in points])
    marginal, fixed = np.polyfit(n_rhs, seconds, 1)
    return float(fixed), float(marginal * 1e9)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--output", default=str(RESULTS))
    args = parser.parse_args(argv)
    case = load_case(REPO / "data" / "cases" / "paper.yaml")
    result = {"machine": machine_info(), "rounds": args.rounds, "systems": {}}
    for system in ("B", "A"):
        field = gear_model(case, system, OMEGA)
        y0 = rest_state(field.params, system)
        t_eval = field.period * np.arange(0, N_PERIODS + 1)
        ref = integrate_periods(field, y0, n_record=N_PERIODS, options=IntegratorOptions(
            rtol=1e-13, atol=1e-15, method="dop853")).samples
        runs, counts = runs_of(field, y0, t_eval)
        errors = {key: float(np.abs(run() - ref).max()) for key, run in runs.items()}
        best = dict.fromkeys(runs, float("inf"))
        for _ in range(args.rounds):
            for key, run in runs.items():
                start = time.process_time()
                run()
                best[key] = min(best[key], time.process_time() - start)
        methods = sorted({m for m, _ in runs})
        points = [dict(method=m, rtol=r, error=errors[m, r], seconds=best[m, r], **counts[m, r],
                       ns_per_rhs=best[m, r] / counts[m, r]["n_rhs"] * 1e9) for m, r in runs]
        at = {m: {f"{t:g}": time_at_error([(errors[m, r], best[m, r]) for r in RTOLS], t)
                  for t in TARGETS} for m in methods}
        rhs_at = {m: {f"{t:g}": time_at_error([(errors[m, r], counts[m, r]["n_rhs"])
                                               for r in RTOLS], t)
                      for t in TARGETS} for m in methods}
        lines = {m: cost_line([pt for pt in points if pt["method"] == m]) for m in methods}
        bare = bare_rhs_ns(field, y0)
        result["systems"][system] = {
            "points": points,
            "seconds_at_error": at,
            "n_rhs_at_error": rhs_at,
            "ns_per_rhs_at_error": {m: {k: (at[m][k] / v * 1e9 if v and at[m][k] else None)
                                        for k, v in rhs_at[m].items()} for m in methods},
            "cost_line": {m: dict(fixed_seconds=f, marginal_ns_per_rhs=b)
                          for m, (f, b) in lines.items()},
            "bare_rhs_ns": bare,
        }
        print(f"System {system}: bare right-hand side {bare:.1f} ns; cost lines: " + ", ".join(
            f"{m} {f * 1e6:.0f} us + {b:.1f} ns/eval" for m, (f, b) in lines.items()))
        for t in TARGETS:
            row = {m: at[m][f"{t:g}"] for m in methods}
            ours = [v for m, v in row.items() if m != NUMBALSODA and v is not None]
            nbl = row[NUMBALSODA]
            ratio = f"{nbl / min(ours):.2f}" if ours and nbl else "n/a"
            cells = ", ".join(
                f"{m} {v * 1e3:.3f} ms / {rhs_at[m][f'{t:g}']:.0f} evals"
                if v and rhs_at[m][f"{t:g}"] else f"{m} n/a" for m, v in row.items())
            print(f"  error {t:g}: {cells}; numbalsoda / best = {ratio}")
        for m, r in runs:
            c = counts[m, r]
            print(f"    {m:18s} rtol {r:.0e}: error {errors[m, r]:.2e}, {c['n_rhs']} evals, "
                  f"{c['n_steps']} accepted, {c['n_rejected']} rejected, "
                  + (f"{c['n_dense_blocks']} dense blocks, " if "n_dense_blocks" in c else "")
                  + f"{best[m, r] / c['n_rhs'] * 1e9:.1f} ns/eval")
    result["machine"]["load_end"] = list(os.getloadavg())
    write_json(Path(args.output), result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
