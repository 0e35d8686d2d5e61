"""The workflow job of one map: its rows gathered into the map table, the verdict table along the
parameter, and the answer (:mod:`replicate.results.maps.conflicts`) as the claims report along
it."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Mapping, Sequence

from replicate import io
from replicate.results.claims import load_claims
from replicate.results.maps.conflicts import answer, markdown
from replicate.results.maps.table import map_table
from replicate.results.maps.verdicts import verdict_table, wide

log = logging.getLogger("replicate")


def write_map_tables(parameter: str, row_files: Sequence[str], report_files: Sequence[str],
                     sweep_files: Sequence[Mapping[str, str]], claims_path, case_value: float,
                     table_out, csv_out, md_out, json_out, *, case_name: str = "", root=None):
    """``row_files``: each row's ``row.json``; ``report_files``: its ``claims_report.json``;
    ``sweep_files``: its sweep tables by system."""
    if not len(row_files) == len(report_files) == len(sweep_files):
        raise ValueError(f"`row_files` ({len(row_files)}), `report_files` ({len(report_files)}) "
                         f"and `sweep_files` ({len(sweep_files)}) must list the same rows")
    records = [json.loads(Path(p).read_text(encoding="utf-8")) for p in row_files]
    for path, rec in zip(row_files, records):
        if rec["parameter"] != parameter:
            raise ValueError(f"{path}: a row of the {rec['parameter']!r} map, not of {parameter!r}")
    sweeps = [(rec["value"], dict(files)) for files, rec in zip(sweep_files, records)]
    table = map_table(parameter, sweeps)
    io.write_parquet(table_out, table)
    reports = [json.loads(Path(p).read_text(encoding="utf-8")) for p in report_files]
    claims = load_claims(claims_path, root)
    branches = {c.id: c.branches for c in claims.claims}
    verdicts = verdict_table(parameter, [(rec["value"], rep, rec)
                                         for rec, rep in zip(records, reports)], branches)
    io.write_csv(csv_out, verdicts)
    result = answer(wide(verdicts), parameter, case_value)
    result["case"] = case_name
    io.write_json(json_out, result)
    title = f"The paper's claims along `{parameter}`" + (f", case `{case_name}`" if case_name else "")
    io.write_text(md_out, markdown(result, title))
    log.info("%s map: %d rows, %d points; consistent values %s", parameter, len(records),
             len(table), result["consistent_values"])
    return table, verdicts, result
