"""Settings of the adaptive integrator, validated in Python and packed into one float64 vector
for the kernels (layout: the ``OPT_*`` indices)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from replicate.ode.cache import engine_jit
from replicate.ode.contract import EPS, require
from replicate.ode.tableau import METHOD_NAMES

# Layout of the packed options vector.
OPT_RTOL = 0
OPT_ATOL = 1
OPT_FIRST_STEP = 2
OPT_MAX_STEP = 3
OPT_MIN_STEP = 4
OPT_STATE_BOUND = 5
OPT_MAX_STEPS = 6
OPT_EVENT_TOL = 7
OPT_METHOD = 8  # index into METHOD_NAMES
OPT_EVENT_MODE = 9  # index into EVENT_MODES
N_OPTIONS = 10

#: What a crossing of an event surface does to the steps (:mod:`replicate.ode.events`):
#: ``land``: the step is re-taken to end on it (a kink of the field: no step straddles it);
#: ``mark``: it is located on the dense output of the accepted step, which is kept (a surface
#: the field is smooth across, where the crossing is only measured).
EVENT_MODES = ("land", "mark")


@dataclass(frozen=True)
class IntegratorOptions:
    """Settings of the adaptive integrator.

    ``rtol``/``atol``: relative/absolute tolerance of the local error; ``first_step``: initial
    step (0 = automatic, Hairer's estimate); ``max_step``: largest step; ``min_step``: smallest
    step the error control may force (below it: ``STATUS_STEP_UNDERFLOW``); ``state_bound``: a
    state component beyond it ends the run (``STATUS_STATE_BOUND``); ``max_steps``: accepted
    steps per call; ``event_tol``: tolerance on a located crossing time (absolute; at least
    4 eps |t| is used); ``method``: the Runge-Kutta pair, ``"dopri5"`` (Dormand-Prince 5(4)) or
    ``"dop853"`` (Dormand-Prince 8(5,3), fewer steps at tight tolerances); ``event_mode``: what
    a crossing of an event surface does (:data:`EVENT_MODES`): ``"land"`` re-takes the step to
    end on it, for surfaces where the field has a kink; ``"mark"`` locates it on the dense output
    of the accepted step and keeps the step, for surfaces the field is smooth across (the
    crossing times, the event log and the time inside are then measured to the dense output's
    accuracy, and the steps are those of a run without events).
    """

    rtol: float = 1e-9
    atol: float = 1e-12
    first_step: float = 0.0
    max_step: float = math.inf
    min_step: float = 1e-12
    state_bound: float = 1e8
    max_steps: int = 50_000_000
    event_tol: float = 1e-13
    method: str = "dopri5"
    event_mode: str = "land"

    def __post_init__(self):
        require(self.rtol, "rtol", lambda v: 100 * EPS <= v < 1.0, f"in [{100 * EPS:.3g}, 1)")
        require(self.atol, "atol", lambda v: 0.0 <= v < math.inf, ">= 0 and finite")
        require(self.first_step, "first_step", lambda v: 0.0 <= v < math.inf, ">= 0 and finite")
        require(self.max_step, "max_step", lambda v: v > 0.0, "> 0")
        require(self.min_step, "min_step", lambda v: 0.0 <= v < math.inf, ">= 0 and finite")
        require(self.state_bound, "state_bound", lambda v: v > 0.0, "> 0")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, (int, np.integer)):
            raise ValueError(f"`max_steps` must be an integer >= 1, got {self.max_steps!r}")
        require(self.max_steps, "max_steps", lambda v: 1 <= v <= 2**53, "in [1, 2**53]")
        require(self.event_tol, "event_tol", lambda v: 0.0 < v < math.inf, "> 0 and finite")
        if not isinstance(self.method, str) or self.method not in METHOD_NAMES:
            raise ValueError(f"`method` must be one of {METHOD_NAMES}, got {self.method!r}")
        if not isinstance(self.event_mode, str) or self.event_mode not in EVENT_MODES:
            raise ValueError(f"`event_mode` must be one of {EVENT_MODES}, got "
                             f"{self.event_mode!r}")

    def as_array(self) -> np.ndarray:
        """The options packed for the kernels (layout: the ``OPT_*`` indices)."""
        out = np.empty(N_OPTIONS)
        out[OPT_RTOL] = self.rtol
        out[OPT_ATOL] = self.atol
        out[OPT_FIRST_STEP] = self.first_step
        out[OPT_MAX_STEP] = self.max_step
        out[OPT_MIN_STEP] = self.min_step
        out[OPT_STATE_BOUND] = self.state_bound
        out[OPT_MAX_STEPS] = float(self.max_steps)
        out[OPT_EVENT_TOL] = self.event_tol
        out[OPT_METHOD] = float(METHOD_NAMES.index(self.method))
        out[OPT_EVENT_MODE] = float(EVENT_MODES.index(self.event_mode))
        return out


@engine_jit(inline="always")
def step_settings(options):
    """What the step loop reads of the packed ``options``: ``(rtol, atol, min_step, max_step,
    max_steps, event_tol, state_bound)``."""
    return (options[OPT_RTOL], options[OPT_ATOL], options[OPT_MIN_STEP], options[OPT_MAX_STEP],
            options[OPT_MAX_STEPS], options[OPT_EVENT_TOL], options[OPT_STATE_BOUND])


@engine_jit(inline="always")
def marks_events(options):
    """Whether the packed ``options`` mark crossings instead of landing on them."""
    return options[OPT_EVENT_MODE] != 0.0


def check_options(options) -> IntegratorOptions:
    """``options``, or the defaults for ``None``; ``ValueError`` for anything else."""
    if options is None:
        return IntegratorOptions()
    if not isinstance(options, IntegratorOptions):
        raise ValueError(f"`options` must be an IntegratorOptions or None, got {options!r}")
    return options
