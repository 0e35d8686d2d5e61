"""``docs/api.md`` cannot go stale: every ```python block of the page runs, and
``replicate.__all__`` is exactly the names the page documents (its ``###`` headings), each
importable from ``replicate`` (issue 29).

Each block runs in a fresh namespace, from the repository root (the page says so: its examples
read ``data/cases/`` and ``tests/data/claims/`` by relative paths), so that no block leans on
another's variables.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import replicate

REPO = Path(__file__).resolve().parents[2]
PAGE = (REPO / "docs" / "api.md").read_text()
BLOCKS = re.findall(r"^```python\n(.*?)^```$", PAGE, re.S | re.M)
#: the names of each ``### `a`, `b``` heading
DOCUMENTED = [name for heading in re.findall(r"^### (.+)$", PAGE, re.M)
              for name in re.findall(r"`([A-Za-z_]\w*)`", heading)]


def test_page_has_examples_and_headings():
    assert len(BLOCKS) >= 6 and DOCUMENTED


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_example_runs(code, monkeypatch):
    monkeypatch.chdir(REPO)
    exec(compile(code, "docs/api.md", "exec"), {"__name__": "__api_example__"})


def test_all_is_exactly_the_documented_api():
    assert sorted(replicate.__all__) == sorted(DOCUMENTED)
    assert len(set(DOCUMENTED)) == len(DOCUMENTED), "a name is documented twice"
    for name in replicate.__all__:
        namespace: dict = {}
        exec(f"from replicate import {name}", namespace)
        assert namespace[name] is getattr(sys.modules[replicate._API[name]], name)
        # and the page shows it in use
        assert any(re.search(rf"\b{name}\b", block) for block in BLOCKS), f"{name}: no example"


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        replicate.nope  # noqa: B018


def test_import_replicate_loads_none_of_the_api_modules():
    """The API is imported on first use: ``import replicate`` alone loads neither the package's
    modules nor numba, pandas or scipy."""
    probe = subprocess.run(
        [sys.executable, "-c", "import sys, replicate; print(sorted(m for m in sys.modules "
         "if m.split('.')[0] in ('numba', 'pandas', 'scipy') or m.startswith('replicate.')))"],
        capture_output=True, text=True, timeout=120, cwd=REPO,
    )
    assert probe.returncode == 0, probe.stderr
    assert probe.stdout.strip() == "[]"


def test_page_names_the_resolutions_of_the_workflow_settings():
    """What the page says of ``SweepResolution.from_mapping``: ``{}`` is the ``paper`` resolution's
    sweep, ``{"points": 200, "chunks": 2}`` the ``ci`` one (as ``replicate point`` reads them)."""
    from replicate.cli import sweep_resolution

    settings = REPO / "workflow" / "config.yaml"
    for name, given in (("paper", {}), ("ci", {"points": 200, "chunks": 2})):
        resolution, _ = sweep_resolution(settings, name, None)
        assert resolution == replicate.SweepResolution.from_mapping(given)
