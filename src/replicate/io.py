"""Atomic, verified output writing and checked reading: the I/O conventions of every workflow step.

Every file is written to a temporary sibling, read back (the writer's round trip), and only then
renamed into place, so an interrupted or failed write never leaves a half-written output that a
later run could mistake for a finished one. Readers of intermediates (:func:`read_parquet`,
:func:`read_json`, :func:`read_csv`) check that the file is whole and raise :class:`DamagedFile`
naming it and how to rebuild it (docs/validation.md). Nothing here deletes a file it did not
just write.

Provenance: a job first declares what produced its tables (:func:`set_provenance`: the
resolution, the integrator settings, the package version and commit); every table it then writes
carries that record, a parquet file in its key-value metadata (:data:`PROVENANCE_KEY`), a CSV,
JSON or Markdown file in a JSON sidecar (:func:`provenance_file`), and every figure a small note
of the resolution. The record holds no time, so a rerun of the same commit writes the same bytes.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any, Iterator

from replicate.settings.paths import rebuild_hint


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds.

    The temporary is removed however the block ends, SIGTERM included: SLURM sends it to every
    process of a job it cancels or that reaches its time limit (Snakemake too, to a local job
    it stops), and its default action ends the process at once, without ``finally``, which left
    ``.<name>.<random><suffix>`` files next to outputs (found by tests/cluster/run_slurm.sh with
    INTERRUPT_AFTER). So in a process that would die of SIGTERM, a SIGTERM during the block (a
    write and its read-back: short) is held until the temporary is renamed or removed, and the
    process then dies of it all the same. A process with its own SIGTERM handler keeps it. A
    SIGKILL (a node lost, a job past SLURM's KillWait) cannot be held: its temporary remains,
    never read as an output.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    held: list[int] = []
    hold = (signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
            and threading.current_thread() is threading.main_thread())
    if hold:
        signal.signal(signal.SIGTERM, lambda signum, frame: held.append(signum))
    try:
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
        except OSError as exc:
            raise _write_error(path, exc) from None
        os.close(fd)
        tmp = Path(tmp)
        try:
            yield tmp
            # mkstemp creates the file 0600; give the output the permissions a plain open() would.
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, path)
        except OSError as exc:
            # a full disk or a quota names the temporary (or nothing); say which output failed
            raise (exc if exc.errno is None else _write_error(path, exc)) from None
        finally:
            if tmp.exists():
                tmp.unlink()
    finally:
        if hold:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            if held:
                os.kill(os.getpid(), signal.SIGTERM)


def _write_error(path: Path, exc: OSError) -> OSError:
    """``exc`` (a failed write) as an error naming the output ``path``, its errno kept."""
    return OSError(exc.errno, f"{path}: could not be written: {exc.strerror or exc}")


class DamagedFile(ValueError):
    """A file that is not whole (truncated, bit-flipped, not of its format); the message names it
    and says how to rebuild it."""


def damaged(path: str | Path, kind: str, reason: str) -> DamagedFile:
    """The error a reader raises for a file that is not a whole ``kind`` file."""
    path = Path(path)
    error = DamagedFile(f"{path}: not a whole {kind} file ({reason}); {rebuild_hint(path)}")
    error.reason = f"not a whole {kind} file: {reason}"
    return error


def _verified(tmp: Path, path: Path, check) -> None:
    """Run ``check(tmp)`` (a reader of the format) on a just-written temporary before the rename:
    a write that did not produce a whole file (e.g. a full disk) fails here, in the job that
    wrote it, instead of in a later job that reads it."""
    try:
        check(tmp)
    except DamagedFile as exc:
        raise OSError(
            f"{path}: the file just written reads back {exc.reason}; it was not put in place "
            "(a full disk?)"
        ) from None


def write_text(path: str | Path, text: str) -> None:
    """Write ``text``; a Markdown table (``.md``) gets the declared provenance's sidecar."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")

        def check(t):
            if t.read_text(encoding="utf-8") != text:
                raise damaged(t, "text", "its content differs from what was written")

        _verified(tmp, path, check)
    if path.suffix == ".md":
        _write_provenance_of(path)


#: The first line of a file written by :func:`write_checked_bytes`: the SHA-256 of the rest.
_DIGEST_PREFIX = b"sha256:"


def write_checked_bytes(path: str | Path, payload: bytes) -> None:
    """Write an opaque intermediate (e.g. a pickle passed between two jobs of one run) headed by
    the SHA-256 of ``payload``, which :func:`read_checked_bytes` verifies."""
    import hashlib

    path = Path(path)
    data = _DIGEST_PREFIX + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)

        def check(t):
            if read_checked_bytes(t) != payload:
                raise damaged(t, "checked", "it reads back different from what was written")

        _verified(tmp, path, check)


def read_checked_bytes(path: str | Path) -> bytes:
    """The payload of a file written by :func:`write_checked_bytes`; :class:`DamagedFile` if its
    digest line is missing or does not match (truncated, bit-flipped)."""
    import hashlib

    path = Path(path)
    head, sep, payload = path.read_bytes().partition(b"\n")
    if not sep or not head.startswith(_DIGEST_PREFIX):
        raise damaged(path, "checked", "it does not begin with its sha256 line")
    if hashlib.sha256(payload).hexdigest().encode() != head[len(_DIGEST_PREFIX):]:
        raise damaged(path, "checked", "its content does not match the sha256 recorded when it "
                      "was written")
    return payload


#: The key of a parquet file's key-value metadata that holds its provenance (JSON).
PROVENANCE_KEY = b"replicate.provenance"
_provenance: dict | None = None


def set_provenance(record: dict | None) -> None:
    """Declare the provenance of the tables this process writes from now on (``None``: none)."""
    global _provenance
    _provenance = None if record is None else json.loads(json.dumps(record, allow_nan=False))


def provenance() -> dict | None:
    """The provenance declared by :func:`set_provenance` (a copy), or ``None``."""
    return None if _provenance is None else json.loads(json.dumps(_provenance))


def provenance_file(path: str | Path) -> Path:
    """The JSON sidecar holding the provenance of table ``path`` (CSV, JSON, Markdown):
    ``<path>.provenance.json``."""
    path = Path(path)
    return path.with_name(path.name + ".provenance.json")


def is_provenance_file(path: str | Path) -> bool:
    """Whether ``path`` is a provenance sidecar (:func:`provenance_file`), not a table."""
    return Path(path).name.endswith(".provenance.json")


def _write_provenance_of(path: Path) -> None:
    """The sidecar of table ``path``, if this process declared a provenance."""
    if _provenance is not None:
        write_json(provenance_file(path), _provenance)


def _jsonable(data: Any) -> str:
    return json.dumps(data, indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as JSON (sorted keys); with the declared provenance's sidecar."""
    path = Path(path)
    text = _jsonable(data)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")

        def check(t):
            if _jsonable(read_json(t)) != text:
                raise damaged(t, "JSON", "it reads back different from what was written")

        _verified(tmp, path, check)
    if not is_provenance_file(path):
        _write_provenance_of(path)


def read_json(path: str | Path) -> Any:
    """Read a JSON file written by :func:`write_json`; :class:`DamagedFile` if it is not whole."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise damaged(path, "JSON", f"not UTF-8 text at byte {exc.start}") from None
    if not text.strip():
        raise damaged(path, "JSON", "it is empty")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise damaged(path, "JSON", f"{exc.msg} at line {exc.lineno}, column {exc.colno}") from None


def write_csv(path: str | Path, frame) -> None:
    """Write a pandas DataFrame as CSV with full float precision (``repr`` round trip)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.17g", lineterminator="\n")

        def check(t):
            back = read_csv(t, dtype=str, keep_default_na=False)
            if back.shape != frame.shape or list(back.columns) != [str(c) for c in frame.columns]:
                raise damaged(
                    t, "CSV", f"it reads back as {back.shape[0]} rows x {back.shape[1]} columns, "
                    f"not the {frame.shape[0]} x {frame.shape[1]} written"
                )

        _verified(tmp, path, check)
    _write_provenance_of(path)


def read_csv(path: str | Path, columns=(), **kwargs):
    """Read a CSV table (as :func:`pandas.read_csv` with ``kwargs``); :class:`DamagedFile` if it is
    not whole: not UTF-8, not ending in a newline (cut inside a row: every table this workflow
    writes ends with one), unparsable, or without the header ``columns``. A file cut exactly at a
    row boundary still parses: CSV carries no checksum (docs/validation.md)."""
    import pandas as pd

    path = Path(path)
    data = path.read_bytes()
    if not data:
        raise damaged(path, "CSV", "it is empty")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise damaged(path, "CSV", f"not UTF-8 text at byte {exc.start}") from None
    if not data.endswith(b"\n"):
        raise damaged(path, "CSV", "it does not end with a newline: cut inside a row")
    try:
        frame = pd.read_csv(path, **kwargs)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise damaged(path, "CSV", f"{type(exc).__name__}: {exc}".strip()) from None
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise damaged(path, "CSV", f"its header lacks the column(s) {', '.join(missing)}")
    return frame


#: Parquet pages carry a CRC32 (written and verified): a bit flip inside a page that leaves the
#: footer intact is caught by the reader instead of decoding to wrong numbers or failing deep in
#: the decompressor.
_PARQUET_WRITE = {"write_page_checksum": True}
_PARQUET_READ = {"page_checksum_verification": True}
#: The footer (schema, column names and types, pandas' metadata) has no checksum of its own: the
#: writer records a SHA-256 of the table's decoded content (:func:`content_digest`) under this
#: key of the file's key-value metadata, and the reader recomputes it, so that any change of the
#: file that changes what it reads back -- a renamed column, another type -- is refused.
CONTENT_DIGEST_KEY = b"replicate.content_sha256"


def content_digest(table) -> str:
    """SHA-256 of a pyarrow table's content: its schema (names, types, pandas' metadata) and its
    values, serialised as an Arrow IPC stream; the recorded digest itself is left out."""
    import hashlib

    import pyarrow as pa

    meta = {k: v for k, v in (table.schema.metadata or {}).items() if k != CONTENT_DIGEST_KEY}
    table = table.replace_schema_metadata(meta).combine_chunks()
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return hashlib.sha256(sink.getvalue()).hexdigest()


def write_parquet(path: str | Path, frame) -> None:
    """Write a pandas DataFrame as parquet (pages checksummed), with the digest of its content in
    the file's metadata (:data:`CONTENT_DIGEST_KEY`): the digest is that of the table as a reader
    decodes it, so the file is written, read back, and written again with the digest."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    table = pa.Table.from_pandas(frame, preserve_index=False)
    if _provenance is not None:
        meta = {**(table.schema.metadata or {}),
                PROVENANCE_KEY: json.dumps(_provenance, sort_keys=True).encode()}
        table = table.replace_schema_metadata(meta)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, **_PARQUET_WRITE)
        try:
            digest = content_digest(pq.read_table(tmp, **_PARQUET_READ))
        except Exception as exc:  # noqa: BLE001 (whatever a cut file raises)
            raise OSError(
                f"{path}: the file just written reads back as no whole parquet file "
                f"({type(exc).__name__}); it was not put in place (a full disk?)"
            ) from None
        meta = {**(table.schema.metadata or {}), CONTENT_DIGEST_KEY: digest.encode()}
        pq.write_table(table.replace_schema_metadata(meta), tmp, **_PARQUET_WRITE)

        def check(t):
            back = read_parquet(t)
            if back.shape != frame.shape or list(back.columns) != list(frame.columns):
                raise damaged(
                    t, "parquet", f"it reads back as {back.shape[0]} rows x {back.shape[1]} "
                    f"columns, not the {frame.shape[0]} x {frame.shape[1]} written"
                )

        _verified(tmp, path, check)


def read_parquet(path: str | Path, **kwargs):
    """Read a whole parquet file written by :func:`write_parquet` (every page decoded and its
    checksum verified, the content's digest recomputed and compared with the recorded one);
    :class:`DamagedFile` if it is truncated, bit-flipped anywhere, not parquet, or carries no
    digest (written by an older version of this package: rebuild it)."""
    import pandas as pd
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    with path.open("rb") as handle:
        head = handle.read(4)
        handle.seek(0, os.SEEK_END)
        size = handle.tell()
        handle.seek(max(size - 4, 0))
        tail = handle.read(4)
    if size < 12 or head != PARQUET_MAGIC or tail != PARQUET_MAGIC:
        raise damaged(path, "parquet", "it does not begin and end with the parquet marker PAR1: "
                      "truncated, or not parquet")
    # A damaged footer fails in many ways (Thrift, JSON, Unicode, key and type errors from the
    # pandas metadata); each is a damaged file, named, never a bare exception.
    try:
        table = pq.read_table(path, **_PARQUET_READ)
        recorded = (table.schema.metadata or {}).get(CONTENT_DIGEST_KEY)
        digest = content_digest(table) if recorded is not None else None
    except Exception as exc:  # noqa: BLE001 (see above)
        raise damaged(path, "parquet", f"{type(exc).__name__}: {exc}") from None
    if recorded is None:
        raise damaged(path, "parquet", "it carries no content digest: written by an older "
                      "version of this workflow, or its footer is damaged")
    if recorded != digest.encode():
        raise damaged(path, "parquet", "its content does not match the digest recorded when it "
                      "was written")
    try:
        return pd.read_parquet(path, engine="pyarrow", **_PARQUET_READ, **kwargs)
    except Exception as exc:  # noqa: BLE001 (a file whose digest matched: not expected)
        raise damaged(path, "parquet", f"{type(exc).__name__}: {exc}") from None


def copy_for_case(source: str | Path, target: str | Path, source_case: str, case: str) -> None:
    """Write ``source`` (an output of case ``source_case``) as ``target``, the same output of
    ``case``: its ``case`` column (parquet, CSV) or key (JSON) renamed, every other value as read.

    For a job of ``case`` whose computation equals that of ``source_case``'s job (the workflow's
    reuse of identical systems): the target is what the job would have written itself. A ``case``
    field that names a third case means the source is not such an output: ``ValueError``.
    """
    source, target = Path(source), Path(target)

    def renamed(values, where):
        values = list(values)
        wrong = sorted({str(v) for v in values} - {source_case})
        if wrong:
            raise ValueError(f"{source}: {where} holds {', '.join(map(repr, wrong))}, not only "
                             f"{source_case!r}: not an output of case {source_case!r}")
        return [case] * len(values)

    if source.suffix == ".parquet":
        frame = read_parquet(source)
        if "case" in frame.columns:
            frame["case"] = renamed(frame["case"], "its column `case`")
        write_parquet(target, frame)
    elif source.suffix == ".csv":
        # every field as text: the numbers are copied digit for digit
        frame = read_csv(source, dtype=str, keep_default_na=False)
        if "case" in frame.columns:
            frame["case"] = renamed(frame["case"], "its column `case`")
        write_csv(target, frame)
    elif source.suffix == ".json":
        data = read_json(source)
        if isinstance(data, dict) and "case" in data:
            data["case"] = renamed([data["case"]], "its key `case`")[0]
        write_json(target, data)
    else:
        raise ValueError(f"`source` must be a .parquet, .csv or .json file, got {str(source)!r}")


def take_reused_outputs(job) -> bool:
    """For a Snakemake job of a reused system (its ``params.reused_from`` names the earlier case
    whose job computes the same, workflow/rules/common.smk): write each named output ``<name>``
    from the input ``reused_<name>``, that case's same output (:func:`copy_for_case`), and return
    True. False for any other job: it computes its outputs itself."""
    source_case = job.params.get("reused_from")
    if not source_case:
        return False
    log = logging.getLogger("replicate")
    for name, target in job.output.items():
        source = job.input[f"reused_{name}"]
        copy_for_case(source, target, source_case, job.wildcards.case)
        log.info("%s: taken from %s (case %r computes the same: workflow setting "
                 "reuse_identical_systems)", target, source, source_case)
    return True


def save_figure(fig, *paths: str | Path) -> None:
    """Save a matplotlib figure to each path (format from the suffix), atomically, reproducibly;
    with a small note of the resolution in its lower right corner when a job declared its
    provenance (:func:`set_provenance`)."""
    if _provenance is not None and _provenance.get("resolution"):
        fig.text(0.995, 0.005, f"resolution {_provenance['resolution']}", ha="right",
                 va="bottom", fontsize=5, color="0.5")
    for path in paths:
        path = Path(path)
        metadata = {"CreationDate": None} if path.suffix == ".pdf" else {"Software": None}
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=path.suffix.lstrip("."), metadata=metadata)


def setup_logging(log_path: str | Path | None) -> logging.Logger:
    """Log to ``log_path`` (the rule's ``log:`` file) and to stderr."""
    logger = logging.getLogger("replicate")
    logger.setLevel(logging.INFO)
    logger.handlers.clear()
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(message)s")
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(log_path, mode="w"))
    for h in handlers:
        h.setFormatter(fmt)
        logger.addHandler(h)
    return logger


#: A parquet file begins and ends with these bytes (its footer sits just before the trailing one).
PARQUET_MAGIC = b"PAR1"
