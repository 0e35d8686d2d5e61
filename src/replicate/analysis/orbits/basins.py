"""Basins of attraction on the stroboscopic section of a periodically forced planar field.

Each cell of a grid of initial conditions ``(D, D')`` at ``t = t0`` is integrated, one forcing
period at a time, by the project's adaptive integrator (event location included where the field
has kinks on its event surfaces, so System A's kinks are landed on exactly as everywhere else; a
smooth field's events mark only contact loss, which a basin does not record, and are not
located), until its Poincare point comes within ``tol``
(relative, max norm) of a point of one of the known attractors on two consecutive periods; the
cell then takes that attractor's label. A cell that has not settled after ``max_periods``
periods is labelled :data:`OTHER` (a chaotic or quasi-periodic attractor, or one not in the
list); one whose integration failed, :data:`FAILED`. The attractors are the stable periodic
orbits of the continuation at that Omega, each given by all ``n`` of its points on the section.
(Nusse & Yorke, *Dynamics: Numerical Explorations* 1998, ch. 6, for the method.)
"""

from __future__ import annotations

import math

import numpy as np

from replicate.ode import (
    CORE_FILES,
    F8,
    FUNCTION_VALUES_TYPE,
    I8,
    INDEX_VECTOR,
    MATRIX,
    MODE_STATE,
    STATUS_SUCCESS,
    VECTOR,
    IntegratorOptions,
    VectorField,
    advance,
    compiled,
    function_values,
    new_recorder,
    new_workspace,
    start,
)

OTHER = -1
FAILED = -2
#: A basin cell's divergence guard and step cap: no cell that settles on an attractor of the
#: mesh equation comes near them (a diverging cell is labelled failed, not integrated for minutes).
BASIN_STATE_BOUND = 1e3
BASIN_MAX_STEPS = 10**6


def basin_options(rtol: float, atol: float, method: str = "dopri5") -> IntegratorOptions:
    """The basins' integrator at the tolerances of ``resolutions.<r>.basins`` (workflow settings
    schema: tight, a cell's distance to an attractor is tested at 1e-4); ``method`` DOP853 for a
    polynomial field, whose events are not located: at rtol 1e-8 it takes fewer evaluations than
    DOPRI5 (benchmarks/README.md: bench_integrators.py, bench_basins.py, where every label of the
    smooth panels is unchanged)."""
    return IntegratorOptions(rtol=rtol, atol=atol, state_bound=BASIN_STATE_BOUND,
                             max_steps=BASIN_MAX_STEPS, method=method)


def _basin_kernel(functions, n_events, p, cells, t0, period, min_periods, max_periods, targets,
                  target_labels, tol, options, out_labels, out_periods):
    """Label every row of ``cells`` (n_cells x n) by the target it settles on.

    ``targets`` (m x n): the attractors' points on the section; ``target_labels`` (m): the
    attractor index of each; ``tol``: relative max-norm distance; a cell is settled when it is
    within ``tol`` of points of the same attractor on two consecutive periods (after
    ``min_periods``). Writes ``out_labels`` (OTHER / FAILED codes) and ``out_periods`` (periods
    integrated). Returns the number of failed cells.
    """
    rhs, jac, events, observables = functions[0]
    n_cells, n = cells.shape
    m = targets.shape[0]
    failed = 0
    rec = new_recorder(-1, 0, 0, np.zeros(0), 0)
    for c in range(n_cells):
        # a fresh workspace per cell: its step counters (and so max_steps) are per trajectory
        ws = new_workspace(MODE_STATE, n, n_events)
        for i in range(n):
            ws.y[i] = cells[c, i]
        start(rhs, jac, events, p, options, ws, t0, period)
        label = OTHER
        previous = OTHER
        done = 0
        for j in range(1, max_periods + 1):
            status = advance(rhs, jac, events, observables, p, options, t0 + j * period, ws, rec)
            done = j
            if status != STATUS_SUCCESS:
                label = FAILED
                failed += 1
                break
            if j < min_periods:
                continue
            hit = OTHER
            for k in range(m):
                dist = 0.0
                size = 1.0
                for i in range(n):
                    dist = max(dist, abs(ws.y[i] - targets[k, i]))
                    size = max(size, abs(targets[k, i]))
                if dist <= tol * size:
                    hit = target_labels[k]
                    break
            if hit != OTHER and hit == previous:
                label = hit
                break
            previous = hit
        out_labels[c] = label
        out_periods[c] = done
    return failed


_BASIN_SIGNATURE = I8(
    FUNCTION_VALUES_TYPE, I8, VECTOR, MATRIX, F8, F8, I8, I8, MATRIX, INDEX_VECTOR, F8, VECTOR,
    INDEX_VECTOR, INDEX_VECTOR,
)
basin_kernel = compiled(_basin_kernel, _BASIN_SIGNATURE, (__file__, *CORE_FILES))


def basins(field: VectorField, d_values, rate_values, attractors, *, t0: float = 0.0,
           min_periods: int = 3, max_periods: int = 300, tol: float = 1e-4,
           options: IntegratorOptions, locate_events: bool = True) -> np.ndarray:
    """Labels (len(rate_values) x len(d_values)) of the grid ``D x D'``.

    ``attractors``: a list of arrays (n_i x 2), the points of each attractor on the section.
    Label ``i`` = ``attractors[i]``; :data:`OTHER`, :data:`FAILED` otherwise. ``options``: the
    integrator's (the workflow's from the resolution's ``basins`` settings,
    :func:`basin_options`). ``locate_events``: locate the field's events (needed where they
    are kinks of the field; nothing is recorded from them).
    """
    if field.n_state != 2:
        raise ValueError(f"`field` must be planar (n_state = 2), got n_state = {field.n_state}")
    if field.period is None:
        raise ValueError(f"`field` {field.name!r} must have a forcing period")
    for name, value, low in (("min_periods", min_periods, 1), ("max_periods", max_periods, 1)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise ValueError(f"`{name}` must be an integer >= {low}, got {value!r}")
    if not (math.isfinite(tol) and tol > 0):
        raise ValueError(f"`tol` must be a finite number > 0, got {tol!r}")
    d = np.asarray(d_values, dtype=np.float64)
    r = np.asarray(rate_values, dtype=np.float64)
    grid_d, grid_r = np.meshgrid(d, r)
    cells = np.ascontiguousarray(np.column_stack([grid_d.ravel(), grid_r.ravel()]))
    if attractors:
        targets = np.ascontiguousarray(np.vstack([np.asarray(a, dtype=np.float64).reshape(-1, 2)
                                                  for a in attractors]))
        labels = np.concatenate([np.full(len(np.asarray(a).reshape(-1, 2)), i, dtype=np.int64)
                                 for i, a in enumerate(attractors)])
    else:
        targets = np.zeros((0, 2))
        labels = np.zeros(0, dtype=np.int64)
    out = np.zeros(cells.shape[0], dtype=np.int64)
    periods = np.zeros(cells.shape[0], dtype=np.int64)
    opts = options
    n_events = field.n_events if locate_events else 0
    basin_kernel()(function_values(field), n_events, field.params, cells, float(t0),
                   float(field.period), int(min_periods), int(max_periods), targets, labels,
                   float(tol), opts.as_array(), out, periods)
    return out.reshape(grid_d.shape)
