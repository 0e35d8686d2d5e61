"""The workflow settings (``workflow/config.yaml`` with ``--config``/``--configfile``): validated,
renamed keys read, and every resolution resolved (its ``extends`` chain applied, the schema's
defaults filled in). What the schema cannot check of a resolution is the business of the layer
that owns those settings; it passes its check as ``resolution_problems``
(:mod:`replicate.study.load`)."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping

from replicate.settings.case import available_cases
from replicate.settings.defaults import fill_defaults
from replicate.settings.errors import raise_problems
from replicate.settings.frozen import thaw
from replicate.settings.merge import merge
from replicate.settings.paths import workflow_root
from replicate.settings.schema import load_schema, problems, short_repr
from replicate.settings.strict_yaml import load_yaml

#: Workflow-settings keys renamed, read under their old name for one release (with a
#: deprecation message): ``profile`` clashed with Snakemake's own ``--profile``.
DEPRECATED_KEYS = {"profile": "resolution", "profiles": "resolutions"}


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
            data[new] = merge(current, value) if isinstance(current, Mapping) else value
        elif new not in data or data[new] == value or (old in given and new not in given):
            # given alone, alike, or on the command line over the settings file's value
            data[new] = value
        else:
            leaves.append(
                f"{where_old}: key `{old}` (the deprecated name of `{new}`) has value "
                f"{short_repr(value)}, but {given.get(new, str(path))} gives `{new}` "
                f"{short_repr(data[new])}; give only `{new}`"
            )
    return data, notes, leaves


def value_source(sources: Mapping[str, str], key: str, path: Path) -> str:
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
                    leaves.append(f"{value_source(sources, key, path)}: key `{key}` has bad value "
                                  f"{short_repr(target)}: {allowed}")
                break
            chain.append(target)
    return chains, leaves


#: What the schema cannot check of one resolved resolution: ``(chain, block, path, sources)`` ->
#: problems, ``chain`` the resolution's name and what it extends, ``block`` its resolved settings.
ResolutionProblems = Callable[[list, Mapping, Path, Mapping], list[str]]


def resolve_settings(
    data: Mapping, path: str | Path, root: str | Path | None = None,
    sources: Mapping[str, str] | None = None,
    resolution_problems: ResolutionProblems | None = None,
) -> tuple[dict, list[str]]:
    """The workflow settings ``data`` (read from ``path``) validated, with every resolution
    resolved: its ``extends`` chain applied and the schema's defaults filled in (the one source of
    every default), so that ``resolutions.<name>`` holds all the settings a job uses. Returns the
    settings and the deprecation notes (old key names read, :data:`DEPRECATED_KEYS`) to show.

    Raises :class:`~replicate.settings.errors.ConfigError` listing every problem (with those
    ``resolution_problems`` finds in each resolved resolution), each naming the file (or the
    command-line option) it came from, the key, the bad value and what is allowed.
    """
    path, sources = Path(path), dict(sources or {})
    data, notes, leaves = _renamed(thaw(data), path, sources)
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
    raise_problems("workflow settings", list(dict.fromkeys(leaves)))
    data = fill_defaults(data, schema)
    raw = data["resolutions"]
    chains, leaves = _extends_chains(raw, path, sources)
    if data["resolution"] not in raw:
        leaves.append(
            f"{value_source(sources, 'resolution', path)}: key `resolution` has bad value "
            f"{short_repr(data['resolution'])}: must be one of "
            + ", ".join(repr(n) for n in raw)
            + " (the names under `resolutions`)"
        )
    resolved = {}
    for name, chain in chains.items():
        block: dict = {}
        for link in reversed(chain):
            block = merge(block, {k: v for k, v in raw[link].items() if k != "extends"})
        resolved[name] = fill_defaults(block, schema["$defs"]["resolution"], schema)
        if resolution_problems is not None:
            leaves += resolution_problems(chain, resolved[name], path, sources)
    raise_problems("workflow settings", list(dict.fromkeys(leaves)))
    data["resolutions"] = resolved
    return data, notes


def load_workflow_config(
    data: Mapping | None = None,
    path: str | Path | None = None,
    root: str | Path | None = None,
    sources: Mapping[str, str] | None = None,
    notes: list | None = None,
    resolution_problems: ResolutionProblems | None = None,
) -> dict:
    """Validate and resolve the workflow settings (already loaded as ``data``, or read from
    ``path``): :func:`resolve_settings`, and every listed case has a file in ``data/cases/``.

    ``sources`` maps keys set elsewhere than ``path`` (``--config``, ``--configfile``) to that
    place, for the messages; the deprecation notes are appended to ``notes`` if given;
    ``resolution_problems`` as for :func:`resolve_settings`.
    """
    root = workflow_root(root)
    path = Path(path) if path else root / "workflow" / "config.yaml"
    sources = dict(sources or {})
    if data is None:
        data = load_yaml(path)
    data, found = resolve_settings(data, path, root, sources, resolution_problems)
    if notes is not None:
        notes.extend(found)
    cases_dir = root / "data" / "cases"
    missing = [c for c in data["cases"] if not (cases_dir / f"{c}.yaml").is_file()]
    if missing:
        # a directory or a dangling symbolic link named *.yaml is not a case
        available = ", ".join(sorted(available_cases(root))) or "(none)"
        raise_problems(
            "workflow settings",
            [
                f"{sources.get('cases', path)}: key `cases` has bad value {c!r}: "
                f"no case file {cases_dir / (c + '.yaml')}; each case must be a file "
                f"data/cases/<name>.yaml, and the available cases are {available}"
                for c in missing
            ],
        )
    return data
