"""Loading the workflow settings: :mod:`replicate.settings.workflow`, with the checks of each
resolved resolution that build its sweep and continuation settings as the jobs will (what the
schema cannot state), once, when the workflow or the command line loads them."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Mapping

from replicate.orbits.analysis import OrbitStudySettings
from replicate.settings import workflow as _settings
from replicate.settings.workflow import value_source
from replicate.sweep import SweepResolution


def _resolution_checks(chain: list, block: Mapping, path: Path, sources: Mapping) -> list[str]:
    """What the schema cannot check of one resolved resolution (with its robustness overrides):
    its sweep settings (:class:`replicate.sweep.SweepResolution`) and continuation settings
    (:class:`replicate.orbits.analysis.OrbitStudySettings`) as the jobs will build them."""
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
