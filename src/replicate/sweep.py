"""Frequency sweeps of Systems A and B: one record per (system, Omega, initial state).

For each Omega of the grid ``numpy.linspace(start, stop, points)`` a point is simulated in three
phases with the engine (:func:`replicate.ode.integrate_periods`,
:func:`replicate.lyapunov.lyapunov_spectrum`, the model of :func:`replicate.model.gear_model`);
``T = 2 pi / Omega`` is the mesh period and every length is a whole number of periods, so all
phases start and end on the stroboscopic section:

1. **transient**, discarded: ``max(transient_periods, ceil(transient_min_time / T))`` periods
   (independent mode, and the first point of a continuation sweep), or
   ``max(continuation_transient_periods, ceil(continuation_transient_min_time / T))`` (the other
   continuation points, which start on the neighbouring attractor). A minimum *time* rather than
   a number of periods, because the slowest decay of the model is the axial one, exp(-xi11 tau),
   whatever Omega is;
2. **record**: ``ceil(record_time / T)`` periods clipped to [record_min_periods, record_periods]
   (see :func:`record_periods`): the stroboscopic samples of X5 and of the relative mesh
   displacement D, the local maxima of X5 (dense output), max |D| (samples and step ends) and the
   exact fraction of time with |D| < b (the integrator lands on the crossings of D = -/+ b, which
   are System A's kinks and are added to System B as pure measurement events);
3. **Lyapunov** spectrum from the end of the record, renormalised once per period, averaged over
   ``max(lyapunov_periods, ceil(lyapunov_min_time / T))`` periods, or only
   ``max(lyapunov_periodic_blocks, ceil(lyapunov_periodic_time / T))`` when the record is
   already periodic (the class of such a point does not depend on its exponent, which only needs
   to show the axial level). The window is cut into ``lyapunov_blocks`` (periodic:
   ``lyapunov_periodic_blocks``) equal blocks; the first is discarded as the alignment of the
   tangent frame (see :func:`_lyapunov`), the exponents are the mean of the others and the
   largest one's standard error their spread over sqrt(blocks - 1).

The motion is classified by :func:`replicate.classify.classify_motion`. The lengths of the
``paper`` and ``ci`` resolutions (the defaults of ``workflow/schemas/config.schema.yaml``) come from
a convergence check recorded in ``docs/calibration.md``.

Two initial-condition modes: ``independent`` (every point from the case's ``initial_state``;
embarrassingly parallel, run in chunks whose union does not depend on the chunk count) and
``continuation`` (``up`` or ``down``: each point from the previous point's final state, one
sequential job per direction). The table schema is in ``docs/sweep_schema.md``.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, fields, replace
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from replicate.classify import ClassificationThresholds, classify_motion, detect_period
from replicate.config import case_from_spec, known_settings, load_case, resolution_defaults
from replicate.ode import (
    STATUS_NONFINITE,
    IntegratorOptions,
    VectorField,
    integrate_periods,
)
from replicate.io import read_parquet, write_parquet
from replicate.lyapunov import lyapunov_spectrum
from replicate.model import (
    CONTACT_LOSS_SIGNS,
    I_OMEGA,
    OBS_D,
    axial_exponents,
    pack_parameters,
    N_EVENTS_A,
    events_a,
    gear_model,
    mesh_period,
    relative_displacement,
    rest_state,
    with_omega,
)
from replicate.model import observables as model_observables
from replicate.tables import recovered_setup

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
    "min_d": "float64",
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
    """Sweep settings of one resolution (``workflow/config.yaml``, ``resolutions.<r>.sweep``).

    No field has a default here: the defaults are those of ``workflow/schemas/config.schema.yaml``
    (``$defs.sweep_resolution``), which :meth:`from_mapping` fills in.
    """

    points: int
    chunks: int
    modes: tuple
    transient_periods: int
    transient_min_time: float
    continuation_transient_periods: int
    continuation_transient_min_time: float
    record_periods: int
    record_min_periods: int
    record_time: float
    lyapunov_periods: int
    lyapunov_min_time: float
    lyapunov_periodic_time: float
    lyapunov_periodic_blocks: int
    lyapunov_blocks: int
    rtol: float
    atol: float
    state_bound: float

    def __post_init__(self):
        for name in ("points", "chunks", "record_periods", "record_min_periods", "lyapunov_periods"):
            _check_int(name, getattr(self, name), 1)
        for name in ("lyapunov_blocks", "lyapunov_periodic_blocks"):
            _check_int(name, getattr(self, name), 3)
        _check_int("transient_periods", self.transient_periods, 0)
        _check_int("continuation_transient_periods", self.continuation_transient_periods, 0)
        if self.points < 2:
            raise ValueError(f"`points` must be >= 2, got {self.points!r}")
        if self.record_periods < 2:
            raise ValueError(f"`record_periods` must be >= 2, got {self.record_periods!r}")
        if self.record_min_periods > self.record_periods:
            raise ValueError(
                f"`record_min_periods` must be <= record_periods ({self.record_periods}), "
                f"got {self.record_min_periods!r}"
            )
        for name in ("transient_min_time", "continuation_transient_min_time", "record_time",
                     "lyapunov_min_time",
                     "lyapunov_periodic_time"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"`{name}` must be a finite number >= 0, got {value!r}")
        for name in ("rtol", "atol"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 < value <= 1e-3):
                raise ValueError(f"`{name}` must be in (0, 1e-3], got {value!r}")
        if not (math.isfinite(self.state_bound) and self.state_bound > 0):
            raise ValueError(f"`state_bound` must be a finite number > 0, got {self.state_bound!r}")
        bad = [m for m in self.modes if m not in MODES]
        if bad or not self.modes:
            raise ValueError(f"`modes` must be a non-empty subset of {MODES}, got {self.modes!r}")

    @classmethod
    def from_mapping(cls, settings: Mapping | None, root=None) -> "SweepResolution":
        """The resolution ``settings`` sets, every other field at the schema's default (of the
        workflow directory ``root``; default: :func:`replicate.config.workflow_root`)."""
        settings = {**resolution_defaults(root), **known_settings(cls, settings, "sweep resolution")}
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
    """The fields of a failed point (see ``docs/sweep_schema.md``): its measurements are missing,
    NaN here and null in the parquet table, never a number such as 0.0 that reads as a result
    (an exponent of 0 looks like quasi-periodic motion)."""
    return {
        "status": int(status),
        "status_message": str(message),
        "poincare_x5": [],
        "poincare_d": [],
        "maxima_x5": [],
        "final_state": [float(v) for v in initial_state],
        "lyapunov_spectrum": [],
        "largest_lyapunov": math.nan,
        "largest_lyapunov_err": math.nan,
        "max_abs_d": math.nan,
        "min_d": math.nan,
        "contact_loss_fraction": math.nan,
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


# --------------------------------------------------------------------------------------------
# one point


def sweep_field(case, system: str, omega: float, fit_results=None) -> VectorField:
    """The gear model of ``system`` at ``omega``, instrumented for the sweep.

    Both systems get the kink surfaces ``D = -/+ b`` as event functions (``model.events_a``) and
    ``D`` as an observable: for System A the events are the kinks the integrator must not step
    across; for System B (smooth) they only make the time inside the backlash exact.
    """
    base = gear_model(case, system, omega, fit_results=fit_results)
    return replace(
        base,
        events=events_a,
        n_events=N_EVENTS_A,
        observables=model_observables,
        n_observables=1,
        period=mesh_period(omega),
    )


def _at_omega(field: VectorField, omega: float) -> VectorField:
    return replace(field, params=with_omega(field.params, omega), period=mesh_period(omega))


def transient_periods(omega: float, periods: int, min_time: float) -> int:
    """``max(periods, ceil(min_time / T))`` mesh periods, ``T = 2 pi / Omega``."""
    return max(int(periods), int(math.ceil(min_time / mesh_period(omega) - 1e-9)))


def record_periods(omega: float, resolution: "SweepResolution") -> int:
    """Recorded periods: ``ceil(record_time / T)`` clipped to [record_min_periods, record_periods].

    At high Omega the record is ``record_periods`` (128: periods up to 64 detectable); at low
    Omega, where a mesh period is long and the response is period-1, it is capped by time, so a
    point at Omega = 0.1 does not cost ten times one at Omega = 1. The largest detectable period is
    half the recorded periods.
    """
    wanted = transient_periods(omega, 0, resolution.record_time)
    return max(resolution.record_min_periods, min(resolution.record_periods, wanted))


def simulate_point(
    field: VectorField,
    initial_state,
    n_transient: int,
    resolution: SweepResolution,
    thresholds: ClassificationThresholds,
) -> dict:
    """Transient, record and Lyapunov phases of one point; the per-point fields of its row.

    Returns every column of the schema except the identifying ones (case, system, mode,
    direction, point_index, omega); ``left_fit_domain`` is filled at gather time from
    ``max_abs_d`` and the fit half-width. Never raises on numerical failure: a failed phase
    gives :func:`failed_record`.
    """
    y0 = np.asarray(initial_state, dtype=np.float64)
    omega = float(field.params[I_OMEGA])
    period = field.period
    options = IntegratorOptions(
        rtol=resolution.rtol, atol=resolution.atol, state_bound=resolution.state_bound
    )
    n_record = record_periods(omega, resolution)
    traj = integrate_periods(
        field,
        y0,
        n_transient=n_transient,
        n_record=n_record,
        period=period,
        extremum_component=4,
        max_extrema=MAX_MAXIMA_PER_PERIOD * n_record,
        inside_signs=CONTACT_LOSS_SIGNS,
        options=options,
    )
    if not traj.ok:
        return failed_record(traj.status, f"transient/record: {traj.message}", y0)
    poincare = traj.poincare
    d_samples = relative_displacement(traj.sample_times, poincare, field.params)
    max_abs_d = float(
        max(np.max(np.abs(d_samples)), abs(traj.observable_max[OBS_D]), abs(traj.observable_min[OBS_D]))
    )
    # the back flank D = -b is reached when the minimum of D over the record is below -b
    min_d = float(min(np.min(d_samples), traj.observable_min[OBS_D]))
    x5 = poincare[:, 4]
    # The period is read from D alone: D obeys a closed 1-DOF equation (docs/model.md), and the
    # axial coordinates, which X5 contains, are slaved to it by a linear, damped subsystem whose
    # homogeneous part decays only like exp(-xi11 tau); D is period-n iff the attractor is.
    samples = d_samples
    amplitude = max(max_abs_d, traj.component_max - traj.component_min)
    # A periodic point's class is settled by its samples; its exponent only needs to show the
    # axial level, so it gets the shorter averaging time (most points are periodic).
    periodic = detect_period(
        samples, amplitude, thresholds.max_period, thresholds.period_rtol, thresholds.tiny
    ) > 0
    if periodic:
        blocks = resolution.lyapunov_periodic_blocks
        n_lyap = transient_periods(omega, blocks, resolution.lyapunov_periodic_time)
    else:
        blocks = resolution.lyapunov_blocks
        n_lyap = transient_periods(omega, resolution.lyapunov_periods, resolution.lyapunov_min_time)
    lyap = _lyapunov(field, traj.final_state, traj.t_final, n_lyap, blocks, options)
    if lyap["status"] != 0:
        return failed_record(lyap["status"], f"lyapunov: {lyap['message']}", y0)
    motion_class, period_n = classify_motion(
        samples, amplitude, lyap["largest"], lyap["largest_err"], thresholds
    )
    return {
        "status": 0,
        "status_message": "",
        "poincare_x5": x5.tolist(),
        "poincare_d": d_samples.tolist(),
        "maxima_x5": traj.maxima_values.tolist(),
        "final_state": traj.final_state.tolist(),
        "lyapunov_spectrum": list(lyap["spectrum"]),
        "largest_lyapunov": float(lyap["largest"]),
        "largest_lyapunov_err": float(lyap["largest_err"]),
        "max_abs_d": max_abs_d,
        "min_d": min_d,
        "contact_loss_fraction": float(traj.inside_fraction),
        "left_fit_domain": False,
        "motion_class": motion_class,
        "period": int(period_n),
    }


#: Cap on stored local maxima of X5 per recorded period (a low-Omega response rings at the
#: natural frequency, several maxima per mesh period; 16 leaves room for Omega >= 0.1).
MAX_MAXIMA_PER_PERIOD = 16


def _lyapunov(field, y, t0, n_periods, blocks, options) -> dict:
    """Lyapunov spectrum from ``(t0, y)``, renormalised once per mesh period (stroboscopic QR).

    The averaging window (``n_periods``, rounded up to a multiple of ``blocks``) is cut into
    ``blocks`` equal blocks; the **first block is discarded** as the alignment of the tangent
    frame, which starts as the identity: the Jacobian of this model is strongly non-normal
    (axial and torsional coordinates coupled through 1/tan(beta) = 3.7), so an arbitrary initial
    frame first grows transiently, which biases a short average upwards (a periodic point at the
    axial level -0.02 reads -0.007 over 300 time units with the first block kept, -0.0208 +/-
    0.0009 without it). The exponents are the mean of the remaining blocks, the standard error is
    their standard deviation over sqrt(blocks - 1).
    """
    blocks = max(3, int(blocks))
    n_periods = blocks * int(math.ceil(max(n_periods, blocks) / blocks))
    result = lyapunov_spectrum(
        field,
        y,
        n_intervals=n_periods,
        interval=field.period,
        n_blocks=blocks,
        t0=t0,
        options=options,
    )
    if not result.ok:
        return {"status": result.status, "message": result.message}
    kept = np.asarray(result.block_exponents, dtype=np.float64)[1:]
    if kept.shape[0] != blocks - 1 or not np.all(np.isfinite(kept)):
        return {"status": STATUS_NONFINITE, "message": "non-finite Lyapunov block exponents"}
    exponents = kept.mean(axis=0)
    stderr = kept.std(axis=0, ddof=1) / math.sqrt(kept.shape[0])
    return {
        "status": 0,
        "message": "",
        "spectrum": [float(v) for v in exponents],
        "largest": float(exponents[0]),
        "largest_err": float(stderr[0]),
        "final_state": result.final_state,
    }


# --------------------------------------------------------------------------------------------
# sweeps


def load_sweep_case(source, case_name: str | None = None, root=None):
    """The case a job runs: from ``source``, its resolved case spec (a mapping its rule declares
    in ``params``: :func:`job_settings` or :func:`case_spec` with ``case_file``;
    :func:`replicate.config.case_from_spec`), or else a case file, validated. ``case_name``
    overrides the file stem, e.g. for derived cases."""
    if isinstance(source, Mapping):
        return case_from_spec(source, case_name)
    return load_case(source, root=root, name=case_name)


def _point_record(case, system, mode, direction, index, omega, fields_) -> dict:
    return {
        "case": case.name,
        "system": system,
        "mode": mode,
        "direction": direction,
        "point_index": int(index),
        "omega": float(omega),
        **fields_,
    }


def case_grid(case, resolution: SweepResolution) -> np.ndarray:
    omega = case.settings["sweep"]["omega"]
    return omega_grid(omega["start"], omega["stop"], resolution.points)


def initial_state(case, field: VectorField, system: str) -> np.ndarray:
    """The case's ``sweep.initial_state``: ``rest`` (the loaded static equilibrium) or 6 numbers."""
    setting = case.settings["sweep"]["initial_state"]
    if isinstance(setting, str):
        return rest_state(field.params, system)
    return np.asarray(setting, dtype=np.float64)


def run_points(
    case,
    system: str,
    indices: Sequence[int],
    resolution: SweepResolution,
    *,
    mode: str = "independent",
    direction: str = "none",
    fit_results=None,
    label: str = "",
) -> pd.DataFrame:
    """Simulate the grid points ``indices`` (in that order) and return their rows.

    ``independent``: each point from the case's initial state with the full transient.
    ``continuation``: each point from the previous point's final state (the first from the
    initial state with the full transient), with ``continuation_transient_periods``; after a
    failed point the next starts from the last successful final state.
    """
    if system not in SYSTEMS:
        raise ValueError(f"`system` must be one of {SYSTEMS}, got {system!r}")
    if mode not in MODES:
        raise ValueError(f"`mode` must be one of {MODES}, got {mode!r}")
    expected = ("none",) if mode == "independent" else ("up", "down")
    if direction not in expected:
        raise ValueError(f"`direction` must be one of {expected} for mode {mode!r}, got {direction!r}")
    grid = case_grid(case, resolution)
    thresholds = ClassificationThresholds.from_mapping(case.settings["sweep"]["classification"])
    template = sweep_field(case, system, grid[0], fit_results=fit_results)
    start = initial_state(case, template, system)
    state = start
    records = []
    progress = Progress(len(indices), label or f"{case.name} {system} {mode}/{direction}")
    for k, index in enumerate(indices):
        omega = grid[index]
        field = _at_omega(template, omega)
        if mode == "continuation" and k > 0:
            n_tr = transient_periods(omega, resolution.continuation_transient_periods,
                                     resolution.continuation_transient_min_time)
            y0 = state
        else:
            n_tr = transient_periods(omega, resolution.transient_periods, resolution.transient_min_time)
            y0 = start
        fields_ = simulate_point(field, y0, n_tr, resolution, thresholds)
        if fields_["status"] == 0:
            state = np.asarray(fields_["final_state"])
        record = _point_record(case, system, mode, direction, index, omega, fields_)
        records.append(record)
        progress.update(record)
    return records_frame(records)


def independent_point(case, system: str, omega: float, resolution, *, fit_results=None) -> dict:
    """One point at ``omega`` exactly as an independent-mode sweep computes it (the case's
    initial state, the full transient, the case's classification thresholds): the per-point
    fields of :func:`simulate_point`. ``omega`` need not lie on the sweep grid (the diagnostics
    of a listed frequency and ``replicate point`` use it)."""
    if system not in SYSTEMS:
        raise ValueError(f"`system` must be one of {SYSTEMS}, got {system!r}")
    resolution = _resolution(resolution)
    field = sweep_field(case, system, omega, fit_results=fit_results)
    y0 = initial_state(case, field, system)
    n_tr = transient_periods(omega, resolution.transient_periods, resolution.transient_min_time)
    thresholds = ClassificationThresholds.from_mapping(case.settings["sweep"]["classification"])
    return simulate_point(field, y0, n_tr, resolution, thresholds)


def run_independent_chunk(
    case, system, chunk, resolution, output, *, fit_results=None, case_name=None, root=None
) -> pd.DataFrame:
    """Independent-mode rows of chunk ``chunk`` (of ``resolution.chunks``), written to ``output``.

    ``case``: the job's case spec or a case file (:func:`load_sweep_case`)."""
    case = load_sweep_case(case, case_name, root)
    resolution = _resolution(resolution)
    lo, hi = chunk_bounds(resolution.points, resolution.chunks, int(chunk))
    log.info("%s %s independent: chunk %d of %d, points [%d, %d)", case.name, system, chunk,
             resolution.chunks, lo, hi)
    frame = run_points(case, system, range(lo, hi), resolution, fit_results=fit_results,
                       label=f"{case.name} {system} independent chunk {chunk}")
    write_parquet(output, frame)
    return frame


def run_continuation(
    case, system, direction, resolution, output, *, fit_results=None, case_name=None, root=None
) -> pd.DataFrame:
    """One continuation sweep (``up``: increasing Omega, ``down``), written to ``output``;
    ``case`` as for :func:`run_independent_chunk`."""
    case = load_sweep_case(case, case_name, root)
    resolution = _resolution(resolution)
    indices = range(resolution.points)
    if direction == "down":
        indices = indices[::-1]
    frame = run_points(case, system, list(indices), resolution, mode="continuation",
                       direction=direction, fit_results=fit_results)
    frame = sort_frame(frame)
    write_parquet(output, frame)
    return frame


def fit_half_width(case, fit_setup) -> float:
    """System B's fit half-width B in the case's units (``fit_setup.json`` is for b = 1)."""
    return float(recovered_setup(fit_setup).half_width) * float(case.parameters["b"])


def gather_sweep(
    case, system, parts, resolution, output, *, fit_setup=None, case_name=None, root=None
) -> pd.DataFrame:
    """Gather chunk and continuation tables of one system, fill ``left_fit_domain``, write;
    ``case`` as for :func:`run_independent_chunk`."""
    case = load_sweep_case(case, case_name, root)
    resolution = _resolution(resolution)
    frame = gather(read_sweep(path) for path in parts)
    check_complete(frame, resolution.points, resolution.modes)
    if system == "B":
        if fit_setup is None:
            raise ValueError("`fit_setup` is required for System B (the fit half-width B)")
        half_width = fit_half_width(case, fit_setup)
        frame["left_fit_domain"] = (frame["status"] == 0) & (frame["max_abs_d"] > half_width)
        log.info("System B fit half-width B = %g; %d of %d points leave it", half_width,
                 int(frame["left_fit_domain"].sum()), len(frame))
    failed = int((frame["status"] != 0).sum())
    log.info("%s %s: %d rows, %d failed; classes %s", case.name, system, len(frame), failed,
             frame["motion_class"].value_counts().to_dict())
    write_parquet(output, frame)
    return frame


def _resolution(resolution) -> SweepResolution:
    if isinstance(resolution, SweepResolution):
        return resolution
    return SweepResolution.from_mapping(resolution)


def job_settings(case, system: str, resolution) -> dict:
    """Everything a sweep job of ``(case, system)`` depends on (Snakemake ``params``).

    Snakemake reruns a job when its params change; listing exactly these (and not the case file
    as an input) means that editing e.g. the fit search space reruns no sweep, while changing a
    model parameter, the polynomial or the resolution reruns the sweeps it affects. The job builds
    its case from these alone (with its rule's ``case_file``, :func:`load_sweep_case`).
    """
    spec = case_spec(case, system)
    # the key order of these params is part of what Snakemake compares to decide on a rerun
    out = {key: spec[key] for key in ("system", "parameters", "sweep")}
    out["resolution"] = _resolution(resolution).as_dict()
    if "backlash" in spec:
        out["backlash"] = spec["backlash"]
    return out


def case_spec(case, system: str, sections: Sequence[str] = ()) -> dict:
    """What a job of ``(case, system)`` other than a sweep reads of the case (Snakemake
    ``params``; :func:`load_sweep_case` builds the case from it): the file it came from, the
    model parameters, the ``sweep:`` settings, System B's polynomial, and ``sections`` of
    :data:`replicate.config.SPEC_SECTIONS` (e.g. ``basins``)."""
    settings = case.as_dict()
    out = {
        "case_file": str(case.path),
        "system": system,
        "parameters": {k: float(case.parameters[k]) for k in sorted(case.parameters)},
        "sweep": settings["sweep"],
    }
    if system == "B":
        out["backlash"] = settings["backlash"]["system_b"]
    for section in sections:
        out[section] = settings[section]
    return out


def part_paths(case_name: str, system: str, resolution) -> list[str]:
    """The files ``sweep_gather`` reads for one system (chunks, then continuation up, down)."""
    resolution = _resolution(resolution)
    base = f"results/{case_name}/sweep/{system}"
    paths = []
    if "independent" in resolution.modes:
        paths += [f"{base}/independent/chunk_{k}.parquet" for k in range(resolution.chunks)]
    if "continuation" in resolution.modes:
        paths += [f"{base}/continuation_{d}.parquet" for d in ("up", "down")]
    return paths


def resolution_text(name: str, resolution) -> str:
    """One line for captions: resolution name, points, transient/record/Lyapunov lengths, tolerances."""
    r = _resolution(resolution)
    return (
        f"resolution '{name}': {r.points} Omega points per sweep; independent transient "
        f"max({r.transient_periods} T, {r.transient_min_time:g}), continuation transient "
        f"max({r.continuation_transient_periods} T, {r.continuation_transient_min_time:g}); record min({r.record_periods} T, "
        f"max({r.record_min_periods} T, {r.record_time:g})); Lyapunov over "
        f"max({r.lyapunov_periods} T, {r.lyapunov_min_time:g}) in {r.lyapunov_blocks} blocks "
        f"(periodic points: {r.lyapunov_periodic_time:g} in {r.lyapunov_periodic_blocks}); "
        f"DOPRI5 rtol {r.rtol:g}, atol {r.atol:g}"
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


def axial_level(case) -> float:
    """The largest axial Lyapunov exponent (-xi for under-damped axial modes): a periodic motion's
    largest exponent sits here (``model.axial_exponents``); shown as a line in the LLE figures."""
    return float(axial_exponents(pack_parameters(case, 1.0))[0])


def check_sweep_settings(case, resolution) -> None:
    """Raise ``ValueError`` (naming the key) if the case's ``sweep:`` settings or the resolution
    cannot be run; the workflow calls it before any job starts. The schema checks types and
    ranges; this checks what it cannot: ``omega.stop > omega.start``, the thresholds, the
    resolution's internal consistency."""
    resolution = _resolution(resolution)
    settings = case.settings["sweep"]
    omega = settings["omega"]
    try:
        omega_grid(omega["start"], omega["stop"], resolution.points)
    except ValueError as exc:
        raise ValueError(f"key `sweep.{str(exc).strip('`').split('`')[0]}`: {exc}") from None
    ClassificationThresholds.from_mapping(settings["classification"])
