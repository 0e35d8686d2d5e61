"""Fixed-step RK4: the classical 4-stage method on a uniform grid, with no event location (its
order drops to 2 at kinks); it exists for comparison and benchmarks. Its step loop works only in
buffers allocated before the loop (no heap allocation per step)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from replicate.ode.cache import compiled, engine_jit
from replicate.ode.contract import (
    F8,
    FUNCTION_VALUES_TYPE,
    I8,
    INDEX_VECTOR,
    MATRIX,
    STATUS_NONFINITE,
    STATUS_STATE_BOUND,
    STATUS_SUCCESS,
    VECTOR,
    IntegrationResult,
    VectorField,
    check_count,
    check_state,
    function_values,
    require,
    status_message,
)

# Layout of the kernel's integer outputs.
RK4_STATUS = 0
RK4_STEPS = 1
RK4_SAMPLES = 2
N_RK4_STATS = 3


#: The gear model's state length: the kernel runs a copy of its step loop with this length as a
#: compile-time constant (what made the benchmark's inlined loop 7-8 ns per step faster than
#: the same loop with the length read at run time): 0.92-0.93x the time per step, the same
#: bits (benchmarks/README.md).
UNROLLED_LENGTH = 6


@engine_jit(inline="always")
def _rk4_steps(rhs, n, p, y, k1, k2, k3, k4, tmp, t0, step, n_steps, steps_per_sample, bound,
               out_samples):
    """``n_steps`` RK4 steps of ``y`` in place; ``(status, steps done, samples written)``."""
    half = 0.5 * step
    sixth = step / 6.0
    countdown = steps_per_sample
    written = 0
    status = STATUS_SUCCESS
    done = 0
    for i in range(n_steps):
        t = t0 + i * step
        rhs(t, y, p, k1)
        for j in range(n):
            tmp[j] = y[j] + half * k1[j]
        rhs(t + half, tmp, p, k2)
        for j in range(n):
            tmp[j] = y[j] + half * k2[j]
        rhs(t + half, tmp, p, k3)
        for j in range(n):
            tmp[j] = y[j] + step * k3[j]
        rhs(t + step, tmp, p, k4)
        for j in range(n):
            y[j] += sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        done = i + 1
        countdown -= 1
        if countdown == 0:
            countdown = steps_per_sample
            # non-finite values propagate, so checking at the samples is enough
            bad = False
            for j in range(n):
                if not math.isfinite(y[j]):
                    status = STATUS_NONFINITE
                    bad = True
                elif abs(y[j]) > bound:
                    status = STATUS_STATE_BOUND
                    bad = True
            if bad:
                break
            if written < out_samples.shape[0]:
                for j in range(n):
                    out_samples[written, j] = y[j]
                written += 1
    return status, done, written


def _rk4_kernel(functions, p, y0, t0, step, n_steps, steps_per_sample, bound, out_samples,
                out_state, out_int):
    rhs = functions[0][0]
    n = y0.shape[0]
    y = y0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    if n == UNROLLED_LENGTH:
        status, done, written = _rk4_steps(rhs, UNROLLED_LENGTH, p, y, k1, k2, k3, k4, tmp, t0,
                                           step, n_steps, steps_per_sample, bound, out_samples)
    else:
        status, done, written = _rk4_steps(rhs, n, p, y, k1, k2, k3, k4, tmp, t0, step, n_steps,
                                           steps_per_sample, bound, out_samples)
    if status == STATUS_SUCCESS:
        for j in range(n):
            if not math.isfinite(y[j]):
                status = STATUS_NONFINITE
    for j in range(n):
        out_state[j] = y[j]
    out_int[RK4_STATUS] = status
    out_int[RK4_STEPS] = done
    out_int[RK4_SAMPLES] = written
    return status


_RK4_SIGNATURE = I8(FUNCTION_VALUES_TYPE, VECTOR, VECTOR, F8, F8, I8, I8, F8, MATRIX, VECTOR,
                    INDEX_VECTOR)
#: Getter of the compiled kernel behind :func:`integrate_rk4`.
rk4_kernel = compiled(_rk4_kernel, _RK4_SIGNATURE)


@dataclass(frozen=True)
class FixedStepTrajectory(IntegrationResult):
    """Result of :func:`integrate_rk4`: samples every ``steps_per_sample`` steps."""

    n_samples: int
    n_steps: int


def integrate_rk4(
    field_: VectorField,
    y0,
    *,
    step: float,
    n_steps: int,
    steps_per_sample: int = 1,
    t0: float = 0.0,
    state_bound: float = 1e8,
) -> FixedStepTrajectory:
    """Classical RK4 with a fixed ``step`` for ``n_steps`` steps from ``t0`` (no events).

    The state is sampled after every ``steps_per_sample`` steps, at ``t0 + i step`` (i the step
    count). Choose ``step = period / m`` to land on the period multiples.
    """
    require(step, "step", lambda v: 0.0 < v < math.inf, "> 0 and finite")
    n_steps = check_count(n_steps, "n_steps", 0)
    every = check_count(steps_per_sample, "steps_per_sample", 1)
    require(t0, "t0", math.isfinite, "finite")
    require(state_bound, "state_bound", lambda v: v > 0.0, "> 0")
    y = check_state(field_, y0)
    n_samples = n_steps // every
    samples = np.full((n_samples, field_.n_state), np.nan)
    state = np.empty(field_.n_state)
    out_int = np.zeros(N_RK4_STATS, dtype=np.int64)
    status = rk4_kernel()(function_values(field_), field_.params, y, float(t0), float(step),
                          n_steps, every, float(state_bound), samples, state, out_int)
    done = int(out_int[RK4_STEPS])
    t_final = float(t0) + done * float(step)
    idx = np.arange(1, n_samples + 1, dtype=np.float64) * every
    return FixedStepTrajectory(
        status=int(status),
        message=status_message(status, t_final),
        t_final=t_final,
        final_state=state,
        sample_times=float(t0) + idx * float(step),
        samples=samples,
        n_samples=int(out_int[RK4_SAMPLES]),
        n_steps=done,
    )
