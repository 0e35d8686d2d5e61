"""Reading a settings file: YAML refused, naming the file, when it is not a regular file, too
large, not UTF-8, not valid YAML, gives a key twice or expands to an alias bomb."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from replicate.settings.errors import ConfigError
from replicate.settings.paths import rebuild_hint

#: shipped files hold a few hundred; an alias bomb (anchors nesting anchors) billions, which every
#: later walk over the data (validation, defaults, hashing) would visit.
MAX_YAML_VALUES = 100_000

#: Largest size in bytes of a settings file (the shipped ones are a few kB).
MAX_YAML_BYTES = 1_000_000

#: Documents already parsed, by their text: planning a workflow run reads the same few case,
#: schema and data files once per job it plans (50 parses of 8 files in one `snakemake -n all`,
#: half of its planning time). Keyed by the text, not the path, so that a changed file is parsed
#: again; callers get a deep copy and may change it.
_PARSED: dict[str, Any] = {}
_PARSED_MAX = 256


class _Strict:
    """What both loaders add to PyYAML's: a document that expands to more than
    :data:`MAX_YAML_VALUES` values is refused before any value is built (the key given twice
    is refused by :func:`_construct_mapping`, registered on both below)."""

    def construct_document(self, node):
        _check_expanded_size(node)
        return super().construct_document(node)


class _StrictLoader(_Strict, yaml.SafeLoader):
    """SafeLoader that refuses a key given twice in one mapping (PyYAML keeps the last silently)
    and a document that expands to more than :data:`MAX_YAML_VALUES` values."""


class _FastStrictLoader(_Strict, getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """:class:`_StrictLoader` with libyaml's parser where PyYAML was built with it (6-8x faster
    on the schemas: every job and every workflow plan reads them). Only a document that parses
    is taken from it; a failure is parsed again by :class:`_StrictLoader`, so the error a user
    reads is the same with or without libyaml."""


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


for _loader in (_StrictLoader, _FastStrictLoader):
    _loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _parse(text: str) -> Any:
    """The document of ``text`` (see :class:`_FastStrictLoader`)."""
    try:
        return yaml.load(text, Loader=_FastStrictLoader)
    except (ValueError, yaml.YAMLError):
        return yaml.load(text, Loader=_StrictLoader)


def _remedy(path: Path) -> str:
    # A settings file under results/ was written by the workflow (a robustness variant's case).
    if "results" in path.parts:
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
    if text in _PARSED:
        return copy.deepcopy(_PARSED[text])
    try:
        data = _parse(text)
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
    data = {} if data is None else data
    if len(_PARSED) >= _PARSED_MAX:
        _PARSED.clear()
    _PARSED[text] = data
    return copy.deepcopy(data)

