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
import dataclasses
import difflib
import functools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import jsonschema
import yaml

_THIS_FILE = Path(__file__).resolve()
#: Repository root when the package runs from a checkout (``src/replicate/config.py`` -> three
#: levels up; an editable install). In an installed copy this path means nothing: use
#: :func:`workflow_root`. Functions take a ``root`` so that a copy of the workflow elsewhere uses
#: its own files.
REPO_ROOT = _THIS_FILE.parents[2]
#: An installed (non-editable) package carries a copy of the files it reads -- ``data/published/``,
#: ``workflow/schemas/`` and ``workflow/config.yaml`` -- under ``replicate/_data/`` with the same
#: layout, copied from the checkout when the wheel is built (``setup.py``); the checkout's files
#: stay the one source.
PACKAGED_ROOT = _THIS_FILE.parent / "_data"


def is_checkout(root: Path = REPO_ROOT) -> bool:
    """Whether ``root`` is the repository this package runs from (its ``src/replicate``)."""
    here = root / "src" / "replicate" / "config.py"
    return here.is_file() and here.resolve() == _THIS_FILE and (root / "workflow" / "schemas").is_dir()


def default_root() -> Path:
    """The checkout this package runs from, else the package's own copy of its data.

    Raises :class:`ConfigError` if neither exists (a package built without its data, e.g. by a
    tool that skipped ``setup.py``'s build step), instead of reading files from a wrong place.
    """
    if is_checkout(REPO_ROOT):
        return REPO_ROOT
    if (PACKAGED_ROOT / "workflow" / "schemas").is_dir() and (PACKAGED_ROOT / "data" / "published").is_dir():
        return PACKAGED_ROOT
    raise ConfigError(
        f"the replicate package at {_THIS_FILE.parent} is neither a checkout of the repository "
        f"nor an installed package with its data ({PACKAGED_ROOT} is missing); install it with "
        "`pip install .` (or `pip install -e .`) from the repository, whose build copies "
        "data/published/ and workflow/schemas/ into the package"
    )


def workflow_root(root: str | Path | None = None) -> Path:
    """The workflow directory holding ``data/`` and ``workflow/``: ``root``, or by default this
    checkout (editable install) or the installed package's copy (:func:`default_root`)."""
    return Path(root).resolve() if root is not None else default_root()


class ConfigError(ValueError):
    """An invalid case or workflow-settings file; the message says where and why."""


#: Most values a settings file may hold once YAML aliases (``*name``) are expanded: the
#: shipped files hold a few hundred; an alias bomb (anchors nesting anchors) billions, which every
#: later walk over the data (validation, defaults, hashing) would visit.
MAX_YAML_VALUES = 100_000

#: Largest size in bytes of a settings file (the shipped ones are a few kB).
MAX_YAML_BYTES = 1_000_000

#: Most candidate fit half-widths ``fit.half_widths`` may give (the paper case: 51).
MAX_FIT_HALF_WIDTHS = 1000

#: Largest integer a setting may hold: beyond 2**53 a float no longer holds every integer, and
#: no setting needs more (the schemas bound each size far lower).
MAX_INTEGER = 2**53


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key given twice in one mapping (PyYAML keeps the last silently)
    and a document that expands to more than :data:`MAX_YAML_VALUES` values."""

    def construct_document(self, node):
        _check_expanded_size(node)
        return super().construct_document(node)


def _check_expanded_size(root: yaml.Node) -> None:
    """Count the values of ``root`` as if every alias were expanded, without expanding it (each
    node's count is computed once); refuse a recursive alias, which no setting needs."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise yaml.constructor.ConstructorError(
                None, None, "an alias refers to a value that contains it (a recursive alias)",
                node.start_mark,
            )
        active.add(key)
        total = 1
        if isinstance(node, yaml.SequenceNode):
            total += sum(size(child) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total += sum(size(k) + size(v) for k, v in node.value)
        active.discard(key)
        sizes[key] = total
        if total > MAX_YAML_VALUES:
            raise yaml.constructor.ConstructorError(
                None, None,
                f"the document expands to more than {MAX_YAML_VALUES} values once its aliases "
                "(*name) are expanded; a settings file needs far fewer (an alias bomb?)",
                node.start_mark,
            )
        return total

    size(root)


_MERGE_TAG = "tag:yaml.org,2002:merge"


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == _MERGE_TAG:
            continue  # a merge key `<<: *base`: its keys may be overridden here, by design
        key = loader.construct_object(key_node, deep=deep)
        try:
            repeated = key in seen
        except TypeError:  # an unhashable key (a list or mapping as key): PyYAML says so below
            break
        if repeated:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"key {key!r} is given twice (first on line {seen[key] + 1}); give each key once",
                key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _remedy(path: Path) -> str:
    # A settings file under results/ was written by the workflow (a robustness variant's case).
    if "results" in path.parts:
        from replicate.io import rebuild_hint

        return f"; {rebuild_hint(path)}"
    return ""


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning every failure into a :class:`ConfigError` naming the file: not a
    file, too large, not UTF-8 text, a syntax error, a key given twice, an alias bomb."""
    path = Path(path)
    try:
        if not path.is_file():
            what = "a directory, not a file" if path.is_dir() else (
                "a symbolic link to a missing file" if path.is_symlink() else "file not found"
            )
            raise ConfigError(f"{path}: {what}")
        size = path.stat().st_size
        if size > MAX_YAML_BYTES:
            raise ConfigError(
                f"{path}: {size} bytes; a settings file must be at most {MAX_YAML_BYTES} bytes"
            )
        raw = path.read_bytes()
    except OSError as exc:  # e.g. a name too long for the file system, no permission
        raise ConfigError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        hint = " (it looks like UTF-16: save it as UTF-8)" if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else ""
        raise ConfigError(
            f"{path}: not UTF-8 text (byte {exc.start} is 0x{raw[exc.start]:02x}){hint}; the file "
            f"must be YAML text in UTF-8{_remedy(path)}"
        ) from None
    try:
        data = yaml.load(text, Loader=_StrictLoader)
    except ValueError as exc:  # an integer of thousands of digits (Python's conversion limit)
        raise ConfigError(f"{path}: a value cannot be read: {exc}; fix the file") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        snippet = ""
        if mark is not None:
            lines = text.splitlines()
            if mark.line < len(lines) and len(lines[mark.line]) <= 200:
                snippet = f"\n    {lines[mark.line]}\n    {' ' * mark.column}^"
        if isinstance(exc, yaml.constructor.ConstructorError):
            kind, rule = "YAML error", ""
        else:
            kind, rule = "YAML syntax error", "; the file must be valid YAML"
        raise ConfigError(f"{path}: {kind}{where}: {problem}{rule}{_remedy(path)}{snippet}") from None
    return {} if data is None else data


def load_schema(name: str, root: str | Path | None = None) -> dict:
    """The JSON Schema ``workflow/schemas/<name>.schema.yaml`` as a dict."""
    return load_yaml(workflow_root(root) / "workflow" / "schemas" / f"{name}.schema.yaml")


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


def _short_repr(value: Any, limit: int = 80) -> str:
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
    return f"{label}: key `{key}` has bad value {_short_repr(error.instance)}: {allowed}"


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
                f"{_short_repr(value, 24)} ({len(str(abs(value)))} digits): must be at most "
                f"{MAX_INTEGER} in magnitude"
            )
    return list(dict.fromkeys(leaves))


def _raise(what: str, leaves: list[str]) -> None:
    if leaves:
        count = f"{len(leaves)} problem{'s' if len(leaves) != 1 else ''}"
        raise ConfigError(f"invalid {what} ({count}):\n  " + "\n  ".join(leaves))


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
    _raise(what, problems(data, schema, path, sources))


def _walk(data: Any, prefix: tuple = ()):
    if isinstance(data, Mapping):
        for k, v in data.items():
            yield from _walk(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _walk(v, prefix + (i,))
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
        if "if" in part and "then" in part and jsonschema.Draft202012Validator(part["if"]).is_valid(out):
            out = fill_defaults(out, part["then"], root)
    return out


def known_settings(cls, settings: Mapping | None, label: str) -> dict:
    """``settings`` as a plain dict, after checking that every key is a field of dataclass ``cls``.

    ``label`` names the settings in the error, e.g. "`classification`".
    """
    settings = dict(settings or {})
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(settings) - known)
    if unknown:
        given = ", ".join(f"`{k}` (value {_short_repr(settings[k])})" for k in unknown)
        raise ValueError(f"{label} has unknown key(s) {given}; allowed keys are {sorted(known)}")
    return settings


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

    @property
    def systems(self) -> tuple[dict, ...]:
        """The case's systems in their order (:func:`case_systems`)."""
        return case_systems(self.settings)

    @property
    def system_names(self) -> tuple[str, ...]:
        return tuple(entry["name"] for entry in self.systems)

    @property
    def fit_domain_systems(self) -> tuple[str, ...]:
        """The systems whose function is the fit's polynomial (published or fitted, as System
        B's): their sweeps record where |D| leaves the fit domain."""
        return tuple(
            entry["name"] for entry in self.systems
            if entry["backlash"]["kind"] == "polynomial"
            and isinstance(entry["backlash"].get("coefficients", "published"), str)
        )

    def system(self, name: str) -> dict:
        """The entry ``{name, label, backlash}`` of system ``name``; ValueError naming the
        case's systems for any other."""
        for entry in self.systems:
            if entry["name"] == name:
                return entry
        raise ValueError(
            f"`system` must be one of the systems of case {self.name!r} "
            f"({', '.join(self.system_names)}), got {name!r}"
        )

    def fingerprint(self) -> str:
        return json.dumps(self.as_dict(), sort_keys=True)


#: The labels of the paper's two systems (a case without a `systems` list has exactly these).
PAPER_SYSTEM_LABELS = {
    "A": "System A (piecewise-linear backlash)",
    "B": "System B (polynomial backlash)",
}


def case_systems(settings: Mapping) -> tuple[dict, ...]:
    """The systems of a case's ``settings``: its ``systems`` list, else the paper's two, A
    (``piecewise_linear``, contact stiffness 1) and B (the ``polynomial`` of
    ``backlash.system_b``: published, or fitted of an order). Each entry is a plain dict
    ``{name, label, backlash: {kind, ...}}``."""
    if "systems" in settings:
        return tuple(_thaw(entry) for entry in settings["systems"])
    system_b = _thaw(settings.get("backlash", {}).get("system_b", {}))
    system_b.setdefault("coefficients", "published")
    system_b.setdefault("order", 7)
    return (
        {"name": "A", "label": PAPER_SYSTEM_LABELS["A"],
         "backlash": {"kind": "piecewise_linear", "k": 1.0}},
        {"name": "B", "label": PAPER_SYSTEM_LABELS["B"],
         "backlash": {"kind": "polynomial", **system_b}},
    )


#: The sections of a case file a job may receive in its resolved case spec (:func:`case_from_spec`).
SPEC_SECTIONS = ("sweep", "basins", "diagnostics")


def case_from_spec(spec: Mapping, name: str | None = None) -> Case:
    """The case a workflow job runs, built from its resolved case spec alone (what its rule
    declares in ``params``: ``replicate.sweep.job_settings`` or ``case_spec``), not from the case
    file, so that what reruns the job and what it computes are the same thing.

    ``spec``: ``case_file`` (where the settings came from: names the case, locates its workflow
    directory), ``parameters`` (every model parameter, resolved), optionally ``systems`` (the
    entries of the systems the job runs, :func:`case_systems`) or, in older specs, ``backlash``
    (System B's ``backlash.system_b``), and the sections :data:`SPEC_SECTIONS`. The case's
    ``settings`` hold only these, so a job that reads another setting fails, naming it, instead
    of reading it from a file its rule did not declare.
    """
    path = Path(spec["case_file"])
    settings = {key: spec[key] for key in SPEC_SECTIONS if key in spec}
    if "systems" in spec:
        settings["systems"] = list(spec["systems"])
    elif "backlash" in spec:
        settings["backlash"] = {"system_b": spec["backlash"]}
    return Case(
        name=path.stem if name is None else name,
        path=path,
        parameters=MappingProxyType({k: float(v) for k, v in spec["parameters"].items()}),
        settings=_freeze(_thaw(settings)),
        published=MappingProxyType({}),
    )


def _case_cross_checks(data: Mapping, path: Path) -> list[str]:
    """Rules between keys that a JSON Schema cannot state (run on a schema-valid case)."""
    leaves = []
    widths = data["fit"]["half_widths"]
    if widths["stop"] < widths["start"]:
        leaves.append(
            f"{path}: key `fit.half_widths.stop` has bad value {widths['stop']!r}: "
            f"must be >= fit.half_widths.start ({widths['start']!r})"
        )
    else:
        count = math.floor((widths["stop"] - widths["start"]) / widths["step"] + 1e-9) + 1
        if count > MAX_FIT_HALF_WIDTHS:
            leaves.append(
                f"{path}: key `fit.half_widths.step` has bad value {widths['step']!r}: the range "
                f"[{widths['start']!r}, {widths['stop']!r}] then holds {count} candidate "
                f"half-widths; it must hold at most {MAX_FIT_HALF_WIDTHS}"
            )
    omega = data.get("sweep", {}).get("omega")
    if omega and omega["stop"] <= omega["start"]:
        leaves.append(
            f"{path}: key `sweep.omega.stop` has bad value {omega['stop']!r}: "
            f"must be > sweep.omega.start ({omega['start']!r})"
        )
    # Each robustness value names a variant (and its results/ directory) by its printed form:
    # values that print alike would be one variant, the others silently dropped.
    from replicate.robustness import _number as variant_number

    robustness = data.get("robustness", {})
    lists = [
        (f"{group}.{name}", values)
        for group in ("parameters", "null_parameters")
        for name, values in robustness.get(group, {}).items()
    ]
    for key, values in lists:
        printed: dict[str, float] = {}
        for value in values:
            text = variant_number(value)
            if text in printed:
                leaves.append(
                    f"{path}: key `robustness.{key}` has values {printed[text]!r} and "
                    f"{value!r}, which both print as {text} and so would name one variant: "
                    "values must differ in their first 6 significant digits"
                )
            printed.setdefault(text, value)
    return leaves


#: Names a system may not have: the summary's pseudo-system and the columns of its wide table
#: and of the decomposition table, which hold a column per system.
RESERVED_SYSTEM_NAMES = ("AB", "A_vs_B", "branch", "metric", "unit", "description", "total",
                         "residual", "claim")


def _system_checks(data: Mapping, path: Path, parameters: Mapping, root: Path) -> list[str]:
    """Rules of the `systems`, `studies` and `decomposition` keys that a JSON Schema cannot
    state: names once, a system's `b` the case's, each function buildable (a table readable and
    monotone, corners that do not overlap), the decomposition naming the case's systems."""
    from replicate import backlash_family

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
        if function["kind"] == "polynomial" and function.get("coefficients") == "fitted":
            continue  # this workflow's fit: built by its job (checked by the fit and Table 1)
        try:
            built = backlash_family.from_mapping(function, b=b, root=root)
        except ValueError as exc:
            # the key the kind's check is about: its table file, its corner width
            sub = {"tabulated": "table", "smoothed_dead_zone": "epsilon"}.get(function["kind"])
            key, value = (f"{where}.backlash.{sub}", function[sub]) if sub else (
                f"{where}.backlash", function)
            leaves.append(f"{path}: key `{key}` has bad value {_short_repr(value)}: {exc}")
            continue
        edge = getattr(built, "linear_beyond", 0.0)
        if edge:
            # the rest state (the sweeps' start) must lie where the function is the polynomial
            from replicate.model import polynomial_rest_displacement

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
    return leaves


def _extended_case(data: Any, path: Path, seen: tuple[Path, ...] = ()) -> Any:
    """A case file with ``extends: <case>`` on top of that case's file (in the same directory):
    mappings merge key by key, any other value replaces, and a key set to null is removed (e.g.
    ``backlash: null`` in a case that lists its own ``systems``). The result is whole: it has no
    ``extends`` (a derived case written from it, a robustness variant or a map row, must not
    look for a base file beside itself); :func:`extended_files` names the files it came from."""
    if not isinstance(data, dict) or "extends" not in data:
        return data
    base_name = data["extends"]
    if not isinstance(base_name, str) or not re.fullmatch(r"[A-Za-z0-9_-]+", base_name):
        raise ConfigError(f"invalid study case (1 problem):\n  {path}: key `extends` has bad value "
                          f"{_short_repr(base_name)}: must be the name of a case file in "
                          f"{path.parent} (letters, digits, _ and -)")
    base_path = path.parent / f"{base_name}.yaml"
    if base_path in (path, *seen) or not base_path.is_file():
        why = "it extends itself" if base_path in (path, *seen) else f"{base_path} does not exist"
        raise ConfigError(f"invalid study case (1 problem):\n  {path}: key `extends` has bad value "
                          f"{base_name!r}: {why}")
    base = _extended_case(load_yaml(base_path), base_path, (*seen, path))
    merged = _merge(base, {k: v for k, v in data.items() if k != "extends"})

    def drop_nulls(d):
        return {k: drop_nulls(v) if isinstance(v, dict) else v for k, v in d.items() if v is not None}

    return drop_nulls(merged)


def extended_files(path: str | Path) -> list[Path]:
    """The case files ``path`` extends, nearest first (what a job reading the case also reads;
    empty for a case without ``extends``). The case is validated elsewhere: a broken chain ends
    the list."""
    path, out = Path(path), []
    while path.is_file():
        data = load_yaml(path)
        base = data.get("extends") if isinstance(data, dict) else None
        if not isinstance(base, str) or not re.fullmatch(r"[A-Za-z0-9_-]+", base):
            break
        path = path.parent / f"{base}.yaml"
        if path in out:
            break
        out.append(path)
    return out


def load_case(
    path: str | Path,
    root: str | Path | None = None,
    *,
    data: Mapping | None = None,
    name: str | None = None,
) -> Case:
    """Load, validate and freeze the case file at ``path``.

    ``root`` is the workflow directory whose schemas and published data apply (default: this
    checkout). Raises :class:`ConfigError` listing every problem of the file. ``data`` (the
    file's content, already read) and ``name`` (default: the file stem) serve derived cases such
    as the robustness variants, whose file is written by a rule from the same data.
    """
    path = Path(path)
    data = load_yaml(path) if data is None else _thaw(data)
    data = _extended_case(data, path)
    schema = load_schema("case", root)
    validate(data, schema, path, what="study case")
    if "systems" in data and "backlash" in data:
        _raise("study case", [
            f"{path}: key `backlash` has bad value {_short_repr(data['backlash'])}: a case with "
            "a `systems` list gives each system's function there, not under `backlash`"
        ])
    data = fill_defaults(data, schema)
    if "systems" in data:
        del data["backlash"]  # the schema's default for the paper's System B: not this case's
    _raise("study case", _case_cross_checks(data, path))
    published = load_published_parameters(root)
    parameters = {name: p.value for name, p in published.items()}
    parameters.update({k: float(v) for k, v in data["published_overrides"].items()})
    parameters.update({k: float(v["value"]) for k, v in data["unstated"].items()})
    _raise("study case", _system_checks(data, path, parameters, workflow_root(root)))
    return Case(
        name=path.stem if name is None else name,
        path=path,
        parameters=MappingProxyType(parameters),
        settings=_freeze(data),
        published=MappingProxyType(published),
    )


def available_cases(root: str | Path | None = None) -> list[str]:
    """Names of the case files ``data/cases/<name>.yaml`` (regular files, or links to one)."""
    cases_dir = workflow_root(root) / "data" / "cases"
    return sorted(p.stem for p in cases_dir.glob("*.yaml") if p.is_file())


#: Workflow-settings keys renamed, read under their old name for one release (with a
#: deprecation message): ``profile`` clashed with Snakemake's own ``--profile``.
DEPRECATED_KEYS = {"profile": "resolution", "profiles": "resolutions"}


def _merge(base: Mapping, over: Mapping) -> dict:
    """``over`` on top of ``base``: mappings merge key by key, any other value replaces."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _renamed(data: dict, path: Path, sources: dict) -> tuple[dict, list[str], list[str]]:
    """``data`` with the :data:`DEPRECATED_KEYS` under their new names; the deprecation notes and
    the problems (an old and a new key that disagree, given in the same place)."""
    data, notes, leaves = dict(data), [], []
    given = dict(sources)
    for key in given:  # messages about a renamed key name the place it was given
        head, _, rest = key.partition(".")
        if head in DEPRECATED_KEYS:
            sources.setdefault(".".join(filter(None, (DEPRECATED_KEYS[head], rest))), given[key])
    for old, new in DEPRECATED_KEYS.items():
        if old not in data:
            continue
        value = data.pop(old)
        where_old = given.get(old, str(path))
        example = f" (on the command line: --config {new}={value})" if old == "profile" else ""
        notes.append(
            f"{where_old}: key `{old}` is deprecated and will be removed in the next release "
            f"(`profile` clashed with Snakemake's own --profile): call it `{new}`{example}"
        )
        if old == "profiles" and isinstance(value, Mapping):
            # merged over the new key: a file of the old form overrides what it names
            current = data.get(new)
            data[new] = _merge(current, value) if isinstance(current, Mapping) else value
        elif new not in data or data[new] == value or (old in given and new not in given):
            # given alone, alike, or on the command line over the settings file's value
            data[new] = value
        else:
            leaves.append(
                f"{where_old}: key `{old}` (the deprecated name of `{new}`) has value "
                f"{_short_repr(value)}, but {given.get(new, str(path))} gives `{new}` "
                f"{_short_repr(data[new])}; give only `{new}`"
            )
    return data, notes, leaves


def _where(sources: Mapping[str, str], key: str, path: Path) -> str:
    """Where the setting at dotted ``key`` came from: the longest prefix of it given elsewhere
    (``--config``, ``--configfile``), else the settings file."""
    parts = key.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in sources:
            return sources[".".join(parts[:n])]
    return str(path)


def _extends_chains(resolutions: Mapping, path: Path, sources: Mapping) -> tuple[dict, list[str]]:
    """For each resolution, the names it inherits from (itself first, then what it extends, ...);
    the problems: an unknown `extends` target, resolutions that extend each other in a cycle
    (each reported once, at the key that names it)."""
    chains, leaves, reported = {}, [], set()
    for name in resolutions:
        chain = [name]
        while True:
            target = resolutions[chain[-1]].get("extends")
            if target is None:
                chains[name] = chain
                break
            key = f"resolutions.{chain[-1]}.extends"
            if target not in resolutions or target in chain:
                what = key if target not in resolutions else frozenset(chain[chain.index(target):])
                if what not in reported:
                    reported.add(what)
                    if target not in resolutions:
                        others = [n for n in resolutions if n != chain[-1]]
                        allowed = (f"must name another resolution ({', '.join(others)})"
                                   if others else "there is no other resolution to extend")
                    else:
                        cycle = " -> ".join(chain[chain.index(target):] + [target])
                        allowed = (f"the resolutions {cycle} extend each other in a cycle; one "
                                   "of them must extend none")
                    leaves.append(f"{_where(sources, key, path)}: key `{key}` has bad value "
                                  f"{_short_repr(target)}: {allowed}")
                break
            chain.append(target)
    return chains, leaves


def _resolution_checks(chain: list, block: Mapping, path: Path, sources: Mapping) -> list[str]:
    """What the schema cannot check of one resolved resolution (with its robustness overrides):
    its sweep settings (:class:`replicate.sweep.SweepResolution`) and continuation settings
    (:class:`replicate.orbits.analysis.OrbitStudySettings`) as the jobs will build them."""
    from replicate.orbits.analysis import OrbitStudySettings
    from replicate.sweep import SweepResolution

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
            leaves.append(f"{_where(sources, key, path)}: key `{key}`{inherited} is invalid: {exc}")
    return leaves


def resolve_settings(
    data: Mapping, path: str | Path, root: str | Path | None = None,
    sources: Mapping[str, str] | None = None,
) -> tuple[dict, list[str]]:
    """The workflow settings ``data`` (read from ``path``) validated, with every resolution
    resolved: its ``extends`` chain applied and the schema's defaults filled in (the one source of
    every default), so that ``resolutions.<name>`` holds all the settings a job uses. Returns the
    settings and the deprecation notes (old key names read, :data:`DEPRECATED_KEYS`) to show.

    Raises :class:`ConfigError` listing every problem, each naming the file (or the command-line
    option) it came from, the key, the bad value and what is allowed.
    """
    path, sources = Path(path), dict(sources or {})
    data, notes, leaves = _renamed(_thaw(data), path, sources)
    schema = load_schema("config", root)
    # `robustness.sweep`, `robustness.continuation` and `maps.continuation` override keys of the
    # resolution's `sweep` and `continuation`: the same schemas, checked here (in
    # config.schema.yaml they are plain mappings, so that no default is filled into them: a
    # filled-in default would replace the resolution's own value)
    sweep, continuation = {"$ref": "#/$defs/sweep_resolution"}, {"$ref": "#/$defs/continuation"}
    overrides = {
        "$defs": schema["$defs"],
        "type": "object",
        "properties": {
            "resolutions": {
                "type": "object",
                "additionalProperties": {
                    "type": "object",
                    "properties": {
                        "robustness": {
                            "type": "object",
                            "properties": {"sweep": sweep, "continuation": continuation},
                        },
                        "maps": {"type": "object", "properties": {"continuation": continuation}},
                    },
                },
            }
        },
    }
    leaves += problems(data, schema, path, sources)
    leaves += problems(data, overrides, path, sources)
    _raise("workflow settings", list(dict.fromkeys(leaves)))
    data = fill_defaults(data, schema)
    raw = data["resolutions"]
    chains, leaves = _extends_chains(raw, path, sources)
    if data["resolution"] not in raw:
        leaves.append(
            f"{_where(sources, 'resolution', path)}: key `resolution` has bad value "
            f"{_short_repr(data['resolution'])}: must be one of "
            + ", ".join(repr(n) for n in raw)
            + " (the names under `resolutions`)"
        )
    resolved = {}
    for name, chain in chains.items():
        block: dict = {}
        for link in reversed(chain):
            block = _merge(block, {k: v for k, v in raw[link].items() if k != "extends"})
        resolved[name] = fill_defaults(block, schema["$defs"]["resolution"], schema)
        leaves += _resolution_checks(chain, resolved[name], path, sources)
    _raise("workflow settings", list(dict.fromkeys(leaves)))
    data["resolutions"] = resolved
    return data, notes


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


def load_workflow_config(
    data: Mapping | None = None,
    path: str | Path | None = None,
    root: str | Path | None = None,
    sources: Mapping[str, str] | None = None,
    notes: list | None = None,
) -> dict:
    """Validate and resolve the workflow settings (already loaded as ``data``, or read from
    ``path``): :func:`resolve_settings`, and every listed case has a file in ``data/cases/``.

    ``sources`` maps keys set elsewhere than ``path`` (``--config``, ``--configfile``) to that
    place, for the messages; the deprecation notes are appended to ``notes`` if given.
    """
    root = workflow_root(root)
    path = Path(path) if path else root / "workflow" / "config.yaml"
    sources = dict(sources or {})
    if data is None:
        data = load_yaml(path)
    data, found = resolve_settings(data, path, root, sources)
    if notes is not None:
        notes.extend(found)
    cases_dir = root / "data" / "cases"
    missing = [c for c in data["cases"] if not (cases_dir / f"{c}.yaml").is_file()]
    if missing:
        # a directory or a dangling symbolic link named *.yaml is not a case
        available = ", ".join(sorted(available_cases(root))) or "(none)"
        _raise(
            "workflow settings",
            [
                f"{sources.get('cases', path)}: key `cases` has bad value {c!r}: "
                f"no case file {cases_dir / (c + '.yaml')}; each case must be a file "
                f"data/cases/<name>.yaml, and the available cases are {available}"
                for c in missing
            ],
        )
    return data
