"""Loading a study case: its file validated (:mod:`replicate.settings.case`), then the rules of
its ``systems``, ``studies`` and ``decomposition`` that need the physics to state (each backlash
function built, the rest state where a function is the polynomial), once, into a frozen
:class:`~replicate.settings.case.Case`.

It sits on top of the physics layer, not in :mod:`replicate.study`, because the analysis job
entry points (sweeps, orbits, maps, robustness variants) load their case files themselves.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from replicate.physics import backlash_family
from replicate.physics.model import polynomial_rest_displacement, static_rest_displacement
from replicate.settings.case import (
    RESERVED_SYSTEM_NAMES,
    Case,
    case_problems,
    case_systems,
    extended_case,
    extended_sources,
    is_fitted,
)
from replicate.settings.defaults import fill_defaults
from replicate.settings.errors import raise_problems
from replicate.settings.frozen import freeze, thaw
from replicate.settings.paths import workflow_root
from replicate.settings.published import load_published_parameters
from replicate.settings.schema import load_schema, short_repr, validate
from replicate.settings.strict_yaml import load_yaml


def _system_checks(data: Mapping, path: Path, parameters: Mapping, root: Path) -> list[str]:
    """Rules of the `systems`, `studies` and `decomposition` keys that a JSON Schema cannot
    state: names once, a system's `b` the case's, each function buildable (a table readable and
    monotone, corners that do not overlap), the decomposition naming the case's systems."""
    b = parameters["b"]
    leaves = []
    systems = case_systems(data)
    names = [entry["name"] for entry in systems]
    folded = [name.lower() for name in names]
    for i, entry in enumerate(systems):
        where = f"systems.{i}"
        if entry["name"] in RESERVED_SYSTEM_NAMES:
            leaves.append(
                f"{path}: key `{where}.name` has bad value {entry['name']!r}: the summary and "
                f"its tables use that name themselves; not one of {', '.join(RESERVED_SYSTEM_NAMES)}"
            )
        if folded.index(folded[i]) != i:
            leaves.append(
                f"{path}: key `{where}.name` has bad value {entry['name']!r}: that name is "
                f"already systems.{folded.index(folded[i])}'s (names that differ only in case "
                "would share their result files on a case-insensitive file system); each "
                "system needs its own"
            )
        function = dict(entry["backlash"])
        if "b" in function and not math.isclose(function["b"], b, rel_tol=0, abs_tol=1e-12):
            leaves.append(
                f"{path}: key `{where}.backlash.b` has bad value {function['b']!r}: it must be "
                f"the case's half backlash b = {b!r} (the model's event surfaces are D = -/+ b)"
            )
            continue
        if is_fitted(function):
            continue  # this workflow's fit: built by its job (checked by the fit and Table 1)
        try:
            built = backlash_family.from_mapping(function, b=b, root=root)
        except ValueError as exc:
            # the key the kind's check is about: its table file, its corner width
            sub = {"tabulated": "table", "smoothed_dead_zone": "epsilon"}.get(function["kind"])
            key, value = (f"{where}.backlash.{sub}", function[sub]) if sub else (
                f"{where}.backlash", function)
            leaves.append(f"{path}: key `{key}` has bad value {short_repr(value)}: {exc}")
            continue
        edge = getattr(built, "linear_beyond", 0.0)
        if edge:
            # the rest state (the sweeps' start) must lie where the function is the polynomial
            try:
                d_star = polynomial_rest_displacement(built.coefficients, parameters)
            except ValueError as exc:
                d_star, why = None, str(exc)
            if d_star is None or abs(d_star) >= edge:
                why = why if d_star is None else (
                    f"the loaded rest displacement D* = {d_star:.6g} lies beyond it, where the "
                    "function is no longer the polynomial")
                leaves.append(f"{path}: key `{where}.backlash.linear_beyond` has bad value "
                              f"{edge!r}: {why}; it must be > |D*|")
            continue
        # every sweep and orbit starts from the loaded static equilibrium: a function without
        # one (a flat table, a polynomial of negative slope) could not run a single point
        try:
            static_rest_displacement(built, parameters)
        except ValueError as exc:
            leaves.append(f"{path}: key `{where}.backlash` has bad value {short_repr(function)}: "
                          f"{exc}; a system needs a loaded static equilibrium k33 f(D*) = f_m "
                          "(its sweeps start there)")
    studies = data.get("studies", {})
    for study, what in (("robustness", "the robustness study's variant jobs"),
                        ("maps", "the two-parameter maps' row jobs")):
        if studies.get(study, True) and names != ["A", "B"]:
            leaves.append(
                f"{path}: key `studies.{study}` has bad value True: {what} are written for the "
                f"paper's two systems A and B, and this case has {', '.join(names)}; set "
                f"`studies.{study}: false`"
            )
    decomposition = data.get("decomposition")
    if decomposition:
        refs = [("decomposition.reference", decomposition["reference"]),
                ("decomposition.target", decomposition["target"])]
        for j, factor in enumerate(decomposition["factors"]):
            refs += [(f"decomposition.factors[{j}].from", factor["from"]),
                     (f"decomposition.factors[{j}].to", factor["to"])]
        for key, value in refs:
            if value not in names:
                leaves.append(f"{path}: key `{key}` has bad value {value!r}: must be one of the "
                              f"case's systems ({', '.join(names)})")
        factor_names = [f["name"] for f in decomposition["factors"]]
        for name in sorted({n for n in factor_names if factor_names.count(n) > 1}):
            leaves.append(f"{path}: key `decomposition.factors` names the factor {name!r} twice")
        # the decomposition table has a column per system and per factor beside its fixed ones:
        # one namespace, so a factor named like either would overwrite that column
        for j, name in enumerate(factor_names):
            if name in RESERVED_SYSTEM_NAMES or name in names:
                what = "a system of the case" if name in names else "a fixed column of the table"
                leaves.append(
                    f"{path}: key `decomposition.factors[{j}].name` has bad value {name!r}: it is "
                    f"{what}, and decomposition.csv holds one column per system and per factor "
                    f"beside its own ({', '.join(RESERVED_SYSTEM_NAMES)}); choose another name"
                )
    return leaves


def fitted_system_problems(check: Mapping, fit_results) -> list[str]:
    """The rest-state rule of :func:`load_case` for the systems whose polynomial is this
    workflow's fit, which the case's loading cannot build: checked by the first job that knows
    the fit (``table1_check``), before any sweep of them. ``check``: ``case_file``, ``systems``
    {name: {``key``: the case file's key of its function, ``backlash``: the function}},
    ``parameters`` (``f_m``, ``k33``, ``b``); ``fit_results``: the fit table (or {order:
    coefficients})."""
    leaves = []
    parameters = check["parameters"]
    for name, system in check["systems"].items():
        function = dict(system["backlash"])
        try:
            built = backlash_family.from_mapping(function, b=parameters["b"],
                                                 fit_results=fit_results)
            static_rest_displacement(built, parameters)
        except ValueError as exc:
            leaves.append(f"{check['case_file']}: key `{system['key']}` (system {name}, the fit of "
                          f"order {function.get('order')}): {exc}; a system needs a loaded static "
                          "equilibrium k33 f(D*) = f_m (its sweeps start there)")
    return leaves


def _as_written_problems(data: Mapping, path: Path) -> list[str]:
    """Rules about what the case file (with the files it extends) gives, before the schema's
    defaults fill it in."""
    leaves = []
    if "systems" in data and "backlash" in data:
        leaves.append(
            f"{path}: key `backlash` has bad value {short_repr(data['backlash'])}: a case with "
            "a `systems` list gives each system's function there, not under `backlash` (one "
            "inherited through `extends` is dropped with `backlash: null`)"
        )
    for i, entry in enumerate(data.get("systems", ())):
        function = entry.get("backlash", {})
        if (function.get("kind") == "polynomial" and "order" in function
                and not isinstance(function.get("coefficients", "published"), str)):
            leaves.append(
                f"{path}: key `systems.{i}.backlash.order` has bad value {function['order']!r}: "
                "`order` chooses the fit of `coefficients: fitted`; listed coefficients give "
                "their order themselves, so remove it"
            )
    return leaves


def load_case(
    path: str | Path,
    root: str | Path | None = None,
    *,
    data: Mapping | None = None,
    name: str | None = None,
) -> Case:
    """Load, validate and freeze the case file at ``path``.

    ``root`` is the workflow directory whose schemas and published data apply (default: this
    checkout). Raises :class:`~replicate.settings.errors.ConfigError` listing every problem of the
    file. ``data`` (the file's content, already read) and ``name`` (default: the file stem) serve
    derived cases such as the robustness variants, whose file is written by a rule from the same
    data.
    """
    path = Path(path)
    given = data is None
    data = load_yaml(path) if given else thaw(data)
    extends = isinstance(data, dict) and "extends" in data
    data = extended_case(data, path)
    schema = load_schema("case", root)
    # a key the case inherits through `extends` is blamed on the file that gives it
    sources = extended_sources(path) if extends and given else None
    validate(data, schema, path, sources=sources, what="study case")
    # every problem past the schema is reported at once: what only the file as written shows
    # (before the defaults fill it), the cross-checks, and the rules that build the physics
    leaves = _as_written_problems(data, path)
    data = fill_defaults(data, schema)
    if "systems" in data:
        data.pop("backlash", None)  # the schema's default for the paper's System B: not this case's
    leaves += case_problems(data, path)
    published = load_published_parameters(root)
    parameters = {name: p.value for name, p in published.items()}
    parameters.update({k: float(v) for k, v in data["published_overrides"].items()})
    parameters.update({k: float(v["value"]) for k, v in data["unstated"].items()})
    leaves += _system_checks(data, path, parameters, workflow_root(root))
    raise_problems("study case", leaves)
    return Case(
        name=path.stem if name is None else name,
        path=path,
        parameters=MappingProxyType(parameters),
        settings=freeze(data),
        published=MappingProxyType(published),
    )
