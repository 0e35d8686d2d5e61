"""Loading the workflow settings: :mod:`replicate.settings.workflow`, with the checks of each
resolved resolution that build its sweep and continuation settings as the jobs will (what the
schema cannot state), once, when the workflow or the command line loads them."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Mapping

from replicate.analysis.orbits.tracing import OrbitStudySettings
from replicate.settings import workflow as _settings
from replicate.settings.errors import ConfigError
from replicate.settings.workflow import DEPRECATED_KEYS, value_source

__all__ = ["ConfigError", "DEPRECATED_KEYS", "command_line_sources", "load_run",
           "load_workflow_config", "resolve_settings"]
from replicate.analysis.sweep import SweepResolution


def _resolution_checks(chain: list, block: Mapping, path: Path, sources: Mapping) -> list[str]:
    """What the schema cannot check of one resolved resolution (with its robustness overrides):
    its sweep settings (:class:`replicate.analysis.sweep.SweepResolution`) and continuation settings
    (:class:`replicate.analysis.orbits.tracing.OrbitStudySettings`) as the jobs will build them."""
    name, robustness = chain[0], block["robustness"]
    inherited = f" (with what it inherits from {', '.join(chain[1:])})" if chain[1:] else ""
    checks = [
        ("sweep", SweepResolution.from_mapping, block["sweep"]),
        ("robustness.sweep", SweepResolution.from_mapping,
         {**block["sweep"], **robustness["sweep"]}),
        ("continuation", OrbitStudySettings.from_mapping, block["continuation"]),
        ("robustness.continuation", OrbitStudySettings.from_mapping,
         {**block["continuation"], **robustness["continuation"]}),
        ("maps.continuation", OrbitStudySettings.from_mapping,
         {**block["continuation"], **block["maps"]["continuation"]}),
    ]
    leaves = []
    for part, build, settings in checks:
        key = f"resolutions.{name}.{part}"
        try:
            build(settings)
        except ValueError as exc:
            leaves.append(f"{value_source(sources, key, path)}: key `{key}`{inherited} is invalid: {exc}")
    return leaves


def resolve_settings(
    data: Mapping, path: str | Path, root: str | Path | None = None,
    sources: Mapping[str, str] | None = None,
) -> tuple[dict, list[str]]:
    """:func:`replicate.settings.workflow.resolve_settings` with each resolution checked."""
    return _settings.resolve_settings(data, path, root, sources, _resolution_checks)


#: :func:`replicate.settings.workflow.load_workflow_config` (same arguments) with each
#: resolution's sweep and continuation settings checked.
load_workflow_config = functools.partial(_settings.load_workflow_config,
                                         resolution_problems=_resolution_checks)


def _leaf_keys(data, prefix=()):
    """Dotted paths of every leaf of a nested mapping (a mapping's own path if it is empty)."""
    if isinstance(data, Mapping) and data:
        for key, value in data.items():
            yield from _leaf_keys(value, prefix + (str(key),))
    elif prefix:
        yield ".".join(prefix)


def command_line_sources(configfiles, config: Mapping) -> dict[str, str]:
    """Settings given on the command line, mapped (by dotted key) to where they came from
    (``configfiles``: each ``--configfile``; ``config``: the ``--config`` items). Each
    --configfile is read again with the workflow's own YAML loader, which refuses what
    Snakemake's takes silently (a key given twice, an alias bomb), naming the file; raises
    :class:`~replicate.settings.errors.ConfigError` listing every such file."""
    from replicate.settings.strict_yaml import load_yaml

    sources, problems = {}, []
    for path in configfiles:
        try:
            data = load_yaml(path)
        except ConfigError as exc:
            problems.append(f"--configfile {exc}")
            continue
        for key in _leaf_keys(data):
            sources[key] = f"--configfile {path}"
    for key, value in config.items():
        for sub in _leaf_keys({key: value}):
            sources[sub] = f"--config {key}={value}"
        sources[str(key)] = f"--config {key}={value}"
    if problems:
        raise ConfigError("\n".join(problems))
    return sources


def load_run(config: Mapping, root: Path, sources: Mapping[str, str], notes: list):
    """Validate everything a run reads, once, before any job: the workflow settings (resolved:
    each resolution with its `extends` chain applied and every default filled in), every case
    of ``cases`` (``data/cases/<name>.yaml``), the claims and the systems they name against each
    case that judges them. Returns ``(settings, cases)``; ``notes`` receives the deprecation
    notes; raises one :class:`~replicate.settings.errors.ConfigError` listing every problem."""
    from replicate.physics.case_loading import load_case
    from replicate.results.claims import case_system_problems, load_claims

    settings = load_workflow_config(config, root=root, sources=sources, notes=notes)
    cases, problems = {}, []
    for name in settings["cases"]:
        try:
            cases[name] = load_case(Path(root) / "data" / "cases" / f"{name}.yaml", root=root)
        except ConfigError as exc:
            problems.append(str(exc))
    try:
        claims = load_claims(root=root)
    except ConfigError as exc:
        problems.append(str(exc))
    else:
        for case in cases.values():
            if case.settings["studies"]["claims"]:
                problems += case_system_problems(claims, case)
    if problems:
        raise ConfigError("\n".join(problems))
    return settings, cases
