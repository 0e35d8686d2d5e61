"""Atomic output writing and the small I/O conventions shared by every workflow step.

Every file is written to a temporary sibling and renamed into place, so an interrupted job never
leaves a half-written output that a later run could mistake for a finished one.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, Iterator


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        # mkstemp creates the file 0600; give the output the permissions a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_json(path: str | Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True, allow_nan=False) + "\n")


def write_csv(path: str | Path, frame) -> None:
    """Write a pandas DataFrame as CSV with full float precision (``repr`` round trip)."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.17g", lineterminator="\n")


def write_parquet(path: str | Path, frame) -> None:
    with atomic_path(path) as tmp:
        frame.to_parquet(tmp, index=False)


def save_figure(fig, *paths: str | Path) -> None:
    """Save a matplotlib figure to each path (format from the suffix), atomically, reproducibly."""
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


#: A parquet file begins and ends with these bytes; the footer (its schema and row groups)
#: sits just before the trailing magic, its length in the 4 bytes before that.
PARQUET_MAGIC = b"PAR1"


def corrupt_parquet_files(root: str | Path) -> list[Path]:
    """The ``.parquet`` files under ``root`` that are not whole parquet files (e.g. truncated).

    A file is whole if it starts and ends with ``PAR1`` and pyarrow can read its footer.
    Hidden files (``.name.*``, :func:`atomic_path`'s temporaries, possibly still being written)
    are skipped. Writes are atomic, so a broken file here was damaged after it was written
    (disk full, an aborted copy): the workflow deletes it so that Snakemake rebuilds it instead
    of a consumer reading it.
    """
    import pyarrow.parquet as pq

    corrupt = []
    root = Path(root)
    if not root.is_dir():
        return corrupt
    for path in sorted(root.rglob("*.parquet")):
        if path.name.startswith(".") or not path.is_file():
            continue
        size = path.stat().st_size
        with path.open("rb") as handle:
            head = handle.read(4)
            handle.seek(max(size - 4, 0))
            tail = handle.read(4)
        whole = size >= 12 and head == PARQUET_MAGIC and tail == PARQUET_MAGIC
        if whole:
            try:
                pq.read_metadata(path)
            except Exception:  # any failure to parse the footer means the file is unusable
                whole = False
        if not whole:
            corrupt.append(path)
    return corrupt
