"""Provenance of the tables a job writes (replicate.io.set_provenance): in a parquet file's
key-value metadata, in a CSV file's JSON sidecar, as a note on a figure; deterministic (the same
record writes the same bytes) and absent when no job declared one."""

from __future__ import annotations

import json

import pandas as pd
import pyarrow.parquet as pq
import pytest

from replicate import io

RECORD = {"resolution": "ci", "integrator": {"sweep": {"rtol": 1e-6, "method": "dopri5"}},
          "version": "0.1.0", "commit": None}


@pytest.fixture
def declared():
    io.set_provenance(RECORD)
    yield
    io.set_provenance(None)


def test_parquet_carries_the_record_and_still_reads_back_whole(tmp_path, declared):
    frame = pd.DataFrame({"x": [1.0, 2.0]})
    io.write_parquet(tmp_path / "a.parquet", frame)
    meta = pq.read_schema(tmp_path / "a.parquet").metadata
    assert json.loads(meta[io.PROVENANCE_KEY]) == RECORD
    assert io.read_parquet(tmp_path / "a.parquet").equals(frame)  # its digest covers the record
    io.write_parquet(tmp_path / "b.parquet", frame)
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()


def test_csv_gets_a_sidecar_and_keeps_its_bytes(tmp_path, declared):
    frame = pd.DataFrame({"x": [1.5]})
    io.write_csv(tmp_path / "a.csv", frame)
    assert (tmp_path / "a.csv").read_text() == "x\n1.5\n"
    assert io.read_json(io.provenance_file(tmp_path / "a.csv")) == RECORD
    assert io.provenance_file(tmp_path / "a.csv").name == "a.csv.provenance.json"


def test_json_and_markdown_get_a_sidecar_and_keep_their_bytes(tmp_path, declared):
    io.write_json(tmp_path / "a.json", {"x": 1})
    io.write_text(tmp_path / "a.md", "| x |\n")
    io.write_text(tmp_path / "a.yaml", "x: 1\n")  # not a table: no sidecar
    assert (tmp_path / "a.json").read_text() == '{\n  "x": 1\n}\n'
    assert (tmp_path / "a.md").read_text() == "| x |\n"
    for name in ("a.json", "a.md"):
        assert io.read_json(io.provenance_file(tmp_path / name)) == RECORD
    # a sidecar has none of its own; the sidecars are told apart from the tables
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "a.json", "a.json.provenance.json", "a.md", "a.md.provenance.json", "a.yaml"]
    assert io.is_provenance_file(tmp_path / "a.json.provenance.json")
    assert not io.is_provenance_file(tmp_path / "a.json")


def test_nothing_is_added_without_a_declared_record(tmp_path):
    io.set_provenance(None)
    io.write_csv(tmp_path / "a.csv", pd.DataFrame({"x": [1]}))
    io.write_parquet(tmp_path / "a.parquet", pd.DataFrame({"x": [1]}))
    io.write_json(tmp_path / "a.json", {"x": 1})
    io.write_text(tmp_path / "a.md", "x\n")
    assert not io.provenance_file(tmp_path / "a.csv").exists()
    assert not io.provenance_file(tmp_path / "a.json").exists()
    assert not io.provenance_file(tmp_path / "a.md").exists()
    assert io.PROVENANCE_KEY not in pq.read_schema(tmp_path / "a.parquet").metadata


def test_a_figure_shows_the_resolution(tmp_path, declared):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure()
    io.save_figure(fig, tmp_path / "f.png")
    assert "resolution ci" in [t.get_text() for t in fig.texts]
    plt.close(fig)
