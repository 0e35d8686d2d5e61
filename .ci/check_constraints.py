"""Check that constraints.txt pins every distribution of the environment, at its version.

    python .ci/check_constraints.py            # CI, in the fresh venv of requirements.txt
    python .ci/check_constraints.py --closure  # only what requirements.txt pulls in (any venv)

Default: every distribution installed in the running environment (except the project itself and
pip/setuptools/wheel, the venv's own tools, which `pip freeze` also leaves out) must be pinned
in constraints.txt with its installed version, and every pin must be installed; CI runs it right
after `pip install -r requirements.txt` in a fresh environment, so that environment *is* the
clean install. ``--closure`` checks only the dependency closure of requirements.txt (from the
installed metadata, markers evaluated), so it can run in a developer's environment that holds
extra tools. Also checks that requirements.txt applies the constraints and that its exact pins
agree with them. Exit status 1 with a list of every problem.
"""

from __future__ import annotations

import argparse
import re
import sys
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: not pinned: the project itself and the tools every venv starts with
UNPINNED = {"replicate", "pip", "setuptools", "wheel"}
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)\s*(?:#.*)?$")


def canonical(name: str) -> str:
    """PEP 503 normalised name (``PyYAML`` == ``pyyaml``, ``smart_open`` == ``smart-open``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def read_pins(path: Path) -> tuple[dict[str, str], list[str]]:
    """``name==version`` lines of a requirements/constraints file; other requirement lines are
    returned apart (options such as ``-c``/``-e`` and comments are skipped)."""
    pins, others = {}, []
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#") or line.startswith("-"):
            continue
        match = _PIN.match(line)
        if match:
            pins[canonical(match.group(1))] = match.group(2)
        else:
            others.append(f"{path.name}:{number}: {line}")
    return pins, others


def installed() -> dict[str, str]:
    out = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            out[canonical(name)] = dist.version
    return out


def closure(roots: list[str]) -> set[str]:
    """Every distribution the requirements ``roots`` (PEP 508 strings) pull in, from the installed
    metadata, environment markers evaluated (with the requested extras)."""
    from packaging.requirements import Requirement

    seen: set[tuple[str, str]] = set()
    names: set[str] = set()
    todo = [Requirement(r) for r in roots]
    while todo:
        req = todo.pop()
        name = canonical(req.name)
        extras = tuple(sorted(req.extras)) or ("",)
        for extra in extras:
            if (name, extra) in seen:
                continue
            seen.add((name, extra))
            names.add(name)
            try:
                requires = metadata.requires(req.name) or []
            except metadata.PackageNotFoundError:
                continue  # reported as "not installed" by the caller
            for text in requires:
                sub = Requirement(text)
                if sub.marker is None or sub.marker.evaluate({"extra": extra}):
                    todo.append(sub)
    return names


def problems(constraints: Path, requirements: Path, use_closure: bool) -> list[str]:
    pins, others = read_pins(constraints)
    out = [f"{o}: not an exact pin (name==version)" for o in others]
    text = requirements.read_text()
    if not re.search(rf"^-c\s+{re.escape(constraints.name)}\s*$", text, re.M):
        out.append(f"{requirements.name}: does not apply the constraints (no line `-c {constraints.name}`)")
    direct, _ = read_pins(requirements)
    for name, version in sorted(direct.items()):
        if pins.get(name) != version:
            out.append(f"{requirements.name}: {name}=={version}, but {constraints.name} pins {pins.get(name, 'nothing')}")
    have = installed()
    if use_closure:
        roots = [f"{n}=={v}" for n, v in direct.items()]
        try:
            roots += metadata.requires("replicate") or []
        except metadata.PackageNotFoundError:
            out.append("the replicate package is not installed (pip install -r requirements.txt)")
        wanted = closure(roots) - UNPINNED
    else:
        wanted = set(have) - UNPINNED
    for name in sorted(wanted):
        if name not in have:
            out.append(f"{name}: required but not installed")
        elif name not in pins:
            out.append(f"{name}=={have[name]}: installed but not pinned in {constraints.name}")
        elif pins[name] != have[name]:
            out.append(f"{name}: {have[name]} installed, {constraints.name} pins {pins[name]}")
    if not use_closure:
        for name in sorted(set(pins) - set(have)):
            out.append(f"{name}=={pins[name]}: pinned in {constraints.name} but not installed (stale pin?)")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--closure", action="store_true",
                        help="check only the dependency closure of requirements.txt")
    parser.add_argument("--constraints", type=Path, default=ROOT / "constraints.txt")
    parser.add_argument("--requirements", type=Path, default=ROOT / "requirements.txt")
    args = parser.parse_args(argv)
    found = problems(args.constraints, args.requirements, args.closure)
    if found:
        print(f"{args.constraints}: {len(found)} problem(s):")
        for line in found:
            print(f"  {line}")
        return 1
    pins, _ = read_pins(args.constraints)
    scope = "the dependency closure of requirements.txt" if args.closure else "every installed distribution"
    print(f"{args.constraints}: {len(pins)} pins; {scope} is pinned at its installed version")
    return 0


if __name__ == "__main__":
    sys.exit(main())
