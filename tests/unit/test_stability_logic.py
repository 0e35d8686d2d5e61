"""Stability and bifurcation logic by behaviour, on a forced linear system whose Floquet
multipliers are known in closed form
(:func:`replicate.physics.reference_systems.floquet_normal_form`).

Over one forcing period ``T = 2 pi / Omega`` its monodromy is ``R(nu T) diag(exp(l1 T),
exp(l2 T))`` with ``l1 = g (Omega - Omega_c)``: with ``detuning = 0`` a complex pair of modulus
``exp(l1 T)`` that leaves the unit circle exactly at ``Omega_c`` (a Neimark-Sacker point, which
the gear model's damped planar mesh map cannot have), with ``half_turns = 1`` a real multiplier
``-exp(l1 T)`` through -1 at ``Omega_c`` (a period doubling). Every expected number below comes
from these formulas: where the crossing is, the critical multiplier, and which side is stable
(inside the unit circle for ``Omega < Omega_c`` when ``g > 0``). The branches are continued and
their bifurcations detected by the same code the gear analysis runs
(:class:`~replicate.analysis.orbits.continuation.Continuation`,
:func:`~replicate.analysis.orbits.bifurcations.detect`).
The S-shaped branch of a hardening resonance, through the gear analysis itself, is in
``test_continuation.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from replicate.analysis.orbits.bifurcations import NEIMARK_SACKER, PERIOD_DOUBLING, detect
from replicate.analysis.orbits.continuation import Branch, Continuation, ContinuationSettings
from replicate.analysis.orbits.floquet import is_stable, multipliers
from replicate.ode import IntegratorOptions
from replicate.physics.reference_systems import floquet_normal_form, floquet_normal_form_monodromy

OPTIONS = IntegratorOptions(rtol=1e-11, atol=1e-13)
OMEGA_C, GROWTH, ROTATION, FORCING = 1.0, 0.1, 0.3, 0.5
#: the pair (detuning 0, a rotation) and the doubling (a half turn per period, second multiplier
#: -exp((l1 - 1) T) far inside the circle)
TORUS = dict(growth=GROWTH, omega_c=OMEGA_C, detuning=0.0, rotation=ROTATION, half_turns=0)
DOUBLING = dict(growth=GROWTH, omega_c=OMEGA_C, detuning=-1.0, rotation=0.0, half_turns=1)


def field_at(shape):
    return lambda omega: floquet_normal_form(**shape, forcing=FORCING, omega=omega)


def continuation(shape, omega_min=0.9, omega_max=1.1):
    settings = ContinuationSettings(omega_min=omega_min, omega_max=omega_max, ds=0.02,
                                    ds_min=1e-5, max_omega_step=0.01, max_points=200, tol=1e-10,
                                    options=OPTIONS)
    return Continuation(field_at(shape), 1, settings)


def omega_of_modulus(modulus: float) -> float:
    """Where the pair's modulus exp(g (Omega - Omega_c) 2 pi / Omega) equals ``modulus``."""
    rate = GROWTH * 2.0 * math.pi
    return rate * OMEGA_C / (rate - math.log(modulus))


def constructed_branch(shape, omegas) -> tuple[Branch, Continuation]:
    """The orbits at the given frequencies, corrected at fixed Omega, as one branch."""
    cont = continuation(shape, min(omegas) - 0.05, max(omegas) + 0.05)
    points = [cont.start(np.zeros(2), omega, 1.0) for omega in omegas]
    assert all(p is not None for p in points)
    return Branch(1, points), cont


@pytest.mark.parametrize("shape", [TORUS, DOUBLING], ids=["pair", "doubling"])
def test_monodromy_of_the_constructed_system_is_the_closed_form(shape):
    branch, _ = constructed_branch(shape, [0.95, 1.05])
    for point in branch.points:
        exact = floquet_normal_form_monodromy(**shape, omega=point.omega)
        np.testing.assert_allclose(point.monodromy, exact, atol=1e-9)
        # the stability rule: inside the unit circle exactly below Omega_c (g > 0)
        assert is_stable(multipliers(point.monodromy)) == (point.omega < OMEGA_C)


def only_bifurcation(shape, kind):
    """The one bifurcation point of the branch continued from Omega = 0.9 past 1.1, of ``kind``,
    located at Omega_c."""
    cont = continuation(shape)
    branch = cont.run(cont.start(np.zeros(2), 0.9, 1.0))
    assert branch.points[-1].omega > 1.1, branch.message
    found = detect(branch, cont)
    assert [bp.kind for bp in found] == [kind], [(bp.kind, bp.omega) for bp in found]
    assert found[0].located and abs(found[0].omega - OMEGA_C) < 1e-6, found[0].omega
    return found[0]


def test_a_complex_pair_through_the_unit_circle_is_a_neimark_sacker_point():
    ns = only_bifurcation(TORUS, NEIMARK_SACKER)
    # the critical pair exp(+/- i rotation T_c) on the unit circle
    angle = ROTATION * 2.0 * math.pi / OMEGA_C
    assert abs(abs(ns.multiplier) - 1.0) < 1e-6, ns.multiplier
    assert abs(abs(np.angle(ns.multiplier)) - angle) < 1e-6, ns.multiplier
    # inside the circle below Omega_c, outside above: the sides in the branch's (arclength) order
    assert (ns.stable_before, ns.stable_after) == (True, False)


#: moduli of the pair at the points of the constructed branches: a pair that reaches the unit
#: circle to within DELTA but does not cross it is no Neimark-Sacker point, one that crosses it
#: between 1 - DELTA and 1 + DELTA is
DELTA = 1e-5
BRANCHES = {
    "inside": ([0.9, 0.99, 0.999, 1.0 - DELTA], 0),
    "outside": ([1.0 + DELTA, 1.001, 1.01, 1.1], 0),
    "crossing": ([0.9, 0.999, 1.0 - DELTA, 1.0 + DELTA, 1.001, 1.1], 1),
}


@pytest.mark.parametrize("name", sorted(BRANCHES))
def test_the_neimark_sacker_test_is_the_unit_circle_itself(name):
    moduli, expected = BRANCHES[name]
    branch, cont = constructed_branch(TORUS, [omega_of_modulus(m) for m in moduli])
    for point, m in zip(branch.points, moduli):
        assert abs(abs(multipliers(point.monodromy)[0]) - m) < 1e-9
    found = [bp for bp in detect(branch, cont) if bp.kind == NEIMARK_SACKER]
    assert len(found) == expected, [(bp.omega, abs(bp.multiplier)) for bp in found]
    if expected:
        assert abs(found[0].omega - OMEGA_C) < 1e-6 and abs(abs(found[0].multiplier) - 1) < 1e-6


@pytest.mark.parametrize("growth, sides", [(GROWTH, (True, False)), (-GROWTH, (False, True))],
                         ids=["losing", "gaining"])
def test_a_multiplier_through_minus_one_is_a_doubling_with_its_sides(growth, sides):
    pd_ = only_bifurcation({**DOUBLING, "growth": growth}, PERIOD_DOUBLING)
    assert abs(pd_.multiplier - (-1.0)) < 1e-6, pd_.multiplier
    # g > 0: -exp(l1 T) inside the circle below Omega_c, so stable before, unstable after (the
    # branch runs up in Omega); g < 0 the other way round
    assert (pd_.stable_before, pd_.stable_after) == sides


#: where the multiplier -exp(l1 T) of the constructed doubling passes through -1 twice: l1 =
#: GROWTH q(Omega) with q = (Omega - 0.97)(1.03 - Omega), outside the circle between them
TWICE = (0.97, 1.03)


def twice_through_minus_one(omega):
    q = (omega - TWICE[0]) * (TWICE[1] - omega)
    return floquet_normal_form(**{**DOUBLING, "omega_c": omega - q}, forcing=FORCING,
                               omega=omega)


def test_two_doublings_inside_one_step_are_found_between_the_points_that_locate_a_grazing():
    """-1 crossed twice between two branch points leaves det(M + I) with one sign at both, so
    the step shows no doubling; a grazing located between them (here a contact count that
    changes at Omega = 1, standing in for an orbit's) splits the step, and on either part the
    sign differs: both doublings are found, where the closed form puts them."""
    settings = ContinuationSettings(omega_min=0.9, omega_max=1.1, ds=0.02, ds_min=1e-5,
                                    max_omega_step=0.01, max_points=200, tol=1e-10,
                                    options=OPTIONS)
    cont = Continuation(twice_through_minus_one, 1, settings)
    points = [cont.start(np.zeros(2), omega, 1.0) for omega in (0.95, 1.05)]
    assert all(p is not None for p in points)
    branch = Branch(1, points)

    def crossings(point):
        return (2 if point.omega > 1.0 else 0), 0

    assert [bp.kind for bp in detect(branch, cont)] == []
    found = detect(branch, cont, crossings)
    doublings = sorted(bp.omega for bp in found if bp.kind == PERIOD_DOUBLING)
    assert len(doublings) == 2, [(bp.kind, bp.omega) for bp in found]
    np.testing.assert_allclose(doublings, TWICE, atol=1e-6)
    assert [bp.kind for bp in found if bp.kind != PERIOD_DOUBLING] == ["grazing"]
