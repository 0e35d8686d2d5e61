"""Bifurcation curves in two parameters (src/replicate/analysis/orbits/two_parameter.py), each
against an independent reference:

* the hardening Duffing oscillator ``x'' + delta x' + x + gamma x^3 = F cos(Omega t)``: its fold
  curve in (Omega, F), traced from a fold the one-parameter continuation located, turns at a
  cusp which first-order harmonic balance places in closed form
  (:func:`replicate.physics.reference_systems.duffing_cusp_harmonic_balance`); harmonic balance's
  error shrinks with the damping (the cusp's amplitude, so its nonlinearity, scales with ``delta``),
  and the one-parameter continuation finds no fold just below the located cusp's F and two just
  above it;
* the fold curve crosses the line F of the one-parameter run at both of its located folds;
* the dead-zone gear oscillator in contact, ``x'' + 2 zeta x' + x - b = f_m + f_a cos(Omega t)``:
  its orbit's minimum touches ``x = b`` where ``f_a = f_m sqrt((1 - Omega^2)^2 + (2 zeta
  Omega)^2)``, the grazing curve in (Omega, f_a) in closed form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from replicate.analysis.orbits.bifurcations import FOLD, detect
from replicate.analysis.orbits.continuation import Continuation, ContinuationSettings
from replicate.analysis.orbits.shooting import ShootingSettings, find_periodic_orbit
from replicate.analysis.orbits.two_parameter import (
    CurveContinuation,
    CurveSettings,
    GrazingCurve,
    MultiplierCurve,
    TwoParameterFamily,
    crossings_of,
    cusps,
)
from replicate.ode import IntegratorOptions
from replicate.physics.reference_systems import (
    duffing_cusp_harmonic_balance,
    forced_duffing,
    gear_oscillator,
)

#: the numerics of these tests, stated here (not the workflow's settings)
_OPTIONS = IntegratorOptions(rtol=1e-10, atol=1e-12, state_bound=1e3, max_steps=1_000_000)
_SHOOTING = ShootingSettings(tol=1e-9, options=_OPTIONS)
_GAMMA = 0.05


def _duffing_folds(delta, forcing):
    """The folds the one-parameter continuation locates on the primary resonance at ``forcing``."""
    settings = ContinuationSettings(omega_min=0.5, omega_max=2.0, ds=0.02, ds_min=1e-6,
                                    max_omega_step=0.01, max_points=3000, tol=1e-9,
                                    options=_OPTIONS)
    cont = Continuation(lambda w: forced_duffing(delta, _GAMMA, forcing, w), 1, settings)
    orbit = find_periodic_orbit(forced_duffing(delta, _GAMMA, forcing, 0.5), [forcing / 0.75, 0.0],
                                1, settings=_SHOOTING)
    branch = cont.run(cont.start(orbit.state, 0.5, 1.0))
    return [bp for bp in detect(branch, cont) if bp.kind == FOLD]


def _duffing_fold_curve(delta, forcing):
    folds = _duffing_folds(delta, forcing)
    assert len(folds) == 2
    fc = duffing_cusp_harmonic_balance(delta, _GAMMA)[1]
    family = TwoParameterFamily(lambda w, f: forced_duffing(delta, _GAMMA, f, w), 1, _OPTIONS)
    bp = folds[0]
    orbit = find_periodic_orbit(forced_duffing(delta, _GAMMA, forcing, bp.omega), bp.state, 1,
                                settings=_SHOOTING)
    system = MultiplierCurve(family, 2, 1.0, orbit.monodromy)
    cont = CurveContinuation(system, CurveSettings(box=(0.5, 2.0, 0.3 * fc, 3.0 * fc),
                                                   max_parameter_step=(0.01, 0.01 * fc), tol=1e-9))
    first = cont.start(np.append(bp.state, [bp.omega, forcing]), fixed=3)
    assert first is not None
    return folds, cont, cont.trace(first, "fold", 1)


@pytest.fixture(scope="module")
def duffing_curve():
    delta = 0.1
    forcing = 2.0 * duffing_cusp_harmonic_balance(delta, _GAMMA)[1]
    return (delta, forcing) + _duffing_fold_curve(delta, forcing)


def test_duffing_fold_curve_has_the_harmonic_balance_cusp(duffing_curve):
    delta, forcing, _, cont, curve = duffing_curve
    found = cusps(cont, curve)
    assert len(found) == 1 and found[0].located
    omega_hb, f_hb = duffing_cusp_harmonic_balance(delta, _GAMMA)
    assert abs(found[0].omega - omega_hb) < 1e-3
    assert abs(found[0].alpha / f_hb - 1.0) < 1e-2
    # the one-parameter analysis, run independently on either side of the located cusp
    assert len(_duffing_folds(delta, found[0].alpha * 0.98)) == 0
    assert len(_duffing_folds(delta, found[0].alpha * 1.02)) == 2


def test_harmonic_balance_error_of_the_cusp_shrinks_with_the_damping(duffing_curve):
    delta, _, _, cont, curve = duffing_curve
    errors = []
    for d, (c, cv) in ((delta, (cont, curve)),
                       (delta / 2, _duffing_fold_curve(
                           delta / 2, 2.0 * duffing_cusp_harmonic_balance(delta / 2, _GAMMA)[1])[1:])):
        cusp, = cusps(c, cv)
        f_hb = duffing_cusp_harmonic_balance(d, _GAMMA)[1]
        errors.append(abs(cusp.alpha / f_hb - 1.0))
    assert errors[1] < 0.75 * errors[0]


def test_the_fold_curve_crosses_the_one_parameter_run_at_its_located_folds(duffing_curve):
    _, forcing, folds, cont, curve = duffing_curve
    crossings = sorted(p.omega for p in crossings_of(cont, curve, forcing))
    assert len(crossings) == 2
    assert np.allclose(crossings, sorted(bp.omega for bp in folds), atol=1e-6, rtol=0)


def test_grazing_curve_of_the_gear_oscillator_in_contact_is_the_closed_form():
    zeta, f_m, b = 0.05, 0.4, 1.0
    closed = lambda w: f_m * math.sqrt((1 - w**2) ** 2 + (2 * zeta * w) ** 2)  # noqa: E731
    family = TwoParameterFamily(lambda w, f: gear_oscillator(zeta, f_m, f, w, b), 1, _OPTIONS)
    omega = 0.6
    f_a = closed(omega)
    # the steady state in contact: x = b + f_m + A cos(Omega t - theta), its minimum at Omega t =
    # theta + pi
    theta = math.atan2(2 * zeta * omega, 1 - omega**2)
    amplitude = f_a / math.sqrt((1 - omega**2) ** 2 + (2 * zeta * omega) ** 2)
    u = np.array([b + f_m + amplitude * math.cos(theta), amplitude * omega * math.sin(theta)])
    t_min = (theta + math.pi) / omega
    system = GrazingCurve(family, 2, b)
    cont = CurveContinuation(system, CurveSettings(box=(0.3, 0.95, 0.01, 1.0),
                                                   max_parameter_step=(0.01, 0.01), tol=1e-9))
    first = cont.start(np.array([u[0], u[1], omega, f_a * 1.001, t_min]), fixed=2)
    assert first is not None
    curve = cont.trace(first, "grazing", 1, b)
    omegas = np.array([p.omega for p in curve.points])
    assert omegas.min() < 0.31 and omegas.max() > 0.94
    gaps = [abs(p.alpha - closed(p.omega)) for p in curve.points]
    assert max(gaps) < 1e-7
