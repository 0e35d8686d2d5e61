"""What the bifurcation analysis costs, and what the reduced mesh equation saves.

Measured in one process, CPU time (the machine is shared; the load average is recorded):

* shooting: Newton's method for the same period-1 orbit on the reduced mesh equation (2 states,
  the workflow's path) and on the 6-state gear model (the general path), System A and B: the
  ratio is what exploiting the decoupled mesh equation buys;
* continuation: one whole period-1 branch over the case's Omega range (points, CPU s, ms per
  point), System A and B;
* basins: ms per cell of a 40 x 40 grid at a coexistence frequency of System A.

    python benchmarks/bench_continuation.py      # ~1 min; writes benchmarks/results/bench_continuation.json
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from replicate.analysis.orbits.basins import basin_options, basins
from replicate.analysis.orbits.shooting import find_periodic_orbit
from replicate.analysis.orbits.tracing import GearOrbitStudy, OrbitStudySettings
from replicate.ode import integrate_periods
from replicate.physics import model
from replicate.physics.case_loading import load_case

ROOT = Path(__file__).resolve().parents[1]


def cpu(func, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        out = func()
        best = min(best, time.process_time() - t)
    return best, out


def main():
    case = load_case(ROOT / "data" / "cases" / "paper.yaml")
    out = {"machine": platform.platform(), "cpus": os.cpu_count(),
           "load_start": os.getloadavg()[0]}
    defaults = OrbitStudySettings.from_mapping({})  # the workflow's (config schema) settings
    shooting = defaults.shooting
    for system, omega in (("A", 0.4), ("B", 0.4)):
        full = model.gear_model(case, system, omega)
        mesh = model.mesh_field_from(full)
        z = integrate_periods(mesh, np.array([1.5, 0.0]), n_transient=300, n_record=1).final_state
        orbit = find_periodic_orbit(mesh, z, 1, settings=shooting)
        study = GearOrbitStudy(case, system, defaults, omega_range=(0.1, 3.0))
        from replicate.analysis.orbits.continuation import BranchPoint

        y6 = study.axial_periodic_state(BranchPoint(omega, orbit.state, orbit.monodromy,
                                                    np.zeros(3), 0), 1)
        # start both from the same perturbed guess
        t2, o2 = cpu(lambda: find_periodic_orbit(mesh, orbit.state * 1.01, 1, settings=shooting))
        t6, o6 = cpu(lambda: find_periodic_orbit(full, y6 * 1.01, 1, settings=shooting))
        out[f"shooting_{system}"] = {"omega": omega, "mesh_cpu_s": t2, "six_state_cpu_s": t6,
                                     "ratio": t6 / t2, "mesh_iterations": o2.iterations,
                                     "six_state_iterations": o6.iterations}
        study = GearOrbitStudy(case, system, OrbitStudySettings.from_mapping({"max_period": 1}),
                               omega_range=(0.1, 3.0))
        guess = integrate_periods(study.mesh_field(0.1), np.array([1.0, 0.0]),
                                  n_transient=300, n_record=1).final_state
        t_branch, tb = cpu(lambda: study.trace(guess, 0.1, 1, "bench"), repeat=1)
        n = len(tb.branch.points)
        out[f"branch_{system}"] = {"points": n, "cpu_s": t_branch, "ms_per_point": 1e3 * t_branch / n,
                                   "bifurcation_points": len(tb.bifurcations)}
    study = GearOrbitStudy(case, "A", defaults, omega_range=(0.1, 3.0))
    mesh = study.mesh_field(0.5226)
    z = integrate_periods(mesh, np.array([1.2, 0.0]), n_transient=300, n_record=1).final_state
    orbit = find_periodic_orbit(mesh, z, 1, settings=shooting)
    grid = 40
    t_basin, _ = cpu(lambda: basins(mesh, np.linspace(-2, 3, grid), np.linspace(-1.2, 1.2, grid),
                                     [orbit.state.reshape(1, 2)], max_periods=300,
                                     options=basin_options(1e-8, 1e-10)), repeat=1)
    out["basins_A"] = {"omega": 0.5226, "cells": grid * grid, "cpu_s": t_basin,
                       "ms_per_cell": 1e3 * t_basin / grid**2}
    out["load_end"] = os.getloadavg()[0]
    path = ROOT / "benchmarks" / "results" / "bench_continuation.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
