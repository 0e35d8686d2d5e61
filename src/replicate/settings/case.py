"""A study case as far as its own file can tell: the frozen :class:`Case`, its systems, the
resolved case spec a job receives, the ``extends`` chain of a case file, and the rules between
its keys that a JSON Schema cannot state. (The checks that build a case's backlash functions,
and :func:`~replicate.physics.case_loading.load_case`, are composed above the physics.)"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from replicate.settings.errors import ConfigError
from replicate.settings.frozen import freeze, thaw
from replicate.settings.merge import merge
from replicate.settings.paths import workflow_root
from replicate.settings.published import PublishedParameter
from replicate.settings.schema import short_repr
from replicate.settings.strict_yaml import load_yaml
from replicate.settings.variant_names import variant_number

#: Most candidate fit half-widths ``fit.half_widths`` may give (the paper case: 51).
MAX_FIT_HALF_WIDTHS = 1000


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
        return thaw(self.settings)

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


def is_fitted(function: Mapping) -> bool:
    """Whether a system's backlash ``function`` (a case file's entry) is this workflow's fit,
    which only a job that has the fit can build."""
    return function["kind"] == "polynomial" and function.get("coefficients") == "fitted"


def case_systems(settings: Mapping) -> tuple[dict, ...]:
    """The systems of a case's ``settings``: its ``systems`` list, else the paper's two, A
    (``piecewise_linear``, contact stiffness 1) and B (the ``polynomial`` of
    ``backlash.system_b``: published, or fitted of an order). Each entry is a plain dict
    ``{name, label, backlash: {kind, ...}}``."""
    if "systems" in settings:
        return tuple(thaw(entry) for entry in settings["systems"])
    system_b = thaw(settings.get("backlash", {}).get("system_b", {}))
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
    declares in ``params``: ``replicate.study.plan.job_settings`` or ``case_spec``), not from the case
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
        settings=freeze(thaw(settings)),
        published=MappingProxyType({}),
    )



def case_problems(data: Mapping, path: Path) -> list[str]:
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



#: Most files of one `extends` chain (the case and the cases it extends): a case builds on the
#: paper case and perhaps one more; a chain of hundreds is a mistake (and would exhaust the
#: recursion).
MAX_EXTENDS_DEPTH = 16


def extended_case(data: Any, path: Path, seen: tuple[Path, ...] = ()) -> Any:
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
                          f"{short_repr(base_name)}: must be the name of a case file in "
                          f"{path.parent} (letters, digits, _ and -)")
    base_path = path.parent / f"{base_name}.yaml"
    chain = (*seen, path)
    why = None
    if base_path == path:
        why = "it extends itself"
    elif base_path in chain:
        cycle = chain[chain.index(base_path):] + (base_path,)
        why = "it closes a cycle of `extends`: " + " -> ".join(p.stem for p in cycle)
    elif not base_path.is_file():
        why = f"{base_path} does not exist"
    elif len(chain) >= MAX_EXTENDS_DEPTH:
        why = (f"an `extends` chain may hold at most {MAX_EXTENDS_DEPTH} files, and "
               f"{chain[0].name} extends through more")
    if why:
        raise ConfigError(f"invalid study case (1 problem):\n  {path}: key `extends` has bad value "
                          f"{base_name!r}: {why}")
    base = extended_case(load_yaml(base_path), base_path, (*seen, path))
    merged = merge(base, {k: v for k, v in data.items() if k != "extends"})

    def drop_nulls(d):
        return {k: drop_nulls(v) if isinstance(v, dict) else v for k, v in d.items() if v is not None}

    return drop_nulls(merged)


def extended_sources(path: str | Path) -> dict[str, str]:
    """Where each key of a case that ``extends`` others came from, for error messages: the
    dotted key (a mapping's leaf, or a whole list, since a list replaces) -> the file of the
    chain nearest ``path`` that gives it, for the keys ``path`` itself does not give."""
    path = Path(path)
    chain = [path, *extended_files(path)]
    sources: dict[str, str] = {}
    for depth, file in enumerate(chain):
        data = load_yaml(file)
        if not isinstance(data, dict):
            break
        for key in _leaf_keys({k: v for k, v in data.items() if k != "extends"}):
            if depth and key not in sources and not _given_above(key, sources):
                sources[key] = f"{file} (extended by {path.name})"
            sources.setdefault(key, "")
    return {k: v for k, v in sources.items() if v}


def _leaf_keys(data: Mapping, prefix: str = ""):
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, Mapping) and value:
            yield from _leaf_keys(value, dotted + ".")
        else:
            yield dotted


def _given_above(key: str, sources: Mapping[str, str]) -> bool:
    """Whether a file nearer the case gave a prefix of ``key`` as a whole value (then the key of
    a farther file was replaced, not merged)."""
    parts = key.split(".")
    return any(".".join(parts[:n]) in sources for n in range(1, len(parts)))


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
        if path in out or len(out) >= MAX_EXTENDS_DEPTH:
            break
        out.append(path)
    return out



def available_cases(root: str | Path | None = None) -> list[str]:
    """Names of the case files ``data/cases/<name>.yaml`` (regular files, or links to one)."""
    cases_dir = workflow_root(root) / "data" / "cases"
    return sorted(p.stem for p in cases_dir.glob("*.yaml") if p.is_file())

