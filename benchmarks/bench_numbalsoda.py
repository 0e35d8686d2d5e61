"""The project's DOPRI5 and DOP853 against numbalsoda's DOP853, every run interleaved.

``bench_integrators.py`` scans each method over its tolerances one method after the other; on a
shared machine a burst of load then hits one method's whole scan and not another's (two runs a
minute apart at load average ~6 gave numbalsoda / best 0.45x and 2.2x on System B). Here every
(method, rtol) pair is run once per round, in turn, and each keeps its smallest CPU time over
the rounds; errors are against the project's DOP853 at rtol 1e-13 (its distance to solve_ivp's
at 1e-12 is 3.3e-12 on B; on A solve_ivp is only good to 4.7e-10, see README.md). The problem,
the error and the equal-error interpolation are those of ``bench_integrators.py``.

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

from replicate.config import load_case  # noqa: E402
from replicate.io import write_json  # noqa: E402
from replicate.model import gear_model, rest_state  # noqa: E402
from replicate.ode import IntegratorOptions, integrate_periods  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "bench_numbalsoda.json"
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)


def runs_of(field, y0, t_eval):
    """``{(method, rtol): run}``; each run returns the samples at the period multiples 1..N."""
    from numba import carray, cfunc
    from numbalsoda import dop853, lsoda_sig

    n_params = field.params.size
    rhs = field.rhs

    @cfunc(lsoda_sig)
    def rhs_c(t, u, du, p):
        rhs(t, carray(u, (6,)), carray(p, (n_params,)), carray(du, (6,)))

    address, params = rhs_c.address, field.params.copy()
    u0 = np.ascontiguousarray(y0, dtype=np.float64)
    runs = {}
    for rtol in RTOLS:
        for method in ("dopri5", "dop853"):
            opts = IntegratorOptions(rtol=rtol, atol=rtol * 1e-3, method=method)
            runs[method, rtol] = (lambda o=opts: integrate_periods(
                field, y0, n_record=N_PERIODS, options=o).samples)
        runs["numbalsoda_dop853", rtol] = (lambda r=rtol: dop853(
            address, u0, t_eval, data=params, rtol=r, atol=r * 1e-3, mxstep=10_000_000)[0][1:])
    return runs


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
        runs = runs_of(field, y0, t_eval)
        errors = {key: float(np.abs(run() - ref).max()) for key, run in runs.items()}
        best = dict.fromkeys(runs, float("inf"))
        for _ in range(args.rounds):
            for key, run in runs.items():
                start = time.process_time()
                run()
                best[key] = min(best[key], time.process_time() - start)
        methods = sorted({m for m, _ in runs})
        at = {m: {f"{t:g}": time_at_error([(errors[m, r], best[m, r]) for r in RTOLS], t)
                  for t in TARGETS} for m in methods}
        result["systems"][system] = {
            "points": [dict(method=m, rtol=r, error=errors[m, r], seconds=best[m, r])
                       for m, r in runs],
            "seconds_at_error": at,
        }
        print(f"System {system}:")
        for t in TARGETS:
            row = {m: at[m][f"{t:g}"] for m in methods}
            ours = [v for m, v in row.items() if m != "numbalsoda_dop853" and v is not None]
            nbl = row["numbalsoda_dop853"]
            ratio = f"{nbl / min(ours):.2f}" if ours and nbl else "n/a"
            cells = ", ".join(f"{m} {v * 1e3:.3f} ms" if v else f"{m} n/a" for m, v in row.items())
            print(f"  error {t:g}: {cells}; numbalsoda / best = {ratio}")
    result["machine"]["load_end"] = list(os.getloadavg())
    write_json(Path(args.output), result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
