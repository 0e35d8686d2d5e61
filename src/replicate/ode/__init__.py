"""The compiled ODE engine: adaptive Dormand-Prince 5(4) or 8(5,3) with event location, and
fixed-step RK4.

Method: Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed. 1993,
sections II.4-II.6 and II.10 and the codes DOPRI5 and DOP853; Dormand & Prince, J. Comput. Appl.
Math. 6, 19-26, 1980. The pair is a setting (``IntegratorOptions(method="dopri5" | "dop853")``).
Each part of the method is described in the module that implements it:

=======================  ======================================================================
``contract``             what a model provides (:class:`VectorField`: compiled ``rhs``, ``jac``,
                         ``events``, ``observables``), the numba types of that contract, status
                         codes, argument checks
``options``              :class:`IntegratorOptions` and their packed layout
``augmented``            the integrated vector of each mode: state, state + tangent matrix
                         (variational), two trajectories (pair)
``workspace``            the buffers of one integration and of a recorded window, and named
                         accessors to what they hold
``tableau``              the Dormand-Prince tableaux (DOPRI5, DOP853) and controller constants
                         as data, stage points, local error norms
``controller``           starting step, PI step-size control, rejection, landing on sample times
``dense``                the dense output (DOPRI5: order 4, DOP853: order 7)
``roots``                Illinois root solving on the dense output (event crossings, extrema;
                         one bracket update) and the secant extrapolation that finishes a
                         landing
``events``               event location: a step that crosses a kink is re-taken to end on it
                         (``event_mode = "land"``); a crossing of a surface the field is
                         smooth across is located on the kept step's dense output (``"mark"``)
``recording``            what a recorded window collects (extrema, observables, time inside)
``stepper``              :func:`start`, :func:`advance` (the step loop of either pair),
                         :func:`refresh`
``api``                  :func:`integrate_periods` and its :class:`Trajectory`
``two_state``            the DOPRI5 kernel of :func:`integrate_periods` specialised for one
                         2-state field (its functions bound at compile time, the step loop
                         fused with sampling and recording; bitwise the general kernel's
                         trajectory): :func:`two_state_kernel`, :func:`uses_two_state_path`
``output``               the packed output vectors of the kernels of :func:`integrate_periods`
``rk4``                  :func:`integrate_rk4`, fixed-step classical Runge-Kutta
``cache``                kernels compiled once for the contract signature and cached on disk,
                         keyed on every file of this package (:func:`compiled`,
                         :func:`engine_jit`)
=======================  ======================================================================

Entry points
------------
* :func:`integrate_periods` -- transient then recorded window, stroboscopic samples, extrema,
  observables, time inside an event-defined region, event log: a :class:`Trajectory`. A 2-state
  field that asks for it (``VectorField.specialise``) runs with DOPRI5 on its own specialised
  kernel (``specialise=`` of the call overrides the field's choice).
* :func:`integrate_rk4` -- fixed-step RK4: a :class:`FixedStepTrajectory`.
* Low level, for other kernels (:mod:`replicate.analysis.lyapunov`): :func:`new_workspace`,
  :func:`new_recorder`, :func:`start`, :func:`advance` (to an exact time), :func:`refresh` (after
  changing the state in place), :func:`open_window`, :func:`current_time`,
  :func:`continue_from`; modes ``MODE_STATE``, ``MODE_VARIATIONAL`` (state + tangent matrix +
  integral of ``trace J``), ``MODE_PAIR``. A kernel is compiled with :func:`compiled` (its
  signature from the contract types), and every compiled helper it calls with
  :func:`engine_jit`.

Everything listed in ``__all__`` is the public API; other modules import only these names.
"""

from replicate.ode.api import (Trajectory, integrate_kernel, integrate_periods,
                               uses_two_state_path)
from replicate.ode.augmented import (MODE_PAIR, MODE_STATE, MODE_VARIATIONAL, eval_events,
                                     eval_rhs, state_size)
from replicate.ode.cache import CORE_FILES, DependencyAwareCache, compiled, engine_jit
from replicate.ode.contract import (EPS, EVENTS_TYPE, F8, FUNCTION_VALUES_TYPE, I8,
                                    INDEX_VECTOR, JAC_SIGNATURE, JAC_TYPE, MATRIX,
                                    OBSERVABLES_TYPE, RHS_SIGNATURE, RHS_TYPE, STATUS_MAX_STEPS,
                                    STATUS_MESSAGES, STATUS_NONFINITE, STATUS_STATE_BOUND,
                                    STATUS_STEP_UNDERFLOW, STATUS_SUCCESS, VECTOR,
                                    IntegrationResult, VectorField, check_count, check_period,
                                    check_state, field_functions, function_values, no_events,
                                    no_observables, require, status_message)
from replicate.ode.dense import DOP853_DENSE, DOPRI_DENSE, dense_slope, dense_value
from replicate.ode.options import (N_OPTIONS, OPT_ATOL, OPT_EVENT_TOL, OPT_FIRST_STEP,
                                   OPT_MAX_STEP, OPT_MAX_STEPS, OPT_METHOD, OPT_MIN_STEP,
                                   OPT_RTOL, OPT_STATE_BOUND, IntegratorOptions, check_options)
from replicate.ode.output import (FLT_LAST_STEP, FLT_T_FINAL, INT_SAMPLES, INT_STATUS, N_FLT_STATS,
                                  N_INT_STATS)
from replicate.ode.recording import open_window
from replicate.ode.rk4 import FixedStepTrajectory, integrate_rk4, rk4_kernel
from replicate.ode.stepper import advance, refresh, start
from replicate.ode.tableau import (DOP853_A, DOP853_B, DOP853_C, DOP853_E3, DOP853_E5, DOPRI_A,
                                   DOPRI_B, DOPRI_C, DOPRI_E, METHOD_DOP853, METHOD_DOPRI5,
                                   METHOD_NAMES)
from replicate.ode.two_state import kernel_for as two_state_kernel
from replicate.ode.workspace import (CNT_EVENTS, CNT_EVENTS_UNCONVERGED, CNT_LOGGED_EVENTS,
                                     CNT_MAXIMA, CNT_REJECTED, CNT_RHS, CNT_STEPS, N_COUNTERS,
                                     N_SCALARS, N_TOTALS, TOT_COMPONENT_MAX, TOT_COMPONENT_MIN,
                                     TOT_TIME_INSIDE, TOT_TIME_RECORDED, Recorder, Workspace,
                                     continue_from, current_time, new_recorder, new_workspace,
                                     step_size)

__all__ = [
    # contract
    "VectorField", "IntegrationResult", "no_events", "no_observables", "field_functions",
    "function_values", "FUNCTION_VALUES_TYPE",
    "check_state", "check_count", "check_period", "require", "EPS",
    "F8", "I8", "VECTOR", "MATRIX", "INDEX_VECTOR", "RHS_SIGNATURE", "JAC_SIGNATURE",
    "RHS_TYPE", "JAC_TYPE", "EVENTS_TYPE", "OBSERVABLES_TYPE",
    "STATUS_SUCCESS", "STATUS_MAX_STEPS", "STATUS_STEP_UNDERFLOW", "STATUS_NONFINITE",
    "STATUS_STATE_BOUND", "STATUS_MESSAGES", "status_message",
    # options
    "IntegratorOptions", "check_options", "N_OPTIONS", "OPT_RTOL", "OPT_ATOL",
    "OPT_FIRST_STEP", "OPT_MAX_STEP", "OPT_MIN_STEP", "OPT_STATE_BOUND", "OPT_MAX_STEPS",
    "OPT_EVENT_TOL", "OPT_METHOD",
    # modes, workspace, stepping
    "MODE_STATE", "MODE_VARIATIONAL", "MODE_PAIR", "state_size", "eval_rhs", "eval_events",
    "Workspace", "Recorder", "new_workspace", "new_recorder", "current_time", "step_size",
    "continue_from", "CNT_STEPS", "CNT_REJECTED", "CNT_RHS", "CNT_EVENTS",
    "CNT_EVENTS_UNCONVERGED", "CNT_MAXIMA", "CNT_LOGGED_EVENTS", "N_COUNTERS",
    "N_SCALARS", "N_TOTALS", "TOT_TIME_INSIDE", "TOT_TIME_RECORDED", "TOT_COMPONENT_MAX",
    "TOT_COMPONENT_MIN",
    "start", "advance", "refresh", "open_window",
    # the method's data
    "METHOD_NAMES", "METHOD_DOPRI5", "METHOD_DOP853",
    "DOPRI_A", "DOPRI_B", "DOPRI_C", "DOPRI_E", "DOPRI_DENSE",
    "DOP853_A", "DOP853_B", "DOP853_C", "DOP853_E5", "DOP853_E3", "DOP853_DENSE",
    "dense_value", "dense_slope",
    # entry points and kernels
    "integrate_periods", "Trajectory", "integrate_kernel", "uses_two_state_path",
    "two_state_kernel", "integrate_rk4",
    "FixedStepTrajectory", "rk4_kernel",
    "INT_STATUS", "INT_SAMPLES", "N_INT_STATS", "FLT_T_FINAL", "FLT_LAST_STEP", "N_FLT_STATS",
    # compilation and caching
    "compiled", "engine_jit", "CORE_FILES", "DependencyAwareCache",
]
