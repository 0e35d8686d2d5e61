"""``replicate``'s answers to bad input, in process: one line naming the argument, exit status 2,
no traceback, and nothing integrated (issue 28). The real runs of the command are in
tests/workflow/test_cli.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from replicate import cli
from replicate.settings.paths import workflow_root
from replicate.settings.schema import load_schema

REPO = Path(__file__).resolve().parents[2]


def _run(argv, capsys, cwd: Path = REPO, monkeypatch=None):
    if monkeypatch is not None:
        monkeypatch.chdir(cwd)
    status = cli.main(argv)
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.mark.parametrize("omega", ["1e300", "1e6", "1e-300", "0", "-1", "nan", "inf", "100.5", "0.0009"])
def test_point_omega_outside_the_sweep_range_is_refused(omega, capsys, monkeypatch):
    status, out, err = _run(["point", "paper", "A", omega], capsys, monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR and out == ""
    assert err.count("\n") == 1 and err.startswith("replicate point: omega: bad value")
    assert "[0.001, 100]" in err


def test_point_omega_range_is_the_case_schema_s():
    start = load_schema("case")["properties"]["sweep"]["properties"]["omega"]["properties"]["start"]
    assert cli.omega_range(None) == (start["minimum"], start["maximum"]) == (0.001, 100)


@pytest.mark.parametrize("option", ["--case-file", "--settings"])
def test_a_directory_given_as_a_file_is_named_as_such(option, tmp_path, capsys, monkeypatch):
    status, out, err = _run(["point", "paper", "A", "1.43", option, str(tmp_path)], capsys,
                            monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR
    assert f"{option} {tmp_path}: is a directory, not a file" in err
    assert err.count("\n") == 1


def test_pinned_directory_is_named_as_such(tmp_path, capsys, monkeypatch):
    results = tmp_path / "results" / "c"
    results.mkdir(parents=True)
    (results / "claims_report.json").write_text('{"claims": [{"id": "x", "verdict": "HOLDS"}]}')
    status, _, err = _run(["claims", "c", "--results", str(tmp_path / "results"), "--pinned",
                           str(tmp_path)], capsys, monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR and "is a directory, not a file" in err


def test_case_file_prefers_the_local_case_then_the_shipped_one(tmp_path):
    """A local data/cases/<name>.yaml overrides the case of that name shipped with the package;
    without one, the shipped case is used (here the checkout's, as in an editable install)."""
    shipped = workflow_root() / "data" / "cases" / "paper.yaml"
    assert cli.case_file("paper", None, tmp_path) == shipped
    local = tmp_path / "data" / "cases" / "paper.yaml"
    local.parent.mkdir(parents=True)
    local.write_text(shipped.read_text())
    assert cli.case_file("paper", None, tmp_path) == local
    with pytest.raises(cli.CliError, match="case 'nope': no case file .* the cases are .*paper"):
        cli.case_file("nope", None, tmp_path)


REPORT = '<html>{"results/paper/fit/fit_setup.json": {"name": "x"}}</html>'


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda d: d, "is a directory, not a report file"),
        (lambda d: d / "none.html", "file not found"),
        (lambda d: _write(d / "page.html", "<html>hello</html>"), "not a Snakemake report"),
    ],
    ids=["directory", "missing", "not-a-report"],
)
def test_check_report_bad_report_file(make, message, tmp_path, capsys, monkeypatch):
    report = make(tmp_path)
    status, _, err = _run(["check-report", str(report)], capsys, monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR and message in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "item, message",
    [("resolution", "--config resolution: must be KEY=VALUE"),
     ("=ci", "--config =ci: must be KEY=VALUE"),
     ("resolution=[", "--config resolution=[: the value is not valid YAML")],
)
def test_check_report_malformed_config(item, message, tmp_path, capsys, monkeypatch):
    report = _write(tmp_path / "report.html", REPORT)
    status, _, err = _run(["check-report", str(report), "--config", item], capsys,
                          monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR and message in err


def test_check_report_missing_snakefile(tmp_path, capsys, monkeypatch):
    report = _write(tmp_path / "report.html", REPORT)
    status, _, err = _run(["check-report", str(report), "--snakefile", str(tmp_path / "Snakefile")],
                          capsys, monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR and "--snakefile" in err and "file not found" in err


def test_unexpected_error_is_one_line_without_traceback(capsys, monkeypatch):
    def broken(args, cwd):
        raise KeyError("x")

    monkeypatch.setattr(cli, "cmd_claims", broken)
    monkeypatch.delenv("REPLICATE_TRACEBACK", raising=False)
    status, _, err = _run(["claims"], capsys, monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR
    assert err.startswith("replicate claims: internal error KeyError") and err.count("\n") == 1


def test_os_error_names_the_file(capsys, monkeypatch):
    def full_disk(args, cwd):
        raise OSError(28, "No space left on device", "/tmp/out.png")

    monkeypatch.setattr(cli, "cmd_claims", full_disk)
    status, _, err = _run(["claims"], capsys, monkeypatch=monkeypatch)
    assert status == cli.EXIT_ERROR
    assert err == "replicate claims: /tmp/out.png: No space left on device\n"


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
