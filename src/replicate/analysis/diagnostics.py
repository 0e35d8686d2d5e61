"""The steady-state window behind a diagnostics figure: a sweep point's attractor recorded over
many mesh periods from the point's final state (uniform samples and the stroboscopic Poincare
section), and the amplitude spectrum of its X5. Computation only: the figure is
:mod:`replicate.figures.diagnostics`; :func:`replicate.study.pipeline.diagnostics_figures` joins
the two for a job.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

#: Poincare samples (mesh periods) per figure: a closed curve or a cloud needs hundreds of points
SECTION_PERIODS = 1000
#: samples per mesh period of the time history and the spectrum (Nyquist frequency 32 Omega)
SAMPLES_PER_PERIOD = 64


@dataclass(frozen=True)
class Trajectory:
    """A recorded steady-state window: uniform samples and the stroboscopic section."""

    tau: np.ndarray
    x5: np.ndarray
    x6: np.ndarray
    section_x5: np.ndarray
    section_x6: np.ndarray
    samples_per_period: int


def amplitude_spectrum(x: np.ndarray, samples_per_period: int) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of ``x`` (Hann window, mean removed), frequencies in units of
    the mesh frequency: a sample spacing of T / samples_per_period puts the mesh frequency at 1.

    Amplitudes are scaled so that a pure cosine of amplitude a on an exact bin reads a.
    """
    x = np.asarray(x, dtype=float)
    if x.size < 4:
        raise ValueError(f"`x` must have at least 4 samples, got {x.size}")
    # periodic Hann window: exact amplitude for a sinusoid on a bin (the symmetric one is not)
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(x.size) / x.size)
    spectrum = np.fft.rfft((x - x.mean()) * window)
    amplitude = 2.0 * np.abs(spectrum) / window.sum()
    freq = np.fft.rfftfreq(x.size, d=1.0 / samples_per_period)
    return freq, amplitude


def simulate_window(
    case,
    system: str,
    omega: float,
    initial_state,
    *,
    section_periods: int = 1000,
    samples_per_period: int = 64,
    integrator: Mapping,
    fit_results=None,
) -> tuple[Trajectory | None, str]:
    """Record ``section_periods`` mesh periods from ``initial_state`` at time 0.

    ``integrator``: ``rtol``, ``atol`` (those of the sweep resolution the point comes from),
    ``method`` and ``state_bound`` (``resolutions.<r>.diagnostics``); no default here: they are
    the workflow settings schema's.

    ``initial_state`` is a sweep point's ``final_state``: the state at the end of its record, a
    whole number of mesh periods after its start, so the forcing phase at time 0 is the same and
    the window continues that point's attractor with no further transient. Returns the trajectory
    and '' or, on numerical failure, None and the integrator's message.
    """
    from replicate.ode import IntegratorOptions, integrate_periods
    from replicate.physics.model import gear_model

    field_ = gear_model(case, system, omega, fit_results=fit_results)
    run = integrate_periods(
        field_,
        np.asarray(initial_state, dtype=float),
        n_transient=0,
        n_record=int(section_periods),
        samples_per_period=int(samples_per_period),
        options=IntegratorOptions(rtol=float(integrator["rtol"]), atol=float(integrator["atol"]),
                                  method=str(integrator["method"]),
                                  state_bound=float(integrator["state_bound"])),
    )
    if not run.ok:
        return None, run.message
    section = run.poincare
    return (
        Trajectory(
            tau=run.sample_times,
            x5=run.samples[:, 4],
            x6=run.samples[:, 5],
            section_x5=section[:, 4],
            section_x6=section[:, 5],
            samples_per_period=int(samples_per_period),
        ),
        "",
    )
