"""Classification of one sweep point's steady motion: periodic (period n), quasi-periodic, chaotic.

Two independent pieces of evidence are combined, in this order:

1. **Period from the stroboscopic Poincare samples.** ``s_i`` (i = 0..N-1) are the samples of one or
   more coordinates taken once per mesh period ``T = 2 pi / Omega`` after the transient. The motion is
   period-n (n mesh periods) when, for the *smallest* n in 1..min(max_period, N // 2),

       max_i |s_{i+n} - s_i| <= period_rtol * amplitude      for all i = 0..N-n-1 and every coordinate,

   where ``amplitude`` is the size of the motion (the sweep passes the largest |relative mesh
   displacement| or the peak-to-peak of X5, whichever is larger; never smaller than ``tiny``).
   The sweep passes the samples of the relative mesh displacement D only: D obeys a closed
   one-degree-of-freedom equation, and the axial coordinates that X5 also contains are slaved to
   it through a linear damped subsystem, so D is period-n exactly when the attractor is, without
   waiting for the slow axial decay exp(-xi11 tau) to die out of X5.
   Requiring N >= 2n means every claimed period has been seen to repeat at least once on every
   sample. A tolerance relative to the amplitude makes the test independent of the scale of the
   response; 1e-3 sits far above the integrator's error (rtol 1e-9) and far below the spread of a
   quasi-periodic or chaotic section, and leaves room for the slow decay of the transient near a
   bifurcation, where the Floquet multiplier approaches 1.

2. **Largest Lyapunov exponent** ``lle`` with its standard error ``lle_err`` (block averages).
   In this model four of the six exponents are fixed by the linear axial subsystem: for
   under-damped axial modes they are -xi11, -xi11, -xi22, -xi22 = -0.02 for the paper case. So a
   periodic motion has ``lle`` close to -0.02 (the axial level, not the torsional Floquet exponent,
   unless the latter is closer to zero), a quasi-periodic motion has ``lle = 0`` and a chaotic one
   ``lle > 0``. A non-periodic point is

   * **chaotic** if ``lle > zero_band`` and ``lle - sigma_factor * lle_err > 0``;
   * **quasi-periodic** if ``|lle| <= zero_band`` and ``lle_err <= zero_band``;
   * **unresolved** otherwise: e.g. no period up to ``max_period`` but ``lle`` clearly negative
     (a longer period or an unfinished transient), or an exponent too uncertain to decide.

   ``zero_band = 0.005`` is a quarter of the gap between 0 and the axial level -0.02, so a periodic
   motion's exponent cannot fall into it unless its torsional Floquet exponent is within 0.005 of
   zero (right at a bifurcation), and it is larger than the finite-time bias of a neutral exponent
   (O(1/T) for an averaging time T of several hundred time units).

A point whose integration failed is class ``failed``, period 0, whatever its samples say.

References: Parker & Chua, *Practical Numerical Algorithms for Chaotic Systems* (1989), ch. 6
(stroboscopic sections, period identification); Benettin et al., Meccanica 15 (1980) (exponents).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from replicate.settings.defaults import case_defaults, known_settings

#: The motion classes, in the order figures and tables list them.
MOTION_CLASSES = ("periodic", "quasi-periodic", "chaotic", "unresolved", "failed")


@dataclass(frozen=True)
class ClassificationThresholds:
    """Thresholds of :func:`classify_motion` (see the module docstring for the reasoning).

    The case settings have no defaults here: they are those of the case schema
    (``sweep.classification`` in ``workflow/schemas/case.schema.yaml``), which :meth:`from_mapping`
    fills in. ``tiny`` is not a case setting: the floor below which an amplitude counts as zero.
    """

    max_period: int
    period_rtol: float
    zero_band: float
    sigma_factor: float
    tiny: float = 1e-12

    def __post_init__(self):
        if not (isinstance(self.max_period, (int, np.integer)) and self.max_period >= 1):
            raise ValueError(f"`max_period` must be an integer >= 1, got {self.max_period!r}")
        for name in ("period_rtol", "zero_band", "sigma_factor", "tiny"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"`{name}` must be a finite number > 0, got {value!r}")

    @classmethod
    def from_mapping(cls, settings: Mapping | None) -> "ClassificationThresholds":
        """Build from a settings mapping (e.g. the case file's ``sweep.classification``); the
        keys it does not set take the case schema's defaults."""
        given = known_settings(cls, settings, "`classification`")
        return cls(**{**case_defaults("sweep.classification"), **given})


def _as_samples(poincare) -> np.ndarray:
    samples = np.asarray(poincare, dtype=float)
    if samples.ndim == 1:
        samples = samples[:, None]
    if samples.ndim != 2:
        raise ValueError(
            f"`poincare` must be a 1-D sequence or an (N, m) array of samples, got shape {samples.shape}"
        )
    if not np.all(np.isfinite(samples)):
        raise ValueError("`poincare` must contain only finite numbers")
    return samples


def detect_period(
    poincare, amplitude: float, max_period: int = 64, period_rtol: float = 1e-3, tiny: float = 1e-12
) -> int:
    """The smallest n <= min(max_period, N // 2) such that the samples repeat after n; 0 if none.

    ``poincare``: N stroboscopic samples, a 1-D sequence or an (N, m) array (m coordinates, all of
    which must repeat). ``amplitude``: the size of the motion the tolerance is relative to.
    """
    samples = _as_samples(poincare)
    if not (np.isfinite(amplitude) and amplitude >= 0):
        raise ValueError(f"`amplitude` must be a finite number >= 0, got {amplitude!r}")
    if not (isinstance(max_period, (int, np.integer)) and max_period >= 1):
        raise ValueError(f"`max_period` must be an integer >= 1, got {max_period!r}")
    tolerance = period_rtol * max(float(amplitude), tiny)
    n_samples = samples.shape[0]
    for n in range(1, min(int(max_period), n_samples // 2) + 1):
        if np.max(np.abs(samples[n:] - samples[:-n])) <= tolerance:
            return n
    return 0


def classify_lyapunov(lle: float, lle_err: float, thresholds: ClassificationThresholds) -> str:
    """Class of a motion without a detected period, from its largest exponent and uncertainty."""
    if not (np.isfinite(lle) and np.isfinite(lle_err) and lle_err >= 0):
        return "unresolved"
    if lle > thresholds.zero_band and lle - thresholds.sigma_factor * lle_err > 0:
        return "chaotic"
    if abs(lle) <= thresholds.zero_band and lle_err <= thresholds.zero_band:
        return "quasi-periodic"
    return "unresolved"


def classify_motion(
    poincare,
    amplitude: float,
    lle: float,
    lle_err: float,
    thresholds: ClassificationThresholds | None = None,
    failed: bool = False,
) -> tuple[str, int]:
    """``(motion_class, period)`` of one point; ``period`` is 0 unless the class is periodic."""
    thresholds = thresholds or ClassificationThresholds.from_mapping({})
    if failed:
        return "failed", 0
    period = detect_period(
        poincare, amplitude, thresholds.max_period, thresholds.period_rtol, thresholds.tiny
    )
    if period:
        return "periodic", period
    return classify_lyapunov(lle, lle_err, thresholds), 0

