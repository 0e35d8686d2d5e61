"""Comparative summary of the frequency sweeps of System A (piecewise-linear backlash) and System B
(polynomial backlash): the numbers the paper's qualitative claims are judged by.

Input is the per-point sweep table (one row per (system, mode, direction, Omega); schema in
``docs/sweep_schema.md``). Each sweep is a *branch*: ``independent`` (every Omega from the same
initial state), ``up`` and ``down`` (continuation, each point starting from its neighbour's final
state). Metrics are computed per system and branch; ``continuation`` holds those that combine the
``up`` and ``down`` branches, and system ``AB`` those that compare A with B on a common grid.

Definitions (every threshold is ours, set in the case file's ``summary:`` key):

* **Fraction of the Omega range** of a class: each point stands for its cell, from the midpoint
  to its left neighbour to the midpoint to its right one (the end points for half a cell), so the
  cells tile ``[Omega_min, Omega_max]`` exactly and a non-uniform grid is weighted correctly.
  ``period-1`` is a periodic point with period 1, ``period-n`` a periodic point with period >= 2.
* **Interval** of a class: a maximal run of consecutive points of that class; its width is the
  sum of its cells (a single point is an interval one cell wide).
* **First Omega where period-1 is lost**: the lowest Omega at which a run of at least
  ``min_run_points`` consecutive non-period-1 points starts (failed points are skipped, so one
  isolated point cannot set it); censored at ``Omega_max`` when period-1 is never lost (flag
  ``period1_never_lost``).
* **Jump**: a discontinuity of the attractor between neighbouring points of one sweep (failed
  points skipped). The envelope of the bifurcation diagram -- the largest local maximum of X5 --
  changes by ``delta`` with ``|delta| > jump_threshold * b``, at least one of the two attractors
  is periodic, and the change is *isolated*: ``|delta| >= jump_isolation * |delta'|`` for each
  neighbouring step ``delta'`` of the same sign (the steps just before and after, where both of
  their points are periodic). A continuous bifurcation (period doubling, Neimark-Sacker onset) keeps the envelope
  continuous; two chaotic or quasi-periodic points are not compared, because the largest maximum
  of a finite record of a non-periodic attractor fluctuates from point to point; the isolation
  test keeps the steep but continuous flank of a resonance, sampled on a coarse grid, from
  counting as a row of jumps (its steps are all alike), while a one-point excursion to another
  attractor still counts twice (out and back: steps of opposite sign). The threshold is in units
  of the half backlash b, the length scale of the non-dimensional model. Counts still depend on
  the grid, so A and B are compared at equal resolution.
* **Grazing-related jump**: a jump within ``grazing_window`` in Omega (in Omega, not in points,
  so that the test means the same at every resolution; on a grid coarser than the window only a
  jump in the same step as the onset counts) of a *boundary onset*: of
  neighbouring points, one attractor reaches a backlash boundary and the other does not -- it has
  just touched (grazed) that boundary. Boundary D = b: one never leaves contact
  (``contact_loss_fraction <= contact_loss_threshold``) and the other does. Boundary D = -b (the
  back flank): one has ``min_d < -b`` and the other not -- evaluated only if the sweep table has
  a ``min_d`` column (the minimum of D over the record); without it, only D = b is seen.
* **Coexisting attractors** (continuation only): at an Omega present in both the ``up`` and
  ``down`` sweeps, the two attractors disagree if their classes differ, or both are periodic with
  different periods, or at least one is periodic and their envelopes differ by more than
  ``jump_threshold * b``. Coexistence intervals are the runs of disagreeing points.
* **Period-5 window with intermittent chaos**: a maximal stretch of points each period-5, of a
  period that is a multiple of 5, or chaotic, in which a chaotic point lies between two period-5
  points (the sweep visits period 5, chaos, and period 5 again).
* **Hopf-type route** P1 -> QP -> brief complex window -> P1: runs shorter than
  ``min_run_points`` are dropped and equal neighbours merged; a route is a period-1 run followed
  directly by a quasi-periodic run, then runs that are quasi-periodic, chaotic, period-n or
  unresolved containing at least one chaotic or period-n run, then a period-1 run. Its *window* is
  the total width of the chaotic and period-n runs in it.
* **Class disagreement A vs B**: the fraction of the common Omega range (same grid) where the two
  systems' motion classes (period-n counted by n) differ.
"""

from __future__ import annotations

import logging
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from replicate import io
from replicate.analysis.orbits.metrics import ORBIT_METRICS, orbit_metrics, runs
from replicate.settings.defaults import case_defaults, known_settings

log = logging.getLogger("replicate")

#: the paper's systems, which the claims and the cross metrics compare (a case may have others:
#: every system of a sweep table gets its own metrics)
SYSTEMS = ("A", "B")
BRANCHES = ("independent", "up", "down")
#: pseudo-branch of metrics that combine the up and down continuation sweeps
CONTINUATION = "continuation"
#: pseudo-system of metrics that compare A with B
CROSS = "AB"
#: pseudo-branch of the metrics of the bifurcation analysis (continued periodic orbits)
ORBITS = "orbits"
MOTION_CLASSES = ("periodic", "quasi-periodic", "chaotic", "unresolved", "failed")
#: summary classes: the motion classes with periodic split into period-1 and period-n
SUMMARY_CLASSES = ("period1", "period_n", "quasi_periodic", "chaotic", "unresolved", "failed")

REQUIRED_COLUMNS = (
    "system",
    "mode",
    "direction",
    "omega",
    "motion_class",
    "period",
    "maxima_x5",
    "largest_lyapunov",
    "contact_loss_fraction",
    "left_fit_domain",
)

#: read when present: ``min_d`` (minimum of D over the record) lets grazing of the back flank show
OPTIONAL_COLUMNS = ("min_d",)

#: metric name -> (description, unit); the one list of what the summary reports
METRICS: dict[str, tuple[str, str]] = {
    "n_points": ("points in the sweep", "count"),
    "omega_min": ("lowest Omega of the sweep", "Omega"),
    "omega_max": ("highest Omega of the sweep", "Omega"),
    "omega_span": ("width of the Omega range, Omega_max - Omega_min", "Omega"),
    **{
        f"fraction_{c}": (f"fraction of the Omega range classified {c.replace('_', '-')}", "fraction")
        for c in SUMMARY_CLASSES
    },
    "fraction_periodic": ("fraction of the Omega range with periodic motion of any period", "fraction"),
    "fraction_unclassified": ("fraction of the Omega range unresolved or failed", "fraction"),
    "fraction_period1_low": ("period-1 fraction of the lowest third of the Omega range", "fraction"),
    "fraction_period1_high": ("period-1 fraction of the highest third of the Omega range", "fraction"),
    "points_period1": ("points with period-1 motion", "count"),
    "points_period_n": ("points with periodic motion of period >= 2", "count"),
    "points_quasi_periodic": ("quasi-periodic points", "count"),
    "points_chaotic": ("chaotic points", "count"),
    "max_period": ("largest period found (0 if no periodic point)", "count"),
    "first_omega_period1_lost": (
        "lowest Omega where a run of >= min_run_points non-period-1 points starts "
        "(Omega_max if never)",
        "Omega",
    ),
    "period1_never_lost": ("1 if period-1 is never lost over the range", "flag"),
    "first_omega_complex": (
        "lowest Omega where a run of >= min_run_points quasi-periodic or chaotic points starts "
        "(Omega_max if never)",
        "Omega",
    ),
    "chaotic_intervals": ("number of chaotic intervals", "count"),
    "chaotic_width_total": ("total width of the chaotic intervals", "Omega"),
    "chaotic_width_mean": ("mean width of the chaotic intervals (0 if none)", "Omega"),
    "chaotic_width_max": ("widest chaotic interval (0 if none)", "Omega"),
    "complex_intervals": ("number of quasi-periodic-or-chaotic intervals", "count"),
    "complex_width_mean": ("mean width of the quasi-periodic-or-chaotic intervals (0 if none)", "Omega"),
    "complex_width_max": ("widest quasi-periodic-or-chaotic interval (0 if none)", "Omega"),
    "largest_lyapunov_max": ("largest exponent over the sweep", "1/tau"),
    "omega_largest_lyapunov_max": ("Omega where the largest exponent is found", "Omega"),
    "widest_period_n_width": ("width of the widest window of one period n >= 2 (0 if none)", "Omega"),
    "widest_period_n": ("its period n (0 if none)", "count"),
    "widest_period_n_omega": ("centre Omega of that window", "Omega"),
    "period5_points": ("period-5 points", "count"),
    "period5_windows": ("number of period-5 windows (runs of period-5 points)", "count"),
    "period5_intermittent_windows": (
        "period-5 windows with intermittent chaos (period 5, chaos, period 5 again)",
        "count",
    ),
    "class_changes": ("changes of motion class (period-n counted by n) between neighbours", "count"),
    "jumps": ("jumps of the bifurcation-diagram envelope between neighbouring points", "count"),
    "grazing_jumps_front": ("jumps within grazing_window (Omega) of an onset at D = b", "count"),
    "grazing_jumps": (
        "jumps within grazing_window (Omega) of an onset at D = b or D = -b (NaN without min_d)",
        "count",
    ),
    "onsets_front": ("neighbouring pairs where contact loss (reaching D = b) starts or stops", "count"),
    "onsets_back": (
        "neighbouring pairs where reaching the back flank D = -b starts or stops (NaN without min_d)",
        "count",
    ),
    "fraction_contact_loss": (
        "fraction of the Omega range whose attractor leaves contact (contact_loss_fraction > "
        "threshold)",
        "fraction",
    ),
    "mean_contact_loss_fraction": ("mean over points of the time fraction inside the backlash", "fraction"),
    "fit_domain_points": ("points whose motion left the fit domain of the system's polynomial (System B; a system with the fit's polynomial)", "count"),
    "fraction_fit_domain_left": ("fraction of the Omega range where the system's polynomial left its fit domain (System B; a system with the fit's polynomial)", "fraction"),
    "hopf_routes": ("Hopf-type routes P1 -> QP -> complex window -> P1 found", "count"),
    "hopf_route_window_fraction": (
        "smallest complex-window width of a Hopf-type route, as a fraction of the range "
        "(NaN if none)",
        "fraction",
    ),
    "hopf_route_omega": ("Omega where that route's quasi-periodic run starts (NaN if none)", "Omega"),
    "coexistence_points": ("Omega where the up and down sweeps disagree", "count"),
    "coexistence_intervals": ("number of Omega intervals where up and down sweeps disagree", "count"),
    "fraction_coexistence": ("fraction of the Omega range where up and down sweeps disagree", "fraction"),
    "class_disagreement_fraction": (
        "fraction of the common Omega range where A and B have different motion classes",
        "fraction",
    ),
    # the bifurcation analysis (pseudo-branch ``orbits``; definitions in
    # replicate.analysis.orbits.metrics)
    **ORBIT_METRICS,
}


#: Where each metric of :data:`METRICS` is reported: metric -> (systems, branches). Unlisted
#: metrics are per sweep: Systems A and B, each of BRANCHES (:func:`sweep_metrics`). The one
#: declaration of which (system, branch, metric) the summary can produce: the claims loader
#: rejects a predicate naming any other, and tests/unit/test_summary.py checks it against summarize().
METRIC_SCOPES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # System B only (A has no fit domain: NaN)
    "fit_domain_points": (("B",), BRANCHES),
    "fraction_fit_domain_left": (("B",), BRANCHES),
    # per sweep, and summed over up and down as `continuation` (summarize)
    **{name: (SYSTEMS, (*BRANCHES, CONTINUATION)) for name in ("jumps", "grazing_jumps", "grazing_jumps_front")},
    # continuation only (continuation_metrics)
    **{name: (SYSTEMS, (CONTINUATION,)) for name in ("coexistence_points", "coexistence_intervals", "fraction_coexistence")},
    # A vs B (cross_metrics)
    "class_disagreement_fraction": ((CROSS,), BRANCHES),
    # the bifurcation analysis of each system (summarize's ``orbits``)
    **{name: (SYSTEMS, (ORBITS,)) for name in ORBIT_METRICS},
}


def metric_scope(metric: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(systems, branches) for which ``metric`` is reported (:data:`METRIC_SCOPES`)."""
    if metric not in METRICS:
        raise KeyError(metric)
    return METRIC_SCOPES.get(metric, (SYSTEMS, BRANCHES))


@dataclass(frozen=True)
class SummarySettings:
    """Thresholds of the summary definitions (module docstring), and the half backlash ``b``.

    No defaults here: the thresholds' are those of the case schema (``summary`` in
    ``workflow/schemas/case.schema.yaml``), which :meth:`from_mapping` fills in.
    """

    jump_threshold: float
    jump_isolation: float
    min_run_points: int
    contact_loss_threshold: float
    grazing_window: float
    b: float
    #: the systems whose function is the fit's polynomial (``Case.fit_domain_systems``): their
    #: points that leave the fit domain are counted
    fit_domain_systems: tuple

    def __post_init__(self):
        object.__setattr__(self, "fit_domain_systems", tuple(self.fit_domain_systems))
        checks = [
            ("jump_threshold", self.jump_threshold > 0, "> 0"),
            ("jump_isolation", self.jump_isolation >= 1, ">= 1"),
            ("min_run_points", self.min_run_points >= 1, ">= 1"),
            ("contact_loss_threshold", 0 <= self.contact_loss_threshold < 1, "in [0, 1)"),
            ("grazing_window", self.grazing_window >= 0, ">= 0"),
            ("b", self.b > 0, "> 0"),
        ]
        for name, ok, allowed in checks:
            value = getattr(self, name)
            if not (ok and math.isfinite(value)):
                raise ValueError(f"`{name}` must be {allowed}, got {value!r}")

    @classmethod
    def from_mapping(cls, settings: Mapping | None, b: float,
                     fit_domain_systems: Sequence[str] = ("B",)) -> "SummarySettings":
        """The thresholds ``settings`` sets (a case's ``summary:``), the others at the case
        schema's defaults, the half backlash ``b`` and the systems with a fit domain."""
        given = known_settings(cls, settings, "`summary`")
        return cls(**{**case_defaults("summary"), **given, "b": float(b),
                      "fit_domain_systems": tuple(fit_domain_systems)})

    @classmethod
    def from_case(cls, case) -> "SummarySettings":
        """Thresholds from ``case.settings['summary']``, the backlash ``b`` of the case and its
        systems with a fit domain."""
        return cls.from_mapping(case.settings.get("summary", {}), case.parameters["b"],
                                case.fit_domain_systems)


# --------------------------------------------------------------------------------------------
# small building blocks


def branch_name(mode: str, direction: str) -> str:
    """``independent``, ``up`` or ``down`` for a sweep's (mode, direction)."""
    if mode == "independent":
        return "independent"
    if mode == "continuation" and direction in ("up", "down"):
        return direction
    raise ValueError(
        f"`mode`/`direction` must be independent/none or continuation/up|down, got {mode!r}/{direction!r}"
    )


def cell_widths(omega: np.ndarray) -> np.ndarray:
    """Width of the Omega cell each point stands for (midpoints to its neighbours)."""
    omega = np.asarray(omega, dtype=float)
    if omega.size == 0:
        return omega.copy()
    if omega.size == 1:
        return np.zeros(1)
    mid = 0.5 * (omega[1:] + omega[:-1])
    edges = np.concatenate([[omega[0]], mid, [omega[-1]]])
    return np.diff(edges)


def summary_class(motion_class: str, period: int) -> str:
    """One of :data:`SUMMARY_CLASSES` for a point's motion class and period."""
    if motion_class == "periodic":
        return "period1" if int(period) == 1 else "period_n"
    if motion_class not in MOTION_CLASSES:
        raise ValueError(f"`motion_class` must be one of {', '.join(MOTION_CLASSES)}, got {motion_class!r}")
    return motion_class.replace("-", "_")


def class_label(motion_class: str, period: int) -> str:
    """Class with period-n told apart by n (``period-3``), for change and disagreement counts."""
    return f"period-{int(period)}" if motion_class == "periodic" else motion_class


def envelope(maxima: Iterable[float]) -> float:
    """Largest local maximum of X5 (NaN if there is none): the bifurcation diagram's envelope."""
    values = np.asarray(list(maxima) if maxima is not None else [], dtype=float)
    values = values[np.isfinite(values)]
    return float(values.max()) if values.size else math.nan


def _interval_records(omega, widths, index_runs) -> list[dict]:
    return [
        {
            "omega_first": float(omega[a]),
            "omega_last": float(omega[b]),
            "points": int(b - a + 1),
            "width": float(widths[a : b + 1].sum()),
        }
        for a, b in index_runs
    ]


def _first_run_start(omega, mask, min_run) -> float:
    for a, b in runs(mask):
        if b - a + 1 >= min_run:
            return float(omega[a])
    return math.nan


# --------------------------------------------------------------------------------------------
# metrics of one sweep


def _prepare(frame: pd.DataFrame) -> pd.DataFrame:
    frame = frame.sort_values("omega", kind="mergesort").reset_index(drop=True)
    omega = frame["omega"].to_numpy(dtype=float)
    if np.any(np.diff(omega) <= 0):
        raise ValueError("`omega` must be strictly increasing within one sweep, got repeated values")
    frame["cls"] = [summary_class(c, p) for c, p in zip(frame["motion_class"], frame["period"])]
    frame["label"] = [class_label(c, p) for c, p in zip(frame["motion_class"], frame["period"])]
    frame["envelope"] = [envelope(m) for m in frame["maxima_x5"]]
    frame["width"] = cell_widths(omega)
    return frame


def _jumps(frame: pd.DataFrame, settings: SummarySettings) -> tuple[list[int], list[int], list[int]]:
    """Indices (into ``frame``) of the left point of every jump, of every onset at D = b and of
    every onset at D = -b (none without a ``min_d`` column)."""
    ok = frame.index[frame["cls"] != "failed"].to_numpy()
    periodic = frame["motion_class"].to_numpy() == "periodic"
    env = frame["envelope"].to_numpy()
    loss = frame["contact_loss_fraction"].to_numpy(dtype=float) > settings.contact_loss_threshold
    if "min_d" in frame.columns and frame["min_d"].notna().any():
        back = frame["min_d"].to_numpy(dtype=float) < -settings.b
    else:
        back = np.zeros(len(frame), dtype=bool)
    pairs = list(zip(ok[:-1], ok[1:]))
    # envelope step of each neighbouring pair; NaN where the pair is not comparable
    steps = np.array(
        [
            env[j] - env[i]
            if (periodic[i] or periodic[j]) and np.isfinite(env[i]) and np.isfinite(env[j])
            else np.nan
            for i, j in pairs
        ]
    )
    # only a step between two periodic points measures the envelope's slope well enough to veto
    clean = [bool(periodic[i] and periodic[j] and np.isfinite(steps[k])) for k, (i, j) in enumerate(pairs)]
    jumps, front, back_onsets = [], [], []
    for k, (i, j) in enumerate(pairs):
        step = steps[k]
        if np.isfinite(step) and abs(step) > settings.jump_threshold * settings.b:
            near = [steps[m] for m in (k - 1, k + 1) if 0 <= m < len(steps) and clean[m]]
            if all(abs(step) >= settings.jump_isolation * abs(d) for d in near if d * step > 0):
                jumps.append(int(i))
        if loss[i] != loss[j]:
            front.append(int(i))
        if back[i] != back[j]:
            back_onsets.append(int(i))
    return jumps, front, back_onsets


def _grazing_jumps(frame, jumps, onsets, window) -> list[int]:
    """Jumps within ``window`` in Omega of an onset (both indexed by the left point of their
    neighbouring pair)."""
    omega = frame["omega"].to_numpy()
    reach = window * (1 + 1e-9)
    onset_omega = omega[np.asarray(onsets, dtype=int)]
    return [j for j in jumps if onset_omega.size and np.min(np.abs(onset_omega - omega[j])) <= reach]


def _period5_windows(frame: pd.DataFrame) -> tuple[list, list]:
    """Runs of period-5 points, and the stretches with period 5, chaos, period 5 again."""
    ok = frame[frame["cls"] != "failed"]
    periodic = ok["motion_class"].to_numpy() == "periodic"
    period = ok["period"].to_numpy(dtype=int)
    chaotic = ok["motion_class"].to_numpy() == "chaotic"
    is5 = periodic & (period == 5)
    in_stretch = is5 | (periodic & (period % 5 == 0) & (period > 0)) | chaotic
    omega = ok["omega"].to_numpy()
    widths = ok["width"].to_numpy()
    p5 = _interval_records(omega, widths, runs(is5))
    intermittent = []
    for a, b in runs(in_stretch):
        idx5 = np.flatnonzero(is5[a : b + 1]) + a
        if idx5.size >= 2 and np.any(chaotic[idx5[0] : idx5[-1] + 1]):
            intermittent.append(_interval_records(omega, widths, [(a, b)])[0])
    return p5, intermittent


def _significant_runs(frame: pd.DataFrame, min_run: int) -> list[dict]:
    """Class runs (failed points dropped) without runs shorter than ``min_run``, equal ones merged."""
    ok = frame[frame["cls"] != "failed"].reset_index(drop=True)
    cls = ok["cls"].to_numpy()
    raw = []
    start = 0
    for i in range(1, len(cls) + 1):
        if i == len(cls) or cls[i] != cls[start]:
            raw.append({"cls": cls[start], "first": start, "last": i - 1})
            start = i
    kept = [r for r in raw if r["last"] - r["first"] + 1 >= min_run]
    merged: list[dict] = []
    for r in kept:
        if merged and merged[-1]["cls"] == r["cls"]:
            merged[-1]["last"] = r["last"]
        else:
            merged.append(dict(r))
    omega = ok["omega"].to_numpy()
    widths = ok["width"].to_numpy()
    for r in merged:
        r["omega_first"] = float(omega[r["first"]])
        r["omega_last"] = float(omega[r["last"]])
        r["width"] = float(widths[r["first"] : r["last"] + 1].sum())
    return merged


def _hopf_routes(frame: pd.DataFrame, min_run: int) -> list[dict]:
    sig = _significant_runs(frame, min_run)
    routes = []
    for i in range(len(sig) - 1):
        if sig[i]["cls"] != "period1" or sig[i + 1]["cls"] != "quasi_periodic":
            continue
        window, complex_seen = 0.0, False
        for j in range(i + 2, len(sig)):
            c = sig[j]["cls"]
            if c == "period1":
                if complex_seen:
                    routes.append(
                        {
                            "omega_qp_first": sig[i + 1]["omega_first"],
                            "omega_period1_again": sig[j]["omega_first"],
                            "window_width": window,
                        }
                    )
                break
            if c in ("chaotic", "period_n"):
                complex_seen = True
                window += sig[j]["width"]
            elif c not in ("quasi_periodic", "unresolved"):
                break
    return routes


def sweep_metrics(frame: pd.DataFrame, settings: SummarySettings, system: str) -> tuple[dict, dict]:
    """Metrics and their details (interval lists) of one sweep of one system."""
    f = _prepare(frame)
    omega, widths, cls = f["omega"].to_numpy(), f["width"].to_numpy(), f["cls"].to_numpy()
    lo, hi = float(omega[0]), float(omega[-1])
    span = hi - lo
    m: dict[str, float] = {"n_points": len(f), "omega_min": lo, "omega_max": hi, "omega_span": span}

    def frac(mask, sub=None):
        w = widths if sub is None else widths[sub]
        mk = np.asarray(mask) if sub is None else np.asarray(mask)[sub]
        total = w.sum()
        return float(w[mk].sum() / total) if total > 0 else math.nan

    for c in SUMMARY_CLASSES:
        m[f"fraction_{c}"] = frac(cls == c)
    m["fraction_periodic"] = m["fraction_period1"] + m["fraction_period_n"]
    m["fraction_unclassified"] = m["fraction_unresolved"] + m["fraction_failed"]
    # thirds of the range: each point belongs to the third containing its Omega
    low, high = omega <= lo + span / 3, omega >= hi - span / 3
    m["fraction_period1_low"] = frac(cls == "period1", low)
    m["fraction_period1_high"] = frac(cls == "period1", high)
    for c in ("period1", "period_n", "quasi_periodic", "chaotic"):
        m[f"points_{c}"] = int(np.sum(cls == c))
    periods = f.loc[f["motion_class"] == "periodic", "period"].to_numpy(dtype=int)
    m["max_period"] = int(periods.max()) if periods.size else 0

    ok = cls != "failed"
    lost = _first_run_start(omega[ok], cls[ok] != "period1", settings.min_run_points)
    m["period1_never_lost"] = int(math.isnan(lost))
    m["first_omega_period1_lost"] = hi if math.isnan(lost) else lost
    onset = _first_run_start(
        omega[ok], np.isin(cls[ok], ["quasi_periodic", "chaotic"]), settings.min_run_points
    )
    m["first_omega_complex"] = hi if math.isnan(onset) else onset

    details: dict[str, list] = {}
    for name, mask in (("chaotic", cls == "chaotic"), ("complex", np.isin(cls, ["quasi_periodic", "chaotic"]))):
        iv = _interval_records(omega, widths, runs(mask))
        details[f"{name}_intervals"] = iv
        w = np.array([r["width"] for r in iv])
        m[f"{name}_intervals"] = len(iv)
        if name == "chaotic":
            m["chaotic_width_total"] = float(w.sum())
        m[f"{name}_width_mean"] = float(w.mean()) if w.size else 0.0
        m[f"{name}_width_max"] = float(w.max()) if w.size else 0.0

    lle = f["largest_lyapunov"].to_numpy(dtype=float)
    good = ok & np.isfinite(lle)
    if good.any():
        k = int(np.flatnonzero(good)[np.argmax(lle[good])])
        m["largest_lyapunov_max"], m["omega_largest_lyapunov_max"] = float(lle[k]), float(omega[k])
    else:
        m["largest_lyapunov_max"] = m["omega_largest_lyapunov_max"] = math.nan

    best = None
    labels = f["label"].to_numpy()
    for a, b in runs(cls == "period_n"):
        # split a period-n run into runs of one n
        start = a
        for i in range(a + 1, b + 2):
            if i == b + 1 or labels[i] != labels[start]:
                rec = _interval_records(omega, widths, [(start, i - 1)])[0]
                rec["period"] = int(f["period"].iloc[start])
                if best is None or rec["width"] > best["width"]:
                    best = rec
                start = i
    details["widest_period_n_window"] = [best] if best else []
    m["widest_period_n_width"] = best["width"] if best else 0.0
    m["widest_period_n"] = best["period"] if best else 0
    m["widest_period_n_omega"] = 0.5 * (best["omega_first"] + best["omega_last"]) if best else math.nan

    p5, intermittent = _period5_windows(f)
    details["period5_windows"], details["period5_intermittent_windows"] = p5, intermittent
    m["period5_points"] = int(sum(r["points"] for r in p5))
    m["period5_windows"], m["period5_intermittent_windows"] = len(p5), len(intermittent)

    lab_ok = labels[ok]
    m["class_changes"] = int(np.sum(lab_ok[1:] != lab_ok[:-1]))
    jumps, front, back = _jumps(f, settings)
    has_back = "min_d" in f.columns and bool(f["min_d"].notna().any())
    grazing_front = _grazing_jumps(f, jumps, front, settings.grazing_window)
    grazing = _grazing_jumps(f, jumps, sorted(front + back), settings.grazing_window)
    m["jumps"] = len(jumps)
    m["onsets_front"] = len(front)
    m["onsets_back"] = len(back) if has_back else math.nan
    m["grazing_jumps_front"] = len(grazing_front)
    # without min_d a grazing of the back flank cannot be seen: the count over both is unknown
    m["grazing_jumps"] = len(grazing) if has_back else math.nan
    if not has_back:
        grazing = grazing_front
    details["jumps_at_omega"] = [float(omega[i]) for i in jumps]
    details["grazing_jumps_at_omega"] = [float(omega[i]) for i in grazing]

    loss = f["contact_loss_fraction"].to_numpy(dtype=float)
    m["fraction_contact_loss"] = frac(ok & (loss > settings.contact_loss_threshold))
    m["mean_contact_loss_fraction"] = float(np.nanmean(loss[ok])) if ok.any() else math.nan

    if system in settings.fit_domain_systems:
        left = f["left_fit_domain"].to_numpy(dtype=bool) & ok
        m["fit_domain_points"] = int(left.sum())
        m["fraction_fit_domain_left"] = frac(left)
        details["fit_domain_left_intervals"] = _interval_records(omega, widths, runs(left))
    else:
        m["fit_domain_points"] = m["fraction_fit_domain_left"] = math.nan

    routes = _hopf_routes(f, settings.min_run_points)
    details["hopf_routes"] = routes
    m["hopf_routes"] = len(routes)
    if routes and span > 0:
        r = min(routes, key=lambda r: r["window_width"])
        m["hopf_route_window_fraction"] = r["window_width"] / span
        m["hopf_route_omega"] = r["omega_qp_first"]
    else:
        m["hopf_route_window_fraction"] = m["hopf_route_omega"] = math.nan
    return m, details


def continuation_metrics(up: pd.DataFrame, down: pd.DataFrame, settings: SummarySettings) -> tuple[dict, dict]:
    """Jumps of both directions together and the Omega where up and down sweeps disagree."""
    fu, fd = _prepare(up), _prepare(down)
    key = "omega_key"
    fu[key], fd[key] = fu["omega"].round(12), fd["omega"].round(12)
    both = fu.merge(fd, on=key, suffixes=("_up", "_down"))
    m: dict[str, float] = {}
    if both.empty:
        raise ValueError("`up` and `down` sweeps must share Omega values, got no common point")
    ok = (both["cls_up"] != "failed") & (both["cls_down"] != "failed")
    periodic_any = (both["motion_class_up"] == "periodic") | (both["motion_class_down"] == "periodic")
    env_diff = (both["envelope_up"] - both["envelope_down"]).abs()
    disagree = ok & (
        (both["label_up"] != both["label_down"])
        | (periodic_any & (env_diff > settings.jump_threshold * settings.b))
    )
    omega = both["omega_up"].to_numpy()
    widths = cell_widths(omega)
    iv = _interval_records(omega, widths, runs(disagree.to_numpy()))
    m["coexistence_points"] = int(disagree.sum())
    m["coexistence_intervals"] = len(iv)
    total = widths.sum()
    m["fraction_coexistence"] = float(widths[disagree.to_numpy()].sum() / total) if total > 0 else math.nan
    return m, {"coexistence_intervals": iv}


def cross_metrics(a: pd.DataFrame, b: pd.DataFrame) -> dict:
    """A-vs-B metrics on the Omega both sweeps share (NaN if they share none)."""
    fa, fb = _prepare(a), _prepare(b)
    fa["k"], fb["k"] = fa["omega"].round(12), fb["omega"].round(12)
    both = fa.merge(fb, on="k", suffixes=("_a", "_b"))
    ok = (both["cls_a"] != "failed") & (both["cls_b"] != "failed")
    if not ok.any():
        return {"class_disagreement_fraction": math.nan}
    widths = cell_widths(both["omega_a"].to_numpy())
    differ = ok & (both["label_a"] != both["label_b"])
    denom = widths[ok.to_numpy()].sum()
    value = float(widths[differ.to_numpy()].sum() / denom) if denom > 0 else math.nan
    return {"class_disagreement_fraction": value}


# --------------------------------------------------------------------------------------------
# the whole summary


@dataclass
class Summary:
    """Long table (system, branch, metric, value) and the interval details behind it."""

    table: pd.DataFrame
    details: dict
    settings: SummarySettings

    def value(self, system: str, branch: str, metric: str) -> float:
        """One metric; NaN if the summary has no such row."""
        return lookup(self.table, system, branch, metric)


def lookup(table: pd.DataFrame, system: str, branch: str, metric: str) -> float:
    row = table[(table["system"] == system) & (table["branch"] == branch) & (table["metric"] == metric)]
    return float(row["value"].iloc[0]) if len(row) else math.nan


def check_points(points: pd.DataFrame) -> None:
    missing = [c for c in REQUIRED_COLUMNS if c not in points.columns]
    if missing:
        raise ValueError(f"`points` must have the sweep-table columns {', '.join(missing)}; they are missing")
    bad = sorted(s for s in set(points["system"]) if not isinstance(s, str) or s == CROSS or not s)
    if bad:
        raise ValueError(f"`system` must be a system's name (not {CROSS!r}, the cross metrics' "
                         f"pseudo-system), got {bad!r}")


def summarize(points: pd.DataFrame, settings: SummarySettings | None = None,
              orbits: Mapping[str, Mapping[str, pd.DataFrame]] | None = None) -> Summary:
    """Summary metrics of every (system, branch) in ``points`` (module docstring for definitions).

    ``orbits``: per system, the bifurcation analysis tables ``points``, ``branches`` and
    ``membership`` (:mod:`replicate.analysis.orbits.tracing`); their metrics form the branch
    ``orbits``.
    """
    # without settings: the case schema's thresholds, b = 1 (the paper's normalised backlash)
    settings = settings or SummarySettings.from_mapping({}, b=1.0)
    check_points(points)
    points = points.copy()
    points["branch"] = [branch_name(m, d) for m, d in zip(points["mode"], points["direction"])]
    rows, details = [], {}
    frames: dict[tuple[str, str], pd.DataFrame] = {}
    for (system, branch), frame in points.groupby(["system", "branch"], sort=True):
        frames[(system, branch)] = frame
        metrics, det = sweep_metrics(frame, settings, system)
        rows += [(system, branch, k, v) for k, v in metrics.items()]
        details.setdefault(system, {})[branch] = det
    for system in system_columns(points["system"]):
        up, down = frames.get((system, "up")), frames.get((system, "down"))
        if up is None or down is None:
            continue
        metrics, det = continuation_metrics(up, down, settings)
        for name in ("jumps", "grazing_jumps", "grazing_jumps_front"):
            metrics[name] = lookup(_rows(rows), system, "up", name) + lookup(_rows(rows), system, "down", name)
        rows += [(system, CONTINUATION, k, v) for k, v in metrics.items()]
        details[system][CONTINUATION] = det
    for branch in BRANCHES:
        a, b = frames.get(("A", branch)), frames.get(("B", branch))
        if a is not None and b is not None:
            rows += [(CROSS, branch, k, v) for k, v in cross_metrics(a, b).items()]
    for system, tables in (orbits or {}).items():
        sweep = points[points["system"] == system]
        omega = np.unique(sweep["omega"].to_numpy())
        metrics = orbit_metrics(tables["points"], tables["branches"], tables["membership"],
                                sweep, omega, cell_widths(omega))
        rows += [(system, ORBITS, k, v) for k, v in metrics.items()]
    table = _rows(rows)
    return Summary(table=table, details=details, settings=settings)


def _rows(rows) -> pd.DataFrame:
    table = pd.DataFrame(rows, columns=["system", "branch", "metric", "value"])
    table["value"] = table["value"].astype(float)
    return table


BRANCH_ORDER = (*BRANCHES, CONTINUATION, ORBITS)


def wide_table(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (metric, branch), a column per system (the paper's A and B first, then the
    others by name) and A_vs_B, plus unit and description."""
    systems = system_columns(table["system"])
    wide = table.pivot_table(index=["metric", "branch"], columns="system", values="value", aggfunc="first", dropna=False)
    wide = wide.reindex(columns=[*systems, CROSS]).rename(columns={CROSS: CROSS_COLUMN}).reset_index()
    # a metric that does not apply to a branch (e.g. coexistence of the independent sweep) has no row
    wide = wide[wide[[*systems, CROSS_COLUMN]].notna().any(axis=1)]
    order = {name: i for i, name in enumerate(METRICS)}
    border = {name: i for i, name in enumerate(BRANCH_ORDER)}
    wide["_o"] = [(border[b], order.get(m, len(order))) for m, b in zip(wide["metric"], wide["branch"])]
    wide = wide.sort_values("_o").drop(columns="_o").reset_index(drop=True)
    wide.columns.name = None
    wide["unit"] = [METRICS[m][1] for m in wide["metric"]]
    wide["description"] = [METRICS[m][0] for m in wide["metric"]]
    return wide[["branch", "metric", *systems, CROSS_COLUMN, "unit", "description"]]


#: the column of the cross metrics in the wide table
CROSS_COLUMN = "A_vs_B"
#: the wide table's columns that are not systems
_WIDE_COLUMNS = ("branch", "metric", CROSS_COLUMN, "unit", "description")


def system_columns(names) -> list[str]:
    """The systems among ``names`` (without the cross pseudo-system) in the summary's order:
    the paper's A and B first, then the others sorted by name."""
    present = {str(n) for n in names} - {CROSS}
    return [s for s in SYSTEMS if s in present] + sorted(present - set(SYSTEMS))


def long_table(wide: pd.DataFrame) -> pd.DataFrame:
    """Inverse of :func:`wide_table` (the claims read the CSV back this way)."""
    parts = []
    columns = [c for c in wide.columns if c not in _WIDE_COLUMNS]
    for column, system in (*((c, c) for c in columns), (CROSS_COLUMN, CROSS)):
        part = wide[["branch", "metric", column]].rename(columns={column: "value"})
        part = part[part["value"].notna()]
        part.insert(0, "system", system)
        parts.append(part)
    return _rows(pd.concat(parts, ignore_index=True).itertuples(index=False))


def _fmt(value: float, unit: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if unit in ("count", "flag"):
        return f"{int(round(value))}"
    return f"{value:.4g}"


def markdown(summary: Summary, title: str) -> str:
    """The wide table and the interval lists as Markdown."""
    wide = wide_table(summary.table)
    lines = [f"# {title}", "", "Definitions: `replicate.results.summary` (module docstring); thresholds:", ""]
    lines += [f"- `{k}` = {v}" for k, v in asdict(summary.settings).items()]
    for branch in BRANCH_ORDER:
        part = wide[wide["branch"] == branch]
        if part.empty:
            continue
        values = [c for c in wide.columns if c not in ("branch", "metric", "unit", "description")]
        heads = [c.replace("_", " ") for c in values]
        lines += ["", f"## {branch}", "", f"| metric | {' | '.join(heads)} | unit | description |",
                  "|---|" + "---|" * (len(values) + 2)]
        for r in part.to_dict("records"):
            cells = " | ".join(_fmt(r[c], r["unit"]) for c in values)
            lines.append(f"| `{r['metric']}` | {cells} | {r['unit']} | {r['description']} |")
    lines += ["", "## Intervals", ""]
    for system, branches in summary.details.items():
        for branch, det in branches.items():
            for name, items in det.items():
                if not items:
                    continue
                if isinstance(items[0], dict) and "omega_first" in items[0]:
                    text = ", ".join(f"[{r['omega_first']:.4g}, {r['omega_last']:.4g}]" for r in items)
                elif isinstance(items[0], dict):
                    text = "; ".join(", ".join(f"{k}={v:.4g}" for k, v in r.items()) for r in items)
                else:
                    text = ", ".join(f"{x:.4g}" for x in items)
                lines.append(f"- System {system}, {branch}, {name.replace('_', ' ')}: {text}")
    return "\n".join(lines) + "\n"


def slim_points(points: pd.DataFrame) -> pd.DataFrame:
    """Only what the summary reads, with ``maxima_x5`` cut to its envelope (a one-item list).

    ``summarize(slim_points(p))`` equals ``summarize(p)``; a slim table of a full sweep is small
    enough to keep as a test fixture.
    """
    check_points(points)
    out = points[[*REQUIRED_COLUMNS, *(c for c in OPTIONAL_COLUMNS if c in points.columns)]].copy()
    out["maxima_x5"] = [[e] if math.isfinite(e) else [] for e in map(envelope, out["maxima_x5"])]
    return out.reset_index(drop=True)


def read_points(paths: Iterable[str | Path]) -> pd.DataFrame:
    """Concatenate per-point sweep tables (parquet)."""
    frames = [io.read_parquet(p) for p in paths]
    if not frames:
        raise ValueError("`paths` must name at least one sweep table, got none")
    return pd.concat(frames, ignore_index=True)


def write_summary(
    points_paths: Iterable[str | Path],
    csv_path: str | Path,
    md_path: str | Path,
    json_path: str | Path,
    settings: SummarySettings,
    title: str,
    orbit_paths: Mapping[str, Mapping[str, str | Path]] | None = None,
) -> Summary:
    """Summarise the sweep tables and write the CSV, Markdown and JSON (details) outputs.

    ``orbit_paths``: per system, the paths of its bifurcation analysis tables (keys
    ``points`` csv, ``branches`` parquet, ``membership`` csv)."""
    points = read_points(points_paths)
    orbits = {
        system: {
            "points": io.read_csv(paths["points"]),
            "branches": io.read_parquet(paths["branches"]),
            "membership": io.read_csv(paths["membership"]),
        }
        for system, paths in (orbit_paths or {}).items()
    }
    summary = summarize(points, settings, orbits)
    log.info("summary of %d points: %d metric rows", len(points), len(summary.table))
    io.write_csv(csv_path, wide_table(summary.table))
    io.write_text(md_path, markdown(summary, title))
    io.write_json(json_path, _json_safe({"settings": asdict(settings), "details": summary.details}))
    return summary


def read_summary(csv_path: str | Path) -> pd.DataFrame:
    """The long table back from a ``comparison_summary.csv``."""
    return long_table(io.read_csv(csv_path, columns=("branch", "metric", CROSS_COLUMN)))


def _json_safe(obj):
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.generic):
        return _json_safe(obj.item())
    return obj


__all__ = [
    "METRICS",
    "METRIC_SCOPES",
    "metric_scope",
    "Summary",
    "SummarySettings",
    "summarize",
    "sweep_metrics",
    "continuation_metrics",
    "cross_metrics",
    "wide_table",
    "long_table",
    "markdown",
    "write_summary",
    "read_summary",
]
