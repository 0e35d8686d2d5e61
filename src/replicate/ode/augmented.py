"""The augmented modes: what vector the integrator carries besides the model state.

* ``MODE_STATE``: the state ``x`` (``n`` components).
* ``MODE_VARIATIONAL``: ``x``, the tangent matrix ``Phi`` (``n x n``, row-major after ``x``; its
  columns are the tangent vectors) and the integral of ``trace J`` (one component), with
  ``dPhi/dt = J(t, x) Phi``; the time average of the last component is the divergence that
  Liouville's formula compares with the sum of the Lyapunov exponents.
* ``MODE_PAIR``: two trajectories of the same field (``2n``), for two-trajectory estimates; each
  has its own set of event functions (``2 n_events``).

Every component of the augmented vector is under the same error control. Events and the state
bound look at the *core* components, the model states (``n``, or ``2n`` for a pair).

The model functions see whole buffers of length ``n`` (:func:`model_point` copies a trajectory
out of the augmented vector), never slices: a slice is a view whose reference counting costs
more than copying ``n`` numbers. The helpers here take arrays only; the model functions are
called by their callers (see :mod:`replicate.ode.contract` for why), and :func:`eval_rhs` /
:func:`eval_events` do it for the evaluations outside the step loop.
"""

from __future__ import annotations

from replicate.ode.cache import engine_jit

MODE_STATE = 0  # y (n)
MODE_VARIATIONAL = 1  # y (n), tangent matrix Phi (n*n, row-major), integral of trace(J) (1)
MODE_PAIR = 2  # reference y (n) and a second trajectory (n), for two-trajectory estimates


@engine_jit
def state_size(mode, n):
    """Length of the integrated vector in ``mode`` for an ``n``-state field."""
    if mode == MODE_VARIATIONAL:
        return n + n * n + 1
    if mode == MODE_PAIR:
        return 2 * n
    return n


@engine_jit
def event_count(mode, n_events):
    """Event functions of the integrated vector (a pair has one set per trajectory)."""
    return 2 * n_events if mode == MODE_PAIR else n_events


@engine_jit
def core_size(mode, n):
    """Leading components that are model states (what events and bounds look at)."""
    return 2 * n if mode == MODE_PAIR else n


@engine_jit(inline="always")
def trajectories(mode):
    """Model trajectories in the integrated vector: 2 for a pair, else 1."""
    return 2 if mode == MODE_PAIR else 1


@engine_jit(inline="always")
def model_point(n, part, z, x):
    """``x`` = the state of trajectory ``part`` of the integrated vector ``z``."""
    for i in range(n):
        x[i] = z[part * n + i]


@engine_jit(inline="always")
def store_part(part, size, values, z):
    """The ``size`` values of trajectory ``part`` (its derivative, its events) into ``z``."""
    for i in range(size):
        z[part * size + i] = values[i]


@engine_jit
def clear(matrix):
    """Zero a Jacobian buffer before the model writes its non-zero entries."""
    for i in range(matrix.shape[0]):
        for j in range(matrix.shape[1]):
            matrix[i, j] = 0.0


@engine_jit
def tangent_derivative(n, z, jac_matrix, dz):
    """The variational part of ``dz``: ``J Phi`` (``Phi`` row-major after the state) and
    ``trace J`` (the last component), from the Jacobian ``J`` at the state of ``z``."""
    trace = 0.0
    for i in range(n):
        trace += jac_matrix[i, i]
        for j in range(n):
            acc = 0.0
            for m in range(n):
                acc += jac_matrix[i, m] * z[n + m * n + j]
            dz[n + i * n + j] = acc
    dz[n + n * n] = trace


@engine_jit(inline="always")
def eval_rhs(rhs, jac, mode, n, t, z, p, dz, jac_matrix, x_buf, f_buf):
    """``dz`` = derivative of the integrated vector ``z`` (outside the step loop, which does the
    same in its own body)."""
    for part in range(trajectories(mode)):
        model_point(n, part, z, x_buf)
        rhs(t, x_buf, p, f_buf)
        store_part(part, n, f_buf, dz)
    if mode == MODE_VARIATIONAL:
        clear(jac_matrix)
        jac(t, x_buf, p, jac_matrix)
        tangent_derivative(n, z, jac_matrix, dz)


@engine_jit(inline="always")
def eval_events(events, mode, n, n_events, t, z, p, g, x_buf, g_buf):
    """Event functions ``g`` of the integrated vector ``z`` (outside the step loop)."""
    if n_events > 0:
        for part in range(trajectories(mode)):
            model_point(n, part, z, x_buf)
            events(t, x_buf, p, g_buf)
            store_part(part, n_events, g_buf, g)
