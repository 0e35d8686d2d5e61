"""What a case file's `table:` may read (issue 28): a regular file inside the workflow directory,
links resolved; a file refused for its location is never opened, and a message about a table's
content quotes a few characters of it, never a row. Bounds on a table's size and values."""

from __future__ import annotations

import os
import stat

import pytest

from replicate.physics import backlash_family as bf
from replicate.physics.case_loading import load_case
from replicate.settings.errors import ConfigError

SECRET = "TOKEN=s3cr3t-do-not-print"
TABLE = "D,f\n-2,-1\n-1,0\n1,0\n2,1\n"


@pytest.fixture
def case_with_table(workflow_copy, paper_case_data, write_yaml):
    """``make(table) -> (case file, message or None)``: the paper's case with a third system T
    whose backlash is the table ``table``, loaded from the workflow copy."""

    def make(table: str):
        data = dict(paper_case_data)
        data.pop("backlash")
        data["studies"] = {"robustness": False, "maps": False}
        data["systems"] = [
            {"name": "A", "label": "dead zone", "backlash": {"kind": "piecewise_linear"}},
            {"name": "T", "label": "measured", "backlash": {"kind": "tabulated", "table": table}},
        ]
        path = write_yaml(workflow_copy / "data" / "cases" / "t.yaml", data)
        try:
            load_case(path, root=workflow_copy)
        except ConfigError as exc:
            return path, str(exc)
        return path, None

    return make


@pytest.fixture
def outside_file(tmp_path):
    """A readable CSV-looking file outside the workflow directory, holding a secret."""
    path = tmp_path / "outside" / "secret.csv"
    path.parent.mkdir()
    path.write_text(f"{SECRET}\n" + TABLE)
    return path


def test_a_table_inside_the_workflow_directory_is_read(workflow_copy, case_with_table):
    (workflow_copy / "data" / "tables").mkdir()
    (workflow_copy / "data" / "tables" / "m.csv").write_text(TABLE)
    assert case_with_table("data/tables/m.csv")[1] is None


@pytest.mark.parametrize("how", ["absolute", "dotdot", "link", "link-dir"])
def test_a_table_outside_the_workflow_directory_is_refused_unread(how, workflow_copy, outside_file,
                                                                  case_with_table):
    tables = workflow_copy / "data" / "tables"
    tables.mkdir()
    if how == "absolute":
        given = str(outside_file)
    elif how == "dotdot":
        given = os.path.relpath(outside_file, workflow_copy)
        assert given.startswith("..")
    elif how == "link":
        (tables / "m.csv").symlink_to(outside_file)
        given = "data/tables/m.csv"
    else:
        (tables / "elsewhere").symlink_to(outside_file.parent, target_is_directory=True)
        given = "data/tables/elsewhere/secret.csv"
    path, message = case_with_table(given)
    assert message is not None
    assert "key `systems.1.backlash.table`" in message and str(path) in message
    assert "inside the workflow directory" in message or "relative to the workflow" in message
    assert "s3cr3t" not in message and "TOKEN" not in message


@pytest.mark.parametrize("special", ["/etc/passwd", "/proc/self/environ", "/dev/zero"])
def test_system_files_are_refused_unread(special, case_with_table):
    message = case_with_table(special)[1]
    assert message is not None and "absolute path" in message
    if os.path.exists("/etc/passwd"):
        assert "root:" not in message


def test_a_special_file_inside_the_workflow_directory_is_refused(workflow_copy, case_with_table):
    fifo = workflow_copy / "data" / "fifo.csv"
    os.mkfifo(fifo)  # opening it would block the parse for ever
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    message = case_with_table("data/fifo.csv")[1]
    assert message is not None and "must be a regular file" in message
    message = case_with_table("data")[1]
    assert message is not None and "must be a regular file" in message


@pytest.mark.parametrize(
    "content, expected",
    [
        (f"{SECRET},{SECRET}\n" + TABLE, "starting 'TOKEN=s3cr3t'..."),
        ("D,f\n" + f"0,{SECRET}\n1,1\n2,2\n3,3\n", "f must be a number, got 'TOKEN=s3cr3t'..."),
        ("D,f\n" + f"0,0,{SECRET}\n1,1\n2,2\n3,3\n", "expected 2 values (D, f), got 3"),
    ],
    ids=["header", "cell", "row"],
)
def test_messages_quote_at_most_a_few_characters(content, expected, tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(content)
    with pytest.raises(ValueError) as info:
        bf.Tabulated.from_csv(path)
    message = str(info.value)
    assert expected in message
    assert "do-not-print" not in message


@pytest.mark.parametrize(
    "content, expected",
    [
        (b"\xef\xbb\xbf" + TABLE.encode(), "byte-order mark"),
        (b"D,f\n\x00\x01\x02\xff\xfe", "binary content"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "binary content"),
    ],
    ids=["bom", "nul", "png"],
)
def test_bom_and_binary_tables_are_named_as_such(content, expected, tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=expected):
        bf.Tabulated.from_csv(path)


def test_size_and_magnitude_bounds(tmp_path):
    rows = bf.MAX_TABLE_POINTS + 1
    path = tmp_path / "long.csv"
    path.write_text("D,f\n" + "".join(f"{i},{i}\n" for i in range(rows)))
    with pytest.raises(ValueError, match=f"at most {bf.MAX_TABLE_POINTS} points"):
        bf.Tabulated.from_csv(path)
    big = tmp_path / "big.csv"
    big.write_text("D,f\n" + "0,0\n" * (bf.MAX_TABLE_BYTES // 4 + 1))
    with pytest.raises(ValueError, match=f"at most {bf.MAX_TABLE_BYTES} bytes"):
        bf.Tabulated.from_csv(big)
    huge = tmp_path / "huge.csv"
    huge.write_text("D,f\n0,0\n1,1\n2,1e300\n3,2e300\n")
    with pytest.raises(ValueError, match=r"row 4: f must lie in \[-1e\+06, 1e\+06\], got 1e\+300"):
        bf.Tabulated.from_csv(huge)


def test_huge_polynomial_coefficients_are_refused_at_parse_time(workflow_copy, paper_case_data,
                                                                write_yaml):
    data = dict(paper_case_data)
    data.pop("backlash")
    data["studies"] = {"robustness": False, "maps": False}
    data["systems"] = [
        {"name": "A", "label": "dead zone", "backlash": {"kind": "piecewise_linear"}},
        {"name": "P", "label": "stiff", "backlash": {"kind": "polynomial",
                                                     "coefficients": [1.0, 1e300]}},
    ]
    path = write_yaml(workflow_copy / "data" / "cases" / "p.yaml", data)
    with pytest.raises(ConfigError) as info:
        load_case(path, root=workflow_copy)
    assert ("key `systems.1.backlash.coefficients.1` has bad value 1e+300: must be <= 1000000"
            in str(info.value))
