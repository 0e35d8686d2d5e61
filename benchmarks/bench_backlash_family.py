"""Benchmark: cost of the backlash family's fields (``model.backlash_model``) against System A's
and System B's own compiled fields, and the design choice behind them.

The family's block (kind code and data) sits in the parameter vector. Two ways to run it: one
compiled field that dispatches on the code at every evaluation (``family_value``; built here,
``rhs_dispatch``), or one compiled field per kind, chosen in Python (``model.FAMILY_FIELDS``,
what the model ships). This measures both against A and B.

    python benchmarks/bench_backlash_family.py            # ~1 min
    python benchmarks/bench_backlash_family.py --quick    # a smoke run

Two measurements, each a ratio of CPU times taken interleaved in this one process (min of
``--repeats`` runs), on the paper case at Omega = 2.0 (periodic) and 1.5 (chaotic for A):

* **per evaluation**: fixed-step RK4 (``integrate_rk4``: 4 right-hand-side calls per step, no
  events, no recording), ns per step, 6-state and mesh equation;
* **per sweep integration**: DOPRI5 ``integrate_periods`` at the sweep's rtol 1e-6 with the
  sweep's instrumentation (events D = -/+ b, contact-loss time, extrema of X5), 400 periods.

Pairs: System A vs ``piecewise_linear`` k = 1, System B vs ``polynomial`` with B's
coefficients, each per kind and dispatching (results bitwise equal, checked here again; since
issue 23 System A and B *are* those per-kind fields, so the per-kind ratios are 1 by
construction: the recorded results measured them against the paper's own fields ``rhs_a``,
``rhs_b``, which they replaced), and, for scale, the ``smoothed_dead_zone`` (epsilon = 0.05, and system C's
0.2) against A and a 306-point ``tabulated`` polynomial against B (per kind). The smoothed dead
zone also runs as it was before issue 24's lever 5 (``*_quadrature``: its ramp by the 48-node
quadrature at every evaluation, the field built here) beside the shipped Chebyshev pieces.
Output: ``benchmarks/results/bench_backlash_family.json`` and a printed table.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from bench_integrators import machine_info  # noqa: E402  (benchmarks/ is the script's path)
from replicate._numba import jit
from replicate.analysis import sweep
from replicate.ode import IntegratorOptions, integrate_periods, integrate_rk4
from replicate.physics import backlash_family as bf
from replicate.physics import model
from replicate.physics.backlash import system_coefficients
from replicate.physics.backlash import piecewise_linear
from replicate.physics.case_loading import load_case
from replicate.physics.model import (I_BACKLASH, _field, _jacobian, _mesh_field, _mesh_jacobian,
                                     _phase)

REPO = Path(__file__).resolve().parents[1]
STEPS_PER_PERIOD = 200


# the dispatching alternative: the model's field with family_value/family_derivative


@jit
def rhs_dispatch(t, y, p, dydt):
    cos_wt, sin_wt, d = _phase(t, y, p)
    _field(t, y, p, cos_wt, sin_wt, bf.family_value(d, p, I_BACKLASH), dydt)


@jit
def jac_dispatch(t, y, p, jac):
    cos_wt, sin_wt, d = _phase(t, y, p)
    _jacobian(p, cos_wt, sin_wt, bf.family_derivative(d, p, I_BACKLASH), jac)


@jit
def mesh_rhs_dispatch(t, z, p, dzdt):
    _mesh_field(t, z, p, bf.family_value(z[0], p, I_BACKLASH), dzdt)


@jit
def mesh_jac_dispatch(t, z, p, jac):
    _mesh_jacobian(t, p, bf.family_derivative(z[0], p, I_BACKLASH), jac)


# the smoothed dead zone as it was evaluated before issue 24's lever 5: its ramp by the 48-node
# quadrature at every evaluation inside a corner band (now the reference of the Chebyshev pieces)


@jit
def _sdz_quadrature_value(x, p, start):
    i = start + bf.BLOCK_DATA
    b, epsilon = p[i], p[i + 1]
    a = abs(x)
    if a >= b + 0.5 * epsilon:
        return piecewise_linear(x, b)
    if a <= b - 0.5 * epsilon:
        return 0.0
    v = epsilon * bf.smooth_ramp_quadrature((a - b + 0.5 * epsilon) / epsilon)
    return v if x > 0.0 else -v


@jit
def rhs_sdz_quadrature(t, y, p, dydt):
    cos_wt, sin_wt, d = _phase(t, y, p)
    _field(t, y, p, cos_wt, sin_wt, _sdz_quadrature_value(d, p, I_BACKLASH), dydt)


@jit
def mesh_rhs_sdz_quadrature(t, z, p, dzdt):
    _mesh_field(t, z, p, _sdz_quadrature_value(z[0], p, I_BACKLASH), dzdt)


def with_quadrature(field):
    """The smoothed dead zone's field with the ramp by quadrature (its slope is unchanged)."""
    return replace(field, rhs=rhs_sdz_quadrature if field.n_state == 6 else mesh_rhs_sdz_quadrature)


def dispatching(field):
    if field.n_state == 6:
        return replace(field, rhs=rhs_dispatch, jac=jac_dispatch)
    return replace(field, rhs=mesh_rhs_dispatch, jac=mesh_jac_dispatch)


def cpu(fn):
    start = time.process_time()
    out = fn()
    return out, time.process_time() - start


def rk4_run(field, y0, periods):
    return lambda: integrate_rk4(field, y0, step=field.period / STEPS_PER_PERIOD,
                                 n_steps=periods * STEPS_PER_PERIOD,
                                 steps_per_sample=STEPS_PER_PERIOD).final_state.tolist()


def dopri_run(field, y0, periods):
    options = IntegratorOptions(rtol=1e-6, atol=1e-8)

    def run():
        traj = integrate_periods(field, y0, n_transient=0, n_record=periods,
                                 extremum_component=4 if field.n_state == 6 else 0,
                                 inside_signs=model.CONTACT_LOSS_SIGNS, options=options)
        return traj.final_state.tolist() + [traj.inside_fraction, traj.n_events]
    return run


def compare(runs: dict, repeats: int) -> dict:
    """Min CPU seconds of each run, taken interleaved; whether the outputs are equal."""
    best = {name: float("inf") for name in runs}
    outputs = {}
    for name, run in runs.items():  # warm-up (compilation, cache loading)
        outputs[name] = run()
    for _ in range(repeats):
        for name, run in runs.items():
            out, seconds = cpu(run)
            assert out == outputs[name]
            best[name] = min(best[name], seconds)
    return {"seconds": best, "outputs": outputs}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    repeats = 2 if args.quick else args.repeats
    periods_rk4 = 40 if args.quick else 400
    periods_dopri = 40 if args.quick else 400

    case = load_case(REPO / "data" / "cases" / "paper.yaml")
    poly = bf.Polynomial(coefficients=tuple(system_coefficients(case, "B")))
    knots = np.linspace(0.45, 3.5, 306)
    others = {"smoothed_dead_zone": bf.SmoothedDeadZone(epsilon=0.05),
              "smoothed_dead_zone_0.2": bf.SmoothedDeadZone(epsilon=0.2),  # system C's
              "tabulated": bf.Tabulated(knots=knots, values=poly.evaluate(knots))}
    info = machine_info()
    report = {"machine": info, "steps_per_period": STEPS_PER_PERIOD, "periods_rk4": periods_rk4,
              "periods_dopri5": periods_dopri, "repeats": repeats, "results": []}
    rows = []
    for omega in (2.0, 1.5):
        fields = {
            "A": sweep.sweep_field(case, "A", omega),
            "piecewise_linear": sweep.sweep_backlash_field(case, bf.PiecewiseLinear(), omega),
            "B": sweep.sweep_field(case, "B", omega),
            "polynomial": sweep.sweep_backlash_field(case, poly, omega),
            **{k: sweep.sweep_backlash_field(case, s, omega) for k, s in others.items()},
        }
        for equations in ("full", "mesh"):
            if equations == "mesh":
                chosen = {k: model.mesh_field_from(f) for k, f in fields.items()}
                starts = {k: model.rest_mesh_state(f.params, k if k in "AB" else None)
                          for k, f in fields.items()}
            else:
                chosen = fields
                starts = {k: model.rest_state(f.params, k if k in "AB" else None)
                          for k, f in fields.items()}
            for name in ("piecewise_linear", "polynomial"):
                chosen[name + "_dispatch"] = dispatching(chosen[name])
                starts[name + "_dispatch"] = starts[name]
            for name in ("smoothed_dead_zone", "smoothed_dead_zone_0.2"):
                chosen[name + "_quadrature"] = with_quadrature(chosen[name])
                starts[name + "_quadrature"] = starts[name]
            for method, make, periods in (("rk4", rk4_run, periods_rk4),
                                          ("dopri5", dopri_run, periods_dopri)):
                runs = {k: make(f, starts[k], periods) for k, f in chosen.items()}
                measured = compare(runs, repeats)
                sec = measured["seconds"]
                out = measured["outputs"]
                entry = {
                    "omega": omega, "equations": equations, "method": method,
                    "seconds": sec,
                    "ratio_piecewise_linear_to_A": sec["piecewise_linear"] / sec["A"],
                    "ratio_polynomial_to_B": sec["polynomial"] / sec["B"],
                    "ratio_dispatch_piecewise_linear_to_A": sec["piecewise_linear_dispatch"] / sec["A"],
                    "ratio_dispatch_polynomial_to_B": sec["polynomial_dispatch"] / sec["B"],
                    "ratio_smoothed_dead_zone_to_A": sec["smoothed_dead_zone"] / sec["A"],
                    "ratio_tabulated_to_B": sec["tabulated"] / sec["B"],
                    "ratio_smoothed_dead_zone_quadrature_to_A":
                        sec["smoothed_dead_zone_quadrature"] / sec["A"],
                    "ratio_smoothed_dead_zone_0.2_to_A": sec["smoothed_dead_zone_0.2"] / sec["A"],
                    "ratio_smoothed_dead_zone_0.2_quadrature_to_A":
                        sec["smoothed_dead_zone_0.2_quadrature"] / sec["A"],
                    "ratio_pieces_to_quadrature": {
                        name: sec[name] / sec[name + "_quadrature"]
                        for name in ("smoothed_dead_zone", "smoothed_dead_zone_0.2")},
                    "pieces_minus_quadrature_final_state": {
                        name: float(np.max(np.abs(np.subtract(
                            out[name][:len(starts[name])],
                            out[name + "_quadrature"][:len(starts[name])]))))
                        for name in ("smoothed_dead_zone", "smoothed_dead_zone_0.2")},
                    "bitwise_piecewise_linear_A": out["piecewise_linear"] == out["A"],
                    "bitwise_polynomial_B": out["polynomial"] == out["B"],
                    "bitwise_dispatch": (out["piecewise_linear_dispatch"] == out["A"]
                                         and out["polynomial_dispatch"] == out["B"]),
                }
                if method == "rk4":
                    entry["ns_per_step"] = {k: 1e9 * s / (periods * STEPS_PER_PERIOD)
                                            for k, s in sec.items()}
                report["results"].append(entry)
                rows.append(entry)
                print(f"Omega {omega} {equations:4s} {method:6s} "
                      f"PL/A {entry['ratio_piecewise_linear_to_A']:.3f} "
                      f"poly/B {entry['ratio_polynomial_to_B']:.3f} "
                      f"dispatch: PL/A {entry['ratio_dispatch_piecewise_linear_to_A']:.3f} "
                      f"poly/B {entry['ratio_dispatch_polynomial_to_B']:.3f} "
                      f"sdz/A {entry['ratio_smoothed_dead_zone_to_A']:.3f} "
                      f"tab/B {entry['ratio_tabulated_to_B']:.3f} "
                      f"sdz quadrature/A {entry['ratio_smoothed_dead_zone_quadrature_to_A']:.3f} "
                      f"sdz0.2/A {entry['ratio_smoothed_dead_zone_0.2_to_A']:.3f} "
                      f"sdz0.2 quadrature/A "
                      f"{entry['ratio_smoothed_dead_zone_0.2_quadrature_to_A']:.3f} "
                      f"bitwise {entry['bitwise_piecewise_linear_A']} "
                      f"{entry['bitwise_polynomial_B']} {entry['bitwise_dispatch']}", flush=True)
    info["load_average_at_end"] = list(os.getloadavg())
    out_path = REPO / "benchmarks" / "results" / "bench_backlash_family.json"
    tmp = out_path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(report, indent=1) + "\n")
    os.replace(tmp, out_path)
    print(f"load {info['load_average_at_start']} -> {info['load_average_at_end']}; {out_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
