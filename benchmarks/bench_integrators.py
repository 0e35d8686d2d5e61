"""Integrator benchmark: the same gear-model trajectory, the same accuracy, several integrators.

Problem: the 6-state helical-gear model of the paper case (``data/cases/paper.yaml``), System B
(smooth polynomial backlash) and System A (piecewise-linear, kinked), at a periodic excitation
frequency, from the loaded rest state, over ``N_PERIODS`` mesh periods. Accuracy of a run = the
largest absolute deviation of the stroboscopic samples (all six states at each period multiple)
from a reference. System B: ``scipy.integrate.solve_ivp`` DOP853 at rtol = atol = 1e-12 with a
pure-Python right-hand side (an independent transcription of the equations in
``docs/model.md``, checked here against the compiled field). System A: solve_ivp steps across
the kinks and is only good to ~5e-10 there, so the reference is the project's DOP853 with event
location at rtol 1e-13, checked against its DOPRI5 at rtol 1e-13 (a different method: their
distance is recorded as the reference's error) and against solve_ivp (distance recorded too).

Methods, each scanned over its accuracy setting:
* ``dopri5``, ``dop853``: :func:`replicate.ode.integrate_periods` with the compiled DOPRI5(4)
  or DOP853 (``IntegratorOptions.method``), event location on System A;
* ``rk4``: :func:`replicate.ode.integrate_rk4` (fixed step, no events);
* ``scipy_rk45`` / ``scipy_dop853``: ``solve_ivp`` with the pure-Python right-hand side;
* ``numbalsoda_dop853``: numbalsoda's DOP853 (C++), right-hand side = the project's compiled
  ``rhs`` wrapped in a numba ``cfunc`` (if numbalsoda is installed).

For each method the Pareto front (CPU time vs error) of its scan is interpolated log-log at
target errors; the ratios of those times at equal accuracy are reported (``<method>/<ours>``:
how many times longer than the project's integrator with ``ours`` = dopri5, dop853 or the
faster of the two, ``best``), and the issue's targets checked against ``best`` (numbalsoda
DOP853 no faster, solve_ivp DOP853 at least 100x slower). Separately: nanoseconds per fixed
RK4 step of the 6-state model (the kernel, an RK4 loop with the field inlined, its stage loops
of fixed or of run-time length, and the same loop in C compiled by gcc -O2, all in this
process), and per DOPRI5 and DOP853 step.

Writes ``benchmarks/results/bench_integrators.json`` and prints a summary.
    python benchmarks/bench_integrators.py [--quick]   # in the project's environment
"""

from __future__ import annotations

import argparse
import ctypes
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
import scipy
from scipy.integrate import solve_ivp

from replicate._numba import jit
from replicate.io import write_json
from replicate.ode import IntegratorOptions, integrate_periods, integrate_rk4
from replicate.physics.case_loading import load_case
from replicate.physics.model import I_BACKLASH, PARAMETER_INDEX, gear_model, rest_state
from replicate.physics.model import rhs_polynomial as rhs_b

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
RESULTS = HERE / "results" / "bench_integrators.json"

OMEGA = 2.0  # periodic for both systems (largest exponent ~ -0.012 and -0.015)
N_PERIODS = 50
TARGETS = (1e-5, 1e-7, 1e-9)


# ---------------------------------------------------------------------------------------------
# the pure-Python right-hand side (independent transcription of docs/model.md)


def python_rhs(system: str, p: np.ndarray):
    """``f(t, y)`` in plain Python floats for solve_ivp."""
    q = {name: float(p[i]) for name, i in PARAMETER_INDEX.items()}
    # System B's block [kind, n, edge (0), alpha_1, alpha_3, ...] (System A's is not read)
    coeffs = [float(c) for c in p[I_BACKLASH + 3 : I_BACKLASH + 1 + int(p[I_BACKLASH + 1])]]
    omega, cot, b, phi = q["omega"], q["cot_beta"], q["b"], q["phi"]

    def backlash(d):
        if system == "A":
            return d - b if d > b else (d + b if d < -b else 0.0)
        return sum(c * d ** (2 * i + 1) for i, c in enumerate(coeffs))

    def fun(t, y):
        e = q["e_0"] + q["e_a"] * math.cos(omega * t)
        e_rate = -q["e_a"] * omega * math.sin(omega * t)
        d = y[4] - cot * y[0] + cot * y[2] - e
        d_rate = y[5] - cot * y[1] + cot * y[3] - e_rate
        mesh = 2 * q["xi33"] * d_rate + q["k33"] * (1 + q["k"] * math.cos(omega * t + phi)) * \
            backlash(d)
        force = q["f_m"] + q["f_a"] * math.cos(q["omega_a_ratio"] * omega * t)
        a1 = -2 * q["xi11"] * y[1] - q["k11"] * y[0] - q["mu_p"] * (mesh + q["f_z"])
        a3 = -2 * q["xi22"] * y[3] - q["k22"] * y[2] + q["mu_g"] * (mesh + q["f_z"])
        return [y[1], a1, y[3], a3, y[5], cot * a1 - cot * a3 + force - mesh]

    return fun


# ---------------------------------------------------------------------------------------------
# timing helpers


def best_time(run, repeats):
    """Smallest CPU time of this process over ``repeats`` runs (the machine is shared: CPU time
    is less disturbed by other jobs than wall time; every method is timed the same way)."""
    best = math.inf
    out = None
    for _ in range(repeats):
        t0 = time.process_time()
        out = run()
        best = min(best, time.process_time() - t0)
    return best, out


def pareto(points):
    """Points (error, seconds) on the lower-left front, sorted by decreasing error."""
    pts = sorted((e, s) for e, s in points if e > 0 and math.isfinite(e))
    front = []
    for e, s in pts:
        if not front or s < front[-1][1]:
            front.append((e, s))
    return front[::-1]


def time_at_error(points, target):
    """Log-log interpolated time to reach ``target`` on the Pareto front; None if out of range."""
    front = pareto(points)
    if not front or target < front[-1][0] or target > front[0][0]:
        return None
    for (e0, s0), (e1, s1) in zip(front, front[1:]):
        if e1 <= target <= e0:
            w = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(s0) + w * (math.log(s1) - math.log(s0)))
    return front[0][1] if front[0][0] == target else None


# ---------------------------------------------------------------------------------------------
# the methods


#: The project's integrator settings compared (``IntegratorOptions.method``).
ENGINE_METHODS = ("dopri5", "dop853")


def scan_engine(method, field, y0, period, ref, quick):
    rows = []
    for rtol in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        opts = IntegratorOptions(rtol=rtol, atol=rtol * 1e-3, method=method)
        run = lambda: integrate_periods(field, y0, n_record=N_PERIODS, period=period,  # noqa
                                        options=opts)
        seconds, tr = best_time(run, 3 if quick else 7)
        assert tr.ok, tr.message
        rows.append(dict(setting={"rtol": rtol}, error=float(np.abs(tr.samples - ref).max()),
                         seconds=seconds, n_steps=tr.n_steps, n_rhs=tr.n_rhs,
                         n_events=tr.n_events))
    return rows


def scan_rk4(field, y0, period, ref, quick):
    rows = []
    for m in (25, 50, 100, 200, 400, 800, 1600, 3200):
        run = lambda: integrate_rk4(field, y0, step=period / m, n_steps=N_PERIODS * m,  # noqa
                                    steps_per_sample=m)
        seconds, tr = best_time(run, 3 if quick else 7)
        err = float(np.abs(tr.samples - ref).max()) if tr.ok else math.inf
        rows.append(dict(setting={"steps_per_period": m}, error=err, seconds=seconds,
                         n_steps=tr.n_steps, n_rhs=4 * tr.n_steps))
    return rows


def scan_scipy(method, fun, y0, t_eval, ref, quick):
    rows = []
    tols = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10) + (() if method == "RK45" else (1e-11,))
    for rtol in tols:
        run = lambda: solve_ivp(fun, (0.0, t_eval[-1]), y0, method=method, rtol=rtol,  # noqa
                                atol=rtol * 1e-3, t_eval=t_eval)
        seconds, sol = best_time(run, 1 if quick else 2)
        assert sol.success, sol.message
        rows.append(dict(setting={"rtol": rtol}, error=float(np.abs(sol.y.T[1:] - ref).max()),
                         seconds=seconds, n_rhs=int(sol.nfev)))
    return rows


def numbalsoda_status():
    try:
        import numbalsoda  # noqa: F401
        from importlib.metadata import version

        return True, f"numbalsoda {version('numbalsoda')}"
    except Exception as exc:  # pragma: no cover - depends on the machine
        return False, f"not installed ({type(exc).__name__}: {exc})"


def scan_numbalsoda(field, y0, t_eval, ref, quick):
    from numba import carray, cfunc
    from numbalsoda import dop853, lsoda_sig

    n_params = field.params.size
    rhs = field.rhs

    # numbalsoda calls a C function pointer; the cfunc wraps the project's own compiled rhs
    @cfunc(lsoda_sig)
    def rhs_c(t, u, du, p):
        rhs(t, carray(u, (6,)), carray(p, (n_params,)), carray(du, (6,)))

    address = rhs_c.address
    params = field.params.copy()
    u0 = np.ascontiguousarray(y0, dtype=np.float64)
    rows = []
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        run = lambda: dop853(address, u0, t_eval, data=params, rtol=rtol,  # noqa
                             atol=rtol * 1e-3, mxstep=10_000_000)
        seconds, (usol, ok) = best_time(run, 3 if quick else 7)
        assert ok
        rows.append(dict(setting={"rtol": rtol}, error=float(np.abs(usol[1:] - ref).max()),
                         seconds=seconds))
    return rows


# ---------------------------------------------------------------------------------------------
# nanoseconds per RK4 step: kernel, inlined numba loop, C


@jit
def _rk4_inlined(p, y, t0, h, n, k1, k2, k3, k4, tmp):
    for i in range(n):
        t = t0 + i * h
        rhs_b(t, y, p, k1)
        for j in range(6):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        rhs_b(t + 0.5 * h, tmp, p, k2)
        for j in range(6):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        rhs_b(t + 0.5 * h, tmp, p, k3)
        for j in range(6):
            tmp[j] = y[j] + h * k3[j]
        rhs_b(t + h, tmp, p, k4)
        for j in range(6):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@jit
def _rk4_inlined_runtime_length(p, y, t0, h, n, k1, k2, k3, k4, tmp):
    """:func:`_rk4_inlined` with the stage loops over the state's length read at run time, as
    the kernel's are (the same arithmetic): what separates the kernel from the loop above."""
    size = y.shape[0]
    for i in range(n):
        t = t0 + i * h
        rhs_b(t, y, p, k1)
        for j in range(size):
            tmp[j] = y[j] + 0.5 * h * k1[j]
        rhs_b(t + 0.5 * h, tmp, p, k2)
        for j in range(size):
            tmp[j] = y[j] + 0.5 * h * k2[j]
        rhs_b(t + 0.5 * h, tmp, p, k3)
        for j in range(size):
            tmp[j] = y[j] + h * k3[j]
        rhs_b(t + h, tmp, p, k4)
        for j in range(size):
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


C_SOURCE = r"""
#include <math.h>
/* System B right-hand side, transcribed from docs/model.md; parameter indices from the model. */
static void rhs(double t, const double *y, const double *p, double *dy) {
    double wt = p[I_OMEGA] * t, c = cos(wt), s = sin(wt), cot = p[I_COT_BETA];
    double d = y[4] - cot * y[0] + cot * y[2] - (p[I_E0] + p[I_EA] * c);
    double dr = y[5] - cot * y[1] + cot * y[3] + p[I_EA] * p[I_OMEGA] * s;
    double x2 = d * d, acc = 0.0;
    /* the polynomial block: [kind, n, edge (0), alpha_1, alpha_3, ...] from I_BACKLASH */
    int n = (int)p[I_BACKLASH + 1] - 1;
    for (int i = n - 1; i >= 0; --i) acc = acc * x2 + p[I_BACKLASH + 3 + i];
    double stiff = p[I_K33] * (1.0 + p[I_K] * (c * p[I_COS_PHI] - s * p[I_SIN_PHI]));
    double mesh = 2.0 * p[I_XI33] * dr + stiff * d * acc;
    double force = p[I_FM];
    if (p[I_FA] != 0.0) force += p[I_FA] * cos(p[I_OMEGA_A_RATIO] * p[I_OMEGA] * t);
    double a1 = -2.0 * p[I_XI11] * y[1] - p[I_K11] * y[0] - p[I_MU_P] * (mesh + p[I_FZ]);
    double a3 = -2.0 * p[I_XI22] * y[3] - p[I_K22] * y[2] + p[I_MU_G] * (mesh + p[I_FZ]);
    dy[0] = y[1]; dy[1] = a1; dy[2] = y[3]; dy[3] = a3; dy[4] = y[5];
    dy[5] = cot * a1 - cot * a3 + force - mesh;
}
void rk4(const double *p, double *y, double t0, double h, long n) {
    double k1[6], k2[6], k3[6], k4[6], tmp[6];
    for (long i = 0; i < n; ++i) {
        double t = t0 + i * h;
        rhs(t, y, p, k1);
        for (int j = 0; j < 6; ++j) tmp[j] = y[j] + 0.5 * h * k1[j];
        rhs(t + 0.5 * h, tmp, p, k2);
        for (int j = 0; j < 6; ++j) tmp[j] = y[j] + 0.5 * h * k2[j];
        rhs(t + 0.5 * h, tmp, p, k3);
        for (int j = 0; j < 6; ++j) tmp[j] = y[j] + h * k3[j];
        rhs(t + h, tmp, p, k4);
        for (int j = 0; j < 6; ++j) y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
}
"""


#: Extra gcc flags of the C variants: as is, and with sin and cos kept as two library calls
#: (gcc -O2 merges the model's cos/sin pair of the same argument into one ``sincos`` call;
#: numba's LLVM calls ``cos`` and ``sin``).
C_VARIANTS = {"rk4_c": (), "rk4_c_separate_sin_cos": ("-fno-builtin-sin", "-fno-builtin-cos")}


def build_c_rk4(flags=()):
    """Compile the C RK4 loop with gcc -O2 (no fast-math) and ``flags``; None if no
    compiler."""
    import replicate.physics.model as model

    defines = [f"-D{name}={getattr(model, name)}" for name in dir(model)
               if name.startswith("I_") and isinstance(getattr(model, name), int)]
    tmp = Path(tempfile.mkdtemp(prefix="bench_c_"))
    (tmp / "rk4.c").write_text(C_SOURCE)
    try:
        subprocess.run(["gcc", "-O2", *flags, "-shared", "-fPIC", *defines, "-o",
                        str(tmp / "rk4.so"),
                        str(tmp / "rk4.c"), "-lm"], check=True, capture_output=True)
    except (OSError, subprocess.CalledProcessError) as exc:
        return None, f"gcc failed: {exc}"
    lib = ctypes.CDLL(str(tmp / "rk4.so"))
    lib.rk4.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                        ctypes.c_long]
    return lib, "gcc " + subprocess.run(["gcc", "-dumpfullversion"], capture_output=True,
                                        text=True).stdout.strip() + " -O2"


def step_costs(field_b, y0, period, quick):
    """ns per step; the variants are timed in turn within each repetition (interleaved), so that
    a burst of load from other jobs on the shared machine hits them alike; minimum over
    repetitions."""
    n = 400_000 if quick else 2_000_000
    h = period / 400
    out = {"n_steps": n, "step": h}
    reps = 3 if quick else 9
    p = field_b.params
    bufs = [np.zeros(6) for _ in range(5)]
    _rk4_inlined(p, np.array(y0), 0.0, h, 10, *bufs)
    _rk4_inlined_runtime_length(p, np.array(y0), 0.0, h, 10, *bufs)
    libs = {name: build_c_rk4(flags) for name, flags in C_VARIANTS.items()}
    out["c_compiler"] = libs["rk4_c"][1]
    periods = 400 if quick else 2000

    def kernel():
        return integrate_rk4(field_b, y0, step=h, n_steps=n, steps_per_sample=n).final_state

    def inlined():
        y = np.array(y0, dtype=np.float64)
        _rk4_inlined(p, y, 0.0, h, n, *bufs)
        return y

    def inlined_runtime_length():
        y = np.array(y0, dtype=np.float64)
        _rk4_inlined_runtime_length(p, y, 0.0, h, n, *bufs)
        return y

    def c_run(lib):
        def run():
            y = np.array(y0, dtype=np.float64)
            lib.rk4(p.ctypes.data, y.ctypes.data, 0.0, h, n)
            return y
        return run

    def adaptive(method):
        opts = IntegratorOptions(rtol=1e-9, atol=1e-12, method=method)
        return lambda: integrate_periods(field_b, y0, n_record=periods, options=opts)

    variants = {"rk4_kernel": kernel, "rk4_numba_inlined": inlined,
                "rk4_numba_inlined_runtime_length": inlined_runtime_length,
                **{method: adaptive(method) for method in ENGINE_METHODS}}
    for name, (lib, _) in libs.items():
        if lib is not None:
            variants[name] = c_run(lib)
    best = {name: math.inf for name in variants}
    results = {}
    for _ in range(reps):
        for name, run in variants.items():
            seconds, results[name] = best_time(run, 1)
            best[name] = min(best[name], seconds)
    for name in ("rk4_kernel", "rk4_numba_inlined", "rk4_numba_inlined_runtime_length",
                 *C_VARIANTS):
        if name in best:
            out[f"{name}_ns"] = best[name] / n * 1e9
    for name in ("rk4_numba_inlined", "rk4_numba_inlined_runtime_length"):
        out[f"rk4_kernel_vs_{name.removeprefix('rk4_numba_')}_max_diff"] = float(
            np.abs(results[name] - results["rk4_kernel"]).max())
    if "rk4_c" in results:
        out["rk4_kernel_vs_c_max_diff"] = float(
            np.abs(results["rk4_c"] - results["rk4_kernel"]).max())
    out["adaptive_rtol"] = 1e-9
    for method in ENGINE_METHODS:
        tr = results[method]
        out[f"{method}_ns_per_step"] = best[method] / tr.n_steps * 1e9
        out[f"{method}_ns_per_rhs"] = best[method] / tr.n_rhs * 1e9
        out[f"{method}_rhs_per_step"] = tr.n_rhs / tr.n_steps
    return out


# ---------------------------------------------------------------------------------------------


def machine_info():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average_at_start": list(os.getloadavg()),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
    }


def equal_accuracy_entry(times):
    """Times at one error, ratios to each of the project's methods and to the faster of them
    (``best``), and the issue's targets against ``best``."""
    ours = {m: times[m] for m in ENGINE_METHODS if times.get(m)}
    entry = {"seconds": times, "ratios": {}, "targets": {}}
    if not ours:
        return entry
    best_method = min(ours, key=ours.get)
    entry["best"] = best_method
    for base, base_time in (*ours.items(), ("best", ours[best_method])):
        entry["ratios"][base] = {f"{name}/{base}": (t / base_time if t else None)
                                 for name, t in times.items() if name != base}
    best_time_ = ours[best_method]
    nbl = times.get("numbalsoda_dop853")
    sdop = times.get("scipy_dop853")
    entry["targets"] = {
        "no_slower_than_numbalsoda_dop853": (nbl / best_time_ >= 1.0) if nbl else None,
        "100x_faster_than_solve_ivp_dop853": (sdop / best_time_ >= 100.0) if sdop else None,
    }
    return entry


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (smoke run)")
    parser.add_argument("--output", default=str(RESULTS))
    args = parser.parse_args(argv)
    case = load_case(REPO / "data" / "cases" / "paper.yaml")
    info = machine_info()
    has_nbl, nbl_status = numbalsoda_status()
    result = {"machine": info, "numbalsoda": nbl_status,
              "problem": {"case": "paper", "omega": OMEGA, "n_periods": N_PERIODS,
                          "initial_state": "replicate.physics.model.rest_state",
                          "error": "max |sample - reference| over the 6 states at the period "
                                   "multiples", "targets": list(TARGETS)},
              "systems": {}}
    for system in ("B", "A"):
        field = gear_model(case, system, OMEGA)
        period = field.period
        y0 = rest_state(field.params, system)
        t_eval = period * np.arange(0, N_PERIODS + 1)
        fun = python_rhs(system, field.params)
        # the transcription must agree with the compiled field
        dydt = np.zeros(6)
        for t, y in ((0.3, y0 + 0.1), (1.7, y0 - 0.2)):
            field.rhs(t, np.ascontiguousarray(y), field.params, dydt)
            assert np.allclose(fun(t, y), dydt, rtol=1e-13, atol=1e-14), system
        t0 = time.perf_counter()
        ref_sol = solve_ivp(fun, (0.0, t_eval[-1]), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                            t_eval=t_eval)
        ref_seconds = time.perf_counter() - t0
        tight = {method: integrate_periods(
            field, y0, n_record=N_PERIODS,
            options=IntegratorOptions(rtol=1e-13, atol=1e-15, method=method)).samples
            for method in ENGINE_METHODS}
        scipy_ref = ref_sol.y.T[1:]
        if field.n_events:
            # solve_ivp steps across the kinks: the event-located DOP853 is the reference
            ref = tight["dop853"]
            reference = {"method": "replicate.ode DOP853 rtol 1e-13, atol 1e-15, event location",
                         "error_estimate": float(np.abs(ref - tight["dopri5"]).max()),
                         "deviation_from_solve_ivp_dop853_1e-12": float(
                             np.abs(ref - scipy_ref).max())}
        else:
            ref = scipy_ref
            reference = {"method": "solve_ivp DOP853 rtol=atol=1e-12, pure-Python rhs",
                         "error_estimate": float(np.abs(ref - tight["dopri5"]).max()),
                         "deviation_from_dop853_rtol1e-13": float(
                             np.abs(ref - tight["dop853"]).max())}
        reference.update(solve_ivp_seconds=ref_seconds, solve_ivp_n_rhs=int(ref_sol.nfev))
        scans = {method: scan_engine(method, field, y0, period, ref, args.quick)
                 for method in ENGINE_METHODS}
        scans.update({
            "rk4": scan_rk4(field, y0, period, ref, args.quick),
            "scipy_rk45": scan_scipy("RK45", fun, y0, t_eval, ref, args.quick),
            "scipy_dop853": scan_scipy("DOP853", fun, y0, t_eval, ref, args.quick),
        })
        if has_nbl:
            scans["numbalsoda_dop853"] = scan_numbalsoda(field, y0, t_eval, ref, args.quick)
        floor_error = reference["error_estimate"]
        equal = {}
        for target in TARGETS:
            if target < 10 * floor_error:
                equal[f"{target:.0e}"] = {"skipped": f"below 10 x the reference's own error "
                                                     f"({floor_error:.1e})"}
                continue
            times = {name: time_at_error([(r["error"], r["seconds"]) for r in rows], target)
                     for name, rows in scans.items()}
            equal[f"{target:.0e}"] = equal_accuracy_entry(times)
        result["systems"][system] = {
            "reference": reference,
            "scans": scans,
            "equal_accuracy": equal,
        }
    field_b = gear_model(case, "B", OMEGA)
    result["step_costs_system_b"] = step_costs(field_b, rest_state(field_b.params, "B"),
                                               field_b.period, args.quick)
    result["machine"]["load_average_at_end"] = list(os.getloadavg())
    write_json(args.output, _finite(result))
    print_summary(result)


def _finite(obj):
    """JSON has no inf/nan: replace them by None."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def print_summary(result):
    print(f"machine: {result['machine']['cpu']}, load {result['machine']['load_average_at_start']}"
          f" -> {result['machine']['load_average_at_end']}")
    print(f"numbalsoda: {result['numbalsoda']}")
    for system, data in result["systems"].items():
        ref = data["reference"]
        print(f"\nSystem {system} (Omega = {OMEGA}, {N_PERIODS} periods); reference "
              f"{ref['method']}, its error ~{ref['error_estimate']:.1e}")
        for target, entry in data["equal_accuracy"].items():
            if "skipped" in entry:
                print(f"  error {target}: skipped, {entry['skipped']}")
                continue
            secs = ", ".join(f"{k} {v * 1e3:.2f} ms" if v else f"{k} n/a"
                             for k, v in entry["seconds"].items())
            print(f"  error {target}: {secs}")
            for base, ratios in entry["ratios"].items():
                rats = ", ".join(f"{k} {v:.3g}x" if v else f"{k} n/a" for k, v in ratios.items())
                print(f"      vs {base}: {rats}")
            print(f"      best = {entry.get('best')}, targets: {entry['targets']}")
    sc = result["step_costs_system_b"]
    c = f"{sc['rk4_c_ns']:.0f} ns (C, {sc['c_compiler']})" if "rk4_c_ns" in sc else "C n/a"
    print(f"\nRK4 step, 6-state System B: kernel {sc['rk4_kernel_ns']:.0f} ns, numba inlined "
          f"{sc['rk4_numba_inlined_ns']:.0f} ns (stage loops of run-time length "
          f"{sc['rk4_numba_inlined_runtime_length_ns']:.0f} ns), {c}; "
          f"C with separate sin/cos calls "
          f"{sc.get('rk4_c_separate_sin_cos_ns', math.nan):.0f} ns")
    for method in ENGINE_METHODS:
        print(f"{method} (rtol {sc['adaptive_rtol']:g}): {sc[f'{method}_ns_per_step']:.0f} ns per "
              f"step, {sc[f'{method}_ns_per_rhs']:.0f} ns per rhs evaluation "
              f"({sc[f'{method}_rhs_per_step']:.2f} per step)")


if __name__ == "__main__":
    sys.exit(main())
