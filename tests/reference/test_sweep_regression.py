"""Regression baseline of a small sweep of each system (24 points, Omega in [0.5, 1.7]), every
point of which is checked against an independent reference before the baseline is compared.

**Independent** (recomputed on every run, without the project's vector field, integrator,
Lyapunov code or classifier): for *every* point, the mesh equation, the closed 1-DOF equation of
the relative displacement D (docs/model.md section 5, written on its own in
``test_model_validation.mesh_oscillator_trajectory``; System A integrated branch by branch
between the kinks, ``test_model_validation.solve_reference``), is integrated with scipy's DOP853
at rtol = atol = 1e-10 from the same initial state over the same transient and record. D of the
full 6-state model obeys that equation: ``test_relative_displacement_obeys_mesh_oscillator`` holds
the project's 6-state trajectories against it (to 1e-8), and ``test_model`` the 6-state field
against the paper's dimensional equations, so the reference is the dimensional equations' D
without their cost (with the 6-state reference, one 3x3 solve per right-hand side in Python,
this file took 33 CPU seconds, nearly all in the reference; with this one 12). Shared with the
sweep, as inputs: the initial state (the case's loaded rest state, ``model.rest_state``, turned into
(D, D') by the reference's own ``DimensionalGear.mesh_state``) and the numbers of transient and
recorded periods (``sweep.transient_periods``, ``sweep.record_periods``). From that reference
trajectory alone come

* the **class and period** of the point: period p, the smallest p <= record/2 with
  ``max |D_{i+p} - D_i| <= 1e-3 max |D|`` over the recorded stroboscopic samples of D (the
  classifier's definition, implemented here on its own); otherwise ``chaotic`` when a
  two-trajectory estimate of the largest exponent on the reference (perturbation 1e-7 in (D, D'),
  renormalised every mesh period over the sweep's Lyapunov window) exceeds ``CHAOS_LEVEL`` = 0.02
  (the 6-state system's largest exponent is the larger of the mesh equation's and the axial
  ones, which are negative, ``model.axial_exponents``: above zero the two are the same number),
  and neither (the sweep must say ``unresolved`` or ``quasi-periodic``) when it is <= 0.005.
  Between those the reference cannot decide, and accepts either neighbouring class: samples that
  repeat only to between 1e-3 and 1e-2 of max |D| (an orbit still converging near a bifurcation:
  periodic with that period, or unresolved), or an exponent in (0.005, 0.02] (chaotic or
  unresolved). At most ``MAX_UNDECIDED`` points per system may be undecided; observed: System A
  point 7 (Omega = 0.865, reference exponent 0.015, sweep unresolved with 0.010 +/- 0.010) and
  point 9 (Omega = 0.970, samples repeat after 8 periods to 3.2e-3 of max |D|, sweep period-8,
  whose tolerance is relative to the larger dense-output amplitude), System B none;
* for the periodic points, every recorded sample of D (``poincare_d``) to 1e-6 (1e-5 for an
  undecided one) and a lower bound on ``max_abs_d`` (the maximum over the reference's samples).

**Recorded** (from the project's code, pinned by the baseline files in ``test_sweep_regression/``,
and only checked for change): the Lyapunov exponents of the periodic points (their axial level is
checked in ``test_model_validation``), ``max_abs_d`` beyond the bound above,
``contact_loss_fraction``, and the Omega grid. A chaotic point's numbers are not pinned: a chaotic
trajectory is not reproducible across integrator changes beyond its predictability horizon; its
point must stay chaotic, by the reference and with a positive exponent in the sweep.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from replicate.analysis import sweep
from replicate.physics.case_loading import load_case
from test_model import adopted_coefficients
from test_model_validation import mesh_oscillator_trajectory

POINTS = 24
RESOLUTION = sweep.SweepResolution.from_mapping(dict(
    points=POINTS, chunks=1, modes=("independent",), transient_periods=10,
    transient_min_time=600.0, record_periods=32, record_min_periods=32, record_time=1.0,
    lyapunov_periods=10, lyapunov_min_time=300.0, lyapunov_periodic_time=150.0,
    lyapunov_periodic_blocks=3, lyapunov_blocks=5, rtol=1e-8, atol=1e-10,
    # the general 6-state path; the mesh path (the workflow's default) has its own test below
    equations="full",
))
REFERENCE_TOL = 1e-10
#: A period holds when the samples repeat to this fraction of max |D| (the classifier's rule) ...
PERIOD_RTOL = 1e-3
#: ... and a point whose samples repeat only to between 1e-3 and 1e-2 of max |D| is *near* that
#: period (an orbit still converging slowly near a bifurcation, Floquet multiplier close to 1).
NEAR_PERIOD_RTOL = 1e-2
#: The reference exponent decides chaos above ``CHAOS_LEVEL``: twice the standard error (about
#: 0.01) of a 300-time-unit average, the sweep's Lyapunov window here; between ``ZERO_BAND`` (the
#: classifier's 0.005) and ``CHAOS_LEVEL`` it is too close to zero to decide.
CHAOS_LEVEL = 0.02
ZERO_BAND = 0.005
SAMPLE_ATOL = 1e-6
NEAR_SAMPLE_ATOL = 1e-5
#: Points the reference cannot decide (near a period, or an exponent in (ZERO_BAND, CHAOS_LEVEL]),
#: at most this many per system; observed: System A points 7 and 9, System B none. One more than
#: observed, because which side of a band edge a point falls on moves with rounding-level changes
#: of the reference: point 7's exponent was 0.0198, a hair under CHAOS_LEVEL, with the 6-state
#: reference and is 0.015 with the mesh equation (the same D, integrated otherwise), so a point
#: now just outside a band may enter it. No more: an undecided point is held only to one of two
#: classes, and more than 3 of the 24 (an eighth) so held would be a drift of the sweep or of the
#: reference towards the band edges, which this test exists to see.
MAX_UNDECIDED = 3


@pytest.fixture(scope="module")
def small_case(repo_root):
    data = load_case(repo_root / "data/cases/paper.yaml").as_dict()
    data["sweep"]["omega"] = {"start": 0.5, "stop": 1.7}
    case = load_case(repo_root / "data/cases/paper.yaml", data=data, name="paper")
    # the reference restarts the clock at 0 every mesh period (two-trajectory exponent): the
    # forcing must then be T-periodic, which it is without the torque fluctuation
    assert case.parameters["f_a"] == 0.0
    return case


def reference_period(d_samples: np.ndarray, max_period: int, rtol: float) -> int:
    """Smallest p <= max_period with max |D_{i+p} - D_i| <= rtol max |D|; 0 if none."""
    tolerance = rtol * np.max(np.abs(d_samples))
    for p in range(1, max_period + 1):
        if np.max(np.abs(d_samples[p:] - d_samples[:-p])) <= tolerance:
            return p
    return 0


def reference_point(case, system, omega, coefficients):
    """From the reference alone: (D samples of the record, accepted sweep classes, description).

    The accepted classes are a set of (motion_class, period) pairs, period None = any.
    """
    from test_model import DimensionalGear, pl_reference

    field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
    period = field.period
    n_tr = sweep.transient_periods(omega, RESOLUTION.transient_periods, RESOLUTION.transient_min_time)
    n_rec = sweep.record_periods(omega, RESOLUTION)
    times = period * np.arange(n_tr + 1, n_tr + n_rec + 1)
    y0 = sweep.initial_state(case, field, system)  # the case's rest state (data/cases/paper.yaml)
    params = case.parameters
    z0 = DimensionalGear(params, omega, pl_reference(params["b"])).mesh_state(0.0, y0)

    def trajectory(z, t_samples):
        return mesh_oscillator_trajectory(params, omega, system, z, t_samples, coefficients,
                                          REFERENCE_TOL)[0]

    states = trajectory(z0, times)
    d = states[:, 0]
    p = reference_period(d, n_rec // 2, PERIOD_RTOL)
    if p:
        return d, {("periodic", p)}, f"period-{p}"
    near = reference_period(d, n_rec // 2, NEAR_PERIOD_RTOL)
    if near:
        return d, {("periodic", near), ("unresolved", None)}, f"near period-{near} (undecided)"
    # two-trajectory largest exponent over the sweep's Lyapunov window, renormalised every period
    # (the clock restarts at 0 each period: the forcing is T-periodic, see small_case)
    n_lyap = sweep.transient_periods(omega, RESOLUTION.lyapunov_periods, RESOLUTION.lyapunov_min_time)
    d0 = 1e-7
    a = states[-1]
    b = a + d0 * np.ones(2) / math.sqrt(2.0)
    total = 0.0
    for _ in range(n_lyap):
        (a,) = trajectory(a, np.array([period]))
        (b,) = trajectory(b, np.array([period]))
        dist = float(np.linalg.norm(b - a))
        total += math.log(dist / d0)
        b = a + (b - a) * (d0 / dist)
    lle = total / (n_lyap * period)
    if lle > CHAOS_LEVEL:
        return d, {("chaotic", None)}, f"chaotic (exponent {lle:.3g})"
    if lle > ZERO_BAND:
        return d, {("chaotic", None), ("unresolved", None)}, f"exponent {lle:.3g} (undecided)"
    return d, {("unresolved", None), ("quasi-periodic", None)}, f"not periodic, exponent {lle:.3g}"


#: (system, point) of the mesh-path check where a chaotic transient may or may not have ended
#: by the record (see test_small_mesh_sweep_against_the_reference). Exactly the observed point, no
#: headroom: the exemption accepts only ``unresolved`` there, and a second point whose transient
#: outlasts the 600 time units would be a change in the dynamics or the transient setting to look
#: at, not rounding. It is rounding-sensitive on the reference's side too: a 6-state reference
#: with its mass matrix inverted once (instead of solved per call) ended the transient within the
#: record, period-5, where the 6-state and the mesh references stay chaotic (exponents 0.070 and
#: 0.078). The baseline test needs no such exemption: it pins every point's class, so a flip
#: there fails it whatever the reference says.
TRANSIENT_CHAOS = {("A", 13)}
#: reference points already computed in this session, by (system, Omega): both paths' tests
#: check against the same reference
_REFERENCES: dict = {}


def check_against_reference(case, system, frame, coefficients):
    """Every point of ``frame`` against the independent reference: (problems, undecided)."""
    problems, undecided = [], []
    for _, row in frame.iterrows():
        key = (system, float(row["omega"]))
        if key not in _REFERENCES:
            _REFERENCES[key] = reference_point(case, system, row["omega"], coefficients)
        d_ref, accepted, what = _REFERENCES[key]
        where = f"point {row['point_index']} (Omega = {row['omega']:.6g}, reference {what})"
        if "undecided" in what:
            undecided.append(where)
        if not {(row["motion_class"], row["period"]), (row["motion_class"], None)} & accepted:
            problems.append(f"{where}: sweep says {row['motion_class']}, period {row['period']}")
        elif row["motion_class"] == "periodic":
            atol = SAMPLE_ATOL if "undecided" not in what else NEAR_SAMPLE_ATOL
            err = float(np.max(np.abs(np.asarray(row["poincare_d"]) - d_ref)))
            if err > atol:
                problems.append(f"{where}: D samples differ from the reference by {err:.2e} > {atol:g}")
            if row["max_abs_d"] < np.max(np.abs(d_ref)) - atol:
                problems.append(f"{where}: max_abs_d {row['max_abs_d']:.6g} is below the reference samples'")
    return problems, undecided


@pytest.mark.parametrize("system", ["A", "B"])
def test_small_sweep_baseline(small_case, repo_root, system, num_regression, data_regression):
    frame = sweep.run_points(small_case, system, range(POINTS), RESOLUTION)
    assert (frame["status"] == 0).all()
    coefficients = adopted_coefficients(repo_root)
    # 1. every point against the independent reference, before any comparison with the baseline
    problems, undecided = check_against_reference(small_case, system, frame, coefficients)
    assert not problems, "\n".join(problems)
    assert len(undecided) <= MAX_UNDECIDED, "\n".join(undecided)
    # 2. the recorded baseline
    data_regression.check({
        "omega": [round(float(w), 12) for w in frame["omega"]],
        "motion_class": frame["motion_class"].tolist(),
        "period": [int(p) for p in frame["period"]],
    })
    # Numbers are pinned for the periodic points only: an attractor's values do not depend on the
    # integration path (to the tolerance), whereas a chaotic trajectory, and a finite-time
    # exponent along it, changes with any change of the integrator's steps.
    periodic = frame[frame["motion_class"] == "periodic"]
    num_regression.check(
        {
            "omega": periodic["omega"].to_numpy(),
            "largest_lyapunov": periodic["largest_lyapunov"].to_numpy(),
            "max_abs_d": periodic["max_abs_d"].to_numpy(),
            "contact_loss_fraction": periodic["contact_loss_fraction"].to_numpy(),
            "last_poincare_d": np.array([s[-1] for s in periodic["poincare_d"]]),
        },
        default_tolerance={"atol": 1e-5, "rtol": 0},
        tolerances={"largest_lyapunov": {"atol": 1e-3}},
    )
    chaotic = frame[frame["motion_class"] == "chaotic"]
    assert (chaotic["largest_lyapunov"] > 0.01).all()


@pytest.mark.parametrize("system", ["A", "B"])
def test_small_mesh_sweep_against_the_reference(small_case, repo_root, system):
    """The reduced mesh path (``equations: mesh``) on the same grid, against the same
    independent reference (classes, periods, D samples, max |D|); nothing of it is recorded.

    Two settings differ from the baseline's, for reasons seen in a first run at the baseline's
    own: the Lyapunov window is the profiles' 1200 time units, not 300 (at 300 System A's point
    13, chaotic by the reference of that time with exponent 0.031, came out unresolved: a 1-2
    sigma event at that window's standard error of about 0.01, which the full path happens to
    escape), and the
    tolerances are rtol 1e-10, atol 1e-12 (at 1e-8 the D samples of point 9, an orbit still
    converging next to a period-8 window, differed from the reference by 2.2e-5, beyond the
    1e-5 allowed; the full path's differed by less). Transient and record are the baseline's, so
    the reference is the same.

    System A's point 13 (Omega = 1.178) is transient chaos after the baseline's short transient
    (600 time units): the reference, chaotic over its window (exponent 0.078 now), has not left it
    yet; the mesh path reaches a periodic attractor within the record (its mesh exponent is
    below the axial level, no period <= 16 in 32 samples: unresolved), and so does the full path
    at these tolerances (unresolved, exponent -0.004 +/- 0.016; chaotic only at rtol 1e-8).
    Where the transient ends depends on the integration, so there ``unresolved`` is accepted
    beside the reference's class (``TRANSIENT_CHAOS``); every other point is held as above.

    The transient is the fixed one (``transient: fixed``), because the reference is integrated
    over that same transient; the adaptive transient is held against the fixed one and against
    closed-form answers in ``tests/unit/test_adaptive_transient.py``."""
    from dataclasses import replace

    frame = sweep.run_points(small_case, system, range(POINTS),
                             replace(RESOLUTION, equations="mesh", lyapunov_min_time=1200.0,
                                     rtol=1e-10, atol=1e-12, transient="fixed"))
    assert (frame["status"] == 0).all()
    problems, undecided = check_against_reference(small_case, system, frame,
                                                  adopted_coefficients(repo_root))
    allowed = [f"point {i} (" for s_, i in TRANSIENT_CHAOS if s_ == system]
    problems = [p for p in problems
                if not (any(p.startswith(a) for a in allowed) and "sweep says unresolved" in p)]
    assert not problems, "\n".join(problems)
    assert len(undecided) <= MAX_UNDECIDED, "\n".join(undecided)
