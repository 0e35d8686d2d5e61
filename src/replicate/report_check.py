"""Check that a Snakemake report contains every target of the workflow's ``all`` rule.

    python -m replicate.report_check results/report.html [--config resolution=ci ...]

The targets are read from the workflow itself (the inputs of rule ``all``, through Snakemake's
API, so the list cannot drift from ``get_all_targets``). The report (``snakemake --report``, a
self-contained HTML file) embeds each result under its path; a target counts as present if the
report holds it or its *twin*, the same path with another suffix of the same kind (a figure's
``.pdf`` next to its ``.png``; a table's ``.md``/``.json`` next to its ``.csv``/``.md``), since
rules put one format of each figure and table into the report. Exit status 1 and a list of what is
missing otherwise; 2 (one line on stderr) if the check cannot be made: the report is missing or is
no Snakemake report, a ``--config`` item is malformed or the workflow does not parse with it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Iterable, Sequence

#: suffixes that are the same item in another format
TWINS = (frozenset({".png", ".pdf", ".svg"}), frozenset({".csv", ".md", ".json", ".tsv"}))

_ENTRY = re.compile(r'"((?:[^"\\]|\\.)+)": \{"name": ')


def report_entries(html: str) -> set[str]:
    """Paths of the results embedded in a Snakemake HTML report."""
    return {json.loads(f'"{m}"') for m in _ENTRY.findall(html)}


def missing_targets(targets: Iterable[str], entries: set[str]) -> list[str]:
    """Targets neither in the report nor represented by a twin in it."""
    present = set(entries)
    out = []
    for target in targets:
        path = Path(target)
        if target in present:
            continue
        group = next((g for g in TWINS if path.suffix in g), frozenset())
        if any(str(path.with_suffix(s)) in present for s in group):
            continue
        out.append(target)
    return out


def all_targets(snakefile: str | Path = "Snakefile", config: dict | None = None) -> list[str]:
    """The inputs of rule ``all``, from the workflow parsed by Snakemake."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    snakefile = Path(snakefile).resolve()
    with SnakemakeApi(OutputSettings()) as api:
        workflow_api = api.workflow(
            resource_settings=ResourceSettings(),
            config_settings=ConfigSettings(config=config or {}),
            snakefile=snakefile,
            workdir=snakefile.parent,
        )
        workflow = workflow_api._workflow  # parsed on creation in the pinned snakemake
        static = [str(t) for t in workflow.get_rule("all").input if not callable(t)]
    return static + checkpoint_targets(static, snakefile.parent)


def checkpoint_targets(static: Sequence[str], root: Path) -> list[str]:
    """The targets of ``all`` that only the ``basins`` checkpoint's output names (its input
    function ``get_basin_figures``): one basin figure per frequency of each basin table, named by
    the same function as in the workflow. A missing table is itself a missing target."""
    from replicate.io import read_csv
    from replicate.study.layout import basin_figures

    out = []
    for target in static:
        parts = Path(target).parts
        if parts[-2:] != ("tables", "basins.csv") or len(parts) != 4:
            continue
        case = parts[1]
        systems = sorted(p.name[len("basins_"):-len(".parquet")]
                         for p in (root / "results" / case / "continuation").glob("basins_*.parquet"))
        for system in systems or ("A", "B"):
            table = root / "results" / case / "tables" / f"basins_{system}.csv"
            if table.exists():
                out += basin_figures(case, system, read_csv(table))
            else:
                out.append(str(table.relative_to(root)))
    return out


class ReportCheckError(ValueError):
    """The check could not be made (a bad argument, a file that is not a report, a workflow that
    does not parse); the message is one line naming the argument or file."""


def _parse_config(items: Sequence[str]) -> dict:
    import yaml

    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ReportCheckError(f"--config {item}: must be KEY=VALUE")
        try:
            out[key] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ReportCheckError(f"--config {item}: the value is not valid YAML") from None
    return out


def read_report(report: str | Path) -> set[str]:
    """The results embedded in the HTML report at ``report``; :class:`ReportCheckError` if it is
    missing, a directory, unreadable, or embeds no result (then it is no Snakemake report)."""
    path = Path(report)
    if path.is_dir():
        raise ReportCheckError(f"{report}: is a directory, not a report file")
    if not path.is_file():
        raise ReportCheckError(f"{report}: file not found (make it with snakemake --report {report})")
    try:
        html = path.read_text(errors="replace")
    except OSError as exc:
        raise ReportCheckError(f"{report}: cannot be read ({exc.strerror})") from None
    entries = report_entries(html)
    if not entries:
        raise ReportCheckError(
            f"{report}: not a Snakemake report (it embeds no results; make one with "
            f"snakemake --report {report})"
        )
    return entries


def _targets(snakefile: str, config: dict) -> list[str]:
    if not Path(snakefile).is_file():
        raise ReportCheckError(f"--snakefile {snakefile}: file not found")
    try:
        return all_targets(snakefile, config)
    except Exception as exc:  # Snakemake's parse errors (a bad --config value among them)
        lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
        first = lines[0] if lines else type(exc).__name__
        raise ReportCheckError(f"the workflow {snakefile} does not parse with this --config: {first}") from None


def check(report: str, snakefile: str = "Snakefile", config: Sequence[str] = ()) -> int:
    """Print what the report at ``report`` lacks of rule ``all``; 0 if nothing, 1 otherwise.
    :class:`ReportCheckError` if the check cannot be made."""
    entries = read_report(report)
    targets = _targets(snakefile, _parse_config(config))
    missing = missing_targets(targets, entries)
    print(f"{report}: {len(entries)} results embedded; rule all has {len(targets)} targets")
    if missing:
        print(f"{len(missing)} target(s) of `all` missing from the report (neither the file nor a twin):")
        for target in missing:
            print(f"  {target}")
        return 1
    print("every target of `all` is in the report")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", help="the HTML report (snakemake --report)")
    parser.add_argument("--snakefile", default="Snakefile")
    parser.add_argument("--config", nargs="*", default=[], help="KEY=VALUE, as for snakemake")
    args = parser.parse_args(argv)
    try:
        return check(args.report, args.snakefile, args.config)
    except ReportCheckError as exc:
        print(f"report check: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
