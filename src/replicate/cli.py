"""The ``replicate`` command: one point, the verdicts of a built case, the report check.

    replicate point paper A 1.43 [--figure point.png]   # simulate one point of a case
    replicate claims [paper] [--pinned PIN.yaml]         # verdict table; exit 1 if pins changed
    replicate check-report results/report.html           # every target of `all` in the report

Paths are resolved against the working directory, as Snakemake does: the case file is
``data/cases/<case>.yaml`` there (or ``--case-file``), the built results are under ``results/``.
The schemas, the published data and the resolutions come from the working directory when
it is a copy of the workflow, else from the installed package (:func:`replicate.settings.paths.workflow_root`).

Exit status: 0 success; 1 the answer is "no" (a point failed, pinned verdicts changed, the report
lacks targets); 2 the question could not be answered (bad arguments, missing or invalid files).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Sequence

from replicate.study import layout

EXIT_OK, EXIT_NO, EXIT_ERROR = 0, 1, 2


class CliError(Exception):
    """A problem with the command's inputs; the message says which file or argument and why."""


# --------------------------------------------------------------------------------------------
# where things are


def _workflow_dir(cwd: Path) -> Path | None:
    """``cwd`` if it is a workflow directory (its own schemas and published data), else None
    (then the checkout's or the installed package's copy applies)."""
    if (cwd / "workflow" / "schemas").is_dir() and (cwd / "data" / "published").is_dir():
        return cwd
    return None


def given_file(option: str, given: str, cwd: Path) -> Path:
    """The file an option names (relative to ``cwd``); :class:`CliError` naming the option if it
    does not exist or is not a file."""
    path = Path(given)
    path = path if path.is_absolute() else cwd / path
    if path.is_dir():
        raise CliError(f"{option} {given}: is a directory, not a file")
    if not path.is_file():
        raise CliError(f"{option} {given}: file not found")
    return path


def case_file(case: str, given: str | None, cwd: Path) -> Path:
    """``--case-file`` if given, else ``data/cases/<case>.yaml`` in the working directory, else
    the case of that name shipped with the package (``data/cases/`` of the installed package's
    data, or of the checkout for an editable install)."""
    if given:
        return given_file("--case-file", given, cwd)
    path = cwd / "data" / "cases" / f"{case}.yaml"
    if path.is_file():
        return path
    from replicate.settings.paths import workflow_root

    shipped = workflow_root() / "data" / "cases" / f"{case}.yaml"
    if shipped.is_file():
        return shipped  # a case shipped with the package (or the checkout's): the output names it
    dirs = [cwd / "data" / "cases", shipped.parent]
    available = sorted({p.stem for d in dirs if d.is_dir() for p in d.glob("*.yaml")})
    hint = (
        f"the cases are {', '.join(available)}"
        if available
        else "run from a directory holding data/cases/ (e.g. the workflow's), or give --case-file PATH"
    )
    raise CliError(f"case {case!r}: no case file {path}, nor one shipped with the package; {hint}")


def settings_file(given: str | None, cwd: Path) -> Path:
    """``--settings`` if given, else ``workflow/config.yaml`` of the working directory, else the
    packaged copy of the workflow settings."""
    from replicate.settings.paths import workflow_root

    if given:
        return given_file("--settings", given, cwd)
    local = cwd / "workflow" / "config.yaml"
    return local if local.is_file() else workflow_root() / "workflow" / "config.yaml"


def sweep_resolution(path: Path, name: str | None, root: Path | None):
    """The sweep settings of resolution ``name`` (default: the one the settings select) of the
    workflow settings file ``path``, validated and resolved as the workflow does
    (:func:`replicate.study.load.resolve_settings`); and the name. Deprecation notes (old key names)
    go to stderr.
    """
    from replicate.analysis.sweep import SweepResolution

    block, name = resolution_block(path, name, root)
    return SweepResolution.from_mapping(block["sweep"], root=root), name


def resolution_block(path: Path, name: str | None, root: Path | None) -> tuple[dict, str]:
    """The resolved settings of resolution ``name`` (as :func:`sweep_resolution`) and the name."""
    from replicate.settings.strict_yaml import load_yaml
    from replicate.study.load import resolve_settings

    data, notes = resolve_settings(load_yaml(path), path, root)
    for note in notes:
        print(f"replicate: warning: {note}", file=sys.stderr)
    name = name or data["resolution"]
    if name not in data["resolutions"]:
        raise CliError(
            f"--resolution {name}: {path} has no resolution {name!r}; its resolutions are "
            f"{', '.join(data['resolutions'])}"
        )
    return data["resolutions"][name], name


# --------------------------------------------------------------------------------------------
# replicate point


def omega_range(root: Path | None) -> tuple[float, float]:
    """The bounds a case's swept Omega may take (``sweep.omega.start`` in the case schema): one
    point is bounded as the sweeps are."""
    from replicate.settings.schema import load_schema

    start = load_schema("case", root)["properties"]["sweep"]["properties"]["omega"]["properties"]["start"]
    return float(start["minimum"]), float(start["maximum"])


def _fmt_period(fields: dict) -> str:
    return str(fields["period"]) if fields["motion_class"] == "periodic" else "none"


def cmd_point(args, cwd: Path) -> int:
    from replicate.analysis import sweep
    from replicate.physics.case_loading import load_case
    from replicate.settings.case import is_fitted

    root = _workflow_dir(cwd)
    low, high = omega_range(root)
    if not (math.isfinite(args.omega) and low <= args.omega <= high):
        raise CliError(
            f"omega: bad value {args.omega!r}: must be a number in [{low:g}, {high:g}] (the range a "
            "case's sweep.omega may take, workflow/schemas/case.schema.yaml)"
        )
    path = case_file(args.case, args.case_file, cwd)
    case = load_case(path, root=root, name=args.case)
    from replicate.analysis.sweep import SweepResolution

    block, resolution_name = resolution_block(settings_file(args.settings, cwd), args.resolution,
                                              root)
    resolution = SweepResolution.from_mapping(block["sweep"], root=root)
    try:
        function = case.system(args.system)["backlash"]
    except ValueError as exc:
        raise CliError(str(exc)) from None
    fit_results = None
    if is_fitted(function):
        if args.fit_results:
            fit_results = given_file("--fit-results", args.fit_results, cwd)
        else:
            fit_results = cwd / layout.result("table1_csv", args.case)
        if not fit_results.is_file():
            raise CliError(
                f"case {args.case!r} gives system {args.system} fitted polynomial coefficients and "
                f"{fit_results} does not "
                f"exist; build it (snakemake {layout.result('table1_csv', args.case)}) "
                "or give --fit-results PATH"
            )
    fields = sweep.independent_point(case, args.system, args.omega, resolution, fit_results=fit_results)
    ok = fields["status"] == 0
    record = {
        "case": args.case,
        "case_file": str(path),
        "system": args.system,
        "omega": args.omega,
        "resolution": resolution_name,
        "motion_class": fields["motion_class"],
        "period": int(fields["period"]) if ok and fields["motion_class"] == "periodic" else None,
        "largest_lyapunov": float(fields["largest_lyapunov"]) if ok else None,
        "largest_lyapunov_err": float(fields["largest_lyapunov_err"]) if ok else None,
        "max_abs_d": float(fields["max_abs_d"]) if ok else None,
        "status": int(fields["status"]),
        "status_message": fields["status_message"],
    }
    if args.figure:
        from replicate.figures.diagnostic_keys import window_integrator

        integrator = window_integrator(resolution, block["diagnostics"])
        record["figure"] = _point_figure(case, args, fields, integrator, fit_results, cwd,
                                         resolution_name)
    if args.json:
        print(json.dumps(record, indent=2))
    else:
        print(f"case {args.case} ({path}), System {args.system}, Omega = {args.omega:g}, "
              f"resolution '{resolution_name}', independent start")
        print(f"  class:                     {fields['motion_class']}")
        if ok:
            print(f"  period:                    {_fmt_period(fields)}")
            print(f"  largest Lyapunov exponent: {fields['largest_lyapunov']:.6g}"
                  f" +/- {fields['largest_lyapunov_err']:.2g}")
            print(f"  max |D|:                   {fields['max_abs_d']:.6g}")
            print("  status:                    0 (ok)")
        else:
            print(f"  status:                    {fields['status']} ({fields['status_message']})")
        if args.figure:
            print(f"  figure:                    {record['figure']}")
    return EXIT_OK if ok else EXIT_NO


def _point_figure(case, args, fields, integrator, fit_results, cwd: Path,
                  resolution_name: str) -> str:
    import matplotlib.pyplot as plt

    from replicate.figures.diagnostic_keys import POINT_KEY
    from replicate.figures.diagnostics import DiagnosticPoint
    from replicate.io import save_figure, set_provenance
    from replicate.study.pipeline import diagnostics_point_figure

    out = Path(args.figure)
    out = out if out.is_absolute() else cwd / out
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise CliError(f"--figure {args.figure}: the name must end in .png, .pdf or .svg")
    point = DiagnosticPoint(POINT_KEY, args.system, float(args.omega))
    fig, point, _ = diagnostics_point_figure(case, point, fields, integrator,
                                             fit_results=fit_results)
    # the note of the resolution that the workflow's figures carry (io.save_figure)
    set_provenance({"resolution": resolution_name, "case_file": str(case.path)})
    try:
        save_figure(fig, out)
    finally:
        set_provenance(None)
    plt.close(fig)
    return str(out)


# --------------------------------------------------------------------------------------------
# replicate claims


def default_pin(case: str, cwd: Path) -> Path:
    """Where the pinned verdicts of ``case`` are kept: ``tests/data/claims/<case>_verdicts.yaml``."""
    return cwd / "tests" / "data" / "claims" / f"{case}_verdicts.yaml"


def load_pin(path: Path) -> dict:
    """A pin file: ``verdicts`` {claim id: verdict} and optional ``provenance`` (``points``:
    Omega points per sweep of the run the verdicts were read from, ``resolution``: the name of
    its resolution; the old name ``profile`` is read with a deprecation message)."""
    from replicate.results.claims import VERDICTS
    from replicate.settings.strict_yaml import load_yaml

    data = load_yaml(path)
    verdicts = data.get("verdicts") if isinstance(data, dict) else None
    if not isinstance(verdicts, dict) or not verdicts:
        raise CliError(f"{path}: key `verdicts` must be a mapping of claim id to verdict")
    bad = {k: v for k, v in verdicts.items() if v not in VERDICTS}
    if bad:
        key, value = next(iter(bad.items()))
        raise CliError(
            f"{path}: key `verdicts.{key}` has bad value {value!r}: must be one of "
            + ", ".join(repr(v) for v in VERDICTS)
        )
    provenance = data.get("provenance") or {}
    if isinstance(provenance, dict):
        from replicate.results.pinned import PinError, with_resolution_key

        try:
            provenance = with_resolution_key(provenance, f"{path}: `provenance`")
        except PinError as exc:
            raise CliError(str(exc)) from None
    return {"verdicts": verdicts, "provenance": provenance}


def _run_points(results: Path, case: str) -> float | None:
    """Omega points per sweep of the built case (from its comparative summary), if known."""
    from replicate.results.summary import lookup, read_summary

    csv = results / case / "tables" / "comparison_summary.csv"
    if not csv.is_file():
        return None
    value = lookup(read_summary(csv), "A", "independent", "n_points")
    return value if math.isfinite(value) else None


def compare_verdicts(verdicts: dict, pinned: dict) -> list[str]:
    """One line per claim whose verdict differs from its pin (or that only one side has)."""
    lines = []
    for claim in dict.fromkeys([*pinned, *verdicts]):
        now, pin = verdicts.get(claim), pinned.get(claim)
        if now != pin:
            lines.append(f"{claim}: pinned {pin or '(not pinned)'}, now {now or '(not in the report)'}")
    return lines


def _claims_of_case(results: Path, case: str, pinned_arg: str | None, cwd: Path) -> int:
    report = results / case / "claims_report.json"
    if not report.is_file():
        raise CliError(
            f"case {case!r}: no claims report {report}; build it first "
            f"(snakemake {layout.result('report_json', case)})"
        )
    try:
        claims = json.loads(report.read_text())["claims"]
        verdicts = {c["id"]: c["verdict"] for c in claims}
    except (ValueError, KeyError, TypeError) as exc:
        raise CliError(f"{report}: not a claims report ({exc})") from None
    width = max(len(c["id"]) for c in claims) if claims else 5
    print(f"case {case}: {report}")
    print(f"  {'claim':<{width}}  {'verdict':<13}  section")
    for c in claims:
        print(f"  {c['id']:<{width}}  {c['verdict']:<13}  {c.get('section', '')}")
    counts = {v: sum(x == v for x in verdicts.values()) for v in dict.fromkeys(verdicts.values())}
    print("  " + ", ".join(f"{v}: {n}" for v, n in counts.items()))

    pin_path = given_file("--pinned", pinned_arg, cwd) if pinned_arg else default_pin(case, cwd)
    if not pin_path.is_file():
        print(f"  no pinned verdicts for case {case!r} ({pin_path}); nothing compared")
        return EXIT_OK
    pin = load_pin(pin_path)
    pin_points = pin["provenance"].get("points")
    run_points = _run_points(results, case)
    if pin_points is not None and run_points is not None and run_points != pin_points:
        raise CliError(
            f"{pin_path} pins a run with {pin_points:g} Omega points per sweep "
            f"(resolution {pin['provenance'].get('resolution', '?')!r}); {layout.case_dir(case)} has "
            f"{run_points:g}: not comparable; give --pinned with a pin of this resolution"
        )
    changed = compare_verdicts(verdicts, pin["verdicts"])
    if changed:
        print(f"  pinned verdicts CHANGED ({pin_path}), {len(changed)} claim(s):")
        for line in changed:
            print(f"    {line}")
        return EXIT_NO
    print(f"  pinned verdicts unchanged ({len(pin['verdicts'])} claims, {pin_path})")
    return EXIT_OK


def cmd_claims(args, cwd: Path) -> int:
    results = Path(args.results)
    results = results if results.is_absolute() else cwd / results
    if args.case:
        cases = [args.case]
    else:
        cases = sorted(p.parent.name for p in results.glob("*/claims_report.json"))
        if not cases:
            raise CliError(f"no built case under {results} (no {results}/<case>/claims_report.json)")
    if args.pinned and len(cases) > 1:
        raise CliError("--pinned applies to one case: name the case")
    status = EXIT_OK
    for case in cases:
        status = max(status, _claims_of_case(results, case, args.pinned, cwd))
    return status


# --------------------------------------------------------------------------------------------
# replicate check-report


def cmd_check_report(args, cwd: Path) -> int:
    from replicate import report_check

    try:
        import snakemake  # noqa: F401  (the report check reads rule `all` through its API)
    except ImportError:
        raise CliError(
            "needs Snakemake, which reads the workflow's targets: pip install -r requirements.txt "
            "(or the package's `workflow` extra)"
        ) from None
    try:
        return report_check.check(args.report, args.snakefile, args.config)
    except report_check.ReportCheckError as exc:
        raise CliError(str(exc)) from None


# --------------------------------------------------------------------------------------------


def parser() -> argparse.ArgumentParser:
    from replicate import __version__

    top = argparse.ArgumentParser(
        prog="replicate",
        description="Helical-gear backlash replication: single points, claim verdicts, report check.",
    )
    top.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "point",
        help="simulate one point of a case (class, period, largest exponent, max |D|)",
        description="Simulate one point as the independent sweep does (the case's initial state, "
        "transient, record, Lyapunov phase and classification) and print its class, period, largest "
        "Lyapunov exponent with its standard error, max |D| and status. Exit status 1 if the "
        "integration failed.",
    )
    p.add_argument("case", help="case name: the file data/cases/<case>.yaml of the working directory")
    p.add_argument("system", help="a system of the case (the paper's: A piecewise-linear backlash, "
                   "B polynomial)")
    p.add_argument("omega", type=float, help="excitation frequency Omega (non-dimensional)")
    p.add_argument("--case-file", metavar="PATH", help="the case file (default data/cases/<case>.yaml)")
    p.add_argument("--resolution", metavar="NAME",
                   help="resolution of the workflow settings (default: the one they select)")
    p.add_argument("--settings", metavar="PATH",
                   help="workflow settings file (default workflow/config.yaml, else the packaged one)")
    p.add_argument("--fit-results", metavar="PATH",
                   help="table1_fit_coefficients.csv, for a case with fitted System B coefficients "
                   "(default results/<case>/tables/table1_fit_coefficients.csv)")
    p.add_argument("--figure", metavar="PATH",
                   help="also write the point's diagnostics figure (.png, .pdf or .svg)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=cmd_point)

    c = sub.add_parser(
        "claims",
        help="verdict table of a built case; exit status 1 if the pinned verdicts changed",
        description="Print the claim verdicts of results/<case>/claims_report.json and compare them "
        "with the pinned verdicts (default tests/data/claims/<case>_verdicts.yaml, if present). Exit "
        "status 1 if a verdict changed, 2 if the pin is for another resolution.",
    )
    c.add_argument("case", nargs="?", help="case name (default: every case built under --results)")
    c.add_argument("--pinned", metavar="PATH",
                   help="pin file: `verdicts: {claim: verdict}`, optional `provenance: {points: N}`")
    c.add_argument("--results", default="results", metavar="DIR", help="results directory (default results)")
    c.set_defaults(run=cmd_claims)

    r = sub.add_parser(
        "check-report",
        help="check that a Snakemake report holds every target of rule all",
        description="Exit status 1 and a list of what is missing unless the HTML report "
        "(snakemake --report) holds every target of the workflow's rule all, or a twin of it.",
    )
    r.add_argument("report", help="the HTML report")
    r.add_argument("--snakefile", default="Snakefile")
    r.add_argument("--config", nargs="*", default=[], metavar="KEY=VALUE", help="as for snakemake")
    r.set_defaults(run=cmd_check_report)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    from replicate.settings.errors import ConfigError

    args = parser().parse_args(argv)
    try:
        return args.run(args, Path.cwd())
    except (CliError, ConfigError) as exc:
        print(f"replicate {args.command}: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        sys.stderr.close()
        return EXIT_OK
    except OSError as exc:  # a full disk, a read-only directory: name the file, no traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"replicate {args.command}: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_ERROR
    except Exception as exc:  # a bug, not the input's fault: one line, the traceback on request
        if os.environ.get("REPLICATE_TRACEBACK"):
            raise
        print(
            f"replicate {args.command}: internal error {type(exc).__name__}: {exc} (a bug; "
            "rerun with REPLICATE_TRACEBACK=1 for the traceback and report it)",
            file=sys.stderr,
        )
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
