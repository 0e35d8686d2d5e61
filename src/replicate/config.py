"""Loading and validating study cases and workflow settings.

A case file (``data/cases/<case>.yaml``) and the workflow settings (``workflow/config.yaml``) are
validated against the JSON Schemas in ``workflow/schemas/`` before anything runs. Errors name the
file, the key (as a dotted path), the bad value and what the schema allows, so that a user can fix
the file without reading the schema.

The validated case becomes one frozen :class:`Case`: the merged non-dimensional parameters
(published values from ``data/published/parameters.yaml`` with the case's overrides, plus the
unstated ones the case chose), and the case's backlash and fit settings.
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import jsonschema
import yaml

#: Repository root of the installed checkout: ``src/replicate/config.py`` -> three levels up.
#: Functions take a ``root`` so that a copy of the workflow elsewhere uses its own files.
REPO_ROOT = Path(__file__).resolve().parents[2]


def workflow_root(root: str | Path | None = None) -> Path:
    """The workflow directory holding ``data/`` and ``workflow/`` (default: this checkout)."""
    return Path(root).resolve() if root is not None else REPO_ROOT


class ConfigError(ValueError):
    """An invalid case or workflow-settings file; the message says where and why."""


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning syntax errors into a :class:`ConfigError` naming the file."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: file not found")
    try:
        with path.open() as handle:
            data = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"{path}: YAML syntax error{where}: {problem}") from None
    return {} if data is None else data


def load_schema(name: str, root: str | Path | None = None) -> dict:
    """The JSON Schema ``workflow/schemas/<name>.schema.yaml`` as a dict."""
    return load_yaml(workflow_root(root) / "workflow" / "schemas" / f"{name}.schema.yaml")


def _key_path(error: jsonschema.ValidationError) -> str:
    parts = [str(p) for p in error.absolute_path]
    return ".".join(parts) if parts else "<top level>"


def _allowed(error: jsonschema.ValidationError) -> str:
    """What the failing schema keyword allows, in words."""
    v, kw = error.validator_value, error.validator
    words = {
        "type": lambda: f"must be of type {v if isinstance(v, str) else ' or '.join(v)}",
        "enum": lambda: "must be one of " + ", ".join(repr(x) for x in v),
        "minimum": lambda: f"must be >= {v}",
        "maximum": lambda: f"must be <= {v}",
        "exclusiveMinimum": lambda: f"must be > {v}",
        "exclusiveMaximum": lambda: f"must be < {v}",
        "minLength": lambda: f"must have at least {v} characters",
        "minItems": lambda: f"must have at least {v} items",
        "uniqueItems": lambda: "must not repeat items",
        "pattern": lambda: f"must match the pattern {v}",
    }
    return words[kw]() if kw in words else error.message


def _describe(error: jsonschema.ValidationError, path: Path) -> str:
    key = _key_path(error)
    if error.validator == "required":
        missing = [k for k in error.validator_value if k not in (error.instance or {})]
        where = "at the top level" if key == "<top level>" else f"under `{key}`"
        return f"{path}: missing required key(s) {', '.join(map(repr, missing))} {where}"
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(allowed))
        where = "at the top level" if key == "<top level>" else f"under `{key}`"
        return (
            f"{path}: unknown key(s) {', '.join(map(repr, extra))} {where}; "
            f"allowed keys are {', '.join(allowed)}"
        )
    return f"{path}: key `{key}` has bad value {error.instance!r}: {_allowed(error)}"


def validate(data: Any, schema: Mapping, path: str | Path) -> None:
    """Validate ``data`` against ``schema``; raise :class:`ConfigError` listing every problem.

    Each line names the file, the key, the bad value and what is allowed.
    """
    path = Path(path)
    validator_cls = jsonschema.validators.validator_for(schema)
    validator = validator_cls(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path)))
    leaves = []
    for error in errors:
        # allOf/$ref wrappers report their innermost failure, which names the real keyword
        while error.context:
            error = min(error.context, key=lambda e: len(list(e.absolute_path)))
        leaves.append(_describe(error, path))
    for key, value in _walk(data):
        if isinstance(value, float) and not math.isfinite(value):
            leaves.append(f"{path}: key `{key}` has bad value {value!r}: must be a finite number")
    if leaves:
        raise ConfigError("invalid settings:\n  " + "\n  ".join(dict.fromkeys(leaves)))


def _walk(data: Any, prefix: str = ""):
    if isinstance(data, Mapping):
        for k, v in data.items():
            yield from _walk(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _walk(v, f"{prefix}.{i}")
    else:
        yield prefix, data


def fill_defaults(data: Any, schema: Mapping, root: Mapping | None = None) -> Any:
    """Return a copy of ``data`` with the schema's ``default`` values filled in, recursively."""
    root = schema if root is None else root
    if "$ref" in schema:
        ref = schema["$ref"].removeprefix("#/").split("/")
        target = root
        for part in ref:
            target = target[part]
        return fill_defaults(data, target, root)
    if not isinstance(data, dict) or "properties" not in schema:
        return copy.deepcopy(data)
    out = copy.deepcopy(data)
    for key, sub in schema["properties"].items():
        if key not in out and "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
        if key in out:
            out[key] = fill_defaults(out[key], sub, root)
    return out


def _freeze(value: Any) -> Any:
    if isinstance(value, Mapping):
        return MappingProxyType({k: _freeze(v) for k, v in value.items()})
    if isinstance(value, list):
        return tuple(_freeze(v) for v in value)
    return value


def _thaw(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [_thaw(v) for v in value]
    return value


@dataclass(frozen=True)
class PublishedParameter:
    name: str
    value: float
    symbol: str
    description: str


def load_published_parameters(root: str | Path | None = None) -> dict[str, PublishedParameter]:
    """The paper's parameter table, from ``data/published/parameters.yaml``."""
    path = workflow_root(root) / "data" / "published" / "parameters.yaml"
    raw = load_yaml(path)["parameters"]
    return {
        name: PublishedParameter(name, float(p["value"]), p["symbol"], p["description"])
        for name, p in raw.items()
    }


@dataclass(frozen=True)
class Case:
    """A validated study case.

    ``parameters`` maps every non-dimensional model parameter to its value: the published ones
    (with any override) and the unstated ones. ``settings`` is the whole validated case file with
    defaults filled in, read-only.
    """

    name: str
    path: Path
    parameters: Mapping[str, float]
    settings: Mapping[str, Any]
    published: Mapping[str, PublishedParameter] = field(repr=False)

    @property
    def overridden(self) -> frozenset[str]:
        return frozenset(self.settings["published_overrides"])

    def reason(self, name: str) -> str:
        """Why the project chose the value of an unstated parameter."""
        return self.settings["unstated"][name]["reason"]

    def as_dict(self) -> dict:
        """Plain, JSON-serialisable copy of the validated settings (for provenance records)."""
        return _thaw(self.settings)

    def fingerprint(self) -> str:
        return json.dumps(self.as_dict(), sort_keys=True)


def load_case(path: str | Path, root: str | Path | None = None) -> Case:
    """Load, validate and freeze the case file at ``path``.

    ``root`` is the workflow directory whose schemas and published data apply (default: this
    checkout).
    """
    path = Path(path)
    data = load_yaml(path)
    schema = load_schema("case", root)
    validate(data, schema, path)
    data = fill_defaults(data, schema)
    published = load_published_parameters(root)
    parameters = {name: p.value for name, p in published.items()}
    parameters.update({k: float(v) for k, v in data["published_overrides"].items()})
    parameters.update({k: float(v["value"]) for k, v in data["unstated"].items()})
    fit = data["fit"]
    if fit["half_widths"]["stop"] < fit["half_widths"]["start"]:
        raise ConfigError(
            f"{path}: key `fit.half_widths.stop` has bad value {fit['half_widths']['stop']!r}: "
            f"must be >= fit.half_widths.start ({fit['half_widths']['start']!r})"
        )
    return Case(
        name=path.stem,
        path=path,
        parameters=MappingProxyType(parameters),
        settings=_freeze(data),
        published=MappingProxyType(published),
    )


def load_workflow_config(
    data: Mapping | None = None, path: str | Path | None = None, root: str | Path | None = None
) -> dict:
    """Validate the workflow settings (already loaded as ``data``, or read from ``path``).

    Also checks that every listed case has a file in ``data/cases/``.
    """
    root = workflow_root(root)
    path = Path(path) if path else root / "workflow" / "config.yaml"
    if data is None:
        data = load_yaml(path)
    data = _thaw(data)
    schema = load_schema("config", root)
    validate(data, schema, path)
    data = fill_defaults(data, schema)
    cases_dir = root / "data" / "cases"
    missing = [c for c in data["cases"] if not (cases_dir / f"{c}.yaml").is_file()]
    if missing:
        raise ConfigError(
            f"{path}: key `cases` has bad value {missing!r}: each case must be a file "
            f"data/cases/<name>.yaml; available cases are "
            + ", ".join(sorted(p.stem for p in cases_dir.glob("*.yaml")))
        )
    return data
