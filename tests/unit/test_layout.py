"""Every ``results/`` and ``logs/`` path of the workflow is spelled once, in
:mod:`replicate.study.layout` (issue 23): no other module of the package, no workflow script and
no rule file holds a string that starts such a path. Docstrings and comments may name them."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LAYOUT = ROOT / "src" / "replicate" / "study" / "layout.py"
#: a path template below the workflow's result or log directories: ``results/`` or ``logs/``
#: followed, in the same path, by a placeholder (``{case}``, an f-string's value); a usage line's
#: ``results/<case>`` is prose
PATH = re.compile(r"(?<![\w.])(results|logs)/[^\s`'\"()]*\{")
#: Text written into a result (a Markdown table's caption naming its file) by the results layer,
#: which cannot import the layout (layer 6): left to pass in from the jobs (issue 23, still open).


def _python_strings(path: Path):
    """``(line, text)`` of every string literal of a module but its docstrings (an f-string's
    literal parts joined)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docstrings.add(id(body[0].value))
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
            yield node.lineno, text
            for v in node.values:
                docstrings.add(id(v))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and id(node) not in docstrings:
            yield node.lineno, node.value


def _rule_strings(path: Path):
    """``(line, text)`` of every quoted string of a rule file, comments left out."""
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        code = line.split("#", 1)[0] if not line.lstrip().startswith(("'", '"')) else line
        for match in re.finditer(r"\"([^\"]*)\"|'([^']*)'", code):
            yield number, match.group(1) or match.group(2) or ""


def layout_violations(files) -> list[str]:
    out = []
    for path in files:
        strings = _rule_strings(path) if path.suffix == ".smk" or path.name == "Snakefile" \
            else _python_strings(path)
        for line, text in strings:
            if PATH.search(text):
                out.append(f"{path.relative_to(ROOT)}:{line}: {text!r}")
    return out


def _sources():
    files = [p for p in sorted((ROOT / "src" / "replicate").rglob("*.py")) if p != LAYOUT]
    files += sorted((ROOT / "workflow").rglob("*.py")) + sorted((ROOT / "workflow").rglob("*.smk"))
    return files + [ROOT / "Snakefile"]


def test_no_results_or_logs_path_outside_the_layout():
    problems = layout_violations(_sources())
    assert not problems, "a results/ or logs/ path outside replicate.study.layout:\n" + \
        "\n".join(problems)


@pytest.mark.parametrize("text", ['out = f"results/{case}/tables/x.csv"\n',
                                  'LOG = "logs/{case}/x.log"\n',
                                  'rule x:\n    output:\n        "results/{case}/x.csv",\n'])
def test_the_check_finds_a_path_spelled_elsewhere(tmp_path, text):
    path = tmp_path / ("rules.smk" if text.startswith("rule") else "module.py")
    path.write_text(text)
    global ROOT
    root, ROOT = ROOT, tmp_path
    try:
        assert len(layout_violations([path])) == 1
    finally:
        ROOT = root


def test_the_check_leaves_docstrings_and_comments_alone(tmp_path):
    path = tmp_path / "module.py"
    path.write_text('"""Writes results/<case>/x.csv."""\n# results/{case}/x.csv\nX = "rest/x"\n')
    global ROOT
    root, ROOT = ROOT, tmp_path
    try:
        assert layout_violations([path]) == []
    finally:
        ROOT = root
