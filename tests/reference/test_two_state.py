"""The specialised 2-state kernel (``replicate.ode.two_state``) against the general one.

``integrate_periods`` integrates a 2-state field with DOPRI5 on a kernel of its own (the field's
functions bound at compile time, the step loop fused with the sampling and the recording);
``specialise=False`` forces the general kernel. The two do the same arithmetic in the same
order, so every field of their trajectories must be bitwise equal: samples, sample times, end
state and time, located extrema, component range, observables, time inside the gap, the event
log and every counter, in both event modes (landed on and marked on the dense output), on the
mesh equations of System A (kinked: its events are kinks), B
(smooth polynomial) and C (smoothed dead zone) over a sweep of Omega, and on failures (a step
that falls below the smallest step, too many steps, a state-bound divergence). The general
kernel is itself held to closed forms and scipy in ``test_integrate.py``.
"""

from __future__ import annotations

import math
from dataclasses import fields, replace

import numpy as np
import pytest

from replicate.ode import (STATUS_MAX_STEPS, STATUS_STATE_BOUND, STATUS_STEP_UNDERFLOW,
                           IntegratorOptions, Trajectory, field_functions, integrate_periods,
                           two_state_kernel, uses_two_state_path)
from replicate.ode.api import TRAJECTORY_FIELDS
from replicate.physics.case_loading import load_case
from replicate.physics.model import CONTACT_LOSS_SIGNS, mesh_model

#: the sweeps' tolerances (workflow/schemas/config.schema.yaml defaults)
SWEEP = IntegratorOptions(rtol=1e-6, atol=1e-8, state_bound=1e6)
OMEGAS = (0.3, 0.6, 0.9, 1.11, 1.3, 1.5, 1.8, 2.0, 2.5, 3.0)
#: (case file, system): A and B of the paper case, C of the decomposition case
SYSTEMS = [("paper", "A"), ("paper", "B"), ("decomposition", "C")]


@pytest.fixture(scope="module")
def cases(repo_root):
    return {name: load_case(repo_root / "data" / "cases" / f"{name}.yaml")
            for name in ("paper", "decomposition")}


def differences(a: Trajectory, b: Trajectory) -> list:
    """The fields in which ``a`` and ``b`` differ (arrays: shape, dtype or any bit; NaN equal to
    NaN)."""
    out = []
    for f in fields(Trajectory):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            if x.shape != y.shape or x.dtype != y.dtype or not np.array_equal(x, y,
                                                                               equal_nan=True):
                out.append(f.name)
        elif type(x) is not type(y) or not (
                x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))):
            out.append(f.name)
    return out


def both(field_, z0, **kw):
    fast = integrate_periods(field_, z0, specialise=True, **kw)
    general = integrate_periods(field_, z0, specialise=False, **kw)
    return fast, general


def sweep_call(field_, z0, options=SWEEP, **kw):
    """``integrate_periods`` as ``sweep.mesh_outcome`` calls it (events, extrema of D, the time
    inside the gap), plus the event log."""
    settings = dict(n_transient=150, n_record=20, extremum_component=0, max_extrema=16 * 20,
                    inside_signs=CONTACT_LOSS_SIGNS, max_events=200, options=options)
    return both(field_, z0, **{**settings, **kw})


@pytest.mark.parametrize("case_name, system", SYSTEMS)
@pytest.mark.parametrize("event_mode", ["land", "mark"])
def test_the_2_state_kernel_gives_the_general_kernels_trajectory_bitwise(cases, case_name,
                                                                        system, event_mode):
    """In both event modes (``contact_crossings: mark_where_smooth`` marks B's crossings on the
    mesh path, ``sweep.mesh_event_mode``; the default lands everywhere); each mode on every
    field here."""
    options = replace(SWEEP, event_mode=event_mode)
    events_seen = 0
    for omega in OMEGAS:
        mesh = mesh_model(cases[case_name], system, omega)
        assert uses_two_state_path(mesh, options)
        fast, general = sweep_call(mesh, [0.1, 0.0], options=options)
        assert fast.ok and general.ok, (omega, fast.message, general.message)
        assert differences(fast, general) == [], omega
        events_seen += fast.n_logged_events
        assert fast.n_maxima > 0 and 0.0 <= fast.inside_fraction <= 1.0
    assert events_seen > 0  # the comparison covers the event log


def test_the_fast_path_is_the_one_taken(cases):
    mesh = mesh_model(cases["paper"], "A", 1.5)
    kernel = two_state_kernel(*field_functions(mesh))
    before = len(kernel.signatures)
    integrate_periods(mesh, [0.1, 0.0], n_record=1, options=SWEEP)
    assert len(kernel.signatures) >= max(before, 1)
    assert not uses_two_state_path(mesh, replace(SWEEP, method="dop853"))


@pytest.mark.parametrize("case_name, system", SYSTEMS)
def test_sampling_and_windows_agree_bitwise(cases, case_name, system):
    mesh = mesh_model(cases[case_name], system, 1.3)
    for kw in (dict(n_transient=0, n_record=5, samples_per_period=7, t0=3.25),
               dict(n_transient=4, n_record=0),
               dict(n_transient=3, n_record=4, samples_per_period=3, max_extrema=2),
               dict(n_transient=2, n_record=3, inside_signs=(0.0, 1.0), max_events=3)):
        fast, general = both(mesh, np.array([0.5, -0.2]), options=SWEEP, **kw)
        assert fast.ok and differences(fast, general) == [], kw
    # a truncated event log and maxima buffer are truncated alike
    fast, general = both(mesh, [0.5, -0.2], n_record=10, extremum_component=0, max_extrema=2,
                         inside_signs=CONTACT_LOSS_SIGNS, max_events=3, options=SWEEP)
    assert fast.maxima_truncated and fast.n_logged_events > 3
    assert differences(fast, general) == []


@pytest.mark.parametrize("case_name, system", SYSTEMS)
@pytest.mark.parametrize("failure, options", [
    (STATUS_STEP_UNDERFLOW, replace(SWEEP, rtol=1e-12, atol=1e-14, min_step=0.05)),
    (STATUS_MAX_STEPS, replace(SWEEP, max_steps=500)),
    (STATUS_STATE_BOUND, replace(SWEEP, state_bound=0.8)),
])
def test_failures_agree_bitwise(cases, case_name, system, failure, options):
    mesh = mesh_model(cases[case_name], system, 1.5)
    for event_mode in ("land", "mark"):
        options = replace(options, event_mode=event_mode)
        if failure == STATUS_STEP_UNDERFLOW and event_mode == "mark":
            # B's marked steps never need to shrink below 0.05 after the automatic first step
            # (its landed ones do; A's and C's do either way): a first step of 1 is rejected
            # below it at once on every field
            options = replace(options, first_step=1.0)
        fast, general = sweep_call(mesh, [0.1, 0.0], options=options)
        assert fast.status == failure, (event_mode, fast.message)
        assert differences(fast, general) == [], event_mode
    assert fast.n_samples < 20 and np.isnan(fast.samples[-1]).all()


def test_a_trajectory_is_built_with_every_field(cases):
    mesh = mesh_model(cases["paper"], "B", 2.0)
    for specialise in (True, False):
        traj = integrate_periods(mesh, [0.1, 0.0], n_record=2, options=SWEEP,
                                 specialise=specialise)
        assert set(vars(traj)) == TRAJECTORY_FIELDS == {f.name for f in fields(Trajectory)}


@pytest.mark.parametrize("case_name, system", SYSTEMS)
def test_logged_minima_are_the_dense_samples_minima_and_change_nothing_else(cases, case_name,
                                                                           system):
    """``log_minima`` logs every local extremum of D, in time order: the maxima are the ones
    logged without it (bitwise), the run is otherwise the same (samples, events, range), on both
    kernels alike; and each minimum equals the lowest of 4096 samples per period around it,
    refined by a parabola (independent of the dense output's root solving)."""
    spp = 4096
    for omega in (0.6, 1.3, 2.0):
        mesh = mesh_model(cases[case_name], system, omega)
        z0 = integrate_periods(mesh, [0.1, 0.0], n_transient=150, n_record=1,
                               options=SWEEP).final_state
        plain = sweep_call(mesh, z0, n_transient=0, n_record=3, samples_per_period=spp)
        logged = sweep_call(mesh, z0, n_transient=0, n_record=3, samples_per_period=spp,
                            log_minima=True)
        assert differences(*logged) == []
        fast, general = plain[0], logged[0]
        changed = [name for name in differences(fast, general)
                   if name not in ("maxima_times", "maxima_values", "n_maxima")]
        assert changed == [], (omega, changed)
        values = general.maxima_values
        # the maxima are logged as before, at the same times; the others are the minima
        is_max = np.isin(general.maxima_times, fast.maxima_times)
        assert np.array_equal(values[is_max], fast.maxima_values), omega
        assert is_max.sum() == fast.maxima_values.size and (~is_max).sum() > 0, omega
        d = np.concatenate([[z0[0]], general.samples[:, 0]])
        for t, v in zip(general.maxima_times[~is_max], values[~is_max]):
            j = int(round(t / (mesh.period / spp)))
            y0, y1, y2 = d[max(j - 1, 0)], d[j], d[min(j + 1, d.size - 1)]
            curvature = y0 - 2.0 * y1 + y2
            assert curvature > 0, (omega, t)  # a minimum
            refined = y1 - (y0 - y2) ** 2 / (8.0 * curvature)
            assert abs(v - refined) < 1e-7, (omega, t, v, refined)
