"""Inputs a hostile or careless user may give (issue 13, "Inputs without bounds"): each is refused
before any job with a message naming the file (or the command line), the key, the value and what
is allowed -- or, for valid YAML the loader used to refuse (merge keys), accepted."""

from __future__ import annotations

import os

import pytest
import yaml

from replicate.physics.case_loading import load_case
from replicate.settings.case import available_cases
from replicate.settings.errors import ConfigError
from replicate.settings.strict_yaml import MAX_YAML_VALUES, load_yaml
from replicate.study.load import load_workflow_config

from helpers import alias_bomb, set_key


# --------------------------------------------------------------------------------------------
# the YAML loader


def test_alias_bomb_is_refused_before_any_value_is_built(tmp_path, monkeypatch, repo_root):
    """The bound is on work, not time: the refusal comes before a single value of the document
    is constructed (the composed node graph shares each anchored node, so composing it and
    counting its expanded size, one visit per node, are linear in the text)."""
    from replicate.settings import strict_yaml

    built = []
    for loader in (strict_yaml._StrictLoader, strict_yaml._FastStrictLoader):
        def counting(self, node, deep=False, construct=loader.construct_object):
            built.append(node)
            return construct(self, node, deep=deep)

        monkeypatch.setattr(loader, "construct_object", counting)
    monkeypatch.setattr(strict_yaml, "_PARSED", {})  # parsed here, not taken from the cache
    load_case(repo_root / "data" / "cases" / "paper.yaml")
    assert len(built) > 100  # the count sees the loader's work on a real case file
    built.clear()
    path = tmp_path / "bomb.yaml"
    path.write_text("description: x\n" + alias_bomb())
    with pytest.raises(ConfigError) as info:
        load_case(path)
    assert built == []
    message = str(info.value)
    assert message.startswith(f"{path}: YAML error")
    assert f"more than {MAX_YAML_VALUES} values" in message and "aliases" in message


def test_a_parsed_document_is_reused_only_for_the_same_text_and_handed_out_as_a_copy(tmp_path):
    """The parse cache (planning reads the same files once per job): a changed file is parsed
    again, and a caller that changes what it got does not change what the next caller gets."""
    path = tmp_path / "settings.yaml"
    path.write_text("a: {b: [1, 2]}\n")
    first = load_yaml(path)
    first["a"]["b"].append(3)
    assert load_yaml(path) == {"a": {"b": [1, 2]}}
    path.write_text("a: {b: [4]}\n")
    assert load_yaml(path) == {"a": {"b": [4]}}


@pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML built without libyaml")
def test_libyaml_and_pure_python_parsers_read_every_shipped_file_alike(repo_root):
    """The fast loader (libyaml's parser) and the pure-Python one give equal documents for every
    YAML file the project ships, and a file that fails gives the pure-Python loader's error."""
    from replicate.settings import strict_yaml

    files = sorted(p for d in ("data", "workflow", "tests/data") for p in (repo_root / d).rglob("*.yaml"))
    assert len(files) >= 10  # the cases, schemas, config, published data, pinned verdicts
    for path in files:
        text = path.read_text()
        fast = yaml.load(text, Loader=strict_yaml._FastStrictLoader)
        assert fast == yaml.load(text, Loader=strict_yaml._StrictLoader), path
    assert yaml.CSafeLoader in strict_yaml._FastStrictLoader.__mro__
    for bad in ("a: [1, 2\n", "a: 1\na: 2\n", "a: b: c\n", "- x\ny: 1\n"):
        with pytest.raises(yaml.YAMLError) as pure:
            yaml.load(bad, Loader=strict_yaml._StrictLoader)
        with pytest.raises(yaml.YAMLError) as chosen:
            strict_yaml._parse(bad)
        assert str(chosen.value) == str(pure.value), bad


def test_recursive_alias_is_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("a: &x [1, *x]\n")
    with pytest.raises(ConfigError, match="recursive alias"):
        load_yaml(path)


def test_merge_keys_are_accepted_and_may_be_overridden(tmp_path, repo_root):
    """`<<: *mu_p` (valid YAML 1.1) used to be refused as invalid YAML."""
    import re

    text = (repo_root / "data" / "cases" / "paper.yaml").read_text()
    text, n = re.subn(r"  mu_p:\n", "  mu_p: &mass\n", text, count=1)
    text, m = re.subn(r"  mu_g:\n    value: 0\.25\n    reason: [^\n]*\n", "  mu_g:\n    <<: *mass\n    value: 0.3\n", text, count=1)
    assert n == m == 1
    path = tmp_path / "merge.yaml"
    path.write_text(text)
    case = load_case(path)
    assert case.parameters["mu_g"] == 0.3
    assert case.reason("mu_g") == case.reason("mu_p")


def test_a_key_given_twice_next_to_a_merge_key_is_still_refused(tmp_path):
    path = tmp_path / "twice.yaml"
    path.write_text("base: &b {x: 1}\nc:\n  <<: *b\n  y: 2\n  y: 3\n")
    with pytest.raises(ConfigError, match="key 'y' is given twice"):
        load_yaml(path)


@pytest.mark.parametrize(
    "content, words",
    [
        ("description: x\n".encode("utf-16"), "looks like UTF-16"),
        (bytes(range(256)) * 4, "not UTF-8 text"),
        (b"description: x\x00\n", "unacceptable character"),
    ],
    ids=["utf-16", "binary", "nul-byte"],
)
def test_binary_or_utf16_case_file_names_the_file(tmp_path, content, words):
    path = tmp_path / "odd.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as info:
        load_case(path)
    assert str(info.value).startswith(f"{path}: ")
    assert words in str(info.value)


def test_case_file_that_is_a_directory_or_a_dangling_link(tmp_path):
    cases = tmp_path / "data" / "cases"
    cases.mkdir(parents=True)
    (cases / "real.yaml").write_text("description: x\n")
    (cases / "folder.yaml").mkdir()
    os.symlink(tmp_path / "nowhere.yaml", cases / "dangling.yaml")
    assert available_cases(tmp_path) == ["real"]
    with pytest.raises(ConfigError, match="a directory, not a file"):
        load_yaml(cases / "folder.yaml")
    with pytest.raises(ConfigError, match="a symbolic link to a missing file"):
        load_yaml(cases / "dangling.yaml")


# --------------------------------------------------------------------------------------------
# bounds of every size a user sets


@pytest.mark.parametrize(
    "dotted, value, allowed",
    [
        ("fit.half_widths.step", 1e-12, "must be >= 0.001"),
        ("fit.spacings", [1e-300], "must be >= 0.0001"),
        ("published_overrides.xi33", 1e300, "must be <= 10"),
        ("published_overrides.xi11", 1e300, "must be <= 10"),
        ("unstated.e_a.value", 1e300, "must be <= 100"),
        ("sweep.omega", {"start": 0.1, "stop": 1e300}, "must be <= 100"),
        ("summary.min_run_points", 10**9, "must be <= 1000"),
        ("diagnostics", [1.0 + k / 100 for k in range(51)], "must have at most 50 items"),
        ("robustness.parameters.e_a", [0.1 * (k + 1) for k in range(21)], "must have at most 20 items"),
    ],
)
def test_case_sizes_have_upper_bounds_stated_in_the_message(
    tmp_path, paper_case_data, write_yaml, dotted, value, allowed
):
    path = write_yaml(tmp_path / "big.yaml", set_key(paper_case_data, dotted, value))
    with pytest.raises(ConfigError) as info:
        load_case(path)
    message = str(info.value)
    assert f"{path}: key `{dotted}" in message and allowed in message, message


def test_too_many_fit_half_widths(tmp_path, paper_case_data, write_yaml):
    set_key(paper_case_data, "fit.half_widths", {"start": 1.5, "stop": 100.0, "step": 0.001})
    path = write_yaml(tmp_path / "many.yaml", paper_case_data)
    with pytest.raises(ConfigError, match="holds 98501 candidate half-widths; it must hold at most 1000"):
        load_case(path)


def test_integer_of_400_digits(tmp_path, paper_case_data, write_yaml):
    text = yaml.safe_dump(paper_case_data, sort_keys=False)
    text = text.replace("  mu_p:\n    value: 0.25", "  mu_p:\n    value: " + "9" * 400, 1)
    path = tmp_path / "huge.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_case(path)
    message = str(info.value)
    assert f"{path}: key `unstated.mu_p.value` has bad value" in message
    assert "(400 digits)" in message and "must be at most" in message


@pytest.mark.parametrize(
    "dotted, value, allowed",
    [
        ("resolutions.paper.sweep.points", 1_000_000_000, "must be <= 100000"),
        ("resolutions.paper.sweep.chunks", 10**6, "must be <= 1000"),
        ("resolutions.paper.sweep.record_periods", 10**9, "must be <= 4096"),
        ("resolutions.paper.sweep.rtol", 1e-300, "must be >= 1e-13"),
        ("resolutions.paper.sweep.transient_min_time", 1e300, "must be <= 1000000.0"),
        ("resolutions.ci.robustness.sweep.points", 10**9, "must be <= 100000"),
        ("cases", ["a" * 300], "must have at most 64 characters"),
    ],
)
def test_workflow_sizes_have_upper_bounds(workflow_config_data, dotted, value, allowed):
    set_key(workflow_config_data, dotted, value)
    with pytest.raises(ConfigError) as info:
        load_workflow_config(data=workflow_config_data)
    assert allowed in str(info.value), str(info.value)


def test_robustness_values_that_print_alike_are_refused(tmp_path, paper_case_data, write_yaml):
    set_key(paper_case_data, "robustness.parameters.e_a", [0.14, 0.1400000001])
    path = write_yaml(tmp_path / "alike.yaml", paper_case_data)
    with pytest.raises(ConfigError) as info:
        load_case(path)
    message = str(info.value)
    assert f"{path}: key `robustness.parameters.e_a` has values 0.14 and 0.1400000001" in message
    assert "print as 0.14" in message


def test_unknown_key_from_the_command_line_is_blamed_on_it(workflow_config_data):
    workflow_config_data["resolutoin"] = "paper"
    with pytest.raises(ConfigError) as info:
        load_workflow_config(data=workflow_config_data, sources={"resolutoin": "--config resolutoin=paper"})
    message = str(info.value)
    assert "--config resolutoin=paper: unknown key(s) `resolutoin` (did you mean `resolution`?)" in message
    assert "config.yaml" not in message
