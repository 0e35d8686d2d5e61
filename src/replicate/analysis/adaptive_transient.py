"""Adaptive transient of a sweep point: integrate in windows, stop once D's section has settled.

A sweep point discards a transient before it records its stroboscopic samples; today's fixed
length (``transient_min_time`` = 2000 time units at the paper resolution) is set by the slowest
points, next to a bifurcation, while most periodic points settle in about 100. This module ends
the transient of a point early only when its section provably will not be classified otherwise
after the full length.

The transient of the mesh equation ``z = (D, D')`` is integrated in **windows** of ``W`` mesh
periods (``W = max(window_periods, ceil(window_time / T))``), each giving ``W`` stroboscopic
samples of D. After every window from the second on, the last two windows' ``2 W`` samples
``s_0 .. s_{2W-1}`` are tested (:func:`settled_period`) for the smallest ``n <= min(max_period, W)``
such that, with ``eps = stop_rtol * amplitude`` (``stop_rtol`` well below the classifier's
``period_rtol``; ``amplitude`` = max |D| over the two windows, samples and dense-output extremes,
as the classifier's):

1. **the samples repeat with period n to eps over both windows**:
   ``max_i |s_{i+n} - s_i| <= eps`` for i = 0 .. 2W-n-1;
2. **where they are does not move by eps before the full length**: the drift over about one
   window, ``d = max_i |s_i - s_{i-L}|`` at the lag ``L = n floor(W / n)`` (a whole number of
   orbit periods), extrapolated linearly over the ``windows_left`` windows still to go to the
   full transient, ``max(windows_left, 1) d <= eps``. Test 1 bounds the change per n periods
   only; next to a bifurcation, where a Floquet multiplier of the orbit is close to +1, the
   samples creep by less than eps per orbit period for hundreds of periods, and the record
   would sit where the full transient's does not (a geometric decay is slower than the linear
   extrapolation, so the bound holds for it);
3. **no shorter lag m < n can change the classifier's answer before the full length**: the
   classifier reports the smallest m whose residual ``r_m = max_i |s_{i+m} - s_i|`` is within
   its tolerance ``tol = period_rtol * amplitude``. Near a period doubling (mu close to -1) an
   orbit converging to period 1 repeats after 2 periods far sooner (``r_2 ~ (1 - mu^2) r_1``) than
   after 1, so a strict period-2 repeat alone does not settle the class. ``r_m`` of each window is
   compared with the previous window's; extrapolated linearly (a geometric decay is slower) over
   the ``windows_left`` windows still to go to the full length, it must stay on the side of
   ``tol`` it is on, by more than eps.

When the test passes, the transient ends there and the record that follows is integrated and
classified exactly as after a full transient (:mod:`replicate.analysis.classify`). The test reads
D's samples alone, so what does not enter the mesh equation (helix angle, mass ratios, e_0) cannot
move where a transient ends. A point that does not pass within the full length is not
shortened: the caller then runs today's fixed transient.

Reference: the stopping rule is a Cauchy criterion on the stroboscopic (Poincare) map of the
periodically forced oscillator, with a tail bound by linear extrapolation of the window-to-window
change, cf. Parker & Chua, *Practical Numerical Algorithms for Chaotic Systems* (1989), ch. 6
(sections, transients and period identification).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from replicate._numba import jit
from replicate.ode import IntegratorOptions, VectorField, integrate_periods

#: How the transient of a mesh-path sweep point is run (``sweep_resolution.transient``):
#: ``adaptive`` (this module) or ``fixed`` (the full length always: the general path).
TRANSIENT_MODES = ("adaptive", "fixed")


@dataclass(frozen=True)
class Settled:
    """The end of an adaptive transient: the state ``z`` at time ``t`` after ``periods`` mesh
    periods; ``period`` the settled n (0: not settled within the periods allowed); ``ok`` False
    when a window's integration failed (``status``, ``message``: the engine's)."""

    z: np.ndarray
    t: float
    periods: int
    period: int
    ok: bool = True
    status: int = 0
    message: str = ""


def window_periods(period: float, periods: int, time: float) -> int:
    """Mesh periods of one window: ``max(periods, ceil(time / T))``."""
    return max(int(periods), int(math.ceil(time / period - 1e-9)))


def settled_period(samples, amplitude: float, max_period: int, stop_rtol: float,
                   period_rtol: float, windows_left: int, tiny: float = 1e-12) -> int:
    """The settled period n of the last two windows' samples (tests 1-3 of the module
    docstring), 0 if they have not settled. ``samples``: the ``2 W`` stroboscopic samples of D of
    the previous and the last window, in order; ``windows_left``: windows still to go to the
    full transient."""
    s = np.ascontiguousarray(samples, dtype=np.float64)
    if s.ndim != 1 or s.size < 2 or s.size % 2:
        raise ValueError(f"`samples` must be a 1-D array of 2 W samples, got shape {s.shape}")
    if not (0 < stop_rtol < period_rtol):
        raise ValueError(f"`stop_rtol` must be in (0, period_rtol = {period_rtol!r}), "
                         f"got {stop_rtol!r}")
    scale = max(float(amplitude), tiny)
    return int(_settled_period(s, s.size // 2, int(max_period), stop_rtol * scale,
                               period_rtol * scale, max(int(windows_left), 0)))


@jit
def _lag_residual(s, lo, hi, lag):
    """max |s[i + lag] - s[i]| for lo <= i < hi - lag."""
    worst = 0.0
    for i in range(lo, hi - lag):
        worst = max(worst, abs(s[i + lag] - s[i]))
    return worst


@jit
def _settled_period(s, w, max_period, eps, tol, windows_left):
    for n in range(1, min(max_period, w) + 1):
        if _lag_residual(s, 0, 2 * w, n) > eps:
            continue
        # n is the smallest strict repeat: it settles the point or nothing does
        if max(windows_left, 1) * _lag_residual(s, 0, 2 * w, n * (w // n)) > eps:
            return 0
        for m in range(1, n):
            previous = _lag_residual(s, 0, w, m)
            last = _lag_residual(s, w, 2 * w, m)
            if abs(last - tol) <= windows_left * abs(last - previous) + eps:
                return 0
        return n
    return 0


def adaptive_transient(mesh: VectorField, z0, t0: float, *, max_periods: int, window: int,
                       max_period: int, stop_rtol: float, period_rtol: float,
                       full_periods: int, options: IntegratorOptions, tiny: float = 1e-12,
                       failed=None) -> Settled:
    """Integrate the transient of ``mesh`` from ``(t0, z0)`` in windows of ``window`` periods
    until D's samples settle (:func:`settled_period`) or ``max_periods`` are done.

    ``full_periods``: the full transient the early stop is judged against (the windows left
    to it enter test 3). ``failed``: a function of a window's trajectory giving a failure or
    None (default: the engine status only)."""
    z = np.asarray(z0, dtype=np.float64)
    t = float(t0)
    done = 0
    previous = None
    while done < max_periods:
        n_window = min(window, max_periods - done)
        traj = integrate_periods(mesh, z, n_record=n_window, period=mesh.period, t0=t,
                                 extremum_component=0, max_extrema=0, options=options)
        failure = failed(traj) if failed is not None else (
            None if traj.ok else (traj.status, traj.message))
        if failure:
            return Settled(z, t, done, 0, ok=False, status=int(failure[0]),
                           message=str(failure[1]))
        z, t, done = traj.final_state, traj.t_final, done + n_window
        d = traj.poincare[:, 0]
        extent = max(abs(traj.component_max), abs(traj.component_min), float(np.max(np.abs(d))))
        if previous is not None and n_window == window:
            d_prev, extent_prev = previous
            left = max(0, math.ceil((full_periods - done) / window))
            n = settled_period(np.concatenate([d_prev, d]), max(extent, extent_prev),
                               max_period, stop_rtol, period_rtol, left, tiny)
            if n:
                return Settled(z, t, done, n)
        previous = (d, extent)
    return Settled(z, t, done, 0)
