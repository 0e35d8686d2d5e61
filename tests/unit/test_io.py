"""replicate.io: writers verify what they wrote before the atomic rename; readers refuse a file
that is not whole with an error naming it and how to rebuild it (issue 13)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from replicate import io


def _frame() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "omega": [0.5, 1.0, 1.5, 2.0],
            "largest_lyapunov": [0.1, float("nan"), -0.2, 0.0],
            "maxima_x5": [[1.0, 2.0], [], [3.0], [4.0, 5.0, 6.0]],
        }
    )


def _results(tmp_path: Path) -> Path:
    return tmp_path / "results" / "paper"


@pytest.mark.parametrize(
    "cut",
    [lambda d: d[: len(d) // 2], lambda d: d[:-1], lambda d: d[4:], lambda d: b""],
    ids=["half", "last-byte", "head", "empty"],
)
def test_truncated_parquet_is_refused_naming_the_file_and_the_rebuild(tmp_path, cut):
    path = _results(tmp_path) / "sweep_A.parquet"
    io.write_parquet(path, _frame())
    path.write_bytes(cut(path.read_bytes()))
    with pytest.raises(io.DamagedFile) as info:
        io.read_parquet(path)
    assert str(info.value).startswith(f"{path}: not a whole parquet file")
    assert f"--forcerun {path}" in str(info.value)


def test_bit_flip_inside_a_parquet_page_is_refused(tmp_path):
    """The footer is intact, so only the page checksums the writer adds can tell: a single-bit
    flip anywhere in the column chunks is refused, or (in a page header's statistics, which no
    reader uses) reads back the same table; it never decodes to other numbers."""
    import pyarrow.parquet as pq

    path = _results(tmp_path) / "sweep_A.parquet"
    io.write_parquet(path, _frame())
    data = path.read_bytes()
    meta = pq.read_metadata(path).row_group(0)
    offsets = []
    for k in range(meta.num_columns):
        column = meta.column(k)
        start = min(o for o in (column.dictionary_page_offset, column.data_page_offset) if o)
        offsets += range(start, start + column.total_compressed_size)
    assert len(offsets) > 100
    refused = _refused_flips(path, data, [(offset, 0x01) for offset in offsets])
    assert refused > len(offsets) // 2


def _refused_flips(path: Path, data: bytes, flips) -> int:
    """How many of the bit ``flips`` ``(offset, mask)`` of the parquet file ``data``, each alone,
    make ``io.read_parquet`` refuse ``path`` by name; every other flip must read back exactly the
    table written."""
    path.write_bytes(data)
    original = io.read_parquet(path)
    refused = 0
    for offset, mask in flips:
        flipped = bytearray(data)
        flipped[offset] ^= mask
        path.write_bytes(bytes(flipped))
        try:
            back = io.read_parquet(path)
        except io.DamagedFile as exc:
            assert str(exc).startswith(f"{path}: not a whole parquet file")
            refused += 1
        else:
            pd.testing.assert_frame_equal(back, original, check_exact=True)
    return refused


def test_truncated_json_is_refused(tmp_path):
    path = _results(tmp_path) / "fit" / "fit_setup.json"
    io.write_json(path, {"best": {"half_width": 2.0}, "candidates": list(range(50))})
    text = path.read_text()
    for cut in (text[: len(text) // 2], "", text[:-3]):
        path.write_text(cut)
        with pytest.raises(io.DamagedFile) as info:
            io.read_json(path)
        assert str(info.value).startswith(f"{path}: not a whole JSON file")
        assert "--forcerun" in str(info.value)


def test_csv_cut_inside_a_row_or_not_utf8_is_refused(tmp_path):
    path = _results(tmp_path) / "tables" / "t.csv"
    io.write_csv(path, pd.DataFrame({"a": [1.5, 2.5], "b": ["x", "y"]}))
    data = path.read_bytes()
    for bad in (data[:-2], b"", b"\xff\xfe" + data, data.replace(b"a,b", b"a,c")):
        path.write_bytes(bad)
        with pytest.raises(io.DamagedFile) as info:
            io.read_csv(path, columns=("a", "b"))
        assert str(info.value).startswith(f"{path}: not a whole CSV file")


def test_input_file_damage_says_restore_not_forcerun(tmp_path):
    path = tmp_path / "data" / "published" / "x.csv"
    path.parent.mkdir(parents=True)
    path.write_bytes(b"a,b\n1,")
    with pytest.raises(io.DamagedFile, match="restore it") as info:
        io.read_csv(path)
    assert "--forcerun" not in str(info.value)


@pytest.mark.parametrize("kind", ["parquet", "json", "csv", "text"])
def test_writer_that_does_not_read_back_leaves_the_old_file_in_place(tmp_path, monkeypatch, kind):
    """A write that does not produce a whole file (simulated: the bytes land cut short, as on a
    full disk) fails in the writing job, and the previous output is not replaced."""
    path = _results(tmp_path) / f"out.{kind}"
    writers = {
        "parquet": lambda: io.write_parquet(path, _frame()),
        "json": lambda: io.write_json(path, {"a": [1, 2, 3]}),
        "csv": lambda: io.write_csv(path, pd.DataFrame({"a": [1.0, 2.0]})),
        "text": lambda: io.write_text(path, "line one\nline two\n"),
    }
    writers[kind]()
    before = path.read_bytes()

    # cut the temporary file as soon as it is written: wrap the low-level write calls
    cut_done = []
    real_write_text = Path.write_text
    import pyarrow.parquet as pq

    real_write_table, real_to_csv = pq.write_table, pd.DataFrame.to_csv

    def cut(p):
        p = Path(p)
        p.write_bytes(p.read_bytes()[: max(1, p.stat().st_size // 2)][:-1] or b"")
        cut_done.append(p)

    def write_text(self, data, *args, **kwargs):
        result = real_write_text(self, data, *args, **kwargs)
        if self.name.startswith(".out."):
            cut(self)
        return result

    def write_table(table, p, *args, **kwargs):
        real_write_table(table, p, *args, **kwargs)
        cut(p)

    def to_csv(self, p, *args, **kwargs):
        real_to_csv(self, p, *args, **kwargs)
        cut(p)

    monkeypatch.setattr(Path, "write_text", write_text)
    monkeypatch.setattr(pq, "write_table", write_table)
    monkeypatch.setattr(pd.DataFrame, "to_csv", to_csv)
    with pytest.raises(OSError, match="reads back") as info:
        writers[kind]()
    assert str(info.value).startswith(f"{path}: the file just written reads back")
    assert cut_done
    assert path.read_bytes() == before
    assert [p.name for p in path.parent.iterdir()] == [path.name], "a temporary was left behind"


def test_round_trip_of_every_writer(tmp_path):
    base = _results(tmp_path)
    io.write_parquet(base / "a.parquet", _frame())
    back = io.read_parquet(base / "a.parquet")
    assert back.shape == _frame().shape
    io.write_json(base / "a.json", {"x": 1.5})
    assert io.read_json(base / "a.json") == {"x": 1.5}
    io.write_csv(base / "a.csv", pd.DataFrame({"x": [0.1, 1 / 3]}))
    assert io.read_csv(base / "a.csv")["x"].tolist() == [0.1, 1 / 3]
    assert json.loads((base / "a.json").read_text()) == {"x": 1.5}


def test_damaged_generated_case_file_names_the_rebuild(tmp_path):
    """A robustness variant's case file is an intermediate too (results/.../variants/*.yaml)."""
    from replicate.settings.errors import ConfigError
    from replicate.settings.strict_yaml import load_yaml

    path = _results(tmp_path) / "robustness" / "variants" / "e_a=0.14.yaml"
    io.write_text(path, "description: x\nunstated: {beta_deg: {value: 15.0\n")
    with pytest.raises(ConfigError) as info:
        load_yaml(path)
    assert str(info.value).startswith(f"{path}: YAML syntax error")
    assert f"--forcerun {path}" in str(info.value)


_WRITER_STOPPED_MID_WRITE = """
import sys, time
from pathlib import Path
from replicate import io

target, go_on = Path(sys.argv[1]), Path(sys.argv[2])
with io.atomic_path(target) as tmp:
    tmp.write_text("whole")
    print("writing", flush=True)
    while not go_on.exists():  # the parent's SIGTERM arrives here, inside the block
        time.sleep(0.01)
print("after the write", flush=True)
"""


def test_sigterm_during_a_write_leaves_no_temporary_and_still_ends_the_process(tmp_path):
    """SLURM's scancel and time limit send SIGTERM; its default action skipped the removal of the
    temporary (a `.sweep_A.parquet.*.parquet` left in results/ by an interrupted cluster run)."""
    import signal
    import subprocess
    import sys

    target, go_on = _results(tmp_path) / "sweep_A.parquet", tmp_path / "go_on"
    writer = subprocess.Popen([sys.executable, "-c", _WRITER_STOPPED_MID_WRITE, str(target), str(go_on)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert writer.stdout.readline() == "writing\n"
        writer.send_signal(signal.SIGTERM)
        go_on.touch()
        out, _ = writer.communicate(timeout=60)
    finally:
        writer.kill()
    assert writer.returncode == -signal.SIGTERM, "the process did not end by the signal"
    assert "after the write" not in out
    assert [p.name for p in target.parent.iterdir() if p.name != target.name] == [], \
        "a temporary was left behind"


def test_a_process_own_sigterm_handler_is_kept(tmp_path):
    import signal

    def handler(signum, frame):
        pass

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        io.write_json(_results(tmp_path) / "a.json", {"x": 1})
        assert signal.getsignal(signal.SIGTERM) is handler
    finally:
        signal.signal(signal.SIGTERM, previous)
    io.write_json(_results(tmp_path) / "b.json", {"x": 1})
    assert signal.getsignal(signal.SIGTERM) is previous


# --------------------------------------------------------------------------------------------
# copy_for_case: a reused system's outputs, the same as the job would write them

def test_copy_for_case_renames_only_the_case_field(tmp_path):
    frame = pd.DataFrame({"case": ["paper", "paper"], "omega": [0.1 + 0.2, 1 / 3],
                          "attractors": ['[{"a": 1, "b": "x,y"}]', ""]})
    io.write_csv(tmp_path / "t.csv", frame)
    io.write_parquet(tmp_path / "t.parquet", frame)
    io.write_json(tmp_path / "t.json", {"case": "paper", "omega": 1 / 3, "rows": [1, 2]})
    for suffix in (".csv", ".parquet", ".json"):
        # to the same case: nothing changes, byte for byte (CSV and JSON) or value for value
        io.copy_for_case(tmp_path / f"t{suffix}", tmp_path / f"same{suffix}", "paper", "paper")
        io.copy_for_case(tmp_path / f"t{suffix}", tmp_path / f"other{suffix}", "paper", "decomp")
    for suffix in (".csv", ".json"):
        assert (tmp_path / f"same{suffix}").read_bytes() == (tmp_path / f"t{suffix}").read_bytes()
    same = io.read_parquet(tmp_path / "same.parquet")
    pd.testing.assert_frame_equal(same, frame)
    for other in (io.read_parquet(tmp_path / "other.parquet"),
                  io.read_csv(tmp_path / "other.csv", dtype=str, keep_default_na=False)):
        assert list(other["case"]) == ["decomp", "decomp"]
    assert io.read_parquet(tmp_path / "other.parquet")["omega"].tolist() == [0.1 + 0.2, 1 / 3]
    # the CSV's numbers digit for digit: only the case field differs
    text = (tmp_path / "t.csv").read_text().replace("paper", "decomp")
    assert (tmp_path / "other.csv").read_text() == text
    assert io.read_json(tmp_path / "other.json") == {"case": "decomp", "omega": 1 / 3,
                                                     "rows": [1, 2]}


def test_copy_for_case_refuses_an_output_of_a_third_case(tmp_path):
    io.write_csv(tmp_path / "t.csv", pd.DataFrame({"case": ["paper", "other"], "x": [1, 2]}))
    with pytest.raises(ValueError, match=r"t\.csv: its column `case` holds 'other'"):
        io.copy_for_case(tmp_path / "t.csv", tmp_path / "u.csv", "paper", "decomp")
    assert not (tmp_path / "u.csv").exists()
    (tmp_path / "t.txt").write_text("x")
    with pytest.raises(ValueError, match="must be a .parquet, .csv or .json"):
        io.copy_for_case(tmp_path / "t.txt", tmp_path / "u.txt", "paper", "decomp")


def test_a_bit_flip_in_every_byte_of_the_footer_is_refused_or_reads_back_the_same(tmp_path):
    """The footer (schema, pandas' metadata, the recorded digest) has no checksum of its own:
    a flip of a bit of every byte in the last 2 kB (the footer: the frame's file is about 3 kB)
    is refused as a damaged file naming it, or reads back exactly the table written -- never a
    renamed column, another type, or a bare exception."""
    path = _results(tmp_path) / "sweep_A.parquet"
    io.write_parquet(path, _frame())
    data = path.read_bytes()
    offsets = range(max(len(data) - 2048, 0), len(data))
    # the bit alternates between the lowest and the case bit of ASCII (names, JSON keys)
    refused = _refused_flips(path, data, [(o, 0x01 if o % 2 else 0x20) for o in offsets])
    assert refused > len(offsets) // 2


def test_a_parquet_file_without_a_digest_is_refused(tmp_path):
    path = _results(tmp_path) / "old.parquet"
    path.parent.mkdir(parents=True)
    _frame().to_parquet(path, index=False)
    with pytest.raises(io.DamagedFile, match="carries no content digest"):
        io.read_parquet(path)


def test_the_digest_is_that_of_the_content_only():
    import pyarrow as pa

    table = pa.Table.from_pandas(_frame(), preserve_index=False)
    tagged = table.replace_schema_metadata({**table.schema.metadata,
                                            io.CONTENT_DIGEST_KEY: b"anything"})
    assert io.content_digest(tagged) == io.content_digest(table)
    renamed = table.rename_columns(["omega", "largest_lyapunov", "maxima_x6"])
    assert io.content_digest(renamed) != io.content_digest(table)


@pytest.mark.parametrize("where", ["write", "mkstemp"])
def test_a_full_disk_names_the_output(tmp_path, monkeypatch, where):
    """ENOSPC raised while the temporary is made or written becomes an error naming the output
    (not the hidden temporary, not nothing), with its errno; no temporary is left behind."""
    import errno
    import tempfile

    path = _results(tmp_path) / "claims_report.json"

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full) if where == "write" else monkeypatch.setattr(
        tempfile, "mkstemp", full)
    with pytest.raises(OSError) as info:
        io.write_json(path, {"a": 1})
    assert info.value.errno == errno.ENOSPC
    assert str(info.value).endswith(f"{path}: could not be written: No space left on device")
    assert list(path.parent.iterdir()) == []


def test_a_checked_intermediate_is_refused_when_damaged(tmp_path):
    """The traced branches a null variant takes (a pickle) carry their SHA-256: any single-bit
    flip or a cut is a DamagedFile naming the file, never an unpickling error."""
    path = _results(tmp_path) / "continuation" / "traced_A.pickle"
    payload = bytes(range(256)) * 4
    io.write_checked_bytes(path, payload)
    assert io.read_checked_bytes(path) == payload
    data = path.read_bytes()
    for offset in range(0, len(data), 7):
        flipped = bytearray(data)
        flipped[offset] ^= 0x04
        path.write_bytes(bytes(flipped))
        with pytest.raises(io.DamagedFile, match="not a whole checked file"):
            io.read_checked_bytes(path)
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(io.DamagedFile):
        io.read_checked_bytes(path)
