"""benchmarks/compare_result_trees.py: two tmp result trees, equal and differing in each way."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pandas as pd
import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "compare_result_trees.py"


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("compare_result_trees", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def _parquet(path: Path, values, metadata: dict[bytes, bytes] | None = None) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(pd.DataFrame({"x": values}), preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **(metadata or {})})
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(table, path)


def _tree(root: Path) -> Path:
    (root / "case" / "tables").mkdir(parents=True)
    (root / "case" / "tables" / "a.csv").write_text("x\n1\n")
    (root / "case" / "fig.png").write_bytes(b"\x89PNG one")
    _parquet(root / "case" / "points.parquet", [1.0, 2.0], {b"resolution": b"ci"})
    return root


def test_equal_trees_pass_and_a_differing_figure_is_only_listed(tool, tmp_path, capsys):
    first, second = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    (second / "case" / "fig.png").write_bytes(b"\x89PNG two")
    assert tool.main([str(first), str(second)]) == 0
    out = capsys.readouterr().out
    assert "2 files byte for byte equal" in out
    assert "1 figures differing (may differ):\n  case/fig.png" in out
    assert out.rstrip().endswith("OK: no difference outside figures")


def test_each_kind_of_difference_fails_and_is_named(tool, tmp_path, capsys):
    first, second = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    (second / "case" / "tables" / "a.csv").write_text("x\n2\n")
    (first / "case" / "only_first.json").write_text("{}")
    (second / "case" / "only_second.md").write_text("")
    _parquet(second / "case" / "points.parquet", [1.0, 2.5], {b"resolution": b"ci"})
    _parquet(first / "case" / "meta.parquet", [1.0], {b"resolution": b"ci"})
    _parquet(second / "case" / "meta.parquet", [1.0], {b"resolution": b"paper"})
    assert tool.main([str(first), str(second)]) == 1
    out = capsys.readouterr().out
    assert "case/tables/a.csv: bytes" in out
    assert "case/points.parquet: table content\n" in out
    assert "case/meta.parquet: key-value metadata (resolution)" in out
    assert f"1 missing from {second}:\n  case/only_first.json" in out
    assert f"1 missing from {first}:\n  case/only_second.md" in out
    assert out.rstrip().endswith("DIFFERENT")


def test_a_missing_figure_is_a_difference(tool, tmp_path):
    first, second = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    (second / "case" / "fig.png").unlink()
    result = tool.compare(first, second)
    assert result.only_in_first == ["case/fig.png"] and not result.ok


def test_provenance_is_ignored_only_when_asked_and_nothing_else_is(tool, tmp_path, capsys):
    first, second = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    _parquet(second / "case" / "points.parquet", [1.0, 2.0],
             {b"resolution": b"ci", b"replicate.provenance": b'{"commit": "abc"}',
              b"replicate.content_sha256": b"other"})
    (second / "case" / "tables" / "a.csv.provenance.json").write_text('{"commit": "abc"}\n')
    assert tool.main([str(first), str(second)]) == 1
    out = capsys.readouterr().out
    assert "case/points.parquet: key-value metadata (replicate.content_sha256, " \
           "replicate.provenance)" in out
    assert tool.main(["--ignore-provenance", str(first), str(second)]) == 0
    out = capsys.readouterr().out
    assert "2 equal but for their provenance (ignored):\n  case/points.parquet\n" \
           "  case/tables/a.csv.provenance.json" in out
    # the table's content and its other metadata still count
    _parquet(second / "case" / "points.parquet", [1.0, 2.5],
             {b"resolution": b"ci", b"replicate.provenance": b"{}"})
    assert tool.main(["--ignore-provenance", str(first), str(second)]) == 1
    assert "case/points.parquet: table content" in capsys.readouterr().out
