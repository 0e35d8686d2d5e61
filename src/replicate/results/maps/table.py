"""The rows of one map gathered into one table: every sweep point of every row.

Columns (one row per system, sweep and Omega of each parameter value): ``parameter``, ``value``,
``system``, ``mode``, ``direction``, ``point_index``, ``omega``, ``status``, ``motion_class``,
``period``, ``largest_lyapunov``, ``largest_lyapunov_err``, copied unchanged from the row's sweep
tables (the figure draws exactly these numbers: tests/test_maps.py).
"""

from __future__ import annotations

from typing import Iterable, Mapping

import numpy as np
import pandas as pd

from replicate.analysis.sweep_table import read_sweep

COLUMNS = ("parameter", "value", "system", "mode", "direction", "point_index", "omega", "status",
           "motion_class", "period", "largest_lyapunov", "largest_lyapunov_err")


def map_table(parameter: str, rows: Iterable[tuple[float, Mapping[str, str]]]) -> pd.DataFrame:
    """``rows``: (value, {system: path of the row's sweep table}) of each row of the map."""
    frames = []
    for value, sweeps in rows:
        for system in sorted(sweeps):
            frame = read_sweep(sweeps[system])
            if set(frame["system"]) - {system}:
                raise ValueError(f"{sweeps[system]}: not a System {system} sweep table")
            frame = frame.assign(parameter=parameter, value=float(value))
            frames.append(frame[list(COLUMNS)])
    if not frames:
        raise ValueError(f"map over {parameter!r} has no rows")
    table = pd.concat(frames, ignore_index=True)
    order = np.lexsort((table["point_index"], table["direction"], table["mode"], table["system"],
                        table["value"]))
    return table.iloc[order].reset_index(drop=True)


def grid(table: pd.DataFrame, system: str, column: str, mode: str = "independent",
         direction: str = "none") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(omega, values, Z) of one system's sweep: ``Z[i, j]`` is ``column`` at ``values[i]``,
    ``omega[j]`` (NaN or None where a row lacks the point)."""
    part = table[(table["system"] == system) & (table["mode"] == mode)
                 & (table["direction"] == direction)]
    omega = np.unique(part["omega"].to_numpy())
    values = np.unique(part["value"].to_numpy())
    wide = part.pivot(index="value", columns="omega", values=column).reindex(index=values,
                                                                           columns=omega)
    return omega, values, wide.to_numpy()
