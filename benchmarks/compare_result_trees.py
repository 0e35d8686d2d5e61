"""Compare two result trees file by file: is a refactoring's output byte for byte the same?

    python benchmarks/compare_result_trees.py [--ignore-provenance] <before>/results results

Every file present in either tree is compared byte for byte. A parquet file that differs is
compared again as a table (its columns and rows) and as its key-value metadata, so that the
summary says which of the two changed. Figures (png, pdf, svg) are listed apart: their bytes
may differ (a renderer's timestamp, a note added to the figure) without a result changing.

``--ignore-provenance``: the provenance a run records of itself (``replicate.io``: a parquet
file's key ``replicate.provenance`` and with it its content digest; a CSV file's sidecar
``<name>.provenance.json``) is no difference: a parquet file equal but for those keys, and a
sidecar present in one tree only, are listed apart as provenance.

Prints a summary (how many files are equal, which differ, which are missing from either side)
and exits with status 1 if any file other than a figure differs or is missing, else 0.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path

#: Suffixes of figures: reported, never a failure.
FIGURE_SUFFIXES = frozenset({".png", ".pdf", ".svg"})
#: A parquet file's provenance, and its content digest, which covers the provenance too.
PROVENANCE_KEYS = frozenset({b"replicate.provenance", b"replicate.content_sha256"})
#: The provenance of a CSV table ``<name>``: a JSON file ``<name>.provenance.json`` beside it.
SIDECAR_SUFFIX = ".provenance.json"


@dataclass
class Comparison:
    equal: list[str] = field(default_factory=list)
    differing: dict[str, str] = field(default_factory=dict)  # path -> what differs
    figures_differing: list[str] = field(default_factory=list)
    only_in_first: list[str] = field(default_factory=list)
    only_in_second: list[str] = field(default_factory=list)
    provenance_only: list[str] = field(default_factory=list)  # equal but for the provenance

    @property
    def ok(self) -> bool:
        """No difference outside the figures (a missing figure counts: a file is missing)."""
        return not (self.differing or self.only_in_first or self.only_in_second)


def _files(root: Path) -> set[str]:
    return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}


def _parquet_difference(first: Path, second: Path, ignored=frozenset()) -> str:
    """What differs between two parquet files whose bytes differ: the table, its metadata (its
    keys ``ignored`` aside); "" if neither does."""
    import pyarrow.parquet as pq

    try:
        a, b = pq.read_table(first), pq.read_table(second)
    except Exception as exc:  # a damaged file: its bytes are all that can be compared
        return f"bytes (not readable as parquet: {exc})"
    parts = []
    if not a.replace_schema_metadata(None).equals(b.replace_schema_metadata(None)):
        parts.append("table content")
    meta_a = {k: v for k, v in (a.schema.metadata or {}).items() if k not in ignored}
    meta_b = {k: v for k, v in (b.schema.metadata or {}).items() if k not in ignored}
    if meta_a != meta_b:
        keys = sorted(k.decode(errors="replace") for k in set(meta_a) | set(meta_b)
                      if meta_a.get(k) != meta_b.get(k))
        parts.append(f"key-value metadata ({', '.join(keys)})")
    if ignored and not parts:
        return ""
    # equal table and metadata, other bytes: the file's encoding (writer version, row groups)
    return ", ".join(parts) or "bytes only (same table and key-value metadata)"


def compare(first: str | Path, second: str | Path, ignore_provenance: bool = False) -> Comparison:
    first, second = Path(first), Path(second)
    for root in (first, second):
        if not root.is_dir():
            raise SystemExit(f"{root}: not a directory")
    a, b = _files(first), _files(second)
    out = Comparison()
    for rel in sorted(a ^ b):
        if ignore_provenance and rel.endswith(SIDECAR_SUFFIX):
            out.provenance_only.append(rel)
        else:
            (out.only_in_first if rel in a else out.only_in_second).append(rel)
    ignored = PROVENANCE_KEYS if ignore_provenance else frozenset()
    for rel in sorted(a & b):
        x, y = first / rel, second / rel
        if x.read_bytes() == y.read_bytes():
            out.equal.append(rel)
        elif Path(rel).suffix.lower() in FIGURE_SUFFIXES:
            out.figures_differing.append(rel)
        elif ignore_provenance and rel.endswith(SIDECAR_SUFFIX):
            out.provenance_only.append(rel)
        elif rel.endswith(".parquet"):
            what = _parquet_difference(x, y, ignored)
            if what:
                out.differing[rel] = what
            else:
                out.provenance_only.append(rel)
        else:
            out.differing[rel] = "bytes"
    return out


def report(result: Comparison, first: Path, second: Path) -> str:
    lines = [f"compared {first} with {second}: {len(result.equal)} files byte for byte equal"]
    sections = [
        ("differing", [f"{rel}: {what}" for rel, what in result.differing.items()]),
        (f"missing from {second}", result.only_in_first),
        (f"missing from {first}", result.only_in_second),
        ("figures differing (may differ)", result.figures_differing),
        ("equal but for their provenance (ignored)", sorted(result.provenance_only)),
    ]
    for title, items in sections:
        lines.append(f"{len(items)} {title}" + (":" if items else ""))
        lines += [f"  {item}" for item in items]
    lines.append("OK: no difference outside figures" if result.ok else "DIFFERENT")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("first", type=Path, help="a result tree (e.g. the baseline)")
    parser.add_argument("second", type=Path, help="the result tree to compare with it")
    parser.add_argument("--ignore-provenance", action="store_true",
                        help="a parquet file's provenance keys and a CSV file's provenance "
                             "sidecar are no difference")
    args = parser.parse_args(argv)
    result = compare(args.first, args.second, args.ignore_provenance)
    print(report(result, args.first, args.second))
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
