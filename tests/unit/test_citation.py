"""``CITATION.cff`` (issue 29): valid Citation File Format 1.2.0, the package's version, and the
replicated paper as the paper text gives it.

Validated against the format's own schema, vendored in ``tests/data/cff/`` (source and license in
its README), so no network is needed.
"""

from __future__ import annotations

import copy
import json
import re
import tomllib
from pathlib import Path

import jsonschema
import pytest
import yaml

import replicate

REPO = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((REPO / "tests" / "data" / "cff" / "schema-1.2.0.json").read_text())
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())


@pytest.fixture(scope="module")
def citation() -> dict:
    return yaml.safe_load((REPO / "CITATION.cff").read_text())


def _errors(data) -> list[str]:
    validator = jsonschema.Draft7Validator(SCHEMA, format_checker=jsonschema.FormatChecker())
    return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}"
            for e in validator.iter_errors(data)]


def test_vendored_schema_is_the_1_2_0_schema():
    assert SCHEMA["$id"] == "https://citation-file-format.github.io/1.2.0/schema.json"
    jsonschema.Draft7Validator.check_schema(SCHEMA)


def test_citation_file_is_valid_cff_1_2_0(citation):
    assert citation["cff-version"] == "1.2.0"
    assert _errors(citation) == []


def test_schema_rejects_what_the_citation_file_must_not_lack(citation):
    """The validation bites: without the required `authors`, or with a reference that is not an
    allowed type, the file is invalid."""
    no_authors = {k: v for k, v in citation.items() if k != "authors"}
    assert any("'authors' is a required property" in e for e in _errors(no_authors))
    bad_type = copy.deepcopy(citation)
    bad_type["references"][0]["type"] = "paper"
    assert any(e.startswith("references/0/type") for e in _errors(bad_type))


def test_version_and_license_are_the_package_s(citation):
    assert str(citation["version"]) == PYPROJECT["project"]["version"] == replicate.__version__
    assert citation["license"] == PYPROJECT["project"]["license"]


def test_reference_is_the_replicated_paper_as_its_text_gives_it(citation, paper_text):
    (paper,) = [r for r in citation["references"] if r["type"] == "article"]
    title = paper_text.splitlines()[0].strip()
    assert paper["title"] == title
    assert f"'{title}'" in PYPROJECT["project"]["description"]
    # the text gives no bibliographic data beyond its title (CITATION.cff says so): should a
    # text with a DOI or a journal line turn up, this fails and the reference is to be completed
    assert not re.search(r"\b10\.\d{4,9}/\S+", paper_text)
    assert not re.search(r"\b(doi|journal|vol\.|volume)\b", paper_text, re.I)
    assert not {"doi", "journal", "year", "volume", "issue"} & set(paper)
