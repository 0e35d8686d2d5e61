"""Frequency sweeps of Systems A and B: one record per (system, Omega, initial state).

For each Omega of the grid ``numpy.linspace(start, stop, points)`` a point is simulated in three
phases with the engine (:func:`replicate.ode.integrate_periods`,
:func:`replicate.analysis.lyapunov.lyapunov_spectrum`, the model of
:func:`replicate.physics.model.gear_model`); ``T = 2 pi / Omega`` is the mesh period and every
length is a whole number of periods, so all phases start and end on the stroboscopic section:

1. **transient**, discarded: ``max(transient_periods, ceil(transient_min_time / T))`` periods
   (independent mode, and the first point of a continuation sweep), or
   ``max(continuation_transient_periods, ceil(continuation_transient_min_time / T))`` (the other
   continuation points, which start on the neighbouring attractor). A minimum *time* rather than
   a number of periods, because the slowest decay of the model is the axial one, exp(-xi11 tau),
   whatever Omega is. On the mesh path the transient is by default **adaptive**
   (``transient: adaptive``, :mod:`replicate.analysis.adaptive_transient`): it ends as soon as D's
   stroboscopic samples have provably settled on a period, runs the full length otherwise, and
   for a point still unresolved after it goes on up to ``transient_cap_time``;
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

Two paths compute these phases (``equations``, default ``full``): ``full`` integrates the
6-state model throughout (the general path, for any model); ``mesh`` integrates the closed
2-state equation of the mesh coordinate and adds what the gear model's structure gives in
closed form (the axial exponents, a periodic orbit's axial steady state), see
:func:`simulate_point_mesh`; ``tests/test_sweep_mesh.py`` holds the two together.

The motion is classified by :func:`replicate.analysis.classify.classify_motion`. The lengths of the
``paper`` and ``ci`` resolutions (the defaults of ``workflow/schemas/config.schema.yaml``) come from
a convergence check recorded in ``docs/calibration.md``.

Two initial-condition modes: ``independent`` (every point from the case's ``initial_state``;
embarrassingly parallel, run in chunks whose union does not depend on the chunk count) and
``continuation`` (``up`` or ``down``: each point from the previous point's final state, one
sequential job per direction). The table schema is in ``docs/sweep_schema.md``.
"""

from __future__ import annotations

import json
import logging
import math
import time
from dataclasses import dataclass, fields, replace
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from replicate.analysis.adaptive_transient import (TRANSIENT_MODES, adaptive_transient,
                                                   window_periods)
from replicate.analysis.classify import (
    ClassificationThresholds,
    classify_lyapunov,
    classify_motion,
    detect_period,
)
from replicate.analysis.lyapunov import lyapunov_spectrum, tangent_map
from replicate.analysis.sweep_table import (COLUMNS, DIRECTIONS, LIST_COLUMNS, MODES,
                                            check_complete, read_sweep)
from replicate.io import write_parquet, write_text
from replicate.ode import (
    STATUS_MESSAGES,
    STATUS_NONFINITE,
    IntegratorOptions,
    VectorField,
    integrate_periods,
)
from replicate.physics.case_loading import load_case
from replicate.physics.fit import recovered_setup
from replicate.physics.model import (
    CONTACT_LOSS_SIGNS,
    I_OMEGA,
    OBS_D,
    axial_exponents,
    axial_transition,
    backlash_model,
    events_are_kinks,
    lands_on_contact,
    full_state,
    mesh_field_from,
    mesh_state,
    pack_scalars,
    N_EVENTS_A,
    contact_events,
    gear_model,
    mesh_period,
    relative_displacement,
    rest_mesh_state,
    rest_state,
    with_omega,
)
from replicate.physics.model import observables as model_observables
from replicate.settings.case import case_from_spec
from replicate.settings.defaults import check_settings, known_settings, settings_defaults

log = logging.getLogger("replicate")

#: How a point is integrated: ``full`` = the general 6-state path; ``mesh`` = the reduced mesh
#: equation, for models whose mesh coordinate decouples (the gear model), see
#: :func:`simulate_point_mesh`.
EQUATIONS = ("full", "mesh")
N_STATE = 6

#: Sweep-level failures of a point whose integration itself succeeded, beside the engine's
#: ``STATUS_*`` codes (0-4): the record's local-maxima buffer overflowed (``maxima_x5`` would be
#: an arbitrary prefix of the maxima), or, for System A, an event landing gave up (a step ended
#: near, not on, a kink D = -/+ b, so the piecewise field was stepped across its kink there).
#: Either way the point's row is a failed point (nulls, class ``failed``), never a partial
#: measurement. System B's field is smooth and its events D = -/+ b only mark contact loss: a
#: landing that gives up moves a step end, not the solution, so it is not a failure (the ci grid's
#: four such points have contact-loss fractions within 3.4e-7 of an rtol 1e-10 run).
STATUS_MAXIMA_TRUNCATED = 101
STATUS_EVENTS_UNCONVERGED = 102
SWEEP_STATUS_MESSAGES = {
    STATUS_MAXIMA_TRUNCATED: "record: local maxima of X5 overflowed their buffer",
    STATUS_EVENTS_UNCONVERGED: "transient/record: an event landing did not converge",
}
assert not set(SWEEP_STATUS_MESSAGES) & set(STATUS_MESSAGES), "sweep and engine status codes clash"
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
    transient: str
    transient_window_periods: int
    transient_window_time: float
    transient_stop_rtol: float
    transient_cap_time: float
    transient_stop_continuation: bool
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
    equations: str
    method: str
    contact_crossings: str

    def __post_init__(self):
        # the range of each field is the schema's alone (from_mapping checks it); what it cannot
        # state is how two fields relate
        if self.record_min_periods > self.record_periods:
            raise ValueError(
                f"`record_min_periods` must be <= record_periods ({self.record_periods}), "
                f"got {self.record_min_periods!r}"
            )

    @classmethod
    def from_mapping(cls, settings: Mapping | None, root=None) -> "SweepResolution":
        """The resolution ``settings`` sets, every other field at the schema's default (of the
        workflow directory ``root``; default: :func:`replicate.settings.paths.workflow_root`),
        checked against the schema (``$defs.sweep_resolution``): raises
        :class:`~replicate.settings.errors.ConfigError` naming each bad value and what is allowed."""
        label = "sweep resolution"
        settings = {**settings_defaults("sweep_resolution", root),
                    **known_settings(cls, settings, label)}
        settings["modes"] = list(settings["modes"])
        check_settings("sweep_resolution", settings, label, root)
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


# --------------------------------------------------------------------------------------------
# one point


def sweep_field(case, system: str, omega: float, fit_results=None) -> VectorField:
    """The gear model of ``system`` at ``omega``, instrumented for the sweep.

    Both systems get the kink surfaces ``D = -/+ b`` as event functions (``model.contact_events``) and
    ``D`` as an observable: for System A the events are the kinks the integrator must not step
    across; for System B (smooth) they only make the time inside the backlash exact.
    """
    return instrumented_field(gear_model(case, system, omega, fit_results=fit_results), omega)


def sweep_backlash_field(case, backlash, omega: float) -> VectorField:
    """:func:`sweep_field` for any backlash function of ``replicate.physics.backlash_family``
    (:func:`model.backlash_model`), instrumented the same way (its kinks, if any, are
    ``D = -/+ b``: ``model.backlash_model`` requires the case's ``b``)."""
    return instrumented_field(backlash_model(case, backlash, omega), omega)


def instrumented_field(base: VectorField, omega: float) -> VectorField:
    """``base`` at ``omega`` with the sweep's instrumentation (:func:`sweep_field`)."""
    return replace(
        base,
        events=contact_events,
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


def point_transient_periods(omega: float, resolution: "SweepResolution", handed_over: bool) -> int:
    """Transient periods of one sweep point: the continuation transient for a point that starts
    from the previous point's attractor (``handed_over``), else the full one."""
    if handed_over:
        return transient_periods(omega, resolution.continuation_transient_periods,
                                 resolution.continuation_transient_min_time)
    return transient_periods(omega, resolution.transient_periods, resolution.transient_min_time)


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
    *,
    mesh_initial_state=None,
    continuation: bool = False,
) -> dict:
    """The per-point fields of one point's row, on the path ``resolution.equations`` selects:
    :func:`simulate_point_full` (the general 6-state path) or :func:`simulate_point_mesh`
    (``mesh_initial_state``: its ``(D, D')`` start, by default that of ``initial_state``;
    ``continuation``: the point is one of a continuation sweep)."""
    if resolution.equations == "mesh":
        return simulate_point_mesh(field, initial_state, n_transient, resolution, thresholds,
                                   mesh_initial_state=mesh_initial_state,
                                   continuation=continuation)
    return simulate_point_full(field, initial_state, n_transient, resolution, thresholds)


def integrator_options(resolution: SweepResolution, event_mode: str = "land") -> IntegratorOptions:
    """The adaptive integrator's options of a sweep point at ``resolution``; ``event_mode``:
    what a crossing of the contact boundaries does to the steps (the mesh path's is
    :func:`mesh_event_mode`)."""
    return IntegratorOptions(
        rtol=resolution.rtol, atol=resolution.atol, state_bound=resolution.state_bound,
        method=resolution.method, event_mode=event_mode,
    )


def mesh_event_mode(field: VectorField, resolution: SweepResolution) -> str:
    """How the mesh path integrates the crossings of ``D = -/+ b`` of ``field``'s point
    (``IntegratorOptions.event_mode``), by the setting ``contact_crossings``.

    ``land`` (the default): every crossing ends a step. ``mark_where_smooth``: the steps end on
    them only where the backlash function turns a corner there (System A's kinks, the smoothed
    dead zone: ``model.lands_on_contact``), so that no step straddles one; elsewhere (B, E, a
    table) the slope is continuous across them and they only measure contact loss, so they are
    marked on the dense output of the steps a run without events takes (``mark``,
    :mod:`replicate.ode.events`; ``benchmarks/bench_marked_events.py``). The mesh path reads
    D's extremes on the dense output too, so its measurements do not depend on where the steps
    end. The 6-state integrations (the full path, and X5's records on the mesh path) land
    either way: the full path reads max |D| at step ends, which the baselines of
    ``tests/reference/test_sweep_regression.py`` pin."""
    if resolution.contact_crossings == "mark_where_smooth" and not lands_on_contact(
            field.params):
        return "mark"
    return "land"


def _record_failure(traj, events_are_kinks: bool, maxima: bool = True) -> tuple[int, str] | None:
    """The status and message of a recorded trajectory that cannot give a row, or None;
    ``events_are_kinks``: the field is discontinuous on its event surfaces (System A);
    ``maxima``: the trajectory's local maxima are kept (a full buffer is then a failure)."""
    if not traj.ok:
        return traj.status, f"transient/record: {traj.message}"
    if maxima and traj.maxima_truncated:
        return (STATUS_MAXIMA_TRUNCATED,
                f"{SWEEP_STATUS_MESSAGES[STATUS_MAXIMA_TRUNCATED]} ({traj.n_maxima} found, "
                f"{traj.maxima_values.size} kept = {MAX_MAXIMA_PER_PERIOD} per recorded period)")
    if traj.n_events_unconverged and events_are_kinks:
        return (STATUS_EVENTS_UNCONVERGED,
                f"{SWEEP_STATUS_MESSAGES[STATUS_EVENTS_UNCONVERGED]} ({traj.n_events_unconverged}"
                f" of {traj.n_events} crossings)")
    return None


def _piecewise(field: VectorField) -> bool:
    """The field has kinks on its events ``D = -/+ b`` (System A, ``model.events_are_kinks``)."""
    return events_are_kinks(field.params)


def _record_x5(field, y0, n_transient, n_record, options, t0=0.0):
    """The 6-state transient and record with X5's stroboscopic samples and local maxima."""
    return integrate_periods(
        field,
        y0,
        n_transient=n_transient,
        n_record=n_record,
        period=field.period,
        t0=t0,
        extremum_component=4,
        max_extrema=MAX_MAXIMA_PER_PERIOD * max(n_record, 1),
        inside_signs=CONTACT_LOSS_SIGNS,
        options=options,
    )


def simulate_point_full(field: VectorField, initial_state, n_transient: int,
                        resolution: SweepResolution, thresholds: ClassificationThresholds) -> dict:
    """Transient, record and Lyapunov phases of one point; the per-point fields of its row.

    Returns every column of the schema except the identifying ones (case, system, mode,
    direction, point_index, omega); ``left_fit_domain`` is filled at gather time from
    ``max_abs_d`` and the fit half-width. Never raises on numerical failure: a failed phase
    gives :func:`failed_record`.
    """
    y0 = np.asarray(initial_state, dtype=np.float64)
    omega = float(field.params[I_OMEGA])
    options = integrator_options(resolution)
    n_record = record_periods(omega, resolution)
    traj = _record_x5(field, y0, n_transient, n_record, options)
    failure = _record_failure(traj, _piecewise(field))
    if failure:
        return failed_record(*failure, y0)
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
    return ok_record(x5, d_samples, traj.maxima_values, traj.final_state, lyap["spectrum"],
                     lyap["largest"], lyap["largest_err"], max_abs_d, min_d, traj.inside_fraction,
                     motion_class, period_n)


def ok_record(x5, d, maxima, final_state, spectrum, largest, largest_err, max_abs_d, min_d,
              contact_loss_fraction, motion_class, period) -> dict:
    """The fields of a successful point (``left_fit_domain`` is filled at gather time)."""
    def floats(values):
        return [float(v) for v in values]

    return {
        "status": 0, "status_message": "", "poincare_x5": floats(x5), "poincare_d": floats(d),
        "maxima_x5": floats(maxima), "final_state": floats(final_state),
        "lyapunov_spectrum": floats(spectrum), "largest_lyapunov": float(largest),
        "largest_lyapunov_err": float(largest_err), "max_abs_d": float(max_abs_d),
        "min_d": float(min_d), "contact_loss_fraction": float(contact_loss_fraction),
        "left_fit_domain": False, "motion_class": motion_class, "period": int(period),
    }


def simulate_point_mesh(field: VectorField, initial_state, n_transient: int,
                        resolution: SweepResolution, thresholds: ClassificationThresholds, *,
                        mesh_initial_state=None, outcome: Mapping | None = None,
                        outcomes: list | None = None, continuation: bool = False) -> dict:
    """The fields of :func:`simulate_point_full`, computed on the reduced mesh equation.

    The gear model's mesh coordinate obeys a closed 1-DOF equation and the axial coordinates a
    linear, damped system driven by the mesh force that does not feed back (docs/model.md), so:

    * the transient and record are integrated for ``z = (D, D')`` only: the samples of D,
      ``max_abs_d``, ``min_d`` (from D's extremes located on the dense output, where the full
      path takes step ends) and the contact-loss fraction (events D = -/+ b) come from it, and
      so does the class (from D's samples, as on the full path);
    * the 6x6 Jacobian is block triangular, so the spectrum is the mesh equation's two exponents
      and the four axial ones, ``-xi +/- Re sqrt(xi^2 - k)`` (:func:`model.axial_exponents`);
    * a **periodic** point (D's samples repeat after ``n`` periods) takes its mesh exponents
      from the mesh monodromy ``M`` over ``n T``: ``log|mu_i| / (n T)``, exact for the orbit,
      with error 0 (no averaging); its X5 comes from the axial periodic steady state
      ``a* = (I - expm(A n T))^-1 a(n T; a = 0)`` (``model.axial_transition``): one 6-state
      integration over ``n T`` for the forced response and one from ``a*`` for X5's samples and local maxima over one orbit
      period, which repeat exactly over the record;
    * a **non-periodic** point takes its mesh exponents from the stroboscopic QR average of the
      2-state equation (same window and blocks as the full path), and X5's samples and maxima
      from a 6-state integration of the same transient and record: a trajectory of the same
      attractor, whose samples are not paired with D's (two integrations of a chaotic motion
      part after a few Lyapunov times, on either path), and whose X5 range enters the
      amplitude of the period test as on the full path.

    The period test's amplitude is ``max|D|`` alone (the full path's also holds X5's range): the
    class and period are then functions of D only, so the parameters that scale X5 (the helix
    angle, the mass ratios) cannot move a period test that sits at its tolerance. A failed
    6-state X5 record of a non-periodic point is retried once at a tenth of the tolerances. Besides the row's fields it returns
    ``mesh_final_state``, ``(D, D')`` at the end of the record (the next continuation point's
    start). A failed mesh integration falls back to
    the full path, which then decides the point's status. What is not on this path's D, class
    and exponents: the helix angle, the mass ratios and ``e_0`` (bitwise, given the same
    ``mesh_initial_state``).

    ``outcome``: the point's :func:`mesh_outcome`, computed before for a field with the same mesh
    equation (a null robustness variant takes its reference's): only X5 and what depends on the
    axial coordinates are then computed. ``outcomes``: a list the point's outcome is appended to.
    """
    y0 = np.asarray(initial_state, dtype=np.float64)
    if outcome is None:
        outcome = mesh_outcome(field, y0, n_transient, resolution, thresholds,
                               mesh_initial_state=mesh_initial_state, continuation=continuation)
    if outcomes is not None:
        outcomes.append(outcome)
    if outcome["fallback"]:
        return simulate_point_full(field, y0, n_transient, resolution, thresholds)
    return _mesh_point_fields(field, y0, n_transient, resolution, thresholds, outcome)


def mesh_outcome(field: VectorField, initial_state, n_transient: int,
                 resolution: SweepResolution, thresholds: ClassificationThresholds, *,
                 mesh_initial_state=None, continuation: bool = False) -> dict:
    """What :func:`simulate_point_mesh` computes on the 2-state mesh equation alone, as plain
    numbers (JSON round-trips them exactly): D's samples and extremes, the contact-loss
    fraction, the end ``(D, D')`` and its time, D's period, the mesh exponents and the periods
    of transient before the record; or ``fallback`` when the mesh integration failed (the
    point is then computed on the full path). None of it depends on the helix angle, the mass
    ratios or ``e_0``.

    The transient is ``n_transient`` periods (``resolution.transient`` ``fixed``), or, when
    ``adaptive``, ended as soon as D's section has settled
    (:mod:`replicate.analysis.adaptive_transient`); a point that has not settled within
    ``n_transient`` periods runs today's fixed transient (its results are then bitwise the fixed
    path's), and one still unresolved after it goes on up to ``transient_cap_time`` before its final
    record. The transient of a point of a ``continuation`` sweep ends early only with
    ``transient_stop_continuation`` (see its reason in the config schema); its extension is
    the same.
    """
    y0 = np.asarray(initial_state, dtype=np.float64)
    mesh = mesh_field_from(field)
    z0 = (mesh_state(0.0, y0, field.params) if mesh_initial_state is None
          else np.asarray(mesh_initial_state, dtype=np.float64))
    if resolution.transient == "fixed":
        return _mesh_record(mesh, z0, 0.0, n_transient, 0, field, resolution, thresholds)
    # a transient shorter than two windows cannot end early (the test needs two)
    early = ((not continuation or resolution.transient_stop_continuation)
             and n_transient >= 2 * _window(mesh, resolution))
    settled = _settle(mesh, z0, 0.0, n_transient, field, resolution, thresholds) if early else None
    outcome = None
    if settled is not None and settled.ok and settled.period:
        # a whole number of orbit periods short of the full transient, so that the record (its
        # samples' order, the state a continuation hands over) has the full transient's phase
        align = (n_transient - settled.periods) % settled.period
        outcome = _mesh_record(mesh, settled.z, settled.t, align, settled.periods, field,
                               resolution, thresholds)
        if outcome["fallback"]:
            outcome = None
    if outcome is None:
        outcome = _mesh_record(mesh, z0, 0.0, n_transient, 0, field, resolution, thresholds)
    return _extended_if_unresolved(mesh, outcome, field, resolution, thresholds)


def _settle(mesh, z, t, max_periods, field, resolution, thresholds, full_periods=None):
    """:func:`adaptive_transient.adaptive_transient` with the point's settings."""
    return adaptive_transient(
        mesh, z, t, max_periods=max_periods,
        window=_window(mesh, resolution),
        max_period=thresholds.max_period, stop_rtol=resolution.transient_stop_rtol,
        period_rtol=thresholds.period_rtol,
        full_periods=max_periods if full_periods is None else full_periods,
        options=integrator_options(resolution, mesh_event_mode(field, resolution)),
        tiny=thresholds.tiny,
        # a window keeps no maxima (only D's extremes, for the amplitude)
        failed=lambda traj: _record_failure(traj, _piecewise(field), maxima=False))


def _window(mesh, resolution) -> int:
    return window_periods(mesh.period, resolution.transient_window_periods,
                          resolution.transient_window_time)


def _mesh_unresolved(outcome: Mapping, thresholds: ClassificationThresholds) -> bool:
    """The mesh outcome has no period and its mesh exponent decides no class: ``unresolved``
    whatever the axial level (read from D alone, so that the extension cannot depend on the
    parameters a null variant changes)."""
    lyap = outcome.get("lyapunov", {})
    return (not outcome["fallback"] and not outcome["n_period"] and lyap.get("status") == 0
            and classify_lyapunov(lyap["largest"], lyap["largest_err"], thresholds)
            == "unresolved")


def _extended_if_unresolved(mesh, outcome, field, resolution, thresholds) -> dict:
    """An unresolved ``outcome`` recomputed after a transient extended from the end of its
    record up to ``transient_cap_time`` (ended early once D's section settles); ``outcome``
    itself when it is resolved, there is no time left, or the extension fails."""
    if not _mesh_unresolved(outcome, thresholds):
        return outcome
    cap = transient_periods(float(field.params[I_OMEGA]), 0, resolution.transient_cap_time)
    elapsed = outcome["transient_periods"] + record_periods(float(field.params[I_OMEGA]),
                                                            resolution)
    if cap <= elapsed:
        return outcome
    z_end = np.asarray(outcome["z_end"], dtype=np.float64)
    settled = _settle(mesh, z_end, outcome["t_end"], cap - elapsed, field, resolution,
                      thresholds)
    if not settled.ok:
        return outcome
    align = (cap - elapsed - settled.periods) % settled.period if settled.period else 0
    extended = _mesh_record(mesh, settled.z, settled.t, align, elapsed + settled.periods, field,
                            resolution, thresholds)
    if extended["fallback"]:
        return outcome
    # a continuation goes on from the end of the full-length record, as without the extension:
    # extending one point's transient changes that point and no other
    return {**extended, "handover_z": outcome["z_end"]}


def _mesh_record(mesh, z, t0, n_transient, periods_before, field, resolution, thresholds):
    """The mesh outcome of a record after ``n_transient`` periods (integrated here) from
    ``(t0, z)``, ``periods_before`` periods into the point's transient."""
    omega = float(field.params[I_OMEGA])
    options = integrator_options(resolution, mesh_event_mode(field, resolution))
    n_record = record_periods(omega, resolution)
    # D's extremes are located on the dense output (extremum_component 0), so they are exact;
    # the full path takes them at step ends and samples, which can miss them by |D''| h^2 / 8
    traj = integrate_periods(mesh, z, n_transient=n_transient, n_record=n_record,
                             period=mesh.period, t0=t0, extremum_component=0,
                             max_extrema=MAX_MAXIMA_PER_PERIOD * n_record,
                             inside_signs=CONTACT_LOSS_SIGNS, options=options)
    if _record_failure(traj, _piecewise(field)):
        return {"fallback": True}
    d_samples = traj.poincare[:, 0]
    max_abs_d = float(max(np.max(np.abs(d_samples)), abs(traj.component_max),
                          abs(traj.component_min)))
    min_d = float(min(np.min(d_samples), traj.component_min))
    z_end, t_end = traj.final_state, traj.t_final
    # the class and period are D's alone: an amplitude with X5 in it (as on the full path) would
    # let the helix angle and the mass ratios, which scale X5, move a period test at its margin
    n_period = detect_period(d_samples, max_abs_d, thresholds.max_period, thresholds.period_rtol,
                             thresholds.tiny)
    if n_period:
        lyap = _monodromy_exponents(mesh, z_end, t_end, n_period, options)
    else:
        blocks = resolution.lyapunov_blocks
        n_lyap = transient_periods(omega, resolution.lyapunov_periods, resolution.lyapunov_min_time)
        lyap = _lyapunov(mesh, z_end, t_end, n_lyap, blocks, options)
    lyap = {"status": int(lyap["status"]), "message": str(lyap["message"]),
            **{k: lyap[k] for k in ("spectrum", "largest", "largest_err") if k in lyap}}
    return {"fallback": False, "d_samples": [float(v) for v in d_samples],
            "max_abs_d": max_abs_d, "min_d": min_d,
            "inside_fraction": float(traj.inside_fraction),
            "z_end": [float(v) for v in z_end], "t_end": float(t_end),
            "n_period": int(n_period), "lyapunov": lyap,
            "transient_periods": int(periods_before + n_transient)}
def _mesh_point_fields(field: VectorField, y0: np.ndarray, n_transient: int,
                       resolution: SweepResolution, thresholds: ClassificationThresholds,
                       outcome: Mapping) -> dict:
    """The row's fields of a point from its :func:`mesh_outcome`: X5 (the axial coordinates),
    the axial exponents and the class."""
    p = field.params
    omega = float(p[I_OMEGA])
    # the 6-state records of X5 are integrated as on the full path (a chaotic point's X5 is
    # the full path's, bitwise); only the mesh integrations mark their crossings
    options = integrator_options(resolution)
    n_record = record_periods(omega, resolution)
    d_samples = np.asarray(outcome["d_samples"], dtype=np.float64)
    max_abs_d, min_d = outcome["max_abs_d"], outcome["min_d"]
    z_end = np.asarray(outcome["z_end"], dtype=np.float64)
    t_end, n_period, lyap = outcome["t_end"], outcome["n_period"], outcome["lyapunov"]
    axial = axial_exponents(p)
    if n_period:
        orbit = _periodic_x5(field, z_end, t_end, n_period, n_record, options)
        if "status" in orbit:
            return failed_record(orbit["status"], orbit["message"], y0)
    else:
        # the transient the mesh outcome had (an unresolved point's may be extended), or
        # n_transient for an outcome recorded before the adaptive transient
        n_transient = outcome.get("transient_periods", n_transient)
        record = _record_x5(field, y0, n_transient, n_record, options)
        failure = _record_failure(record, _piecewise(field))
        if failure:
            # this 6-state record only supplies X5 (the point's D, class and exponents are the
            # mesh equation's); a landing or step failure of it is retried once at a tenth of
            # the tolerances before it fails the point
            record = _record_x5(field, y0, n_transient, n_record,
                                replace(options, rtol=options.rtol / 10, atol=options.atol / 10))
            failure = _record_failure(record, _piecewise(field))
        if failure:
            return failed_record(*failure, y0)
        orbit = {"x5": record.poincare[:, 4], "maxima": record.maxima_values,
                 "final_state": full_state(t_end, z_end, record.final_state[:4], p)}
    if lyap["status"] != 0:
        return failed_record(lyap["status"], f"lyapunov: {lyap['message']}", y0)
    spectrum = np.sort(np.concatenate([lyap["spectrum"], axial]))[::-1]
    # the largest exponent: the mesh one with its error, or the exact axial level
    mesh_largest = max(lyap["spectrum"])
    largest, largest_err = ((mesh_largest, lyap["largest_err"]) if mesh_largest >= axial[0]
                            else (float(axial[0]), 0.0))
    motion_class, period_n = classify_motion(d_samples, max_abs_d, largest, largest_err,
                                             thresholds)
    return {**ok_record(orbit["x5"], d_samples, orbit["maxima"], orbit["final_state"], spectrum,
                        largest, largest_err, max_abs_d, min_d, outcome["inside_fraction"],
                        motion_class, period_n),
            "mesh_final_state": [float(v) for v in outcome.get("handover_z", z_end)]}


def _periodic_x5(field, z_end, t_end, n, n_record, options) -> dict:
    """X5 over the record of a period-``n`` orbit whose mesh state at ``t_end`` (the end of the
    record) is ``z_end``: the axial periodic steady state, then one orbit period of the 6-state
    equation from it, tiled over the record (samples and local maxima repeat with period nT).
    Returns ``x5`` (the record's samples), ``maxima``, ``final_state``, or a
    failure's ``status`` and ``message``."""
    p = field.params
    period = field.period
    duration = n * period
    forced = integrate_periods(field, full_state(t_end, z_end, np.zeros(4), p), n_record=n,
                               period=period, t0=t_end, options=options)
    if not forced.ok:
        return {"status": forced.status, "message": f"axial steady state: {forced.message}"}
    phi = axial_transition(p, duration)
    axial = np.linalg.solve(np.eye(4) - phi, forced.final_state[:4])
    start = full_state(t_end, z_end, axial, p)
    orbit = _record_x5(field, start, 0, n, options, t0=t_end)
    failure = _record_failure(orbit, _piecewise(field))
    if failure:
        return {"status": failure[0], "message": f"axial steady state: {failure[1]}"}
    # sample j of the record (time t_end - (n_record - 1 - j) T) is at phase j + 1 - n_record of
    # the orbit; orbit sample k is at t_end + (k + 1) T
    phases = (np.arange(n_record) + 1 - n_record - 1) % n
    x5 = orbit.poincare[phases, 4]
    # a maximum at t_end + s (0 < s <= nT) recurs at t_end + s - m nT inside the record
    # [t_end - n_record T, t_end]
    times, values = [], []
    for s_i, v in zip(orbit.maxima_times - t_end, orbit.maxima_values):
        m = np.arange(1, int(math.floor((s_i + n_record * period) / duration + 1e-12)) + 1)
        times += list(s_i - m * duration)
        values += [v] * m.size
    order = np.argsort(times, kind="stable")
    return {
        "x5": x5,
        "maxima": np.asarray(values)[order],
        "final_state": start,
    }


def _monodromy_exponents(mesh, z, t0, n, options) -> dict:
    """The mesh equation's two exponents of the period-``n`` orbit through ``(t0, z)``:
    ``log|mu_i| / (n T)`` for the eigenvalues ``mu_i`` of the monodromy over ``n T`` (one period
    of variational integration; exact for the orbit, so its error is reported as 0)."""
    duration = n * mesh.period
    tm = tangent_map(mesh, z, duration=duration, t0=t0, options=options)
    if not tm.ok:
        return {"status": tm.status, "message": tm.message}
    mu = np.abs(np.linalg.eigvals(tm.matrix))
    if not (np.all(np.isfinite(mu)) and np.all(mu > 0)):
        return {"status": STATUS_NONFINITE, "message": "non-finite or zero monodromy multipliers"}
    exponents = np.sort(np.log(mu) / duration)[::-1]
    return {"status": 0, "message": "", "spectrum": [float(v) for v in exponents],
            "largest": float(exponents[0]), "largest_err": 0.0}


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
    in ``params``: :func:`replicate.study.plan.job_settings` or ``case_spec`` with ``case_file``;
    :func:`replicate.settings.case.case_from_spec`), or else a case file, validated. ``case_name``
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
    mesh_outcomes: list | None = None,
    mesh_replay: Mapping | None = None,
) -> pd.DataFrame:
    """Simulate the grid points ``indices`` (in that order) and return their rows.

    ``independent``: each point from the case's initial state with the full transient.
    ``continuation``: each point from the previous point's final state (the first from the
    initial state with the full transient), with ``continuation_transient_periods``; after a
    failed point the next starts from the last successful final state.

    On the mesh path, ``mesh_outcomes`` (a list) receives each point's
    :func:`mesh_outcome` with its ``point_index`` and ``status``; ``mesh_replay`` (such records
    of a case with the same mesh equation, by point index: a null robustness variant's
    reference) supplies them instead of integrating the mesh equation again. A continuation
    whose point succeeds where the replayed one failed, or fails where it succeeded, hands a
    different start to the next point: from there on the mesh equation is integrated again.
    """
    case.system(system)  # ValueError naming the case's systems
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
    # the mesh path starts from (D, D') itself (and continues from the previous point's), so that
    # what does not enter the mesh equation does not enter its results through rounding either
    start_mesh = mesh_start(case, template, system) if resolution.equations == "mesh" else None
    state_mesh = start_mesh
    records = []
    progress = Progress(len(indices), label or f"{case.name} {system} {mode}/{direction}")
    for k, index in enumerate(indices):
        omega = grid[index]
        field = _at_omega(template, omega)
        handed_over = mode == "continuation" and k > 0
        n_tr = point_transient_periods(omega, resolution, handed_over)
        y0, z0 = (state, state_mesh) if handed_over else (start, start_mesh)
        if resolution.equations == "mesh" and (mesh_replay is not None
                                               or mesh_outcomes is not None):
            replayed = mesh_replay.get(int(index)) if mesh_replay is not None else None
            own = [] if mesh_outcomes is not None else None
            fields_ = simulate_point_mesh(field, y0, n_tr, resolution, thresholds,
                                          mesh_initial_state=z0, outcomes=own,
                                          outcome=replayed, continuation=mode == "continuation")
            if own is not None:
                mesh_outcomes.append({"point_index": int(index), "status": fields_["status"],
                                      **own[0]})
            if (replayed is not None and mode == "continuation"
                    and (replayed["status"] == 0) != (fields_["status"] == 0)):
                mesh_replay = None
        else:
            fields_ = simulate_point(field, y0, n_tr, resolution, thresholds,
                                     mesh_initial_state=z0,
                                     continuation=mode == "continuation")
        if fields_["status"] == 0:
            state = np.asarray(fields_["final_state"])
            state_mesh = fields_.get("mesh_final_state")
        record = _point_record(case, system, mode, direction, index, omega, fields_)
        records.append(record)
        progress.update(record)
    return records_frame(records)


def independent_point(case, system: str, omega: float, resolution, *, fit_results=None) -> dict:
    """One point at ``omega`` exactly as an independent-mode sweep computes it (the case's
    initial state, the full transient, the case's classification thresholds): the per-point
    fields of :func:`simulate_point`. ``omega`` need not lie on the sweep grid (the diagnostics
    of a listed frequency and ``replicate point`` use it)."""
    case.system(system)  # ValueError naming the case's systems
    return field_point(case, sweep_field(case, system, omega, fit_results=fit_results), system,
                       resolution)


def field_point(case, field: VectorField, system: str | None, resolution) -> dict:
    """:func:`independent_point` of an instrumented ``field`` (:func:`sweep_field`,
    :func:`sweep_backlash_field`; ``system`` is not read for the latter's general layout)."""
    resolution = _resolution(resolution)
    omega = float(field.params[I_OMEGA])
    y0 = initial_state(case, field, system)
    n_tr = point_transient_periods(omega, resolution, handed_over=False)
    thresholds = ClassificationThresholds.from_mapping(case.settings["sweep"]["classification"])
    if resolution.equations == "mesh":
        return simulate_point(field, y0, n_tr, resolution, thresholds,
                              mesh_initial_state=mesh_start(case, field, system))
    return simulate_point(field, y0, n_tr, resolution, thresholds)


def mesh_start(case, field: VectorField, system: str) -> np.ndarray:
    """The ``(D, D')`` of the case's ``sweep.initial_state`` at ``t = 0`` (for ``rest`` from the
    mesh quantities alone, :func:`model.rest_mesh_state`)."""
    if isinstance(case.settings["sweep"]["initial_state"], str):
        return rest_mesh_state(field.params, system)
    return mesh_state(0.0, initial_state(case, field, system), field.params)


def run_independent_chunk(
    case, system, chunk, resolution, output, *, fit_results=None, case_name=None, root=None,
    mesh_output=None, mesh_replay=None,
) -> pd.DataFrame:
    """Independent-mode rows of chunk ``chunk`` (of ``resolution.chunks``), written to ``output``.

    ``case``: the job's case spec or a case file (:func:`load_sweep_case`). On the mesh path,
    ``mesh_output`` (a JSON file) receives the points' mesh outcomes, and ``mesh_replay`` (such
    a file of a case with the same mesh equation) supplies them (:func:`run_points`)."""
    case = load_sweep_case(case, case_name, root)
    resolution = _resolution(resolution)
    lo, hi = chunk_bounds(resolution.points, resolution.chunks, int(chunk))
    log.info("%s %s independent: chunk %d of %d, points [%d, %d)", case.name, system, chunk,
             resolution.chunks, lo, hi)
    outcomes = [] if mesh_output is not None else None
    frame = run_points(case, system, range(lo, hi), resolution, fit_results=fit_results,
                       label=f"{case.name} {system} independent chunk {chunk}",
                       mesh_outcomes=outcomes, mesh_replay=_read_outcomes(mesh_replay))
    write_parquet(output, frame)
    _write_outcomes(mesh_output, outcomes)
    return frame


def run_continuation(
    case, system, direction, resolution, output, *, fit_results=None, case_name=None, root=None,
    mesh_output=None, mesh_replay=None,
) -> pd.DataFrame:
    """One continuation sweep (``up``: increasing Omega, ``down``), written to ``output``;
    ``case``, ``mesh_output`` and ``mesh_replay`` as for :func:`run_independent_chunk`."""
    case = load_sweep_case(case, case_name, root)
    resolution = _resolution(resolution)
    indices = range(resolution.points)
    if direction == "down":
        indices = indices[::-1]
    outcomes = [] if mesh_output is not None else None
    frame = run_points(case, system, list(indices), resolution, mode="continuation",
                       direction=direction, fit_results=fit_results, mesh_outcomes=outcomes,
                       mesh_replay=_read_outcomes(mesh_replay))
    frame = sort_frame(frame)
    write_parquet(output, frame)
    _write_outcomes(mesh_output, outcomes)
    return frame


def _write_outcomes(path, outcomes) -> None:
    # json's float repr round-trips every double exactly (NaN and inf included, which
    # io.write_json refuses): the replayed outcomes are bitwise the recorded ones
    if path is not None:
        write_text(path, json.dumps({"mesh_outcomes": outcomes or []}) + "\n")


def _read_outcomes(path) -> dict | None:
    """The mesh outcomes of a ``mesh_output`` file by point index (``None``: no file)."""
    if path is None:
        return None
    with open(path, encoding="utf-8") as handle:
        records = json.load(handle)["mesh_outcomes"]
    return {int(r["point_index"]): r for r in records}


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
    if system in case.fit_domain_systems:
        if fit_setup is None:
            raise ValueError(f"`fit_setup` is required for system {system!r} (the fit "
                             "half-width B of its polynomial)")
        half_width = fit_half_width(case, fit_setup)
        frame["left_fit_domain"] = (frame["status"] == 0) & (frame["max_abs_d"] > half_width)
        log.info("%s: fit half-width B = %g; %d of %d points leave it", system, half_width,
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
        f"{r.method.upper()} rtol {r.rtol:g}, atol {r.atol:g}"
        + ("; on the reduced mesh equation" if r.equations == "mesh" else "")
        + (f"; transient ended once D's samples settle to {r.transient_stop_rtol:g} (windows of "
           f"max({r.transient_window_periods} T, {r.transient_window_time:g})), unresolved "
           f"points extended to {r.transient_cap_time:g}"
           if r.equations == "mesh" and r.transient == "adaptive" else "")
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
    return float(axial_exponents(pack_scalars(case, 1.0))[0])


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
    thresholds = ClassificationThresholds.from_mapping(settings["classification"])
    if resolution.transient_stop_rtol >= thresholds.period_rtol:
        raise ValueError(
            f"key `transient_stop_rtol`: the adaptive transient's stop tolerance "
            f"({resolution.transient_stop_rtol!r}) must be below the case's "
            f"`sweep.classification.period_rtol` ({thresholds.period_rtol!r})")
