"""The claim verdicts of the ``ci`` resolution, pinned, and compared with a fresh run.

CI (``.ci/run``) builds the whole workflow at the reduced ``ci`` resolution and then runs

    python -m replicate.results.pinned

which compares the verdicts in ``results/paper/claims_report.json`` with the pin
``tests/data/claims/ci_verdicts.yaml`` and fails, naming every claim whose verdict changed, every
new claim and every claim that disappeared. A change of the dynamics, the sweep, the summary
metrics, the predicates or ``claims.yaml`` that flips a verdict at CI resolution therefore fails CI
until it is re-pinned on purpose, with a reason:

    snakemake -c2 all --config resolution=ci
    python -m replicate.results.pinned --repin --reason "why the verdicts changed"

The re-pin writes the new verdicts, the commit they were made at (and the files that differed from
it, if any), and appends the reason with the list of changed claims to the pin's ``history``.

The ``ci`` verdicts are *not* the paper's verdicts (200 points per sweep instead of 2000; the
paper-resolution verdicts, checked by hand, are pinned in ``paper_verdicts.yaml``): they pin what the
current code does at that resolution, so that a change of it is seen and explained.

The run is identified as a ``ci``-resolution run by its number of Omega points per sweep
(``n_points`` of System A's independent sweep in ``comparison_summary.csv``); a report of another
resolution is refused rather than compared.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Mapping

import yaml

from replicate import io
from replicate.results.summary import lookup, read_summary
from replicate.settings.paths import workflow_root

PIN = Path("tests") / "data" / "claims" / "ci_verdicts.yaml"
REPORT = Path("results") / "paper" / "claims_report.json"
SUMMARY = Path("results") / "paper" / "tables" / "comparison_summary.csv"
RESOLUTION = "ci"

HEADER = """\
# Claim verdicts of the paper case at the `ci` resolution, pinned (replicate.results.pinned).
# Checked by .ci/run after its workflow stage: `python -m replicate.results.pinned` fails, naming each
# claim whose verdict differs from this file. Not edited by hand; after an intended change re-pin:
#   snakemake -c2 all --config resolution=ci
#   python -m replicate.results.pinned --repin --reason "why the verdicts changed"
# `made_at` is the commit the pinned run was made from (`uncommitted` lists files that differed
# from it); `history` keeps every re-pin with its reason and the claims it changed.
"""


class PinError(RuntimeError):
    """The report, the summary or the pin cannot be read or do not describe a comparable run."""


def report_verdicts(report: Path) -> dict[str, str]:
    """{claim id: verdict} of a ``claims_report.json``."""
    if not report.is_file():
        raise PinError(f"{report}: no claims report; run `snakemake -c2 all --config resolution={RESOLUTION}` first")
    try:
        claims = json.loads(report.read_text())["claims"]
        return {c["id"]: c["verdict"] for c in claims}
    except (ValueError, KeyError, TypeError) as err:
        raise PinError(f"{report}: not a claims report (expected a `claims` list of {{id, verdict}}): {err}") from err


def run_points(summary: Path) -> int:
    """Omega points per sweep of the run (System A, independent sweep), from its summary CSV."""
    if not summary.is_file():
        raise PinError(f"{summary}: no comparison summary, so the run's resolution is unknown")
    points = lookup(read_summary(summary), "A", "independent", "n_points")
    if not math.isfinite(points):
        raise PinError(f"{summary}: no `n_points` of System A's independent sweep")
    return int(points)


#: The pins' former name of their ``resolution`` key (as the workflow setting: ``profile``
#: clashed with Snakemake's own ``--profile``). Pins are written with ``resolution``; a pin file
#: with the old key is still read, with a deprecation message, for one release.
OLD_RESOLUTION_KEY = "profile"
_told: set[str] = set()


def with_resolution_key(block: Mapping, where: str) -> dict:
    """``block`` (a pin, or a pin's ``provenance``) with its resolution under ``resolution``:
    an old ``profile`` key is renamed, with a deprecation message once per ``where`` (the file
    and key named in it). Raises :class:`PinError` if both keys are given and differ."""
    block = dict(block)
    if OLD_RESOLUTION_KEY not in block:
        return block
    old = block.pop(OLD_RESOLUTION_KEY)
    if block.setdefault("resolution", old) != old:
        raise PinError(f"{where}: key `{OLD_RESOLUTION_KEY}` (the old name of `resolution`) has "
                       f"value {old!r}, but `resolution` is {block['resolution']!r}; give only "
                       "`resolution`")
    if where not in _told:
        _told.add(where)
        warnings.warn(f"{where}: key `{OLD_RESOLUTION_KEY}` is deprecated and will not be read "
                      "after the next release: call it `resolution` (a re-pin writes it so)",
                      FutureWarning, stacklevel=2)
    return block


def load_pin(path: Path) -> dict:
    if not path.is_file():
        raise PinError(f"{path}: no pin; make one with `python -m replicate.results.pinned --repin --reason ...`")
    pin = yaml.safe_load(path.read_text())
    if isinstance(pin, dict):
        pin = with_resolution_key(pin, str(path))
    for key in ("resolution", "points", "verdicts"):
        if not isinstance(pin, dict) or key not in pin:
            raise PinError(f"{path}: key `{key}` is missing")
    return pin


def differences(pinned: dict[str, str], current: dict[str, str]) -> list[str]:
    """One line per claim whose verdict changed, that is new, or that is gone, in claim order."""
    lines = []
    for cid, verdict in current.items():
        if cid not in pinned:
            lines.append(f"{cid}: new claim, now {verdict} (not in the pin)")
        elif pinned[cid] != verdict:
            lines.append(f"{cid}: pinned {pinned[cid]}, now {verdict}")
    lines += [f"{cid}: pinned {v}, no longer in the report" for cid, v in pinned.items() if cid not in current]
    return lines


def check(pin_path: Path, report: Path, summary: Path) -> list[str]:
    """The differences between the pin and the run (empty: the verdicts are the pinned ones)."""
    pin = load_pin(pin_path)
    points = run_points(summary)
    if points != pin["points"]:
        raise PinError(
            f"{summary}: the run has {points} Omega points per sweep, the pin ({pin_path}) was made "
            f"from a `{pin['resolution']}`-resolution run with {pin['points']}; run "
            f"`snakemake -c2 all --config resolution={pin['resolution']}`, or re-pin if the `{RESOLUTION}` "
            "resolution itself changed"
        )
    return differences(pin["verdicts"], report_verdicts(report))


def _git(root: Path, *args: str) -> str:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return ""
    return out.stdout.strip()


def repin(root: Path, pin_path: Path, report: Path, summary: Path, reason: str) -> list[str]:
    """Write the run's verdicts as the new pin; returns the differences from the old one."""
    if not reason.strip():
        raise PinError("`--reason` must say why the verdicts changed (it is kept in the pin's history)")
    current = report_verdicts(report)
    points = run_points(summary)
    old = load_pin(pin_path) if pin_path.is_file() else {"verdicts": {}, "history": []}
    changed = differences(old["verdicts"], current)
    history_changed = changed if old["verdicts"] else [f"first pin, {len(current)} claims"]
    commit = _git(root, "rev-parse", "HEAD") or "unknown (not a git checkout)"
    # Files that differ from the commit (tracked changes only; results/ and the pin are not code).
    uncommitted = [
        line[3:]
        for line in _git(root, "status", "--porcelain", "--untracked-files=no").splitlines()
        if line[3:] != str(PIN)
    ]
    entry = {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": commit,
        "reason": " ".join(reason.split()),
        "changed": history_changed or ["(no verdict changed)"],
    }
    pin = {
        "resolution": RESOLUTION,
        "points": points,
        "report": str(REPORT),
        "made_at": {"commit": commit, "uncommitted": uncommitted},
        "verdicts": current,
        "history": [*old.get("history", []), entry],
    }
    io.write_text(pin_path, HEADER + yaml.safe_dump(pin, sort_keys=False, width=100, allow_unicode=True))
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m replicate.results.pinned", description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=None, help="repository root (default: this checkout)")
    parser.add_argument("--pin", type=Path, default=None, help=f"pin file (default: <root>/{PIN})")
    parser.add_argument("--report", type=Path, default=None, help=f"claims report (default: <root>/{REPORT})")
    parser.add_argument("--summary", type=Path, default=None, help=f"summary CSV (default: <root>/{SUMMARY})")
    parser.add_argument("--repin", action="store_true", help="write the run's verdicts as the new pin")
    parser.add_argument("--reason", default="", help="why the verdicts changed (required with --repin)")
    args = parser.parse_args(argv)
    root = workflow_root(args.root)
    pin_path = args.pin or root / PIN
    report = args.report or root / REPORT
    summary = args.summary or root / SUMMARY
    try:
        if args.repin:
            changed = repin(root, pin_path, report, summary, args.reason)
            print(f"re-pinned {pin_path}: " + ("; ".join(changed) if changed else "no verdict changed"))
            return 0
        changed = check(pin_path, report, summary)
    except PinError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if changed:
        print(f"{len(changed)} claim verdict(s) differ from the pin {pin_path}:", file=sys.stderr)
        for line in changed:
            print(f"  {line}", file=sys.stderr)
        print(
            "If the change is intended, re-pin with a reason:\n"
            '  python -m replicate.results.pinned --repin --reason "why the verdicts changed"',
            file=sys.stderr,
        )
        return 1
    print(f"the {len(load_pin(pin_path)['verdicts'])} claim verdicts equal the pin {pin_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
