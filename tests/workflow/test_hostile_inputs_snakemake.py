"""Hostile inputs (tests/unit/test_hostile_inputs.py) through Snakemake, where the user meets
them: each is refused while the workflow is parsed, before any job."""

from __future__ import annotations

from replicate.settings.strict_yaml import MAX_YAML_VALUES

from helpers import alias_bomb

# --------------------------------------------------------------------------------------------
# through snakemake, where the user meets them


def _refused(result, *parts: str) -> str:
    output = result.stdout
    assert result.returncode != 0, output
    for part in parts:
        assert part in output, (part, output)
    assert "Nothing was run" in output, output
    assert "Traceback (most recent call last)" not in output, output
    return output


def test_snakemake_blames_a_misspelt_command_line_key_on_the_command_line(workflow_copy, snakemake):
    result = snakemake(workflow_copy, dry_run=True, config={"resolutoin": "paper"})
    output = _refused(result, "--config resolutoin=paper: unknown key(s) `resolutoin`")
    assert "config.yaml: unknown" not in output


def test_snakemake_blames_configfile_and_lists_every_problem(workflow_copy, snakemake, write_yaml):
    extra = write_yaml(
        workflow_copy / "mine.yaml",
        {"resolutions": {"ci": {"robustness": {"sweep": {"points": 1, "chunks": 0}}},
                      "paper": {"sweep": {"points": 1_000_000_000}}}},
    )
    result = snakemake(workflow_copy, dry_run=True, extra=("--configfile", str(extra)))
    output = _refused(
        result,
        f"--configfile {extra}: key `resolutions.ci.robustness.sweep.points` has bad value 1: must be >= 2",
        f"--configfile {extra}: key `resolutions.ci.robustness.sweep.chunks` has bad value 0: must be >= 1",
        f"--configfile {extra}: key `resolutions.paper.sweep.points` has bad value 1000000000: "
        "must be <= 100000",
    )
    assert "workflow/config.yaml: key" not in output


def test_snakemake_refuses_a_key_given_twice_in_a_configfile(workflow_copy, snakemake):
    extra = workflow_copy / "twice.yaml"
    extra.write_text("resolution: ci\nresolution: paper\n")
    result = snakemake(workflow_copy, dry_run=True, extra=("--configfile", str(extra)))
    _refused(result, f"--configfile {extra}: YAML error (line 2, column 1): key 'resolution' is given twice")


def test_snakemake_refuses_hostile_case_files_before_any_job(workflow_copy, snakemake):
    cases = workflow_copy / "data" / "cases"
    (cases / "bomb.yaml").write_text("description: x\n" + alias_bomb())
    (cases / "utf16.yaml").write_bytes((cases / "paper.yaml").read_text().encode("utf-16"))
    (cases / "folder.yaml").mkdir()
    # `all`, not a dry run: the refusal must come before any job (no results/ below). The timeout
    # is a hang guard (an expanded bomb would never finish), not a measure of speed.
    result = snakemake(workflow_copy, "all", config={"cases": "[bomb,utf16,paper]"}, timeout=600)
    _refused(
        result,
        f"{cases / 'bomb.yaml'}: YAML error",
        f"more than {MAX_YAML_VALUES} values",
        f"{cases / 'utf16.yaml'}: not UTF-8 text",
    )
    assert not (workflow_copy / "results").exists()
    result = snakemake(workflow_copy, dry_run=True, config={"cases": "[ghost]"})
    output = _refused(result, "available cases are bomb, decomposition, paper, utf16")
    assert "folder" not in output


def test_snakemake_refuses_a_300_character_case_name(workflow_copy, snakemake):
    result = snakemake(workflow_copy, dry_run=True, config={"cases": f"[{'a' * 300}]"})
    _refused(result, "key `cases.0` has bad value", "must have at most 64 characters")
    assert "File name too long" not in result.stdout


def test_snakemake_blames_a_bad_maps_setting_on_its_configfile(workflow_copy, snakemake, write_yaml):
    """A maps axis too fine to plan (counted, not built) given in a --configfile is that file's
    to fix, not workflow/config.yaml's."""
    extra = write_yaml(workflow_copy / "maps.yaml",
                       {"resolutions": {"ci": {"maps": {"axes": {"e_a": {"step": 1e-7}}}}}})
    result = snakemake(workflow_copy, dry_run=True, config={"resolution": "ci"},
                       extra=("--configfile", str(extra)))
    output = _refused(result, f"--configfile {extra}: key `resolutions.ci.maps.axes.e_a.step` "
                      "has bad value 1e-07")
    assert "workflow/config.yaml: key" not in output
