"""One function per workflow script (``workflow/scripts/<name>.py`` calls ``<name>(snakemake)``):
the job's params and inputs, as its rule declares them (the case file is not read where the
params carry the case), handed to the one function of the package that computes its outputs.

Each takes Snakemake's ``snakemake`` object of the job (``job``) and starts with :func:`start`:
the job's log opened and the provenance of its tables declared.
"""

from __future__ import annotations

import logging

from replicate import io
from replicate.study import layout

log = logging.getLogger("replicate")


def commit(root=".") -> str | None:
    """The git commit of the checkout ``root`` (``None``: not a checkout, or no git)."""
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                             text=True, check=False)
    except OSError:
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def declare_provenance(job) -> None:
    """Declare the provenance of the tables the job writes (:func:`replicate.io.set_provenance`):
    its params' ``provenance`` (the resolution, the integrator settings) with the package version
    and the commit."""
    from replicate import __version__

    record = job.params.get("provenance")
    io.set_provenance(None if record is None else
                      {**record, "version": __version__, "commit": commit()})


def start(job) -> None:
    """Open the job's log and declare the provenance of its tables."""
    io.setup_logging(job.log[0])
    declare_provenance(job)


def _spec(job) -> dict:
    """A sweep job's case, as the rule's params declare it."""
    return {**job.params.settings, "case_file": job.params.case_file}


# ---------------------------------------------------------------- fit and tables

def fit_setup(job) -> None:
    """Search the fit set-ups (method, B, h) for the one that reproduces the published Table 1."""
    from replicate.physics.fit import FitSetup, search_fit_settings

    start(job)
    fit = job.params.fit
    record = search_fit_settings(fit["fit"], fit["b"], job.wildcards.case, root=".")
    io.write_json(job.output.setup, record)
    best = record["best"]
    log.info(
        "best of %d candidates: %s; score %.4g, %d/%d printed coefficients reproduced; "
        "%d candidate(s) reproduce every digit",
        record["search_space"]["candidates"], FitSetup.from_dict(best).describe(), best["score"],
        best["digits_matched"], best["coefficients"], len(record["reproducing_candidates"]))


def table1(job) -> None:
    """Fit all orders with the recovered set-up; Table 1 and the fit quality per order."""
    from replicate.physics.fit import recovered_setup
    from replicate.results.tables import write_fit_quality, write_table1

    start(job)
    setup = recovered_setup(job.input.setup)
    b = job.params.fit["b"]
    out = job.output
    table = write_table1(setup, b, out.csv, out.md, root=".")
    quality = write_fit_quality(setup, b, out.quality_csv, out.quality_md, root=".")
    log.info("%s: %d of %d coefficients round to the printed digits", setup.describe(),
             table["rounds_to_published"].sum(), len(table))
    log.info("fit quality:\n%s", quality.to_string())


def table1_check(job) -> None:
    """Fail if a fitted coefficient does not round to the printed digits, or if a system built
    from the fit has no loaded static equilibrium; the fitted systems' sweeps wait for this."""
    from replicate.physics.case_loading import fitted_system_problems
    from replicate.results.tables import check_table1
    from replicate.settings.errors import raise_problems

    start(job)
    try:
        raise_problems("study case", fitted_system_problems(job.params.fitted, job.input.table))
        check_table1(job.input.table, job.output.ok)
    except Exception:
        log.exception("Table 1 check failed")
        raise
    log.info("Table 1 check passed")


def table2(job) -> None:
    """Table 2: every non-dimensional parameter of the case, published and unstated."""
    from replicate.physics.case_loading import load_case
    from replicate.results.tables import write_table2

    start(job)
    table = write_table2(load_case(job.input.case, root="."), job.output.csv, job.output.md)
    log.info("%d parameters written (%d published, %d unstated)", len(table),
             (table["group"] == "published").sum(), (table["group"] == "unstated").sum())


def backlash_figure(job) -> None:
    """Figure: f_PL, the four fits, their deviations and the case's System B function."""
    from replicate.figures.backlash_functions import make_backlash_figure
    from replicate.physics.case_loading import load_case

    start(job)
    make_backlash_figure(load_case(job.input.case, root="."), job.input.setup, job.input.table1,
                         job.output.png, job.output.pdf)
    log.info("wrote %s and %s", job.output.png, job.output.pdf)


# ---------------------------------------------------------------- sweeps and orbits

def sweep_independent_chunk(job) -> None:
    """One chunk of the independent-mode frequency sweep of one system."""
    from replicate.analysis.sweep import run_independent_chunk

    start(job)
    run_independent_chunk(_spec(job), job.wildcards.system, int(job.wildcards.chunk),
                          job.params.settings["resolution"], job.output[0], root=".",
                          fit_results=job.input.get("fit_results"))


def sweep_continuation(job) -> None:
    """One continuation sweep (up or down) of one system, sequential."""
    from replicate.analysis.sweep import run_continuation

    start(job)
    run_continuation(_spec(job), job.wildcards.system, job.wildcards.direction,
                     job.params.settings["resolution"], job.output[0], root=".",
                     fit_results=job.input.get("fit_results"))


def sweep_gather(job) -> None:
    """The chunks and continuation sweeps of one system gathered into its sweep table."""
    from replicate.analysis.sweep import gather_sweep

    start(job)
    # a system whose jobs compute what an earlier case's compute takes its outputs
    if not io.take_reused_outputs(job):
        gather_sweep(_spec(job), job.wildcards.system, list(job.input.parts),
                     job.params.settings["resolution"], job.output[0], root=".",
                     fit_setup=job.input.get("setup"))


def continuation(job) -> None:
    """Continue the periodic orbits of one system and locate their bifurcations."""
    from replicate.analysis.orbits.tracing import run_case_study

    start(job)
    if not io.take_reused_outputs(job):
        out = job.output
        run_case_study(job.params.case, job.wildcards.system, job.input.sweep,
                       job.params.settings, out.branches, out.points, out.membership,
                       out.validation, out.jumps, fit_setup=job.input.get("setup"),
                       fit_results=job.input.get("fit_results"), root=".",
                       sweep_resolution=job.params.sweep_resolution)


def basins(job) -> None:
    """Basins of attraction of one system at its coexistence frequencies."""
    from replicate.analysis.orbits.tracing import run_case_basins

    start(job)
    if not io.take_reused_outputs(job):
        run_case_basins(job.params.case, job.wildcards.system, job.input.branches,
                        job.input.sweep, job.params.settings, job.output.table,
                        job.output.grids, integrator=job.params.integrator,
                        fit_results=job.input.get("fit_results"), root=".")


def basins_table(job) -> None:
    """The basin fractions of every system in one table."""
    import pandas as pd

    start(job)
    io.write_csv(job.output[0], pd.concat([io.read_csv(p) for p in job.input], ignore_index=True))


# ---------------------------------------------------------------- summary and claims

def _orbit_inputs(job, systems):
    from replicate.study import pipeline

    return pipeline.orbit_paths(systems, lambda name: job.input[name])


def comparison_summary(job) -> None:
    """Comparative summary of the sweeps and bifurcation analyses of a case's systems."""
    from replicate.results.summary import SummarySettings, write_summary

    systems = job.params.systems
    start(job)
    write_summary([job.input[f"sweep_{s}"] for s in systems], job.output.csv, job.output.md,
                  job.output.json, SummarySettings(**job.params.settings),
                  f"Comparative summary, case `{job.wildcards.case}`",
                  orbit_paths=_orbit_inputs(job, systems))


def claims_report(job) -> None:
    """The paper's claims judged on the comparative summary."""
    from replicate.results.claims import write_report

    start(job)
    write_report(job.input.summary, job.output.md, job.output.json,
                 f"The paper's claims, case `{job.wildcards.case}`",
                 claims_path=job.input.claims)


def readme_results(job) -> None:
    """The README's results block of a case and the generated blocks of docs/claims.md."""
    from replicate.results.readme_results import write_block

    start(job)
    case = job.wildcards.case
    write_block(job.input.summary, job.input.report, job.output.readme, case,
                layout.result("report_md", case), claims_doc=job.output.doc)
    log.info("wrote %s and %s", job.output.readme, job.output.doc)


def decomposition(job) -> None:
    """Decomposition table and figure of a case (replicate.results.decomposition)."""
    from replicate.figures.decomposition import make_decomposition_figure
    from replicate.physics import backlash_family
    from replicate.results.decomposition import DecompositionSpec, write_decomposition
    from replicate.results.summary import SummarySettings

    start(job)
    params, inputs, output = job.params, job.input, job.output
    spec = DecompositionSpec.from_mapping(params.case["decomposition"])
    entries = {entry["name"]: entry for entry in params.case["systems"]}
    labels = {name: entry["label"] for name, entry in entries.items()}
    frame, _ = write_decomposition(
        spec, inputs.summary, {s: inputs[f"sweep_{s}"] for s in params.systems},
        _orbit_inputs(job, params.systems), SummarySettings(**params.summary), labels,
        inputs.claims, output.csv, output.claims, output.md, output.readme, job.wildcards.case,
        {"markdown": layout.result("decomposition_md", job.wildcards.case),
         "claims": layout.result("decomposition_claims", job.wildcards.case)})
    functions = {
        name: backlash_family.from_mapping(entry["backlash"], b=params.case["b"], root=".",
                                           fit_results=inputs.get("fit_results"))
        for name, entry in entries.items()
    }
    make_decomposition_figure(frame, spec, functions, labels, params.case["b"], output.png,
                              output.pdf)
    log.info("wrote %s, %s and the figure", output.csv, output.claims)


# ---------------------------------------------------------------- figures

def figure_bifurcation(job) -> None:
    """Figure: bifurcation diagram of one system."""
    from replicate.figures.bifurcation import make

    start(job)
    make(job.input[0], job.output.png, job.output.pdf, job.wildcards.system)
    log.info("wrote %s (%s)", job.output.png, job.params.resolution)


def figure_lle(job) -> None:
    """Figure: largest Lyapunov exponent of one system against Omega."""
    from replicate.figures.lle import make

    start(job)
    make(job.input[0], job.output.png, job.output.pdf, job.wildcards.system,
         axial_level=job.params.axial_level)
    log.info("wrote %s (%s)", job.output.png, job.params.resolution)


def figure_comparison(job) -> None:
    """Figure: Systems A and B on shared axes."""
    from replicate.figures.comparison import make

    start(job)
    make(job.input.a, job.input.b, job.output.png, job.output.pdf,
         axial_level=job.params.axial_level)
    log.info("wrote %s (%s)", job.output.png, job.params.resolution)


def figure_continuation(job) -> None:
    """Figure of the continued branches of one system over its sweeps."""
    from replicate.figures.continuation import make

    start(job)
    make(job.input.sweep, job.input.branches, job.input.points, job.output.png, job.output.pdf,
         job.wildcards.system)


def figure_basins(job) -> None:
    """Figure: the basins of attraction of one system at one coexistence frequency."""
    from replicate.analysis.orbits.tracing import basin_panel
    from replicate.figures.basins import plot_basins
    from replicate.study.layout import basin_figure_stem

    start(job)
    system = job.wildcards.system
    table = io.read_csv(job.input.table)
    grids = io.read_parquet(job.input.grids)
    # the frequency whose figure name is this job's (the name rounds it to 4 decimals)
    omega = next(o for o in grids["omega"]
                 if basin_figure_stem(system, o).endswith(job.wildcards.omega))
    io.save_figure(plot_basins([basin_panel(grids, omega)], system, table), job.output.png,
                   job.output.pdf)


def diagnostics_figure(job) -> None:
    """Diagnostics figure of one system at a frequency the case lists."""
    _diagnostics(job, {job.wildcards.key: (job.output.png, job.output.pdf)})


def diagnostics_class_figures(job) -> None:
    """The diagnostics figures of one system at the points picked by class (one job: the four
    figures read one sweep table and load the kernels once)."""
    from replicate.figures.diagnostic_keys import AUTO_KINDS

    _diagnostics(job, {key: (job.output[f"png_{key}"], job.output[f"pdf_{key}"])
                       for key in AUTO_KINDS})


def _diagnostics(job, outputs) -> None:
    from replicate.study import pipeline

    start(job)
    settings = job.params.settings
    pipeline.diagnostics_figures(
        {**settings["sweep"], "case_file": settings["case_file"]}, job.input.sweep,
        job.wildcards.system, outputs, settings["resolution"], listed=settings["listed"],
        integrator=settings["integrator"], fit_results=job.input.get("fit_results"),
        case_name=job.wildcards.case)


# ---------------------------------------------------------------- robustness

def robustness_variant_case(job) -> None:
    """The case file of one robustness variant."""
    from replicate.physics.case_loading import load_case
    from replicate.results.robustness import write_variant_case

    start(job)
    write_variant_case(load_case(job.input.case), job.wildcards.variant, job.output[0],
                       subset=job.params.settings["subset"])


def robustness_variant(job) -> None:
    """Every step of one robustness variant in one process (replicate.study.pipeline): per
    system it sweeps, gathers and analyses, then summarises and judges. A null variant takes
    its reference's mesh results (reference_<name> inputs)."""
    from replicate.study import pipeline

    output, logs, params = job.output, job.log, job.params
    declare_provenance(job)
    reference = {k.removeprefix("reference_"): v for k, v in job.input.items()
                 if k.startswith("reference_")}
    for system, settings in params.sweeps.items():
        pipeline.run_variant_system(
            system, settings, case_file=params.case_file, orbit_case=params.orbit_cases[system],
            continuation=params.continuation, sweep_resolution=params.sweep_resolution,
            outputs=dict(output.items()), logs=dict(logs.items()),
            # read only for a system whose function needs them (a fitted polynomial, its domain)
            fit_results=job.input.get("fit_results"), fit_setup=job.input.get("setup"),
            reference=reference)

    def own_or_input(name):
        """A table of the variant's own steps, else the one it shares (the reference's)."""
        return output.get(name) or job.input[name]

    pipeline.summarise(
        [own_or_input(f"sweep_{s}") for s in params.systems],
        pipeline.orbit_paths(params.systems, own_or_input),
        _summary_settings(params.summary), dict(output.items()),
        f"case `{job.wildcards.case}`", claims_path=job.input.claims,
        step=lambda name: io.setup_logging(logs[name]))


def _summary_settings(mapping):
    from replicate.results.summary import SummarySettings

    return SummarySettings(**mapping)


def robustness_null_check(job) -> None:
    """The null variant run from scratch against its reference variant and against the reuse of
    the reference's mesh results (replicate.results.variant_job.check_null_variant)."""
    from replicate.results.variant_job import check_null_variant
    from replicate.study import pipeline

    start(job)
    inputs = dict(job.input.items())

    def named(prefix):
        return {k.removeprefix(prefix): v for k, v in inputs.items() if k.startswith(prefix)}

    jobs = {system: {**spec, "fit_results": inputs.get("fit_results"),
                     "fit_setup": inputs.get("setup")}
            for system, spec in job.params.jobs.items()}
    reference = named("reference_")
    findings = check_null_variant(
        list(jobs), jobs, named("checked_"), reference_tables=reference,
        reference_mesh={k: v for k, v in reference.items() if k.startswith(("mesh_", "traced_"))},
        run=pipeline.run_variant_system)
    io.write_json(job.output[0], findings)


def robustness_table(job) -> None:
    """The claims reports of the case and its robustness variants in one table."""
    from replicate.physics.case_loading import load_case
    from replicate.results.robustness import write_robustness_table

    start(job)
    settings = job.params.settings
    write_robustness_table(list(job.input.reports), settings["labels"],
                           load_case(job.input.case), job.output.csv, job.output.md,
                           subset=settings["subset"], resolution=settings["resolution"])


def claims_robustness_figure(job) -> None:
    """Figure: claims against robustness parameter sets, coloured by verdict."""
    from replicate.figures.claims_robustness import make

    start(job)
    make(job.input[0], job.output.png, job.output.pdf, job.wildcards.case)


# ---------------------------------------------------------------- maps

def map_row(job) -> None:
    """One row of a two-parameter map: the case at one parameter value, swept, analysed, judged."""
    from pathlib import Path

    from replicate.analysis.sweep import SweepResolution
    from replicate.physics.case_loading import load_case
    from replicate.results.maps.grid import Axis
    from replicate.study import pipeline

    start(job)
    settings = job.params.settings
    axis = {**settings["axis"], "modes": tuple(settings["axis"]["modes"])}
    pipeline.run_map_row(load_case(job.input.case, root="."), Axis(**axis), settings["value"],
                         SweepResolution.from_mapping(settings["resolution"]),
                         settings["omega_points"], settings["orbit_settings"],
                         Path(job.output.row).parent, fit_setup=job.input.setup,
                         fit_results=job.input.get("fit_results"), root=".")


def map_table(job) -> None:
    """The rows of one map gathered: the map table, the verdicts along the parameter, the answer."""
    from replicate.results.maps.output import write_map_tables
    from replicate.study.plan import MAP_SYSTEMS

    start(job)
    sweeps = list(job.input.sweeps)
    n = len(MAP_SYSTEMS)
    sweep_files = [dict(zip(MAP_SYSTEMS, sweeps[i:i + n])) for i in range(0, len(sweeps), n)]
    write_map_tables(job.wildcards.parameter, list(job.input.rows), list(job.input.reports),
                     sweep_files, job.input.claims, job.params.case_value, job.output.table,
                     job.output.csv, job.output.md, job.output.json,
                     case_name=job.wildcards.case)


def map_figure(job) -> None:
    """Figure: class map and largest-Lyapunov-exponent map of one system."""
    from replicate.figures.maps import plot_map

    start(job)
    fig = plot_map(io.read_parquet(job.input[0]), job.wildcards.system, job.params.case_value,
                   axial_level=job.params.axial_level)
    io.save_figure(fig, job.output.png, job.output.pdf)


def map_claims_figure(job) -> None:
    """Figure: the claims' verdicts along a map's parameter."""
    from replicate.figures.claims_map import plot_claims_map

    start(job)
    io.save_figure(plot_claims_map(io.read_csv(job.input[0]), job.params.case_value),
                   job.output.png, job.output.pdf)


# ---------------------------------------------------------------- bifurcation curves

def bifurcation_curves(job) -> None:
    """The fold, doubling and grazing curves in (Omega, e_a) of both systems, their checks
    against the map rows and the claims' thresholds
    (:func:`replicate.results.maps.curves.run_case_curves`)."""
    from replicate.analysis.sweep import fit_half_width
    from replicate.physics.case_loading import load_case
    from replicate.results.maps.curves import run_case_curves
    from replicate.study.plan import MAP_SYSTEMS

    start(job)
    settings = job.params.settings
    case = load_case(job.input.case, root=".")
    omega = case.settings["sweep"]["omega"]
    half_widths = {s: fit_half_width(case, job.input.setup) for s in case.fit_domain_systems}
    by_value = lambda tables: {float(v): paths for v, paths in tables.items()}  # noqa: E731
    out = job.output
    run_case_curves(
        case, settings["orbit_settings"], (omega["start"], omega["stop"]), settings["e_a_range"],
        dict(zip(MAP_SYSTEMS, job.input.case_points)), by_value(settings["row_points"]),
        io.read_csv(job.input.verdicts), half_widths,
        {"curves_A": out.curves_a, "curves_B": out.curves_b, "summary": out.summary,
         "codim2": out.codim2, "thresholds": out.thresholds, "validation": out.validation},
        row_branches=by_value(settings["row_branches"]),
        row_memberships=by_value(settings["row_memberships"]),
        row_summaries=by_value(settings["row_summaries"]),
        fit_results=job.input.get("fit_results"), root=".")


def curves_figures(job) -> None:
    """Figures: the curves over each system's map, A's and B's side by side, and the verdict
    strip with the claims' thresholds."""
    from replicate.figures.curves import (
        plot_curves_side_by_side,
        plot_map_with_curves,
        plot_strip_with_thresholds,
    )

    start(job)
    table = io.read_parquet(job.input.map)
    curves = {"A": io.read_parquet(job.input.curves_a), "B": io.read_parquet(job.input.curves_b)}
    codim2 = io.read_csv(job.input.codim2)
    case_value = job.params.case_value
    out = job.output
    for system, png, pdf in (("A", out.map_a_png, out.map_a_pdf),
                             ("B", out.map_b_png, out.map_b_pdf)):
        fig = plot_map_with_curves(table, curves[system], codim2[codim2["system"] == system],
                                   system, case_value, axial_level=job.params.axial_level)
        io.save_figure(fig, png, pdf)
    omega, values = table["omega"], table["value"]
    box = (float(omega.min()), float(omega.max()), float(values.min()), float(values.max()))
    io.save_figure(plot_curves_side_by_side(curves, codim2, case_value, box), out.ab_png,
                   out.ab_pdf)
    io.save_figure(plot_strip_with_thresholds(io.read_csv(job.input.verdicts),
                                              io.read_csv(job.input.thresholds), case_value),
                   out.strip_png, out.strip_pdf)
