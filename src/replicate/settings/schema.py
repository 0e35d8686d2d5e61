"""Validating settings against a JSON Schema: every problem, one line each, naming the file (or
the command-line option a value came from), the key as a dotted path, the bad value and what
the schema allows, so that a user can fix the file without reading the schema.

``jsonschema`` is imported on first use, not with this module: importing it costs ~0.1 s, and
most workflow jobs read settings (this module's loaders) without validating anything."""

from __future__ import annotations

import copy
import difflib
import functools
import math
from pathlib import Path
from typing import Any, Mapping

from replicate.settings.errors import raise_problems
from replicate.settings.paths import workflow_root
from replicate.settings.strict_yaml import load_yaml

#: Largest integer a setting may hold: beyond 2**53 a float no longer holds every integer, and
#: no setting needs more (the schemas bound each size far lower).
MAX_INTEGER = 2**53


def load_schema(name: str, root: str | Path | None = None) -> dict:
    """The JSON Schema ``workflow/schemas/<name>.schema.yaml`` as a dict (a fresh copy: callers
    may change it).

    A workflow parse reads the schemas twenty-odd times (each case, each variant, each settings
    block) and the YAML parser is most of its time; a file is parsed once per process and read
    again only when its modification time or size changes."""
    path = workflow_root(root) / "workflow" / "schemas" / f"{name}.schema.yaml"
    try:
        stat = path.stat()
    except OSError:
        return load_yaml(path)  # its own error, naming the file
    return copy.deepcopy(_parsed_schema(str(path), stat.st_mtime_ns, stat.st_size))


@functools.lru_cache(maxsize=64)
def _parsed_schema(path: str, mtime_ns: int, size: int) -> dict:
    return load_yaml(path)


def _key_path(parts) -> str:
    parts = [str(p) for p in parts]
    return ".".join(parts) if parts else "<top level>"


_TYPE_WORDS = {
    "number": "a number",
    "integer": "an integer",
    "string": "text",
    "object": "a mapping of keys to values",
    "array": "a list",
    "boolean": "true or false",
    "null": "empty",
}


def short_repr(value: Any, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def _allowed(error: jsonschema.ValidationError, hints: bool = True) -> str:
    """What the failing schema keyword allows, in words (``hints``: how to write it instead)."""
    v, kw = error.validator_value, error.validator
    if kw == "type":
        types = [v] if isinstance(v, str) else list(v)
        text = "must be " + " or ".join(_TYPE_WORDS.get(t, t) for t in types)
        if hints and isinstance(error.instance, str) and {"number", "integer"} & set(types):
            try:
                float(error.instance)
            except ValueError:
                pass
            else:  # YAML 1.1 reads 1e-3 (no dot) or a quoted number as text
                text += (
                    " (it was read as text; write it unquoted with a decimal point,"
                    f" e.g. {float(error.instance)!r})"
                )
        if hints and "array" in types and isinstance(error.instance, (str, int, float)):
            text += f" (for a single item write [{error.instance}])"
        return text
    words = {
        "enum": lambda: "must be one of " + ", ".join(repr(x) for x in v),
        "const": lambda: f"must be {v!r}",
        "minimum": lambda: f"must be >= {v}",
        "maximum": lambda: f"must be <= {v}",
        "exclusiveMinimum": lambda: f"must be > {v}",
        "exclusiveMaximum": lambda: f"must be < {v}",
        "minLength": lambda: f"must have at least {v} character{'s' if v != 1 else ''}",
        "maxLength": lambda: f"must have at most {v} character{'s' if v != 1 else ''}",
        "minItems": lambda: f"must have at least {v} item{'s' if v != 1 else ''}",
        "maxItems": lambda: f"must have at most {v} item{'s' if v != 1 else ''}",
        "uniqueItems": lambda: "must not repeat items",
        "pattern": lambda: f"must match the pattern {v}",
    }
    return words[kw]() if kw in words else error.message


def _innermost(error: jsonschema.ValidationError) -> tuple[jsonschema.ValidationError, str | None]:
    """The failure that names the real problem, and (for alternatives) what each would allow.

    ``allOf``/``$ref`` wrappers report their innermost failure. For ``oneOf``/``anyOf``: if one
    alternative got further into the value (its failure lies deeper), that one is meant; else
    the value fits none of them and every alternative is listed ("must be 'rest' or a list").
    """
    if not error.context:
        return error, None
    if error.validator in ("oneOf", "anyOf"):
        branches: dict[Any, list] = {}
        for sub in error.context:
            branches.setdefault(sub.relative_schema_path[0], []).append(sub)
        depth = len(list(error.absolute_path))
        deepest = max(error.context, key=lambda e: len(list(e.absolute_path)))
        if len(list(deepest.absolute_path)) > depth:
            return _innermost(deepest)
        words = []
        for subs in branches.values():
            texts = [_allowed(_innermost(e)[0], hints=False) for e in subs]
            words.append(" and ".join(dict.fromkeys(texts)))
        return error, " or ".join(dict.fromkeys(words))
    return _innermost(min(error.context, key=lambda e: len(list(e.absolute_path))))


def _describe(
    error: jsonschema.ValidationError, label: str, allowed: str | None = None, only=None
) -> str:
    parts = list(error.absolute_path)
    key = _key_path(parts)
    where = "at the top level" if not parts else f"under `{key}`"
    prefix = f"{key}." if parts else ""
    if error.validator == "required":
        missing = [k for k in error.validator_value if k not in (error.instance or {})]
        return (
            f"{label}: missing required key(s) {', '.join(f'`{prefix}{k}`' for k in missing)}; "
            f"the keys required {where} are {', '.join(error.validator_value)}"
        )
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(only if only is not None else set(error.instance) - set(allowed), key=str)
        hints = []
        for k in extra:
            close = difflib.get_close_matches(str(k), allowed, n=1)
            hints.append(f"`{prefix}{k}`" + (f" (did you mean `{close[0]}`?)" if close else ""))
        return (
            f"{label}: unknown key(s) {', '.join(hints)}; "
            f"the keys allowed {where} are {', '.join(allowed) or '(none)'}"
        )
    allowed = allowed or _allowed(error)
    return f"{label}: key `{key}` has bad value {short_repr(error.instance)}: {allowed}"


def problems(
    data: Any, schema: Mapping, path: str | Path, sources: Mapping[str, str] | None = None
) -> list[str]:
    """Every way ``data`` breaks ``schema``, one line each: file, key, bad value, what is allowed.

    ``sources`` maps a top-level key to the place its value came from when that is not ``path``
    (e.g. ``--config`` on the command line), so that the message points at what to fix.
    """
    path, sources = Path(path), sources or {}

    def label(parts) -> str:
        # the longest dotted prefix of the key that came from elsewhere, else the file
        for n in range(len(parts), 0, -1):
            where = sources.get(_key_path(parts[:n]))
            if where is not None:
                return where
        return str(path)

    import jsonschema  # on first use (module docstring)

    validator_cls = jsonschema.validators.validator_for(schema)
    validator = validator_cls(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path)))
    leaves = []
    for error in errors:
        # allOf/$ref wrappers report their innermost failure, which names the real keyword
        error, allowed = _innermost(error)
        parts = list(error.absolute_path)
        if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
            # each unknown key is blamed on where it was given (e.g. `--config proflie=paper`)
            known = set(error.schema.get("properties", {}))
            extra = [k for k in error.instance if k not in known]
            for where in dict.fromkeys(label(parts + [k]) for k in extra):
                leaves.append(_describe(error, where, allowed, only=[
                    k for k in extra if label(parts + [k]) == where
                ]))
            continue
        leaves.append(_describe(error, label(parts), allowed))
    for parts, value in _walk(data):
        if isinstance(value, float) and not math.isfinite(value):
            leaves.append(
                f"{label(parts)}: key `{_key_path(parts)}` has bad value {value!r}: "
                "must be a finite number"
            )
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_INTEGER:
            leaves.append(
                f"{label(parts)}: key `{_key_path(parts)}` has bad value "
                f"{short_repr(value, 24)} ({len(str(abs(value)))} digits): must be at most "
                f"{MAX_INTEGER} in magnitude"
            )
    return list(dict.fromkeys(leaves))



def validate(
    data: Any,
    schema: Mapping,
    path: str | Path,
    sources: Mapping[str, str] | None = None,
    what: str = "settings",
) -> None:
    """Validate ``data`` against ``schema``; raise :class:`ConfigError` listing every problem.

    Each line names the file, the key, the bad value and what is allowed.
    """
    raise_problems(what, problems(data, schema, path, sources))


def _walk(data: Any, prefix: tuple = ()):
    if isinstance(data, Mapping):
        for k, v in data.items():
            yield from _walk(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _walk(v, prefix + (i,))
    else:
        yield prefix, data
