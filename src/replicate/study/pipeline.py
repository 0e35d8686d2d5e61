"""The steps of one case, written once: per system its sweep parts (independent chunks,
continuation sweeps up and down), their gathering and its bifurcation analysis, then the
comparative summary and the claims report.

The per-step rules run one step per job (:mod:`replicate.study.jobs`); a robustness variant's
job (:func:`run_variant_system`, rule robustness_variant) and a map row (:func:`run_map_row`,
rule map_row) run them in one process, since a job per step would cost a process start, the
imports and the compiled-code cache load per step, most of a short step's time. Each step
writes the files the step's own rule would (named as in :meth:`RunPlan.variant_job_files
<replicate.study.plan.RunPlan.variant_job_files>`: ``chunk_0_A``, ``sweep_A``, ``branches_A``,
..., ``summary_csv``, ``report_json``).
"""

from __future__ import annotations

import logging
import shutil
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable, Mapping, Sequence

import yaml

from replicate import io
from replicate.analysis.orbits.tracing import OrbitStudySettings, run_case_study
from replicate.analysis.sweep import (SweepResolution, gather_sweep, independent_point,
                                      load_sweep_case, read_sweep, run_continuation,
                                      run_independent_chunk)
from replicate.results.claims import write_report
from replicate.results.maps.grid import Axis, directions, row_name
from replicate.results.maps.row import row_case_data, row_resolution
from replicate.results.summary import SummarySettings, write_summary
from replicate.study import layout
from replicate.study.plan import MAP_SYSTEMS

log = logging.getLogger("replicate")

#: The tables of a system's bifurcation analysis that the summary reads.
ORBIT_TABLES = ("points", "branches", "membership")


def sweep_parts(resolution) -> list[tuple[str, Callable, object]]:
    """``(step, run, which)`` of each sweep part of ``resolution`` (a SweepResolution or its
    mapping), in the order they are gathered: the chunks, then the continuation up and down."""
    res = resolution if isinstance(resolution, SweepResolution) else \
        SweepResolution.from_mapping(resolution)
    parts = []
    if "independent" in res.modes:
        parts += [(f"chunk_{k}", run_independent_chunk, k) for k in range(res.chunks)]
    if "continuation" in res.modes:
        parts += [(f"continuation_{d}", run_continuation, d) for d in ("up", "down")]
    return parts


def run_system(case, system: str, resolution, files: Mapping, *, orbit_case=None,
               orbit_settings=None, sweep_resolution=None, fit_results=None, fit_setup=None,
               case_name=None, root=None, step: Callable[[str], None] = lambda name: None,
               reference: Mapping | None = None) -> None:
    """Sweep one system of ``case`` (a job's case spec or a case file), gather it and, unless
    ``orbit_settings`` is None, run its bifurcation analysis (on ``orbit_case``, default
    ``case``), writing ``files`` (by step name, with the system: ``chunk_0_A``, ``sweep_A``,
    ...; the mesh files ``mesh_<part>_A``, ``traced_A`` where given). ``step(name)`` is called
    before each step (a variant's job opens its log); ``reference``: a reference variant's mesh
    files by the same names, taken instead of integrating the mesh equation (a null variant)."""
    reference = reference or {}
    parts = []
    for part, run, which in sweep_parts(resolution):
        name = f"{part}_{system}"
        step(name)
        run(case, system, which, resolution, files[name], fit_results=fit_results,
            case_name=case_name, root=root, mesh_output=files.get(f"mesh_{name}"),
            mesh_replay=reference.get(f"mesh_{name}"))
        parts.append(files[name])
    step(f"sweep_{system}")
    gather_sweep(case, system, parts, resolution, files[f"sweep_{system}"], fit_setup=fit_setup,
                 case_name=case_name, root=root)
    if orbit_settings is None:
        return
    step(f"continuation_{system}")
    run_case_study(
        case if orbit_case is None else orbit_case,
        system,
        files[f"sweep_{system}"],
        orbit_settings,
        *(files[f"{kind}_{system}"] for kind in ("branches", "points", "membership",
                                                   "validation")),
        files.get(f"jumps_{system}"),
        fit_setup=fit_setup,
        fit_results=fit_results,
        case_name=case_name,
        root=root,
        sweep_resolution=sweep_resolution,
        traced_out=files.get(f"traced_{system}"),
        traced_in=reference.get(f"traced_{system}"),
    )


def orbit_paths(systems: Sequence[str], files: Callable[[str], str]) -> dict:
    """The summary's orbit tables of each system (``files(name)``: the file of step ``name``)."""
    return {s: {kind: files(f"{kind}_{s}") for kind in ORBIT_TABLES} for s in systems}


def summarise(sweeps: Sequence, orbits: Mapping | None, settings: SummarySettings,
              files: Mapping, label: str, *, claims_path=None, root=None,
              step: Callable[[str], None] = lambda name: None) -> None:
    """The comparative summary of a case's systems and the claims judged on it (``label``: the
    case named in both titles, e.g. "case `paper`")."""
    step("summary")
    write_summary(sweeps, files["summary_csv"], files["summary_md"], files["summary_json"],
                  settings, f"Comparative summary, {label}", orbit_paths=orbits)
    step("report")
    write_report(files["summary_csv"], files["report_md"], files["report_json"],
                 f"The paper's claims, {label}", claims_path=claims_path, root=root)


def run_variant_system(system: str, settings: Mapping, *, case_file, orbit_case, continuation,
                       sweep_resolution, outputs: Mapping, logs: Mapping | None = None,
                       fit_results=None, fit_setup=None, reference: Mapping | None = None) -> None:
    """A robustness variant's steps of one system, from its params (``settings``: the sweep
    jobs' params, ``orbit_case``: the continuation's case spec), writing ``outputs``; ``logs``:
    a log file per step, by the same names."""

    def step(name):
        if logs is not None:
            io.setup_logging(logs[name])

    run_system({**settings, "case_file": case_file}, system, settings["resolution"], outputs,
               orbit_case=orbit_case, orbit_settings=continuation,
               sweep_resolution=sweep_resolution, fit_results=fit_results, fit_setup=fit_setup,
               root=".", step=step, reference=reference)


def run_map_row(case, axis: Axis, value: float, resolution: SweepResolution, omega_points: int,
                orbit_settings, row_dir, *, fit_setup=None, fit_results=None, root=None) -> dict:
    """One map row of ``case`` (a :class:`~replicate.settings.case.Case`) at ``axis.parameter``
    = ``value``: a derived case written under ``row_dir`` and run through :func:`run_system` and
    :func:`summarise` (every point of a sweep in one chunk); returns the row's record
    (``row.json``)."""
    started = time.process_time()
    name = row_name(case.name, axis.parameter, value)
    paths = layout.row_paths(row_dir, MAP_SYSTEMS)
    header = "# Generated by replicate.results.maps.row from the case file; do not edit.\n"
    io.write_text(paths["case"], header + yaml.safe_dump(row_case_data(case, axis.parameter, value),
                                                         sort_keys=False))
    case_file = paths["case"]
    derived = load_sweep_case(case_file, name, root)
    res = row_resolution(resolution, omega_points, axis.modes)
    parts_dir = layout.result_in(row_dir, "row_parts")
    shutil.rmtree(parts_dir, ignore_errors=True)
    # the schema's defaults filled in, checked once: what the row runs and what row.json records
    settings = (asdict(OrbitStudySettings.from_mapping(orbit_settings, root)) if axis.orbits
                else None)
    files = dict(paths)
    for system in MAP_SYSTEMS:
        for part, _, _ in sweep_parts(res):
            files[f"{part}_{system}"] = layout.result_in(row_dir, "row_part", system=system,
                                                         part=part)
    for system in MAP_SYSTEMS:
        run_system(case_file, system, res, files, orbit_settings=settings,
                   sweep_resolution=res.as_dict(), fit_results=fit_results, fit_setup=fit_setup,
                   case_name=name, root=root)
    shutil.rmtree(parts_dir, ignore_errors=True)
    summarise([files[f"sweep_{s}"] for s in MAP_SYSTEMS],
              orbit_paths(MAP_SYSTEMS, files.__getitem__) if axis.orbits else None,
              SummarySettings.from_case(derived), files, f"map row `{name}`", root=root)
    record = {
        "case": case.name,
        "row": name,
        "parameter": axis.parameter,
        "value": float(value),
        "omega_points": int(omega_points),
        "sweeps": list(directions(res.modes)),
        "orbits": bool(axis.orbits),
        "resolution": res.as_dict(),
        "orbit_settings": settings,
    }
    # the CPU time goes to the log only: row.json is a result, the same bytes on every run (the
    # rule's benchmark file records the cost)
    io.write_json(paths["row"], record)
    log.info("%s: row done in %.1f s CPU", name, time.process_time() - started)
    return record


# ---------------------------------------------------------------- diagnostics figures

def diagnostics_point_figure(case, point, fields_, integrator: Mapping, *, fit_results=None):
    """The diagnostics figure of ``point``, whose sweep fields are ``fields_`` (its sweep-table
    row, or :func:`replicate.analysis.sweep.independent_point`; None: the kind is absent). Records
    :data:`~replicate.analysis.diagnostics.SECTION_PERIODS` periods from the point's final state
    with ``integrator`` (:func:`~replicate.analysis.diagnostics.simulate_window`). Returns the
    figure, the point
    (its ``reason`` says why the figure is empty, if it is) and the class information drawn."""
    from replicate.analysis.diagnostics import SAMPLES_PER_PERIOD, SECTION_PERIODS, simulate_window
    from replicate.figures.diagnostics import DiagnosticPoint, plot_diagnostics

    trajectory, info = None, {}
    if fields_ is not None:
        if fields_["status"] != 0:
            point = DiagnosticPoint(point.key, point.system, point.omega, None,
                                    f"integration failed: {fields_['status_message']}")
        else:
            trajectory, message = simulate_window(
                case, point.system, point.omega, fields_["final_state"],
                section_periods=SECTION_PERIODS, samples_per_period=SAMPLES_PER_PERIOD,
                integrator=integrator, fit_results=fit_results,
            )
            if trajectory is None:
                point = DiagnosticPoint(point.key, point.system, point.omega, None,
                                        f"recording failed: {message}")
            info = dict(
                motion_class=fields_["motion_class"], period=int(fields_["period"]),
                largest_lyapunov=float(fields_["largest_lyapunov"]),
                largest_lyapunov_err=float(fields_["largest_lyapunov_err"]),
            )
    # an empty figure (no trajectory) draws no class information
    fig = plot_diagnostics(trajectory, point, **(info if trajectory is not None else {}))
    return fig, point, info


def diagnostics_figures(case, sweep_table, system, outputs, resolution, *, listed, integrator,
                        fit_results=None, case_name=None):
    """For each key of ``outputs`` ({key: (png, pdf)}): pick that point of ``system`` from its
    sweep table, record it, draw, save; the case and the table read once. Returns {key: (point,
    info)}.

    ``case``: the job's case spec, or a case file
    (:func:`replicate.analysis.sweep.load_sweep_case`); ``listed``: the case's extra diagnostics
    frequencies (its ``diagnostics:`` list); ``integrator``: the window's
    (:func:`~replicate.analysis.diagnostics.simulate_window`)."""
    import matplotlib.pyplot as plt

    from replicate.figures.diagnostic_keys import AUTO_KINDS
    from replicate.figures.diagnostics import pick_points

    case = load_sweep_case(case, case_name)
    resolution = SweepResolution.from_mapping(resolution)
    picks = {p.key: p for p in pick_points(read_sweep(sweep_table), system, list(listed))}
    unknown = [key for key in outputs if key not in picks]
    if unknown:
        raise ValueError(f"the keys of `outputs` must be among {', '.join(picks)}, got "
                         f"{', '.join(map(repr, unknown))}")
    done = {}
    for key, (png, pdf) in outputs.items():
        point = picks[key]
        fields_ = None
        if point.row is not None:
            if key in AUTO_KINDS:
                fields_ = point.row.to_dict()
            else:
                fields_ = independent_point(case, system, point.omega, resolution,
                                            fit_results=fit_results)
        fig, point, info = diagnostics_point_figure(case, point, fields_, integrator,
                                                    fit_results=fit_results)
        log.info("diagnostics %s %s: Omega=%s %s", system, key, point.omega, info or point.reason)
        io.save_figure(fig, png, pdf)
        plt.close(fig)
        done[key] = (point, info)
    return done
