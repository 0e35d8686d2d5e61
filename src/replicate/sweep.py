"""Frequency sweeps of Systems A and B: one record per (system, Omega, initial state).

For each Omega of the grid ``numpy.linspace(start, stop, points)`` a point is simulated in three
phases, all with the engine of :mod:`replicate.integrate` / :mod:`replicate.lyapunov`:

1. **transient** of ``max(transient_periods, ceil(transient_min_time / T))`` mesh periods
   ``T = 2 pi / Omega`` (the minimum time lets the axial modes, decaying like exp(-xi11 tau),
   settle at high Omega where a period is short), discarded;
2. **record** of ``record_periods`` periods: stroboscopic samples of X5 and D at the period
   multiples, local maxima of X5 (dense output), max |D|, the fraction of time with |D| < b;
3. **Lyapunov** spectrum over ``max(lyapunov_periods, ceil(lyapunov_min_time / T))`` periods
   from the end of the record (variational equations with QR re-orthonormalisation), the largest
   exponent's standard error from ``lyapunov_blocks`` block averages.

The motion is then classified by :func:`replicate.classify.classify_motion`.

Two initial-condition modes: ``independent`` (every point from the case's ``initial_state``;
embarrassingly parallel, run in chunks) and ``continuation`` (``up`` or ``down``: each point from
the previous point's final state, with a shorter transient). The table schema is in
``docs/sweep_schema.md``.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, fields
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from replicate.classify import ClassificationThresholds, classify_motion

log = logging.getLogger("replicate")

MODES = ("independent", "continuation")
DIRECTIONS = ("none", "up", "down")
SYSTEMS = ("A", "B")
N_STATE = 6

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
    "contact_loss_fraction": "float64",
    "left_fit_domain": "bool",
    "motion_class": "object",
    "period": "int64",
}
LIST_COLUMNS = ("poincare_x5", "poincare_d", "maxima_x5", "final_state", "lyapunov_spectrum")
_MODE_ORDER = {m: i for i, m in enumerate(MODES)}
_DIRECTION_ORDER = {d: i for i, d in enumerate(DIRECTIONS)}


# --------------------------------------------------------------------------------------------
# settings


@dataclass(frozen=True)
class SweepResolution:
    """Resolution settings of one profile (``workflow/config.yaml``, ``profiles.<p>.sweep``)."""

    points: int = 2000
    chunks: int = 8
    modes: tuple = MODES
    transient_periods: int = 300
    transient_min_time: float = 300.0
    continuation_transient_periods: int = 100
    record_periods: int = 128
    lyapunov_periods: int = 200
    lyapunov_min_time: float = 600.0
    lyapunov_blocks: int = 10
    rtol: float = 1e-9
    atol: float = 1e-11

    def __post_init__(self):
        for name in ("points", "chunks", "record_periods", "lyapunov_periods", "lyapunov_blocks"):
            _check_int(name, getattr(self, name), 1)
        _check_int("transient_periods", self.transient_periods, 0)
        _check_int("continuation_transient_periods", self.continuation_transient_periods, 0)
        if self.points < 2:
            raise ValueError(f"`points` must be >= 2, got {self.points!r}")
        if self.record_periods < 2:
            raise ValueError(f"`record_periods` must be >= 2, got {self.record_periods!r}")
        for name in ("transient_min_time", "lyapunov_min_time"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"`{name}` must be a finite number >= 0, got {value!r}")
        for name in ("rtol", "atol"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 < value <= 1e-3):
                raise ValueError(f"`{name}` must be in (0, 1e-3], got {value!r}")
        bad = [m for m in self.modes if m not in MODES]
        if bad or not self.modes:
            raise ValueError(f"`modes` must be a non-empty subset of {MODES}, got {self.modes!r}")

    @classmethod
    def from_mapping(cls, settings: Mapping | None) -> "SweepResolution":
        settings = dict(settings or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(settings) - known)
        if unknown:
            raise ValueError(
                f"sweep resolution has unknown key(s) {unknown}; allowed keys are {sorted(known)}"
            )
        if "modes" in settings:
            settings["modes"] = tuple(settings["modes"])
        return cls(**settings)

    def as_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["modes"] = list(self.modes)
        return out


def _check_int(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"`{name}` must be an integer >= {minimum}, got {value!r}")


def omega_grid(start: float, stop: float, points: int) -> np.ndarray:
    """The sweep's Omega grid ``linspace(start, stop, points)``; the one definition of it."""
    if not (math.isfinite(start) and start > 0):
        raise ValueError(f"`omega.start` must be a finite number > 0, got {start!r}")
    if not (math.isfinite(stop) and stop > start):
        raise ValueError(f"`omega.stop` must be a finite number > omega.start ({start!r}), got {stop!r}")
    _check_int("points", points, 2)
    return np.linspace(float(start), float(stop), int(points))


def chunk_bounds(points: int, chunks: int, chunk: int) -> tuple[int, int]:
    """Half-open index range ``[lo, hi)`` of chunk ``chunk`` of ``chunks`` over ``points`` points.

    Sizes differ by at most one (``numpy.array_split`` convention); chunks never overlap and their
    union, in order, is the whole grid.
    """
    _check_int("points", points, 1)
    _check_int("chunks", chunks, 1)
    if not (isinstance(chunk, (int, np.integer)) and 0 <= chunk < chunks):
        raise ValueError(f"`chunk` must be an integer in [0, {chunks}), got {chunk!r}")
    base, extra = divmod(points, chunks)
    lo = chunk * base + min(chunk, extra)
    hi = lo + base + (1 if chunk < extra else 0)
    return lo, hi


# --------------------------------------------------------------------------------------------
# records and tables


def failed_record(status: int, message: str, initial_state) -> dict:
    """The NaN-free placeholder fields of a failed point (see ``docs/sweep_schema.md``)."""
    return {
        "status": int(status),
        "status_message": str(message),
        "poincare_x5": [],
        "poincare_d": [],
        "maxima_x5": [],
        "final_state": [float(v) for v in initial_state],
        "lyapunov_spectrum": [],
        "largest_lyapunov": 0.0,
        "largest_lyapunov_err": 0.0,
        "max_abs_d": 0.0,
        "contact_loss_fraction": 0.0,
        "left_fit_domain": False,
        "motion_class": "failed",
        "period": 0,
    }


def empty_frame() -> pd.DataFrame:
    return pd.DataFrame({name: pd.Series(dtype=dtype) for name, dtype in COLUMNS.items()})


def records_frame(records: Sequence[Mapping]) -> pd.DataFrame:
    """A sweep table from records (dicts with every column), columns in schema order and dtype."""
    if not records:
        return empty_frame()
    missing = set(COLUMNS) - set(records[0])
    if missing:
        raise ValueError(f"`records` lack column(s) {sorted(missing)}")
    frame = pd.DataFrame([{name: rec[name] for name in COLUMNS} for rec in records])
    for name in LIST_COLUMNS:
        frame[name] = [list(map(float, v)) for v in frame[name]]
    return frame.astype({k: v for k, v in COLUMNS.items() if v != "object"})


def sort_frame(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows in the documented order: mode, direction, point_index."""
    key = pd.DataFrame(
        {
            "m": frame["mode"].map(_MODE_ORDER),
            "d": frame["direction"].map(_DIRECTION_ORDER),
            "i": frame["point_index"],
        }
    )
    order = np.lexsort((key["i"].to_numpy(), key["d"].to_numpy(), key["m"].to_numpy()))
    return frame.iloc[order].reset_index(drop=True)


def gather(frames: Iterable[pd.DataFrame]) -> pd.DataFrame:
    """Concatenate chunk and continuation tables into one sorted table; check no row repeats."""
    frames = [f for f in frames if len(f)]
    if not frames:
        return empty_frame()
    frame = sort_frame(pd.concat(frames, ignore_index=True))
    dup = frame.duplicated(subset=["system", "mode", "direction", "point_index"])
    if dup.any():
        first = frame.loc[dup].iloc[0]
        raise ValueError(
            f"sweep tables repeat point {first['system']}/{first['mode']}/{first['direction']}"
            f"/{first['point_index']}"
        )
    return frame


def read_sweep(path) -> pd.DataFrame:
    """Read a sweep table, checking that it has the documented columns (no silent partial read)."""
    frame = pd.read_parquet(path)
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


# --------------------------------------------------------------------------------------------
# progress


class Progress:
    """Logs points done, rate and failures to the job's log at most every ``interval`` seconds."""

    def __init__(self, total: int, label: str, interval: float = 10.0, clock: Callable = time.monotonic):
        self.total, self.label, self.interval, self.clock = total, label, interval, clock
        self.start = self.last = clock()
        self.done = self.failed = 0

    def update(self, record: Mapping) -> None:
        self.done += 1
        if record["status"] != 0:
            self.failed += 1
            log.warning(
                "%s: point %d (omega=%.6g) failed: %s",
                self.label, record["point_index"], record["omega"], record["status_message"],
            )
        now = self.clock()
        if now - self.last >= self.interval or self.done == self.total:
            self.last = now
            elapsed = max(now - self.start, 1e-9)
            log.info(
                "%s: %d/%d points, %.2f points/s, %d failed, %.0f s elapsed",
                self.label, self.done, self.total, self.done / elapsed, self.failed, elapsed,
            )
