"""The ``replicate`` command, driven as a user drives it: the installed console script, in a
subprocess, from a chosen working directory."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from replicate import io
from replicate.results.claims import write_report
from replicate.results.summary import wide_table

REPO = Path(__file__).resolve().parents[2]
CLAIMS_DATA = REPO / "tests" / "data" / "claims"


def replicate_command() -> str:
    """The ``replicate`` console script of the running environment (what pip installed)."""
    script = Path(sys.executable).with_name("replicate")
    found = str(script) if script.is_file() else shutil.which("replicate")
    if not found:
        pytest.fail("no `replicate` console script in this environment (pip install -e . installs it)")
    return found


def run(*args: str, cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [replicate_command(), *args],
        cwd=cwd,
        env=dict(os.environ, MPLBACKEND="Agg"),
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_help_lists_the_three_commands(tmp_path):
    result = run("--help", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    for command in ("point", "claims", "check-report"):
        assert command in result.stdout


# --------------------------------------------------------------------------------------------
# replicate point


def test_point_of_the_paper_case_is_chaotic_at_1_43(tmp_path):
    figure = tmp_path / "point.png"
    result = run("point", "paper", "A", "1.43", "--figure", str(figure), cwd=REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = dict(
        (k.strip(), v.strip()) for k, v in (l.split(":", 1) for l in result.stdout.splitlines()[1:])
    )
    assert lines["class"] == "chaotic"
    assert lines["period"] == "none"
    lle, err = lines["largest Lyapunov exponent"].split("+/-")
    # the paper-resolution sweep reads 0.098 +/- 0.005 here (clearly positive: chaos)
    assert float(lle) > 5 * float(err) > 0
    assert float(lines["max |D|"]) > 1.0
    assert lines["status"] == "0 (ok)"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the note of the resolution in the lower right corner, as on the workflow's figures (grey
    # text: ~320 pixels darker than 0.9 there; 7 without the note, the edge of a panel)
    import matplotlib.image

    pixels = matplotlib.image.imread(figure)
    height, width = pixels.shape[:2]
    corner = pixels[int(0.975 * height):, int(0.85 * width):, :3]
    assert (corner.min(axis=2) < 0.9).sum() > 100, "no resolution note on the figure"


def test_point_json_matches_the_sweep_code(tmp_path):
    from replicate.analysis import sweep
    from replicate.physics.case_loading import load_case
    from replicate.study.load import load_workflow_config

    result = run("point", "paper", "B", "2.5", "--resolution", "ci", "--json", cwd=REPO)
    assert result.returncode == 0, result.stderr
    got = json.loads(result.stdout)
    case = load_case(REPO / "data" / "cases" / "paper.yaml")
    settings = load_workflow_config(root=REPO)["resolutions"]["ci"]["sweep"]
    expected = sweep.independent_point(case, "B", 2.5, settings)
    assert got["resolution"] == "ci"
    for key in ("motion_class", "period", "largest_lyapunov", "largest_lyapunov_err", "max_abs_d", "status"):
        assert got[key] == expected[key], key


def test_point_finds_the_case_in_the_working_directory(tmp_path):
    """Case files resolve against the working directory first: a case only there works, and a
    missing one is named with the directory searched and the cases there and shipped."""
    data = yaml.safe_load((REPO / "data" / "cases" / "paper.yaml").read_text())
    data["unstated"]["e_a"]["value"] = 0.0  # no excitation: the loaded rest state, period-1
    (tmp_path / "data" / "cases").mkdir(parents=True)
    (tmp_path / "data" / "cases" / "quiet.yaml").write_text(yaml.safe_dump(data))
    result = run("point", "quiet", "A", "1.43", "--resolution", "ci", "--json", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["motion_class"] == "periodic"

    # a name neither there nor shipped with the package (whose paper case a directory without
    # its own paper.yaml gets: tests/unit/test_cli_errors.py, .ci/check_install.sh)
    missing = run("point", "nope", "A", "1.43", cwd=tmp_path)
    assert missing.returncode == 2
    assert str(tmp_path / "data" / "cases" / "nope.yaml") in missing.stderr
    assert "the cases are decomposition, paper, quiet" in missing.stderr

    given = run("point", "other", "A", "1.43", "--resolution", "ci", "--json",
                "--case-file", str(tmp_path / "data" / "cases" / "quiet.yaml"), cwd=tmp_path / "data")
    assert given.returncode == 0, given.stderr


def test_point_rejects_bad_arguments_with_a_message(tmp_path):
    bad_system = run("point", "paper", "C", "1.0", cwd=REPO)
    assert bad_system.returncode == 2 and "must be one of the systems of case 'paper' (A, B), got 'C'" in bad_system.stderr
    bad_omega = run("point", "paper", "A", "-1", cwd=REPO)
    assert bad_omega.returncode == 2 and "omega: bad value -1.0: must be a number in [0.001, 100]" in bad_omega.stderr
    bad_resolution = run("point", "paper", "A", "1.0", "--resolution", "fast", cwd=REPO)
    assert bad_resolution.returncode == 2 and "has no resolution 'fast'" in bad_resolution.stderr


# --------------------------------------------------------------------------------------------
# replicate claims


@pytest.fixture
def built_case(tmp_path, paper_summary) -> Path:
    """A working directory holding results/paper/ as the workflow writes it, from the pinned slim
    sweep fixture: the comparative summary and the claims report."""
    csv = tmp_path / "results" / "paper" / "tables" / "comparison_summary.csv"
    io.write_csv(csv, wide_table(paper_summary.table))
    write_report(csv, tmp_path / "results" / "paper" / "claims_report.md",
                 tmp_path / "results" / "paper" / "claims_report.json", "claims")
    return tmp_path


def _report_verdicts(workdir: Path) -> dict:
    report = json.loads((workdir / "results" / "paper" / "claims_report.json").read_text())
    return {c["id"]: c["verdict"] for c in report["claims"]}


def test_claims_compares_with_the_default_pin_of_the_paper_case(built_case):
    """From the checkout's layout, `replicate claims paper` reads the pin
    tests/data/claims/paper_verdicts.yaml; the fixture run is the pinned run, so nothing changed."""
    pins = built_case / "tests" / "data" / "claims"
    pins.mkdir(parents=True)
    shutil.copy(CLAIMS_DATA / "paper_verdicts.yaml", pins)
    result = run("claims", "paper", cwd=built_case)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "pinned verdicts unchanged" in result.stdout
    assert "A_period5_window" in result.stdout


def test_claims_exit_status_1_names_the_changed_verdict(built_case, write_yaml):
    verdicts = _report_verdicts(built_case)
    pin = write_yaml(built_case / "pin.yaml", {"provenance": {"points": 2000}, "verdicts": verdicts})
    same = run("claims", "paper", "--pinned", str(pin), cwd=built_case)
    assert same.returncode == 0, same.stdout + same.stderr

    flipped = dict(verdicts, A_period5_window="DOES NOT HOLD" if verdicts["A_period5_window"] == "HOLDS" else "HOLDS")
    write_yaml(pin, {"verdicts": flipped})
    changed = run("claims", "paper", "--pinned", "pin.yaml", cwd=built_case)
    assert changed.returncode == 1
    assert f"A_period5_window: pinned {flipped['A_period5_window']}, now {verdicts['A_period5_window']}" in changed.stdout

    extra = dict(verdicts, not_a_claim="HOLDS")
    write_yaml(pin, {"verdicts": extra})
    assert run("claims", "paper", "--pinned", "pin.yaml", cwd=built_case).returncode == 1


def test_claims_refuses_a_pin_of_another_resolution(built_case, write_yaml):
    pin = write_yaml(built_case / "pin.yaml",
                     {"provenance": {"points": 200, "resolution": "ci"}, "verdicts": _report_verdicts(built_case)})
    result = run("claims", "paper", "--pinned", str(pin), cwd=built_case)
    assert result.returncode == 2
    assert "pins a run with 200 Omega points" in result.stderr and "has 2000" in result.stderr


def test_claims_without_a_pin_or_a_build(built_case, tmp_path):
    unpinned = run("claims", cwd=built_case)  # every built case; no pin file in this directory
    assert unpinned.returncode == 0, unpinned.stderr
    assert "no pinned verdicts for case 'paper'" in unpinned.stdout
    empty = tmp_path / "empty"
    empty.mkdir()
    nothing = run("claims", "paper", cwd=empty)
    assert nothing.returncode == 2 and "no claims report" in nothing.stderr


# --------------------------------------------------------------------------------------------
# replicate check-report


def test_check_report_is_the_report_check(tmp_path):
    """Same answer as `python -m replicate.report_check`, through the command (exit 1: the report
    lacks targets); a missing file is a usage error."""
    report = tmp_path / "report.html"
    report.write_text('<html>{"results/paper/fit/fit_setup.json": {"name": "x"}}</html>')
    args = [str(report), "--snakefile", str(REPO / "Snakefile"), "--config", "resolution=ci"]
    result = run("check-report", *args, cwd=REPO)
    module = subprocess.run([sys.executable, "-m", "replicate.report_check", *args], cwd=REPO,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == module.returncode == 1, result.stdout + result.stderr
    assert "missing from the report" in result.stdout
    assert result.stdout == module.stdout
    missing = run("check-report", str(tmp_path / "none.html"), cwd=tmp_path)
    assert missing.returncode == 2 and "file not found" in missing.stderr
