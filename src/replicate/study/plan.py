"""The plan of a run: what each job of each case, robustness variant and map row computes from,
built once from the complete (defaults-filled) workflow settings and the loaded cases.

:class:`RunPlan` holds the selected resolution's settings as the jobs take them
(:class:`~replicate.analysis.sweep.SweepResolution`,
:class:`~replicate.analysis.orbits.tracing.OrbitStudySettings`,
:class:`~replicate.results.summary.SummarySettings`,
:class:`~replicate.results.maps.grid.MapSettings`), with the robustness overrides of a variant and
the tolerance null variant's scaling applied here, and answers for each job its inputs (paths of
:mod:`replicate.study.layout`) and its params. The workflow's input and params functions
(``workflow/rules/common.smk``) are one-line calls into it.
"""

from __future__ import annotations

import functools
import re
from dataclasses import asdict
from pathlib import Path
from typing import Mapping

from replicate.analysis.orbits.tracing import OrbitStudySettings
from replicate.analysis.sweep import SweepResolution, check_sweep_settings
from replicate.figures.diagnostic_keys import figure_keys as diagnostics_figure_keys
from replicate.results import robustness as design
from replicate.results.maps.grid import MapSettings, MapSettingsError, axis_values, value_name
from replicate.results.summary import SummarySettings
from replicate.settings.case import extended_files, is_fitted
from replicate.settings.errors import ConfigError
from replicate.settings.workflow import value_source
from replicate.study import layout as L

#: The rules whose jobs a reused system does not run (the sweep parts, their gathering, the
#: bifurcation analysis, the basins): the identity of a system's jobs is read from their params.
REUSE_RULES = ("sweep_independent_chunk", "sweep_continuation", "sweep_gather", "continuation",
               "basins")
#: The systems of a map row (a case with maps has the paper's systems; case_loading checks it).
MAP_SYSTEMS = ("A", "B")


def alternation(names) -> str:
    """A wildcard pattern matching exactly ``names`` (none: a pattern matching nothing)."""
    return "|".join(re.escape(name) for name in sorted(names)) or "(?!)"


def job_settings(case, system: str, resolution) -> dict:
    """Everything a sweep job of ``(case, system)`` depends on (Snakemake ``params``).

    Snakemake reruns a job when its params change; listing exactly these (and not the case file
    as an input) means that editing e.g. the fit search space reruns no sweep, while changing a
    model parameter, the polynomial or the resolution reruns the sweeps it affects. The job builds
    its case from these alone (with its rule's ``case_file``,
    :func:`replicate.analysis.sweep.load_sweep_case`).
    """
    spec = case_spec(case, system)
    if not isinstance(resolution, SweepResolution):
        resolution = SweepResolution.from_mapping(resolution)
    # the key order of these params is part of what Snakemake compares to decide on a rerun
    out = {key: spec[key] for key in ("system", "parameters", "sweep")}
    out["resolution"] = resolution.as_dict()
    out["systems"] = spec["systems"]
    return out


def case_spec(case, system: str, sections=()) -> dict:
    """What a job of ``(case, system)`` other than a sweep reads of the case (Snakemake
    ``params``; :func:`replicate.analysis.sweep.load_sweep_case` builds the case from it): the file
    it came from, the model parameters, the ``sweep:`` settings, the system's entry (its backlash
    function; a one-item ``systems`` list), and ``sections`` of
    :data:`replicate.settings.case.SPEC_SECTIONS` (e.g. ``basins``)."""
    settings = case.as_dict()
    out = {
        "case_file": str(case.path),
        "system": system,
        "parameters": {k: float(case.parameters[k]) for k in sorted(case.parameters)},
        "sweep": settings["sweep"],
        # the function only: a system's label or reason is prose, rerunning nothing
        "systems": [{"name": system, "backlash": case.system(system)["backlash"]}],
    }
    for section in sections:
        out[section] = settings[section]
    return out


def _without_case_file(value):
    """A params value with the case file's name left out (the file's own path differs per case;
    the jobs build the case from the params, not from the file)."""
    if isinstance(value, dict):
        return {k: v for k, v in value.items() if k != "case_file"}
    return value


class RunPlan:
    """Every job of a run of ``settings`` (the workflow settings, resolved) over ``cases``
    (name -> :class:`~replicate.settings.case.Case`); ``root``: the workflow directory;
    ``sources``: where each command-line setting came from (for the blame of a bad map key)."""

    def __init__(self, settings: Mapping, cases: Mapping, root: str | Path,
                 sources: Mapping[str, str] | None = None):
        self.root = Path(root)
        self.settings = settings
        self.resolution = settings["resolution"]
        #: the selected resolution, resolved: every sweep and robustness setting present
        self.block = settings["resolutions"][self.resolution]
        self.robustness = self.block["robustness"]
        self.subset = self.robustness["subset"]
        self.cases = dict(cases)
        self.reuse_identical_systems = bool(settings["reuse_identical_systems"])
        self._plan_variants()
        self.check_sweeps()
        self.maps = self._map_settings(sources or {})
        #: the cases whose maps are built (`studies.maps` of the case file)
        self.map_cases = [n for n, c in self.cases.items() if c.settings["studies"]["maps"]]

    # ---------------------------------------------------------------- cases and variants

    def _plan_variants(self) -> None:
        """Robustness variants: derived cases named ``<case>/robustness/<variant>``, their case
        files written by rule robustness_variant_case, the Case objects built from the same data.
        """
        self.variants = {}
        for base, case in self.cases.items():
            variants = design.variants(case, self.subset)
            if self.robustness["enabled"] and case.settings["studies"]["robustness"] \
                    and len(variants) > 1:
                for variant in variants:
                    self.variants[design.variant_case_name(base, variant.name)] = (base, variant)
        self.variant_cases = {
            name: design.variant_case(self.cases[base], variant,
                                      self.root / self.variant_case_file(name), root=self.root)
            for name, (base, variant) in self.variants.items()
        }
        self.sweeping_a = {name for name, (_, variant) in self.variants.items()
                           if variant.changes_system_a or variant.name == design.REFERENCE}
        # Null variants whose mesh results are their reference's (Variant.reuses_mesh, on the
        # mesh path): their jobs take the reference's mesh outcomes and traced branches. With
        # `robustness.null_check`, the last of each case is run from scratch instead, and rule
        # robustness_null_check verifies it.
        self.mesh_path = self._sweep_resolution(variant=True).equations == "mesh"
        self.null_checked, self.reusing = {}, {}
        for name, (base, variant) in self.variants.items():
            if self.mesh_path and variant.reuses_mesh:
                self.reusing[name] = design.variant_case_name(base, design.REFERENCE)
                if self.robustness["null_check"]:
                    self.null_checked[base] = name
        for name in self.null_checked.values():
            del self.reusing[name]

    def variant_case_file(self, name: str) -> str:
        base, variant = design.split_case_name(name)
        return L.result("variant_case", base, variant=variant)

    @property
    def base_case_pattern(self) -> str:
        return "|".join(re.escape(name) for name in self.cases)

    @property
    def case_pattern(self) -> str:
        return "|".join(re.escape(name) for name in [*self.cases, *self.variant_cases])

    @property
    def system_pattern(self) -> str:
        """Every system name of the cases."""
        return "|".join(sorted({re.escape(name) for case in self.cases.values()
                                for name in case.system_names}))

    @property
    def variants_ab_pattern(self) -> str:
        return alternation(self.sweeping_a)

    @property
    def variants_b_pattern(self) -> str:
        return alternation(set(self.variants) - self.sweeping_a)

    def case(self, name: str):
        return self.variant_cases[name] if name in self.variant_cases else self.cases[name]

    def case_file(self, name: str) -> str:
        if name in self.variant_cases:
            return self.variant_case_file(name)
        return f"data/cases/{name}.yaml"

    def extended_case_files(self, name: str) -> list[str]:
        """The case files a study case's file extends (none for a variant's generated file)."""
        if name in self.variant_cases:
            return []
        path = self.root / "data" / "cases" / f"{name}.yaml"
        return [str(p.relative_to(self.root)) for p in extended_files(path)]

    def systems(self, name: str) -> tuple[str, ...]:
        return self.case(name).system_names

    def variant_systems(self, name: str) -> tuple[str, ...]:
        """The systems a case sweeps itself: all of them, except a robustness variant that
        changes only the polynomials (it shares the reference variant's other systems)."""
        systems = self.systems(name)
        if name in self.variants and name not in self.sweeping_a:
            return tuple(s for s in systems if s in self.case(name).fit_domain_systems)
        return systems

    def variant_names(self, base: str) -> list[str]:
        return [name for name, (b, _) in self.variants.items() if b == base]

    @staticmethod
    def fit_case(name: str) -> str:
        """Whose fit results a case uses: a variant shares its base case's fit."""
        return design.split_case_name(name)[0]

    # ---------------------------------------------------------------- settings of a job

    def _sweep_mapping(self, variant: bool) -> dict:
        settings = dict(self.block["sweep"])
        if variant:
            settings.update(self.robustness["sweep"])
        return settings

    def _sweep_resolution(self, variant: bool) -> SweepResolution:
        return SweepResolution.from_mapping(self._sweep_mapping(variant), root=self.root)

    def _scaled(self, settings: dict, name) -> dict:
        """The tolerance null variant's settings: rtol and atol times its factor (then checked
        against the schema like any other)."""
        factor = self.variants[name][1].tolerance_factor if name in self.variants else None
        if factor is None:
            return settings
        return {**settings, "rtol": settings["rtol"] * factor, "atol": settings["atol"] * factor}

    @functools.cache
    def sweep(self, name: str | None = None) -> SweepResolution:
        """The sweep settings of case ``name`` (a variant's with the robustness overrides and
        the tolerance variant's scaling; ``None``: the study cases')."""
        variant = name in self.variant_cases
        settings = self._scaled(self._sweep_mapping(variant), name)
        return SweepResolution.from_mapping(settings, root=self.root)

    @functools.cache
    def continuation(self, name: str) -> OrbitStudySettings:
        settings = dict(self.block["continuation"])
        if name in self.variant_cases:
            settings.update(self.robustness.get("continuation", {}))
        return OrbitStudySettings.from_mapping(self._scaled(settings, name), self.root)

    def basin_integrator(self) -> dict:
        """The basins' integrator tolerances (``resolutions.<r>.basins``)."""
        return dict(self.block["basins"])

    def diagnostics_integrator(self, name: str) -> dict:
        """The diagnostics windows' integrator: the case's sweep tolerances, and the method and
        divergence guard of ``resolutions.<r>.diagnostics``."""
        from replicate.figures.diagnostic_keys import window_integrator

        return window_integrator(self.sweep(name), self.block["diagnostics"])

    def continuation_dict(self, name: str) -> dict:
        return asdict(self.continuation(name))

    def sweep_dict(self, name: str) -> dict:
        return self.sweep(name).as_dict()

    def summary_settings(self, name: str) -> dict:
        return asdict(SummarySettings.from_case(self.case(name)))

    #: The sweep settings that say how a point is integrated (the others say how long).
    SWEEP_INTEGRATOR = ("method", "rtol", "atol", "state_bound", "equations", "contact_crossings")

    def provenance(self, name: str, map_row: bool = False) -> dict:
        """What produced the tables of case ``name`` (its jobs' params; the job adds the
        package version and the commit: :func:`replicate.study.jobs.start`): the resolution's
        name and the integrator settings of its sweeps, its orbits (a map row's with the maps'
        overrides) and its basins."""
        sweep = self.sweep(name)
        orbits = self.continuation(name)
        if map_row:
            orbits = OrbitStudySettings.from_mapping(
                {**self.block["continuation"], **self.maps.continuation}, self.root)
        return {"resolution": self.resolution,
                "integrator": {"sweep": {k: getattr(sweep, k) for k in self.SWEEP_INTEGRATOR},
                               "orbits": {"rtol": orbits.rtol, "atol": orbits.atol},
                               "basins": self.basin_integrator()}}

    def sweep_settings(self, name: str, system: str) -> dict:
        return job_settings(self.case(name), system, self.sweep(name))

    def orbit_case(self, name: str, system: str) -> dict:
        """What the continuation and basins jobs read of the case, as params; the case file's
        path as the rules name it (relative: a moved workflow directory reruns nothing)."""
        spec = case_spec(self.case(name), system, sections=("basins",))
        return {**spec, "case_file": self.case_file(name)}

    def fit_settings(self, name: str) -> dict:
        """What the fit rules read from a case: its `fit:` search space and the published b."""
        case = self.case(name)
        return {"fit": case.as_dict()["fit"], "b": case.published["b"].value}

    def fitted_systems(self, name: str) -> dict:
        """The systems built from this workflow's fit, for rule table1_check."""
        case = self.case(name)
        listed = "systems" in case.as_dict()
        fitted = {}
        for i, system in enumerate(case.system_names):
            function = case.system(system)["backlash"]
            if is_fitted(function):
                key = f"systems.{i}.backlash" if listed else "backlash.system_b"
                fitted[system] = {"key": key, "backlash": dict(function)}
        # the case file as the workflow names it (relative to its root): an absolute path in
        # the params would rerun the check, and what reads it, once the tree is moved
        return {"case_file": self.case_file(name), "systems": fitted,
                "parameters": {k: case.parameters[k] for k in ("f_m", "k33", "b")}}

    def resolution_text(self, name: str) -> str:
        from replicate.analysis.sweep import resolution_text

        return resolution_text(self.resolution, self.sweep(name))

    def axial_level(self, name: str) -> float:
        from replicate.analysis.sweep import axial_level

        return axial_level(self.case(name))

    def diagnostics_settings(self, name: str, system: str) -> dict:
        case = self.case(name)
        return {"case_file": self.case_file(name), "resolution": self.sweep_dict(name),
                "sweep": self.sweep_settings(name, system),
                "listed": list(case.settings["diagnostics"]),
                "integrator": self.diagnostics_integrator(name)}

    def decomposition_params(self, name: str) -> dict:
        case = self.case(name)
        return {"decomposition": case.as_dict()["decomposition"],
                "systems": [dict(entry) for entry in case.systems],
                "b": float(case.parameters["b"])}

    def check_sweeps(self) -> None:
        """Sweep settings the schemas cannot check (e.g. omega.stop > omega.start)."""
        problems = []
        for case in self.cases.values():
            try:
                check_sweep_settings(case, self.sweep())
            except ValueError as exc:
                problems.append(f"{case.path}: {exc}")
        if problems:
            raise ConfigError("\n".join(problems))

    # ---------------------------------------------------------------- inputs of a job

    def variant_file_input(self, name: str) -> dict:
        """A variant's generated case file (the caller marks it ancient)."""
        if name in self.variant_cases:
            return {"variant_case": self.variant_case_file(name)}
        return {}

    def function_inputs(self, name: str, system: str) -> dict:
        """The files the system's backlash function is built from: a fitted polynomial this
        workflow's fit table (and its check), a published one the adopted polynomial, a table
        its CSV file; a piecewise-linear or smoothed function reads no file."""
        function = self.case(name).system(system)["backlash"]
        inputs = {}
        if is_fitted(function):
            fit = self.fit_case(name)
            inputs["fit_results"] = L.result("table1_csv", fit)
            # the fit's check, which refuses a fitted function without a rest state
            inputs["fit_checked"] = L.result("table1_check", fit)
        elif function["kind"] == "polynomial" and function.get("coefficients") == "published":
            inputs["adopted"] = "data/published/adopted_polynomial.csv"
        elif function["kind"] == "tabulated":
            # keyed by system: a job reading several systems (decomposition, variants) has them all
            inputs[f"table_{system}"] = function["table"]
        return inputs

    def sweep_inputs(self, name: str, system: str) -> dict:
        """A sweep job's inputs: the variant's case file and what the function is built from."""
        return {**self.variant_file_input(name), **self.function_inputs(name, system)}

    def fit_setup_input(self, name: str, system: str) -> dict:
        """The fit set-up (its half-width B) for a system whose function is the fit's polynomial."""
        if system in self.case(name).fit_domain_systems:
            return {"setup": L.result("fit_setup", self.fit_case(name))}
        return {}

    def sweep_parts(self, name: str, system: str, resolution=None) -> list[str]:
        res = resolution or self.sweep(name)
        return L.sweep_parts(name, system, res.modes, res.chunks)

    def sweep_gather_inputs(self, name: str, system: str) -> dict:
        return {"parts": self.sweep_parts(name, system), **self.variant_file_input(name),
                **self.fit_setup_input(name, system)}

    def continuation_inputs(self, name: str, system: str) -> dict:
        return {"sweep": L.result("sweep", name, system=system),
                **self.sweep_inputs(name, system), **self.fit_setup_input(name, system)}

    def basin_inputs(self, name: str, system: str) -> dict:
        return {"branches": L.result("branches", name, system=system),
                "sweep": L.result("sweep", name, system=system),
                **self.sweep_inputs(name, system)}

    def summary_inputs(self, name: str) -> dict:
        """Per system, its sweep table and bifurcation analysis; an `order=n` variant reuses
        its reference's other systems."""
        own = self.variant_systems(name)
        inputs = {}
        for system in self.systems(name):
            source = name
            if system not in own:
                source = design.variant_case_name(self.variants[name][0], design.REFERENCE)
            for kind in ("sweep", "points", "branches", "membership"):
                inputs[f"{kind}_{system}"] = L.result(kind, source, system=system)
        return inputs

    def diagnostics_inputs(self, name: str, system: str) -> dict:
        return {"sweep": L.result("sweep", name, system=system),
                **self.sweep_inputs(name, system)}

    def decomposition_inputs(self, name: str) -> dict:
        inputs = {"summary": L.result("summary_csv", name),
                  "claims": "data/published/claims.yaml", **self.summary_inputs(name)}
        for system in self.systems(name):
            inputs.update(self.sweep_inputs(name, system))
        return inputs

    def basin_figures(self, name: str, system: str, table_path) -> list[str]:
        """The basin figures of a system, one per frequency of its basin table."""
        from replicate.io import read_csv

        return L.basin_figures(name, system, read_csv(table_path))

    def basin_tables(self, name: str) -> list[str]:
        return [L.result("basin_table", name, system=s) for s in self.systems(name)]

    # ---------------------------------------------------------------- reuse of identical systems
    # The sweep, continuation and basin jobs of a system of a study case depend on the case only
    # through their params and input files. When all of these equal those of the same system of
    # an earlier case, the later case takes the earlier one's outputs (io.copy_for_case renames
    # their `case` field) instead of recomputing them.

    def _system_job_identity(self, name: str, system: str, rules) -> str:
        """Every param of REUSE_RULES' jobs for ``(name, system)`` (read from ``rules``, so that
        a param added later counts), the case file and the reuse itself aside, and their input
        files with the case's own directory written ``results/<case>/``."""
        from types import SimpleNamespace

        w = SimpleNamespace(case=name, system=system)
        params = {
            f"{rule}.{key}": _without_case_file(value(w) if callable(value) else value)
            for rule in REUSE_RULES
            for key, value in getattr(rules, rule).params.items()
            if key not in ("case_file", "reused_from")
        }
        fit = self.fit_case(name)
        inputs = {key: L.relative_to_case(path, fit) for key, path in
                  {**self.function_inputs(name, system),
                   **self.fit_setup_input(name, system)}.items()}
        return repr((sorted(params.items()), self.fit_settings(name), sorted(inputs.items())))

    def reused_systems(self, rules) -> dict:
        """``{(case, system): earlier case}`` for every system a study case takes from another."""
        if not self.reuse_identical_systems:
            return {}
        if getattr(self, "_reused", None) is None:
            reused, first = {}, {}
            for name in self.cases:
                for system in self.systems(name):
                    identity = self._system_job_identity(name, system, rules)
                    if identity in first:
                        reused[(name, system)] = first[identity]
                    else:
                        first[identity] = name
            self._reused = reused
        return self._reused

    def reused_from(self, name: str, system: str, rules) -> str:
        """The case whose outputs the system's jobs take (``""``: they compute their own)."""
        return self.reused_systems(rules).get((name, system), "")

    # ---------------------------------------------------------------- a robustness variant's job

    def variant_job_files(self, systems) -> tuple[dict, dict]:
        """``(outputs, logs)`` of a variant's job sweeping ``systems``, named by step, at the
        paths the per-step rules use for a case (``{case}`` kept as a wildcard)."""
        outputs, logs = {}, {}
        resolution = self._sweep_resolution(variant=True)
        for system in systems:
            for path in self.sweep_parts("{case}", system, resolution):
                step = f"{Path(path).stem}_{system}"
                outputs[step] = path
                logs[step] = L.part_log(path)
            for kind in ("sweep", "branches", "points", "membership", "validation", "jumps"):
                outputs[f"{kind}_{system}"] = L.result(kind, system=system)
            logs[f"sweep_{system}"] = L.log("sweep", system=system)
            logs[f"continuation_{system}"] = L.log("continuation", system=system)
            outputs |= self.variant_mesh_files("{case}", system)
        for kind in ("summary_csv", "summary_md", "summary_json", "report_md", "report_json"):
            outputs[kind] = L.result(kind)
        logs["summary"] = L.log("summary")
        logs["report"] = L.log("report")
        return outputs, logs

    def variant_mesh_files(self, name: str, system: str) -> dict:
        """A variant job's mesh outcomes per sweep part and traced branches (mesh path only)."""
        if not self.mesh_path:
            return {}
        files = {f"mesh_{Path(path).stem}_{system}": L.part_mesh_file(path)
                 for path in self.sweep_parts(name, system, self._sweep_resolution(True))}
        files[f"traced_{system}"] = L.result("traced", name, system=system)
        return files

    def variant_reference(self, name: str) -> str:
        """The reference variant whose mesh results the variant takes ("": none)."""
        return self.reusing.get(name, "")

    def variant_job_inputs(self, name: str) -> dict:
        """What a variant's job reads: what its systems' functions are built from and the fit
        set-up, the claims, and the reference's tables of the systems it shares."""
        inputs = {"claims": "data/published/claims.yaml",
                  "schema": "workflow/schemas/claims.schema.yaml"}
        own = self.variant_systems(name)
        for system in own:
            inputs.update(self.sweep_inputs(name, system))
            inputs.update(self.fit_setup_input(name, system))
        summary = self.summary_inputs(name)
        for system in set(self.systems(name)) - set(own):
            for kind in ("sweep", "points", "branches", "membership"):
                inputs[f"{kind}_{system}"] = summary[f"{kind}_{system}"]
        reference = self.variant_reference(name)
        for system in own if reference else ():
            for key, path in self.variant_mesh_files(reference, system).items():
                inputs[f"reference_{key}"] = path
        return inputs

    def variant_job_params(self, name: str) -> dict:
        """Per system the variant sweeps, its sweep jobs' params and its continuation's case."""
        systems = self.variant_systems(name)
        return {"sweeps": {s: self.sweep_settings(name, s) for s in systems},
                "orbit_cases": {s: self.orbit_case(name, s) for s in systems}}

    def null_check_inputs(self, base: str) -> dict:
        """The checked null variant's tables (``checked_<name>``) and what its job read, and
        the reference variant's tables and mesh results (``reference_<name>``)."""
        checked = self.null_checked[base]
        reference = design.variant_case_name(base, design.REFERENCE)
        systems = self.variant_systems(checked)
        inputs = self.variant_job_inputs(checked)
        for key, path in self.variant_job_files(systems)[0].items():
            if any(key.endswith(f"_{system}") for system in systems):
                inputs[f"checked_{key}"] = str(path).format(case=checked)
                inputs[f"reference_{key}"] = str(path).format(case=reference)
        return inputs

    def null_check_jobs(self, base: str) -> dict:
        """Per system the checked variant sweeps, what its job passes to run_variant_system."""
        checked = self.null_checked[base]
        return {system: {"settings": self.sweep_settings(checked, system),
                         "case_file": self.case_file(checked),
                         "orbit_case": self.orbit_case(checked, system),
                         "continuation": self.continuation_dict(checked),
                         "sweep_resolution": self.sweep_dict(checked)}
                for system in self.variant_systems(checked)}

    def variant_settings(self, base: str, variant: str) -> dict:
        name = design.variant_case_name(base, variant)
        if name not in self.variants:
            raise ValueError(f"case {base!r} has no robustness variant {variant!r}")
        return {"subset": self.subset,
                "data": design.variant_case_data(self.cases[base], self.variants[name][1])}

    def robustness_reports(self, base: str) -> dict:
        return {"case": self.case_file(base), "extended": self.extended_case_files(base),
                "reports": [L.result("report_json", n)
                            for n in [base, *self.variant_names(base)]]}

    def robustness_settings(self, base: str) -> dict:
        labels = [design.CASE_RUN] + [self.variants[n][1].name for n in self.variant_names(base)]
        return {"labels": labels, "subset": self.subset, "resolution": self.resolution}

    # ---------------------------------------------------------------- maps

    def _map_settings(self, sources: Mapping) -> MapSettings:
        """The resolution's map settings, checked against every case; a problem is blamed on
        where its key was given (a --configfile, --config, else workflow/config.yaml)."""
        key = f"resolutions.{self.resolution}.maps"
        try:
            settings = MapSettings.from_mapping(self.block.get("maps", {}), key)
            for case in self.cases.values():
                if case.settings["studies"]["maps"]:
                    settings.check_case(case, key)
        except MapSettingsError as exc:
            named = re.search(r"key `([^`]+)`", str(exc))
            where = value_source(sources, named.group(1) if named else key, "workflow/config.yaml")
            raise ConfigError(f"{where}: {exc}") from None
        return settings

    @property
    def map_parameters(self) -> str:
        return "|".join(re.escape(axis.parameter) for axis in self.maps.axes)

    def map_values(self, name: str, parameter: str) -> dict:
        """{file-name form: value} of the rows of one map of ``name``."""
        values = axis_values(self.maps.axis(parameter), self.cases[name].parameters[parameter])
        return {value_name(v): v for v in values}

    def map_row_params(self, name: str, parameter: str, value: str) -> dict:
        """Everything a row depends on: the case's data, the row's value, the sweep resolution,
        the Omega points and the orbit settings (a change of any reruns it; nothing else does)."""
        values = self.map_values(name, parameter)
        if value not in values:
            raise ValueError(f"case {name!r} has no map row {parameter}={value}; the rows are "
                             f"{', '.join(values)}")
        axis = self.maps.axis(parameter)
        orbits = {**self.block.get("continuation", {}), **self.maps.continuation}
        return {
            "case": self.cases[name].as_dict(),
            "value": values[value],
            "axis": {"parameter": axis.parameter, "start": axis.start, "stop": axis.stop,
                     "step": axis.step, "modes": list(axis.modes), "orbits": axis.orbits},
            "omega_points": self.maps.omega_points,
            "resolution": self.sweep().as_dict(),
            "orbit_settings": (asdict(OrbitStudySettings.from_mapping(orbits, self.root))
                               if axis.orbits else None),
        }

    def map_row_inputs(self, name: str) -> dict:
        """The case file, the fit set-up (System B's fit domain) and what each system's
        function is built from, as for its sweeps."""
        inputs = {"case": self.case_file(name), "extended": self.extended_case_files(name),
                  "setup": L.result("fit_setup", name)}
        for system in self.cases[name].system_names:
            inputs.update(self.sweep_inputs(name, system))
        return inputs

    def map_rows(self, name: str, parameter: str) -> dict:
        dirs = [L.result("map_row_dir", name, parameter=parameter, value=v)
                for v in self.map_values(name, parameter)]
        return {"rows": [str(L.result_in(d, "row")) for d in dirs],
                "sweeps": [str(L.result_in(d, "sweep", system=s))
                           for d in dirs for s in MAP_SYSTEMS],
                "reports": [str(L.result_in(d, "report_json")) for d in dirs],
                "claims": "data/published/claims.yaml"}

    # ---------------------------------------------------------------- bifurcation curves

    #: The map parameter the bifurcation curves are continued in (with Omega).
    CURVE_PARAMETER = "e_a"

    @property
    def curve_cases(self) -> list[str]:
        """The cases whose e_a map traces orbits: their curves start from the rows' points
        (none when the resolution's maps are switched off)."""
        if not self.maps.enabled or not any(axis.parameter == self.CURVE_PARAMETER and axis.orbits
                   for axis in self.maps.axes):
            return []
        return list(self.map_cases)

    def _curve_row_dirs(self, name: str) -> dict:
        return {v: L.result("map_row_dir", name, parameter=self.CURVE_PARAMETER, value=v)
                for v in self.map_values(name, self.CURVE_PARAMETER)}

    def curves_inputs(self, name: str) -> dict:
        """The case's located points of A and B, each e_a row's row.json (a row's bifurcation
        tables are written by its job before it: map_row declares only what every axis's rows
        write), the verdicts along e_a, and what the rows' systems are built from."""
        return {"case_points": [L.result("points", name, system=s) for s in MAP_SYSTEMS],
                "rows": [str(L.result_in(d, "row")) for d in self._curve_row_dirs(name).values()],
                "verdicts": L.result("map_claims_csv", name, parameter=self.CURVE_PARAMETER),
                **self.map_row_inputs(name)}

    def curves_params(self, name: str) -> dict:
        """The case, each row's located-point, branch and membership tables and its comparison
        summary by e_a, the map's e_a range and the rows' orbit settings."""
        axis = self.maps.axis(self.CURVE_PARAMETER)
        orbits = {**self.block.get("continuation", {}), **self.maps.continuation}
        rows = {v: d for v, d in self._curve_row_dirs(name).items()}
        return {
            "case": self.cases[name].as_dict(),
            "row_points": {v: {s: str(L.result_in(d, "points", system=s)) for s in MAP_SYSTEMS}
                           for v, d in rows.items()},
            "row_branches": {v: {s: str(L.result_in(d, "branches", system=s))
                                 for s in MAP_SYSTEMS} for v, d in rows.items()},
            "row_memberships": {v: {s: str(L.result_in(d, "membership", system=s))
                                    for s in MAP_SYSTEMS} for v, d in rows.items()},
            "row_summaries": {v: str(L.result_in(d, "summary_csv")) for v, d in rows.items()},
            "e_a_range": [axis.start, axis.stop],
            "orbit_settings": asdict(OrbitStudySettings.from_mapping(orbits, self.root)),
        }

    def curves_targets(self, name: str) -> list[str]:
        return [*(L.result(kind, name) for kind in (
            "claim_thresholds", "curves_table", "codim2", "curves_validation")),
            *(path for stem in ("map_A_omega_e_a_curves", "map_B_omega_e_a_curves", "curves_A_B",
                                "claims_vs_e_a_thresholds") for path in L.figures(stem, name))]

    def all_curves_targets(self) -> list[str]:
        return [t for name in self.curve_cases for t in self.curves_targets(name)]

    # ---------------------------------------------------------------- targets

    def claims_targets(self, name: str) -> list[str]:
        return [L.result(kind, name) for kind in (
            "summary_csv", "summary_md", "summary_json", "report_md", "report_json",
            "readme_results", "claims_doc_results")]

    def diagnostics_targets(self, name: str) -> list[str]:
        keys = diagnostics_figure_keys(self.cases[name].settings["diagnostics"])
        return [path for system in self.systems(name) for key in keys
                for path in L.figures(f"diagnostics_{system}_{key}", name)]

    def robustness_targets(self, name: str) -> list[str]:
        if not self.variant_names(name):
            return []
        checks = [L.result("null_check", name)] if name in self.null_checked else []
        return checks + [L.result("robustness_csv", name), L.result("robustness_md", name),
                         *L.figures("claims_robustness", name)]

    def sweep_targets(self, name: str) -> list[str]:
        systems = self.systems(name)
        figures = [f"{kind}_{s}" for kind in ("bifurcation", "lle") for s in systems]
        if {"A", "B"} <= set(systems):
            figures.append("comparison_AB")
        return [L.result("sweep", name, system=s) for s in systems] + [
            L.figure(figure, name, ext) for figure in figures for ext in L.FIGURE_FORMATS]

    def continuation_targets(self, name: str) -> list[str]:
        return [L.result("basins", name)] + [
            path for system in self.systems(name)
            for path in (L.result("branches", name, system=system),
                         L.result("points", name, system=system),
                         L.result("validation", name, system=system),
                         *L.figures(f"continuation_{system}", name))]

    def decomposition_targets(self, name: str) -> list[str]:
        return [L.result(kind, name) for kind in ("decomposition_csv", "decomposition_claims",
                                                  "decomposition_md", "readme_decomposition")
                ] + L.figures("decomposition", name)

    def maps_targets(self, name: str) -> list[str]:
        """Per axis: the map table, the two systems' map figures, the verdict table and figure,
        and the claims report along the axis."""
        out = []
        for axis in self.maps.axes:
            p = axis.parameter
            out += [L.result("map_table", name, parameter=p)]
            out += [path for s in MAP_SYSTEMS for path in L.figures(f"map_{s}_omega_{p}", name)]
            out += [L.result("map_claims_csv", name, parameter=p),
                    *L.figures(f"claims_vs_{p}", name),
                    L.result("map_claims_md", name, parameter=p),
                    L.result("map_claims_json", name, parameter=p)]
        return out

    def all_map_targets(self) -> list[str]:
        return [t for name in self.map_cases for t in self.maps_targets(name)]

    def study_targets(self, name: str) -> list[str]:
        """The tracked targets of one case's own study: its tables, figures, sweeps,
        continuation, basin tables, claims and diagnostics, without the robustness study, the
        maps and the decomposition (the Snakefile's ``paper`` target for the paper case; the
        basin figures, known once the basin tables are, come from ``basin_figures``)."""
        case = self.cases[name]
        return [
            *(L.result(kind, name) for kind in (
                "fit_setup", "table1_csv", "table1_md", "fit_quality_csv", "fit_quality_md",
                "table1_check", "table2_csv", "table2_md")),
            # the fit and System B's polynomial (a case without a system B has no such figure)
            *(L.figures("backlash_functions", name) if "B" in case.fit_domain_systems else []),
            *self.sweep_targets(name),
            *self.continuation_targets(name),
            *(self.claims_targets(name) if case.settings["studies"]["claims"] else []),
            *self.diagnostics_targets(name),
        ]

    def case_targets(self, name: str) -> list[str]:
        """Every tracked target of one case."""
        case = self.cases[name]
        return [
            *self.study_targets(name),
            *self.robustness_targets(name),
            *(self.maps_targets(name) if self.maps.enabled and name in self.map_cases else []),
            *(self.decomposition_targets(name) if "decomposition" in case.settings else []),
        ]

    def all_targets(self) -> list[str]:
        return [t for name in self.cases for t in self.case_targets(name)]
