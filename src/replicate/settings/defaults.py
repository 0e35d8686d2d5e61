"""The schemas' defaults, the one place each is given, filled into settings once; and the check
that a mapping holds only the fields of the settings dataclass built from it."""

from __future__ import annotations

import copy
import dataclasses
import functools
from pathlib import Path
from typing import Any, Mapping

from replicate.settings.errors import ConfigError
from replicate.settings.paths import workflow_root
from replicate.settings.schema import load_schema, short_repr, validate

def fill_defaults(data: Any, schema: Mapping, root: Mapping | None = None) -> Any:
    """Return a copy of ``data`` with the schema's ``default`` values filled in, recursively."""
    root = schema if root is None else root
    if "$ref" in schema:
        ref = schema["$ref"].removeprefix("#/").split("/")
        target = root
        for part in ref:
            target = target[part]
        return fill_defaults(data, target, root)
    if isinstance(data, list) and isinstance(schema.get("items"), Mapping):
        return [fill_defaults(item, schema["items"], root) for item in data]
    if not isinstance(data, dict):
        return copy.deepcopy(data)
    out = copy.deepcopy(data)
    for key, sub in schema.get("properties", {}).items():
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if key in out:
            out[key] = fill_defaults(out[key], sub, root)
    # the branch of an `if`/`then` that applies (e.g. a backlash function's kind) has defaults too
    for part in schema.get("allOf", ()):
        if "if" in part and "then" in part and _matches(part["if"], out):
            out = fill_defaults(out, part["then"], root)
    return out


def _matches(schema: Mapping, data) -> bool:
    # jsonschema on first use only: importing it costs every job ~0.1 s of its start-up, and
    # most jobs never fill a default under an `if`
    import jsonschema

    return jsonschema.Draft202012Validator(schema).is_valid(data)


def known_settings(cls, settings: Mapping | None, label: str) -> dict:
    """``settings`` as a plain dict, after checking that every key is a field of dataclass ``cls``.

    ``label`` names the settings in the error, e.g. "`classification`".
    """
    settings = dict(settings or {})
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(settings) - known)
    if unknown:
        given = ", ".join(f"`{k}` (value {short_repr(settings[k])})" for k in unknown)
        raise ValueError(f"{label} has unknown key(s) {given}; allowed keys are {sorted(known)}")
    return settings


def settings_defaults(definition: str, root: str | Path | None = None) -> dict:
    """The defaults of the workflow settings' block ``definition`` (a ``$defs`` name of
    ``workflow/schemas/config.schema.yaml``, e.g. ``sweep_resolution``, ``continuation``): the
    one place they are given."""
    return copy.deepcopy(_settings_defaults(definition, workflow_root(root)))


@functools.lru_cache(maxsize=8)
def _settings_defaults(definition: str, root: Path) -> dict:
    # read once per workflow directory: every sweep and continuation job's params are built from it
    properties = load_schema("config", root)["$defs"][definition]["properties"]
    missing = sorted(key for key, sub in properties.items() if "default" not in sub)
    if missing:  # a dataclass built from these would fail with a bare TypeError instead
        raise ConfigError(f"workflow/schemas/config.schema.yaml: `$defs.{definition}` gives no "
                          f"default for {missing}; every property of it needs one")
    return {key: sub["default"] for key, sub in properties.items()}


def check_settings(definition: str, settings: Mapping, label: str,
                   root: str | Path | None = None) -> None:
    """Raise :class:`ConfigError` unless ``settings`` satisfy ``$defs.<definition>`` of the
    workflow-settings schema; each line of the message names ``label``, the key, its bad value and
    what is allowed (:func:`problems`)."""
    validate(dict(settings), _definition_schema(definition, workflow_root(root)), label,
             what=label)


@functools.lru_cache(maxsize=8)
def _definition_schema(definition: str, root: Path) -> dict:
    # read once per workflow directory: the workflow builds settings for every job
    defs = load_schema("config", root)["$defs"]
    return {"$defs": defs, "$ref": f"#/$defs/{definition}"}


def case_defaults(section: str, root: str | Path | None = None) -> dict:
    """The defaults of the case-file section ``section`` (dotted, e.g. ``sweep.classification``),
    from ``workflow/schemas/case.schema.yaml`` (the one place they are given)."""
    return copy.deepcopy(_case_defaults(section, workflow_root(root)))


@functools.lru_cache(maxsize=16)
def _case_defaults(section: str, root: Path) -> dict:
    schema = load_schema("case", root)
    for part in section.split("."):
        schema = schema["properties"][part]
    return {key: sub["default"] for key, sub in schema["properties"].items() if "default" in sub}
