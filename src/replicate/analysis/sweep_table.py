"""The sweep table: its columns, and reading it back checked.

Apart from :mod:`replicate.analysis.sweep` (which computes the points) so that a job that only
reads sweep tables, a figure or a table, does not import the integrator, the model and numba
with it (about 0.2-0.3 CPU s of a light job's 1.3 s).
"""

from __future__ import annotations

import logging
import math
from typing import Sequence

import pandas as pd

from replicate.io import read_parquet

log = logging.getLogger("replicate")

#: How each point of a sweep starts: from the fixed initial state, or from the previous point.
MODES = ("independent", "continuation")
#: The order of a continuation sweep ("none" for the independent one).
DIRECTIONS = ("none", "up", "down")

#: Columns of a sweep table, in order, with their pandas dtypes ("object" = list or string).
COLUMNS = {
    "case": "object",
    "system": "object",
    "mode": "object",
    "direction": "object",
    "point_index": "int64",
    "omega": "float64",
    "status": "int64",
    "status_message": "object",
    "poincare_x5": "object",
    "poincare_d": "object",
    "maxima_x5": "object",
    "final_state": "object",
    "lyapunov_spectrum": "object",
    "largest_lyapunov": "float64",
    "largest_lyapunov_err": "float64",
    "max_abs_d": "float64",
    "min_d": "float64",
    "contact_loss_fraction": "float64",
    "left_fit_domain": "bool",
    "motion_class": "object",
    "period": "int64",
}
LIST_COLUMNS = ("poincare_x5", "poincare_d", "maxima_x5", "final_state", "lyapunov_spectrum")


def read_sweep(path) -> pd.DataFrame:
    """Read a sweep table, checking that it has the documented columns (no silent partial read)."""
    frame = read_parquet(path)
    if "min_d" not in frame.columns and "max_abs_d" in frame.columns:
        # tables written before min_d was recorded: the back flank is then unknown (null)
        log.warning("%s: no min_d column (a table from before it was recorded); taken as null",
                    path)
        frame["min_d"] = math.nan
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise ValueError(f"{path}: not a sweep table, missing column(s) {missing}")
    for name in LIST_COLUMNS:
        frame[name] = [list(v) for v in frame[name]]
    return frame[list(COLUMNS)]


def check_complete(frame: pd.DataFrame, points: int, modes: Sequence[str]) -> None:
    """Raise ``ValueError`` unless ``frame`` holds every grid point of every mode/direction."""
    expected = []
    if "independent" in modes:
        expected.append(("independent", "none"))
    if "continuation" in modes:
        expected += [("continuation", "up"), ("continuation", "down")]
    for mode, direction in expected:
        rows = frame[(frame["mode"] == mode) & (frame["direction"] == direction)]
        if sorted(rows["point_index"]) != list(range(points)):
            raise ValueError(
                f"sweep table is incomplete: {mode}/{direction} has {len(rows)} of {points} points"
            )
