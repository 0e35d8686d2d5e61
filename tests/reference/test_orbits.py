"""Periodic orbits, continuation and bifurcations (src/replicate/analysis/orbits/), each against an
independent reference:

* the linear regime (System A never leaving contact, constant stiffness): orbit and all six
  multipliers against the closed-form forced response and ``exp(lambda_i T)``, the lambda_i the
  eigenvalues of the paper's dimensional equations in contact (numpy, built here);
* the structure shortcut (2 mesh + 4 closed-form axial multipliers) against the 6x6 monodromy of
  the general 6-state path, on nonlinear orbits of both systems;
* Liouville: the product of the six multipliers against ``exp(div n T)`` on continued points;
* a hardening Duffing oscillator (written here, not the gear model): folds of the continued
  primary resonance against the jumps of brute-force up/down sweeps, and the branch against the
  harmonic-balance amplitude where that approximation is accurate;
* bad input: no convergence and a state bound end with a status, never an exception.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from replicate._numba import jit
from replicate.analysis.lyapunov import tangent_map
from replicate.analysis.orbits.bifurcations import FOLD, detect
from replicate.analysis.orbits.continuation import (Branch, BranchPoint, Continuation,
                                                    ContinuationSettings)
from replicate.analysis.orbits.floquet import gear_multipliers, multipliers
from replicate.analysis.orbits.grazing import locate_grazing, nearest_extremum, orbit_extrema
from replicate.analysis.orbits.shooting import (ORBIT_CONVERGED, ShootingSettings,
                                                find_periodic_orbit)
from replicate.analysis.orbits.tracing import (
    BranchHit,
    GearOrbitStudy,
    OrbitStudySettings,
    TracedBranch,
    attractors_at,
    settling_periods,
)
from replicate.ode import IntegratorOptions, VectorField, integrate_periods
from replicate.physics import model
from replicate.physics.case_loading import load_case
from test_model import DimensionalGear, pl_reference
from test_model_validation import linear_contact_matrices


#: The numerics of the tests on oscillators other than the gear model (Duffing, the linear
#: regime): stated here, not taken from the workflow's continuation settings.
_OPTIONS = IntegratorOptions(rtol=1e-10, atol=1e-12, state_bound=1e3, max_steps=1_000_000)
_SHOOTING = ShootingSettings(tol=1e-9, options=_OPTIONS)


def _branch_settings(**given) -> ContinuationSettings:
    return ContinuationSettings(**{"ds": 0.02, "ds_min": 1e-7, "max_points": 4000, "tol": 1e-8,
                                   "options": _OPTIONS, **given})


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / "data" / "cases" / "paper.yaml")


def _at(field_: VectorField, p, omega):
    return dataclasses.replace(field_, params=model.with_omega(p, omega),
                               period=model.mesh_period(omega))


def _assert_same_multipliers(got, expected, atol):
    """Equal as multisets (greedy nearest matching; repeated axial pairs are allowed)."""
    left = list(np.asarray(got, dtype=complex))
    assert len(left) == len(expected)
    for value in np.asarray(expected, dtype=complex):
        k = int(np.argmin([abs(v - value) for v in left]))
        assert abs(left[k] - value) <= atol, (got, expected)
        left.pop(k)


# -- linear regime -----------------------------------------------------------------------------


def _linear_response(p, omega):
    """(D, D') at t = 0 of D'' + 2 xi D' + k33 (D - b) = f_m + e_a Omega^2 cos(Omega t)."""
    xi, k33 = p[model.I_XI33], p[model.I_K33]
    amp = p[model.I_EA] * omega**2 / (k33 - omega**2 + 2j * xi * omega)
    d0 = p[model.I_B] + p[model.I_FM] / k33
    return np.array([d0 + amp.real, (1j * omega * amp).real])


def _linear_contact_exponents(parameters) -> np.ndarray:
    """The six eigenvalues, per unit of non-dimensional time, of the paper's dimensional
    equations in contact with constant stiffness (``test_model_validation.linear_contact_matrices``,
    built from ``test_model.DimensionalGear``): numpy's eigenvalues of the first-order system,
    nothing of ``replicate.physics.model``'s closed forms (the axial pairs included)."""
    gear = DimensionalGear(parameters, 1.0, pl_reference(parameters["b"]))
    mass, damping, stiffness = linear_contact_matrices(gear)
    inverse = np.linalg.inv(mass)
    first_order = np.block([[np.zeros((3, 3)), np.eye(3)],
                            [-inverse @ stiffness, -inverse @ damping]])
    return np.linalg.eigvals(first_order) / gear.omega_n


def test_linear_regime_orbit_and_multipliers_match_closed_form(case):
    full = model.gear_model(case, "A", 0.5)
    p = full.params.copy()
    p[model.I_K] = 0.0  # constant stiffness: a linear oscillator while in contact
    p[model.I_EA] = 0.02  # small enough that |D - D*| << f_m: contact never lost
    mesh = dataclasses.replace(model.mesh_field_from(full), params=p)
    cont = Continuation(lambda om: _at(mesh, p, om), 1,
                        _branch_settings(omega_min=0.4, omega_max=0.8, max_omega_step=0.05,
                                         tol=1e-11,
                                         options=IntegratorOptions(rtol=1e-12, atol=1e-14)))
    first = cont.start(_linear_response(p, 0.4), 0.4, +1.0)
    branch = cont.run(first)
    assert len(branch.points) > 5
    exponents = _linear_contact_exponents(dict(case.parameters, k=0.0))
    # the mesh pair among them is the 1-DOF oscillator's D'' + 2 xi D' + k33 D = ..., in closed form
    xi, k33 = p[model.I_XI33], p[model.I_K33]
    lam = -xi + 1j * math.sqrt(k33 - xi**2)
    assert min(abs(exponents - lam)) < 1e-12 and min(abs(exponents - lam.conjugate())) < 1e-12
    for point in branch.points:
        if point.omega > 0.8:
            continue
        exact = _linear_response(p, point.omega)
        np.testing.assert_allclose(point.state, exact, rtol=0, atol=1e-8)
        period = model.mesh_period(point.omega)
        got = gear_multipliers(p, point.monodromy, period)
        _assert_same_multipliers(got, np.exp(exponents * period), 1e-8)


# -- structure: reduced path against the general 6-state path -----------------------------------


@pytest.mark.parametrize("system, omega", [("A", 1.6), ("A", 0.55), ("B", 1.6), ("B", 0.8)])
def test_mesh_and_axial_multipliers_equal_the_six_state_monodromy(case, system, omega):
    study = GearOrbitStudy(case, system, OrbitStudySettings.from_mapping({}), omega_range=(0.1, 3.0))
    mesh = study.mesh_field(omega)
    guess = integrate_periods(mesh, np.array([1.5, 0.0]), n_transient=300, n_record=1).final_state
    orbit = find_periodic_orbit(mesh, guess, 1, settings=study.shooting)
    assert orbit.status == ORBIT_CONVERGED
    from replicate.analysis.orbits.continuation import BranchPoint

    point = BranchPoint(omega, orbit.state, orbit.monodromy, np.zeros(3), 0)
    y6 = study.axial_periodic_state(point, 1)
    full = study.full_field(omega)
    # the general path as the reference, integrated tighter than the shooting (at the same
    # rtol 1e-10 its variational solution across System A's kinks is good to a few 1e-8 only)
    tight = IntegratorOptions(rtol=1e-12, atol=1e-14, state_bound=1e3, max_steps=10**6)
    tm = tangent_map(full, y6, duration=full.period, options=tight)
    assert tm.ok
    # the 6-state orbit is periodic too (the axial steady state is exact)
    np.testing.assert_allclose(tm.final_state, y6, rtol=0, atol=1e-8)
    six = multipliers(tm.matrix)
    reduced = gear_multipliers(full.params, orbit.monodromy, full.period)
    _assert_same_multipliers(six, reduced, 1e-8)


# -- Liouville ----------------------------------------------------------------------------------


@pytest.mark.parametrize("system", ["A", "B"])
def test_liouville_on_every_continued_point(case, system):
    study = GearOrbitStudy(case, system, OrbitStudySettings.from_mapping({}), omega_range=(0.4, 0.9))
    mesh = study.mesh_field(0.4)
    guess = integrate_periods(mesh, np.array([1.5, 0.0]), n_transient=300, n_record=1).final_state
    tb = study.trace(guess, 0.4, 1, "test")
    assert len(tb.branch.points) > 20
    div = model.divergence(study.p0)
    for point in tb.branch.points:
        period = model.mesh_period(point.omega)
        mu = gear_multipliers(study.p0, point.monodromy, period)
        assert abs(np.prod(mu).real / math.exp(div * period) - 1.0) < 1e-8
        # the mesh block alone: det M = exp(-2 xi33 T), the part the integration decides
        det = np.linalg.det(point.monodromy)
        assert abs(det / math.exp(-2.0 * study.p0[model.I_XI33] * period) - 1.0) < 1e-8


# -- Duffing: folds against brute-force jumps, branch against harmonic balance --------------------

ZETA, GAMMA, FORCE = 0.05, 0.1, 0.3


@jit
def duffing_rhs(t, y, p, dydt):
    dydt[0] = y[1]
    dydt[1] = -2.0 * p[1] * y[1] - y[0] - p[2] * y[0] ** 3 + p[3] * math.cos(p[0] * t)


@jit
def duffing_jac(t, y, p, jac):
    jac[0, 0] = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -1.0 - 3.0 * p[2] * y[0] ** 2
    jac[1, 1] = -2.0 * p[1]


def duffing(omega: float) -> VectorField:
    """x'' + 2 zeta x' + x + gamma x^3 = F cos(Omega t)."""
    return VectorField(rhs=duffing_rhs, jac=duffing_jac, n_state=2,
                       params=np.array([omega, ZETA, GAMMA, FORCE]),
                       period=2.0 * math.pi / omega, name="duffing")


def _hb_amplitudes(omega):
    """Real roots a > 0 of [(1 - W^2 + 3/4 g a^2)^2 + (2 z W)^2] a^2 = F^2 (cubic in a^2)."""
    c = 0.75 * GAMMA
    d = 1.0 - omega**2
    # (c s + d)^2 s + (2 z W)^2 s - F^2 = 0 with s = a^2
    coeffs = [c * c, 2 * c * d, d * d + (2 * ZETA * omega) ** 2, -FORCE**2]
    roots = np.roots(coeffs)
    return sorted(math.sqrt(r.real) for r in roots if abs(r.imag) < 1e-9 and r.real > 0)


def _amplitude(field_, y0):
    traj = integrate_periods(field_, y0, n_record=1, extremum_component=0)
    return traj.component_max, traj.final_state


def test_duffing_folds_match_sweep_jumps_and_harmonic_balance():
    grid = np.linspace(0.8, 2.2, 281)
    step = grid[1] - grid[0]
    amplitudes = {}
    for name, order in (("up", grid), ("down", grid[::-1])):
        y = np.array([0.0, 0.0])
        out = []
        for omega in order:
            traj = integrate_periods(duffing(omega), y, n_transient=150, n_record=1)
            y = traj.final_state
            out.append(_amplitude(duffing(omega), y)[0])
        amplitudes[name] = np.array(out) if name == "up" else np.array(out)[::-1]
    jumps = {}
    for name, amp in amplitudes.items():
        ratio = np.abs(np.diff(amp)) / amp[:-1]
        k = int(np.argmax(ratio))
        assert ratio[k] > 0.25  # a clear jump (smooth steps of the grid change it by < 5 %)
        jumps[name] = 0.5 * (grid[k] + grid[k + 1])
    cont = Continuation(duffing, 1, _branch_settings(omega_min=0.8, omega_max=2.2,
                                                     max_omega_step=0.01))
    y = integrate_periods(duffing(0.8), np.zeros(2), n_transient=200, n_record=1).final_state
    branch = cont.run(cont.start(y, 0.8, +1.0))
    folds = sorted(bp.omega for bp in detect(branch, cont) if bp.kind == FOLD)
    assert len(folds) == 2
    lower, upper = folds
    assert abs(jumps["up"] - upper) <= 2 * step  # the up sweep falls off the upper fold
    assert abs(jumps["down"] - lower) <= 2 * step  # the down sweep jumps up at the lower fold
    # harmonic balance is accurate where the amplitude is small: the non-resonant ends
    for point in branch.points:
        if point.omega > 2.0 or point.omega < 0.9:
            amp = _amplitude(duffing(point.omega), point.state)[0]
            hb = _hb_amplitudes(point.omega)
            assert min(abs(amp - a) / a for a in hb) < 0.02


# -- bad input ----------------------------------------------------------------------------------


def test_no_convergence_is_a_status():
    result = find_periodic_orbit(duffing(1.3), np.array([50.0, -80.0]), 1,
                                 settings=dataclasses.replace(_SHOOTING, max_iterations=1))
    assert result.status != ORBIT_CONVERGED
    assert result.message


def test_state_bound_ends_the_branch_with_a_status(case):
    settings = _branch_settings(omega_min=0.8, omega_max=2.2, max_omega_step=0.01,
                                options=IntegratorOptions(rtol=1e-10, atol=1e-12,
                                                          state_bound=1.5))
    cont = Continuation(duffing, 1, settings)
    y = integrate_periods(duffing(0.8), np.zeros(2), n_transient=200, n_record=1).final_state
    branch = cont.run(cont.start(y, 0.8, +1.0))
    assert branch.status == "corrector_failed"
    assert "Omega" in branch.message


# -- grazing: located against the closed-form linear response -------------------------------------


def test_grazing_is_located_where_the_linear_response_first_touches_the_backlash(case):
    """System A with constant stiffness is linear while in contact: D = D* + Re(A e^(i Omega t)),
    D* = b + f_m/k33. Its minimum touches D = +b when |A(Omega)| = f_m/k33; below that frequency
    the orbit never crosses the boundary, above it crosses twice per period. The crossing count
    brackets it to 1e-6; the tangency condition (``.grazing``) locates it to 1e-9."""
    from scipy.optimize import brentq

    full = model.gear_model(case, "A", 0.5)
    p = full.params.copy()
    p[model.I_K] = 0.0
    p[model.I_EA] = 0.1
    xi, k33, fm = p[model.I_XI33], p[model.I_K33], p[model.I_FM]

    def gap(omega):
        return p[model.I_EA] * omega**2 / abs(k33 - omega**2 + 2j * xi * omega) - fm / k33

    exact = brentq(gap, 0.3, 0.99)
    mesh = dataclasses.replace(model.mesh_field_from(full), params=p)
    make = lambda om: _at(mesh, p, om)  # noqa: E731
    cont = Continuation(make, 1, _branch_settings(omega_min=0.3, omega_max=exact + 0.03,
                                                  max_omega_step=0.01))
    branch = cont.run(cont.start(_linear_response(p, 0.3), 0.3, +1.0))

    def crossings(point):
        traj = integrate_periods(make(point.omega), point.state, n_record=1, max_events=16,
                                 options=cont.settings.options)
        codes = traj.event_codes
        return int(np.sum(np.abs(codes) == 1)), int(np.sum(np.abs(codes) == 2))

    grazing = [bp for bp in detect(branch, cont, crossings) if bp.kind in ("grazing",
                                                                           "border_collision")]
    assert len(grazing) == 1
    assert grazing[0].flank == "+b"
    assert grazing[0].located
    assert abs(grazing[0].omega - exact) < 1e-6

    # the count brackets the grazing late (measured: 8.7e-7 above `exact` with a bracket of
    # 7.5e-8, a crossing pair inside one step is not seen); on the tangency condition it is exact
    b = p[model.I_B]

    def tangency(point, flank, t_start=None):
        return locate_grazing(make, 1, b if flank == "+b" else -b, point.state, point.omega,
                              cont.settings.options, t_start=t_start)

    on_tangency = [bp for bp in detect(branch, cont, crossings, tangency=tangency)
                   if bp.kind in ("grazing", "border_collision")]
    assert len(on_tangency) == 1 and on_tangency[0].located
    assert abs(on_tangency[0].omega - exact) < 1e-9
    assert np.max(np.abs(on_tangency[0].state - _linear_response(p, exact))) < 1e-8
    lowest = nearest_extremum(make(exact), _linear_response(p, exact), 1, b,
                              cont.settings.options)
    assert lowest.sign == -1 and abs(lowest.value - b) < 1e-10

    # from the orbits' extrema (the minimum changes side of D = +b), started at its time
    def extrema(point):
        return orbit_extrema(make(point.omega), point.state, 1, cont.settings.options)[1]

    by_extremum = [bp for bp in detect(branch, cont, crossings, tangency=tangency,
                                       extrema=extrema, levels={"+b": b, "-b": -b})
                   if bp.kind in ("grazing", "border_collision")]
    assert len(by_extremum) == 1 and by_extremum[0].flank == "+b"
    assert abs(by_extremum[0].omega - exact) < 1e-9


def test_a_shallow_excursion_the_events_miss_is_seen_by_the_extrema(case):
    """System B of the paper case at e_a = 0.25 (a row of the map along e_a): near Omega = 0.38
    a local minimum of D dips below D = +b and, near 0.39, the maximum before it falls below too,
    so D crosses +b four times per period between the two grazings and twice outside them. The
    three orbits are the row's branch points there (paper resolution); at the middle one the
    maximum is 6e-5 above +b, the smooth field's long DOP853 steps pass over that excursion and
    the event count is 2, as at the points outside the pair: a count from events locates
    neither grazing. The extrema (their sides of the level) locate
    both. The check counts the crossings from 4096 samples per period (neither the events nor
    the logged extrema)."""
    from types import MappingProxyType

    from replicate.analysis.orbits.bifurcations import BORDER_COLLISION, GRAZING
    from replicate.analysis.orbits.shooting import find_periodic_orbit

    row = dataclasses.replace(case, parameters=MappingProxyType({**case.parameters,
                                                                 "e_a": 0.25}))
    study = GearOrbitStudy(row, "B", OrbitStudySettings.from_mapping({}), omega_range=(0.36, 0.41))
    b = float(study.p0[model.I_B])
    cont = study.continuation(1)
    state = integrate_periods(study.mesh_field(0.375), np.array([1.5, 0.0]), n_transient=300,
                              n_record=1).final_state
    points = []
    for omega in (0.375101, 0.389632, 0.406825):
        points.append(cont.start(state if not points else points[-1].state, omega, 1.0))
        assert points[-1] is not None
    branch = Branch(1, points)

    def sampled_crossings(omega, state):
        orbit = find_periodic_orbit(study.mesh_field(omega), state, 1, settings=study.shooting)
        assert orbit.ok
        d = integrate_periods(study.mesh_field(omega), orbit.state, n_record=1,
                              samples_per_period=4096, options=study.settings.options
                              ).samples[:, 0]
        above = d > b
        return int(np.sum(above != np.roll(above, 1)))

    def event_crossings(point):
        traj = integrate_periods(study.mesh_field(point.omega), point.state, n_record=1,
                                 max_events=64, options=study.settings.options)
        codes = np.abs(traj.event_codes)
        return int(np.sum(codes == 1)), int(np.sum(codes == 2))

    assert [event_crossings(p)[0] for p in points] == [2, 2, 2]
    assert [sampled_crossings(p.omega, p.state) for p in points] == [2, 4, 2]
    grazing = (GRAZING, BORDER_COLLISION)
    assert [bp for bp in detect(branch, cont, event_crossings) if bp.kind in grazing] == []
    pair = [bp for bp in detect(branch, cont, study.crossings(1), tangency=study.tangency(1, cont),
                                extrema=study.extrema(1), levels=study.flank_levels())
            if bp.kind in grazing]
    assert [bp.flank for bp in pair] == ["+b", "+b"], [(bp.kind, bp.omega) for bp in pair]
    assert all(bp.located for bp in pair) and pair[0].omega < 0.389632 < pair[1].omega
    for bp, outside in zip(pair, (-2e-3, 2e-3)):
        assert sampled_crossings(bp.omega + outside, bp.state) == 2
        assert sampled_crossings(bp.omega - 0.5 * outside, bp.state) == 4


# -- basins --------------------------------------------------------------------------------------


def test_basins_of_the_two_coexisting_duffing_orbits():
    """Between the folds of the Duffing resonance a small and a large stable orbit coexist: each
    takes a share of the grid, and cells placed on an orbit's own point take its label."""
    from replicate.analysis.orbits.basins import OTHER, basin_options, basins

    omega = 1.18  # between the folds at 1.152 and 1.213
    cont = Continuation(duffing, 1, _branch_settings(omega_min=0.8, omega_max=2.2,
                                                     max_omega_step=0.01))
    y = integrate_periods(duffing(0.8), np.zeros(2), n_transient=200, n_record=1).final_state
    branch = cont.run(cont.start(y, 0.8, +1.0))
    orbits = []
    for a, b in zip(branch.points, branch.points[1:]):
        if min(a.omega, b.omega) <= omega <= max(a.omega, b.omega):
            orbit = find_periodic_orbit(duffing(omega), 0.5 * (a.state + b.state), 1,
                                        settings=_SHOOTING)
            mu = multipliers(orbit.monodromy)
            if orbit.ok and np.max(np.abs(mu)) < 1:
                orbits.append(orbit.state.reshape(1, 2))
    assert len(orbits) == 2  # the lower and the upper stable sheet
    labels = basins(duffing(omega), np.linspace(-3, 3, 21), np.linspace(-3, 3, 21), orbits,
                    options=basin_options(1e-8, 1e-10))
    assert set(np.unique(labels)) <= {0, 1, OTHER}
    assert (labels == 0).sum() > 0 and (labels == 1).sum() > 0
    for i, orbit in enumerate(orbits):
        own = basins(duffing(omega), orbit[:, 0], orbit[:, 1], orbits,
                     options=basin_options(1e-8, 1e-10))
        assert own.ravel().tolist() == [i]


def _system_b_orbit(case, omega=2.0):
    """A study of the paper's System B near ``omega``, its mesh field there and the period-1
    orbit Newton's method finds from where the loaded rest state is after 300 periods (at 2 the
    attractor; at 0.6, past the doubling at 0.497, the unstable orbit inside the period-2 one)."""
    study = GearOrbitStudy(case, "B", OrbitStudySettings.from_mapping({"seed_from_sweeps": False}),
                           omega_range=(omega - 0.1, omega + 0.1))
    field_ = study.mesh_field(omega)
    z0 = model.mesh_state(0.0, model.rest_state(study.p0, "B"), study.p0)
    start = integrate_periods(field_, z0, n_transient=300, n_record=1,
                              options=study.settings.options).final_state
    orbit = find_periodic_orbit(field_, start, 1, settings=study.shooting)
    assert orbit.ok
    return study, field_, orbit


def _segments(*branches):
    """A branch table of two-point segments around ``omega``: ``(period, state, flags)`` each."""
    rows = []
    for b, (period, omega, state, flags) in enumerate(branches):
        for point, (w, stable) in enumerate(zip((omega - 0.001, omega + 0.001), flags)):
            rows.append({"branch": b, "point": point, "period": period, "omega": w,
                         "stable": stable, "d": state[0], "d_rate": state[1]})
    return pd.DataFrame(rows)


def test_a_basin_attractor_is_stable_by_its_multipliers_at_omega_not_by_the_segment_ends(case):
    """A stable stretch shorter than one continuation step (paper System A's period-16 orbit at
    Omega = 0.8399: stable at the branch's first point, unstable at its second) is still an
    attractor of the basins at an Omega inside it: the orbit corrected there decides, whatever
    the segment's end flags say. It is the attractor of the segment it lies on (not of one whose
    Newton solve reached it from afar), with its minimal period (not of a period-2 segment whose
    Newton solve reached it next to a doubling)."""
    study, field_, orbit = _system_b_orbit(case)
    omega = 2.0
    mu = gear_multipliers(study.p0, orbit.monodromy, field_.period)
    assert np.max(np.abs(mu)) < 1.0  # the attractor the sweep reaches: stable
    x = orbit.state
    for flags in ([True, True], [True, False], [False, False]):
        found = attractors_at(study, _segments((1, omega, x, flags)), omega)
        assert [(a["branch"], a["period"]) for a in found] == [(0, 1)], flags
        assert np.max(np.abs(found[0]["points"][0] - x)) < 1e-8
    # a segment that does not bracket Omega gives nothing
    assert attractors_at(study, _segments((1, omega, x, [True, True])), omega + 0.01) == []
    # listed first: a period-2 segment on the orbit (Newton on P^2 reaches the period-1 orbit)
    # and a period-1 segment 0.05 away from it (Newton reaches it from outside the segment)
    found = attractors_at(study, _segments((2, omega, x, [True, True]),
                                           (1, omega, x + np.array([0.05, 0.0]), [True, True]),
                                           (1, omega, x, [True, True]),
                                           (1, omega, x, [True, True])), omega)
    assert [(a["branch"], a["period"]) for a in found] == [(2, 1)]  # once, from its segment
    # an unstable orbit flagged stable at both ends is no attractor: System B's period-1 orbit at
    # Omega = 0.6, between the doubling at 0.497 and the period-2 attractor's end at 0.70
    low, f06, saddle = _system_b_orbit(case, 0.6)
    assert np.max(np.abs(gear_multipliers(low.p0, saddle.monodromy, f06.period))) > 1.2
    assert attractors_at(low, _segments((1, 0.6, saddle.state, [True, True])), 0.6) == []


def test_a_branch_leaving_the_fit_domain_ends_with_a_status(case):
    """With ``end_outside_fit_domain``, System B's branch ends, with a message, where its orbit's
    |D| first exceeds the fit half-width (here a small one, 1.3, so the resonance crosses it)."""
    settings = OrbitStudySettings.from_mapping({"end_outside_fit_domain": True, "max_period": 1})
    study = GearOrbitStudy(case, "B", settings, omega_range=(0.3, 1.0), fit_half_width=1.3)
    guess = integrate_periods(study.mesh_field(0.3), np.array([1.0, 0.0]), n_transient=300,
                              n_record=1).final_state
    tb = study.trace(guess, 0.3, 1, "test")
    assert tb.branch.status == "stopped"
    assert "left the fit domain" in tb.branch.message
    last = tb.branch.points[-1]
    props = study.orbit_properties(last, 1)
    assert max(abs(props["d_max"]), abs(props["d_min"])) > 1.3
    assert last.omega < 1.0


# -- membership of sweep points ------------------------------------------------------------------


def _membership(case, hits, rows, sweep_resolution):
    """The membership rows of ``GearOrbitStudy.run`` for sweep ``rows``, with the branches
    replaced by ``hits[n]`` (what ``on_branch`` returns for period ``n``): the decision logic
    alone, no tracing."""
    from replicate.analysis.sweep import SweepResolution

    study = GearOrbitStudy(case, "B", OrbitStudySettings.from_mapping({"seed_from_sweeps": False,
                                                                  "seed_transient": 1}),
                           omega_range=(1.16, 1.17))
    study._drain = lambda queue: None
    study.on_branch = lambda z, omega, n: hits.get(n)
    study._bifurcation_omegas = lambda index: []
    y = model.rest_state(study.p0, "B").tolist()
    sweep = pd.DataFrame([{"status": 0, "motion_class": "periodic", "final_state": y,
                           "point_index": i, **row} for i, row in enumerate(rows)])
    resolution = None if sweep_resolution is None else SweepResolution.from_mapping(sweep_resolution)
    study.run(sweep, resolution)
    return pd.DataFrame(study.membership)


def test_slow_transients_count_on_the_branch_only_when_the_multiplier_explains_them(case):
    """A sample 2e-4 from a stable period-6 orbit lies on it if the orbit's slowest multiplier
    (0.97) leaves that much of a unit deviation after the sweep's settling time, 0.97^(periods/6),
    and not if it is 0.5; a period-12 reading of that orbit is a misread period whose residual is
    taken over 6-period iterations; without the sweep's resolution nothing is a slow transient."""
    from replicate.analysis.sweep import SweepResolution

    resolution = {"transient_periods": 20, "transient_min_time": 2000.0,
                  "continuation_transient_periods": 20, "continuation_transient_min_time": 300.0}
    rows = [{"mode": "continuation", "direction": "up", "omega": 1.165, "period": 6},
            {"mode": "independent", "direction": "none", "omega": 1.165, "period": 6}]
    slow = _membership(case, {6: BranchHit(0, True, 2e-4, 0, 0.97)}, rows, resolution)
    settled = settling_periods("continuation", 1.165, SweepResolution.from_mapping(resolution))
    assert settled == 56 + 128  # ceil(300 / T) transient periods, then the record
    assert slow["residual_bound"].iloc[0] == pytest.approx(0.97 ** (settled / 6))
    assert slow["slow_transient"].tolist() == [True, True]
    assert slow["on_stable_branch"].tolist() == [True, True]
    fast = _membership(case, {6: BranchHit(0, True, 2e-4, 0, 0.5)}, rows, resolution)
    assert fast["on_stable_branch"].tolist() == [False, False]
    misread = _membership(case, {6: BranchHit(0, True, 2e-4, 0, 0.97)},
                          [{**rows[0], "period": 12}], resolution)
    assert misread["misread_period"].tolist() == [6]
    assert misread["residual_bound"].iloc[0] == pytest.approx(0.97 ** (settled / 6))
    unknown = _membership(case, {6: BranchHit(0, True, 2e-4, 0, 0.97)}, rows, None)
    assert unknown["slow_transient"].tolist() == [False, False]
    assert unknown["on_stable_branch"].tolist() == [False, False]


def test_a_sweep_sample_offset_by_the_sweeps_integrator_lies_on_the_branch():
    """The decomposition case's System C (the dead zone smoothed over 0.2) at Omega = 0.6498: the
    sweep's period-1 sample (rtol 1e-6) lies 2.8e-5 from the exact orbit (shooting at rtol 1e-10),
    more than membership_rtol; it is the sweep integrator's error (1000 times smaller at rtol
    1e-8), and the sweep's integrator started on the exact orbit strays as far from it (the
    spread): a point of the branch. A sample three times as far is not."""
    import replicate.analysis.sweep as sweep

    root = Path(__file__).resolve().parents[2]
    case = sweep.load_sweep_case(root / "data" / "cases" / "decomposition.yaml")
    omega = 0.649825
    study = GearOrbitStudy(case, "C", OrbitStudySettings.from_mapping({}), omega_range=(0.1, 3.0))
    resolution = sweep.SweepResolution.from_mapping({})
    row = sweep.independent_point(case, "C", omega, resolution)
    assert row["motion_class"] == "periodic" and row["period"] == 1
    z = model.mesh_state(0.0, np.asarray(row["final_state"]), model.with_omega(study.p0, omega))
    orbit = find_periodic_orbit(study.mesh_field(omega), z, 1, settings=study.shooting)
    scale = 1.0 + np.max(np.abs(z))
    distance = float(np.max(np.abs(orbit.state - z)) / scale)
    assert 1e-5 < distance < 1e-4
    finer = sweep.independent_point(case, "C", omega,
                                    dataclasses.replace(resolution, rtol=1e-8, atol=1e-10))
    z_fine = model.mesh_state(0.0, np.asarray(finer["final_state"]), model.with_omega(study.p0, omega))
    assert np.max(np.abs(orbit.state - z_fine)) / scale < 1e-2 * distance
    rho = float(np.max(np.abs(multipliers(orbit.monodromy))))
    hit = BranchHit(0, True, distance, 0, rho, orbit.state)
    settled = settling_periods("independent", omega, resolution)
    spread = study.sweep_integrator_spread(z, hit, 1, omega, SimpleNamespace(**row), resolution,
                                           settled)
    assert distance <= spread < 3 * distance
    tight = dataclasses.replace(resolution, rtol=1e-10, atol=1e-12)
    assert study.sweep_integrator_spread(z, hit, 1, omega, SimpleNamespace(**row), tight,
                                         settled) < 1e-7


def test_of_two_segments_giving_the_sweeps_orbit_the_nearer_one_is_its_segment(case):
    """Next to a fold two segments of one branch bracket Omega (the unstable sheet and the stable
    one) and Newton from the sweep's own sample gives the same orbit for both: the segment whose
    interpolated state is nearest the orbit is the point's segment, not the first one tried. Of
    two branches giving it, the earlier one is the point's branch."""
    study, field_, orbit = _system_b_orbit(case)
    omega = 2.0
    x = orbit.state
    far = x + np.array([0.05, 0.0])

    def point(w, state):
        return BranchPoint(w, np.array(state), orbit.monodromy, np.zeros(3), 0)

    branch = Branch(1, [point(omega - 0.001, far), point(omega + 0.001, x), point(omega - 0.001, x)])
    study.branches = [TracedBranch(branch, "test")]
    hit = study.on_branch(x, omega, 1)
    assert hit is not None and hit.distance < 1e-12
    assert hit.segment == 1
    assert np.max(np.abs(hit.nearest - x)) < 1e-12
    # two branches tracing that orbit: the earlier one keeps it, however near the later one's
    # segment lies (otherwise a sweep alternates between them and every step reads as a jump)
    first = Branch(1, [point(omega - 0.001, far), point(omega + 0.001, x)])
    second = Branch(1, [point(omega - 0.001, x), point(omega + 0.001, x)])
    study.branches = [TracedBranch(first, "first"), TracedBranch(second, "second")]
    hit = study.on_branch(x, omega, 1)
    assert hit is not None and hit.branch == 0 and hit.distance < 1e-12


def test_a_doubled_branch_ends_at_the_next_doubling_even_when_a_step_crosses_its_vertex(case):
    """System B's period-2 bubble between the doublings of its period-1 orbit near 0.497 and
    0.702, traced at coarse steps (|Delta Omega| <= 0.02, the ci setting): a step crosses the
    vertex at 0.702 onto the other half of the bubble (the same orbit shifted by one period)
    without coming near the vertex. The branch must end there, once, not come back along the
    shifted copy to the first doubling (which counted its bifurcations twice)."""
    settings = OrbitStudySettings.from_mapping({"max_period": 2, "max_branches": 2,
                                                "max_omega_step": 0.02, "seed_from_sweeps": False})
    study = GearOrbitStudy(case, "B", settings, omega_range=(0.1, 3.0))
    study.run(None)
    doublings = sorted(bp.omega for bp in study.branches[0].bifurcations
                       if bp.kind == "period_doubling" and bp.omega < 0.75)
    assert len(doublings) == 2 and doublings[0] == pytest.approx(0.4973, abs=1e-3)
    bubble = study.branches[1].branch
    omegas = [p.omega for p in bubble.points]
    assert "period fell to 1" in bubble.message
    # it runs from the first doubling to within two steps of the second, and never back
    assert omegas[0] == pytest.approx(doublings[0], abs=1e-3)
    assert doublings[1] - 0.04 <= omegas[-1] <= doublings[1] + 1e-6
    assert all(b >= a for a, b in zip(omegas, omegas[1:]))
    # the end names the doubling where the period-1 orbit's multiplier reaches -1, located on
    # that orbit itself: the parent branch's located doubling, with the end in its last step
    assert _located_doubling(bubble.message) == pytest.approx(doublings[1], abs=1e-6)
    assert doublings[1] - settings.max_omega_step <= omegas[-1] <= doublings[1]


def _located_doubling(message: str) -> float:
    """The Omega of the doubling a branch-end message names (``located at Omega = ...``)."""
    import re

    found = re.search(r"located at Omega = ([0-9.]+)", message)
    assert found, message
    return float(found.group(1))


def test_cached_orbit_properties_are_those_of_the_point_itself(case):
    """A point's crossings of +b/-b and D extremes (what grazing is read from) are its own orbit's
    even when it has the ``id`` of an earlier point with another orbit (Python reuses the id of a
    freed object, as it did for refused corrector and bisection points): they were cached by
    ``id(point)``, so a point could get another orbit's crossings, the grazing count depended on
    memory layout, and null variants of the same mesh equation differed in it. Whether Python
    reuses an id is up to its allocator (a first version of this test waited for it and failed
    when it did not happen), so the same id is made certain here: one object whose orbit is
    replaced in place between the two calls."""
    from replicate.analysis.orbits.continuation import BranchPoint

    study = GearOrbitStudy(case, "A", OrbitStudySettings.from_mapping({}), omega_range=(0.3, 1.2))
    field_ = study.mesh_field(0.8)
    contact = integrate_periods(field_, np.array([1.5, 0.0]), n_transient=300, n_record=1).final_state
    free = np.array([0.0, 0.0])  # inside the backlash: a different orbit segment, other crossings

    point = BranchPoint(0.8, np.array(contact, dtype=float), np.eye(2), np.zeros(3), 0)
    old_id, old = id(point), study.orbit_properties(point, 1)
    point.state[:] = free
    assert id(point) == old_id
    direct = integrate_periods(field_, free, n_record=1, extremum_component=0, max_events=128,
                               options=study.settings.options)
    got = study.orbit_properties(point, 1)
    assert got["d_max"] == direct.component_max and got["d_min"] == direct.component_min
    assert (got["d_max"], got["d_min"]) != (old["d_max"], old["d_min"])


def test_a_branch_ends_where_it_runs_onto_a_traced_orbit_and_not_beside_a_distinct_one(case):
    """System A's period-1 S-curve (folds near 0.458 and 0.603). Branch 0 is its lower sheet,
    traced only up to 0.5; a second branch, started on the upper sheet at 0.479, runs down to the
    fold at 0.458, along the unstable middle sheet up to the fold at 0.603 and back along the
    lower sheet. It passes the Omega of branch 0's orbits twice on other orbits (0.458-0.5, upper
    and middle sheet), and must join branch 0 only once it is on that orbit: before, it traced
    the lower sheet a second time, counted as a second stable orbit wherever the two overlapped."""
    settings = OrbitStudySettings.from_mapping({"seed_from_sweeps": False})
    study = GearOrbitStudy(case, "A", settings, omega_range=(0.3, 0.65))
    z0 = model.mesh_state(0.0, model.rest_state(study.p0, "A"), study.p0)
    low = integrate_periods(study.mesh_field(0.3), z0, n_transient=300, n_record=1,
                            options=settings.options).final_state
    s_curve = study.trace(low, 0.3, 1, "the whole S-curve").branch
    omegas = [p.omega for p in s_curve.points]
    crossing = [k for k in range(len(omegas) - 1)
                if min(omegas[k], omegas[k + 1]) <= 0.48 <= max(omegas[k], omegas[k + 1])]
    assert len(crossing) == 3  # lower, middle, upper sheet
    upper = s_curve.points[crossing[-1]]

    study = GearOrbitStudy(case, "A", settings, omega_range=(0.3, 0.5))
    lower = study.trace(low, 0.3, 1, "the lower sheet").branch
    assert max(p.omega for p in lower.points) < 0.51
    study.omega_range = (0.3, 0.65)
    second = study.trace(upper.state, upper.omega, 1, "the upper sheet")
    folds = sorted(bp.omega for bp in second.bifurcations if bp.kind == "fold")
    assert folds == [pytest.approx(0.458, abs=2e-3), pytest.approx(0.603, abs=2e-3)]
    assert second.branch.message.count("joined branch 0") == 1
    # the last point is the first on branch 0's orbit: within its span, on the lower sheet
    end = second.branch.points[0]
    assert "joined branch 0" in second.branch.message.split("; ")[0]
    assert 0.46 < end.omega <= max(p.omega for p in lower.points) + settings.max_omega_step
    hit = study.on_branch(end.state, end.omega, 1)
    assert hit is not None and hit.branch == 0 and hit.distance < 1e-6


def test_a_branch_ends_where_it_runs_onto_its_own_orbit_shifted(case):
    """System A's period-12 bubble between its period-6 parent at 0.8664 and the vertex near
    0.832, started at a point of the paper-resolution run (0.8326, next to the vertex): the
    downward half turns at the vertex and comes back along the other prong (the same orbit
    shifted by 6 periods); the upward half, on the first prong, must stop once its orbit is one
    the downward half has traced, so that the bubble's fold and doublings are counted once
    (before, the fold at 0.866575 and both doublings were counted twice)."""
    settings = OrbitStudySettings.from_mapping({"seed_from_sweeps": False})
    study = GearOrbitStudy(case, "A", settings, omega_range=(0.8, 0.9))
    omega = 0.832616308154077
    orbit = find_periodic_orbit(study.mesh_field(omega),
                                np.array([0.7256955188881469, 0.09581693735200818]), 12,
                                settings=study.shooting)
    assert orbit.ok
    tb = study.trace(orbit.state, omega, 12, "test")
    assert "ran onto its own orbit shifted by 6 periods" in tb.branch.message
    # the vertex is the period-6 orbit's doubling, located on that orbit next to the end
    own = [m for m in tb.branch.message.split("; ") if m.startswith("ran onto")][0]
    vertex = _located_doubling(own)
    assert "period-6 orbit" in own and 0.830 < vertex < 0.8326
    assert min(p.omega for p in tb.branch.points) - vertex <= settings.max_omega_step
    located = [(bp.kind, bp.omega) for bp in tb.bifurcations]
    for kind, at in (("fold", 0.866575), ("period_doubling", 0.865995),
                     ("period_doubling", 0.833179)):
        assert sum(1 for k, o in located if k == kind and abs(o - at) < 1e-5) == 1, located


@pytest.mark.parametrize("origin, message, expected", [
    # born at a doubling, ended at the next: both ends lie at a doubling
    ("doubling at 0.500000", "period fell to 1 at Omega = 0.7 (passed the vertex of a doubling "
     "of the period-1 orbit, located at Omega = 0.7001 +- 1e-07)", [0.5, 0.7]),
    # traced both ways from a sweep point, only its upper half fell to the shorter period: the
    # lower end (the Omega range) is none (both were added before)
    ("sweep point up #3", "left [0.1, 3] at Omega = 0.5; period fell to 1 at Omega = 0.7 "
     "(rejoined the period-1 orbit at its doubling, located at Omega = 0.7 +- 1e-07)", [0.7]),
    ("sweep point up #3", "joined branch 0 at Omega = 0.5 (the same period-2 orbit); left "
     "[0.1, 3] at Omega = 0.7", []),
])
def test_only_the_ends_at_a_doubling_count_as_bifurcations_of_a_branch(case, origin, message,
                                                                       expected):
    """The membership's slow-transient test reads a branch's located bifurcations and those of
    its ends that lie at a doubling (``_bifurcation_omegas``), end by end."""
    study = GearOrbitStudy(case, "A", OrbitStudySettings.from_mapping({}), omega_range=(0.1, 3.0))
    points = [BranchPoint(o, np.zeros(2), np.eye(2), np.zeros(3), 0) for o in (0.5, 0.6, 0.7)]
    branch = Branch(2, points)
    branch.message = message
    study.branches = [TracedBranch(branch, origin)]
    assert study._bifurcation_omegas(0) == expected


def test_a_grazing_beyond_a_branch_end_is_located_where_the_arclength_locator_finds_it(case):
    """The grazing found beyond the end of a half (``_end_grazing``, fixed-Omega Newton, used
    where a corrector failed) against the one located on the traced branch by arclength
    bisection (``detect``): System A's period-1 lower sheet grazes D = +b near 0.4725 (the
    paper run's branch 0). A point 0.002 below it, its tangent towards higher Omega, finds the
    same grazing to 1e-6; pointed the other way, none (there is none below it on the branch)."""
    settings = OrbitStudySettings.from_mapping({"seed_from_sweeps": False})
    study = GearOrbitStudy(case, "A", settings, omega_range=(0.3, 0.5))
    z0 = model.mesh_state(0.0, model.rest_state(study.p0, "A"), study.p0)
    low = integrate_periods(study.mesh_field(0.3), z0, n_transient=300, n_record=1,
                            options=settings.options).final_state
    traced = study.trace(low, 0.3, 1, "the lower sheet")
    grazings = [bp for bp in traced.bifurcations if bp.kind == "grazing" and bp.flank == "+b"]
    assert len(grazings) == 1 and 0.46 < grazings[0].omega < 0.48
    arclength = grazings[0].omega

    below = arclength - 0.002
    orbit = find_periodic_orbit(study.mesh_field(below), low, 1, settings=study.shooting)
    assert orbit.ok
    up = BranchPoint(below, orbit.state, orbit.monodromy, np.array([0.0, 0.0, 1.0]), 0)
    omega, bracket, flank = study._end_grazing(up, 1)
    assert flank == "+b" and bracket <= 1e-6 and abs(omega - arclength) < 1e-6
    down = BranchPoint(below, orbit.state, orbit.monodromy, np.array([0.0, 0.0, -1.0]), 0)
    assert study._end_grazing(down, 1) is None  # the branch has no other grazing below 0.4725
