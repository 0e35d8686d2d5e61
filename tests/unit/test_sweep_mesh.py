"""The sweep's reduced mesh path (``equations: mesh``, ``sweep.simulate_point_mesh``) against the
general 6-state path, on points of both systems that cover period-1, period-n and chaotic motion.

What is independent here: the full path integrates the 6-state model and averages the QR
exponents of its 6x6 tangent matrix; the mesh path integrates the 2-state mesh equation, takes
a periodic point's exponent from its monodromy and the axial exponents from their closed form,
and rebuilds X5 from the axial periodic steady state. Agreement of the two is what is tested;
neither's output is recorded. The monodromy exponent is further checked against a long QR
average of the mesh equation and against Liouville's formula (the two mesh exponents sum to
-2 xi33 exactly).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import yaml
from helpers import CI_SWEEP_SETTINGS

from replicate.analysis import sweep
from replicate.analysis.lyapunov import lyapunov_spectrum
from replicate.physics.case_loading import load_case
from replicate.physics.model import (I_COT_BETA, I_E0, I_MU_G, I_MU_P, I_XI33, mesh_field_from,
                                     rest_mesh_state, rest_state)
from replicate.settings.errors import ConfigError

CASE_FILE = "data/cases/paper.yaml"
#: the ci profile's lengths and tolerances, written out (tests/helpers.py)
RESOLUTION = sweep.SweepResolution.from_mapping(CI_SWEEP_SETTINGS)
#: (system, Omega, class the full path gives there): period-1, period-5 (System A's window),
#: period-2, chaotic, and a period-1 point of System B near its doubling (mesh exponent -0.005,
#: above the axial level, so the largest exponent is the mesh one)
POINTS = [("A", 0.5), ("A", 1.0), ("A", 1.11), ("A", 1.5), ("A", 2.0), ("A", 2.5),
          ("B", 0.5), ("B", 1.11), ("B", 1.5), ("B", 2.0)]


@pytest.fixture(scope="module")
def case(repo_root):
    return load_case(repo_root / CASE_FILE)


@pytest.fixture(scope="module")
def pairs(case):
    out = {}
    for system, omega in POINTS:
        out[system, omega] = tuple(
            sweep.independent_point(case, system, omega, replace(RESOLUTION, equations=eq))
            for eq in ("full", "mesh"))
    return out


@pytest.mark.parametrize("system, omega", POINTS)
def test_mesh_path_gives_the_full_paths_class_period_and_exponent(pairs, system, omega):
    full, mesh = pairs[system, omega]
    assert full["status"] == mesh["status"] == 0
    assert (mesh["motion_class"], mesh["period"]) == (full["motion_class"], full["period"])
    # exponents within 4 combined standard errors; 1e-3 more for the full path's short periodic
    # window (3 kept blocks of 75 time units: its spread understates a bias of that order)
    err = math.hypot(full["largest_lyapunov_err"], mesh["largest_lyapunov_err"])
    assert abs(full["largest_lyapunov"] - mesh["largest_lyapunov"]) <= 4 * err + 1e-3
    assert len(mesh["lyapunov_spectrum"]) == 6
    assert mesh["lyapunov_spectrum"] == sorted(mesh["lyapunov_spectrum"], reverse=True)


@pytest.mark.parametrize("system, omega", [pt for pt in POINTS if pt not in (("A", 1.0),
                                                                             ("A", 1.5))])
def test_mesh_path_rebuilds_the_periodic_record_and_x5(pairs, system, omega):
    """Periodic points: D's samples, the contact-loss fraction, the extremes of D and X5's
    samples, maxima and final state agree with the 6-state record to the integration error
    (rtol 1e-6: 1e-4 allows for its growth over the transient)."""
    full, mesh = pairs[system, omega]
    assert full["motion_class"] == "periodic"
    for name in ("poincare_d", "poincare_x5", "final_state"):
        np.testing.assert_allclose(mesh[name], full[name], rtol=0, atol=1e-4, err_msg=name)
    assert len(mesh["maxima_x5"]) == len(full["maxima_x5"])
    np.testing.assert_allclose(mesh["maxima_x5"], full["maxima_x5"], rtol=0, atol=1e-4)
    assert mesh["contact_loss_fraction"] == pytest.approx(full["contact_loss_fraction"], abs=1e-4)
    # the full path takes D's extremes at step ends and samples, the mesh path locates them on
    # the dense output: at least as far out, and by no more than a step end can miss (1 %)
    assert full["max_abs_d"] - 1e-6 <= mesh["max_abs_d"] <= full["max_abs_d"] * 1.01
    assert full["min_d"] - 0.01 * abs(full["min_d"]) <= mesh["min_d"] <= full["min_d"] + 1e-6


@pytest.mark.parametrize("omega", [1.0, 1.5])
def test_chaotic_points_share_x5_with_the_full_record(pairs, omega):
    """A chaotic point's X5 comes from the same 6-state transient and record as on the full
    path (bitwise), its D from the mesh equation (the same attractor, not the same samples)."""
    full, mesh = pairs["A", omega]
    assert full["motion_class"] == mesh["motion_class"] == "chaotic"
    assert mesh["poincare_x5"] == full["poincare_x5"]
    assert mesh["maxima_x5"] == full["maxima_x5"]
    assert len(mesh["poincare_d"]) == len(full["poincare_d"])


@pytest.mark.parametrize("system, omega, n", [("B", 1.11, 1), ("A", 1.11, 5), ("B", 1.5, 2)])
def test_monodromy_exponents_match_a_long_qr_average(case, system, omega, n):
    """log|mu_i| / (n T) from one period of variational integration against the QR average of
    the same mesh equation over 4000 time units (10 blocks, the first discarded), and their sum
    against Liouville's -2 xi33."""
    field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
    mesh = mesh_field_from(field)
    p = field.params
    res = RESOLUTION
    rec = sweep.simulate_point(field, rest_state(p, system), 400, replace(res, equations="mesh"),
                               sweep.ClassificationThresholds.from_mapping({}),
                               mesh_initial_state=rest_mesh_state(p, system))
    assert rec["period"] == n
    z = np.asarray(rec["mesh_final_state"])
    t0 = 0.0  # the end of the record is a whole number of periods: the same phase
    mono = sweep._monodromy_exponents(mesh, z, t0, n, sweep.integrator_options(res))
    assert mono["status"] == 0
    n_intervals = 10 * math.ceil(4000.0 / field.period / 10)
    qr = lyapunov_spectrum(mesh, z, n_intervals=n_intervals, n_blocks=10,
                           options=sweep.integrator_options(replace(res, rtol=1e-9, atol=1e-11)))
    kept = qr.block_exponents[1:]
    mean, err = kept.mean(axis=0), kept.std(axis=0, ddof=1) / math.sqrt(kept.shape[0])
    assert mono["spectrum"][0] == pytest.approx(mean[0], abs=4 * err[0] + 2e-4)
    assert sum(mono["spectrum"]) == pytest.approx(-2.0 * p[I_XI33], abs=1e-6)


def test_null_parameters_leave_the_mesh_results_bitwise_unchanged(case):
    """The helix angle, the mass ratios and e_0 are not in the mesh equation: with the mesh
    state as the start, D's samples, the class, the exponents and the contact loss are
    bitwise the same; X5 (which contains the axial coordinates) is not. Omega 0.8785 is in
    System A's doubling cascade, where the period test once took X5's range into its tolerance
    and the helix angle moved a period-64 point to period 32 (paper robustness resolution)."""
    res = replace(RESOLUTION, equations="mesh")
    for system, omega in (("A", 0.878523), ("A", 1.11), ("A", 1.5), ("B", 2.0)):
        field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
        results = []
        for values in ({}, {I_COT_BETA: 1.0 / math.tan(math.radians(25.0)), I_MU_P: 0.4,
                            I_MU_G: 0.1, I_E0: 0.3}):
            q = field.params.copy()
            for index, value in values.items():
                q[index] = value
            variant = replace(field, params=q)
            results.append(sweep.simulate_point(
                variant, rest_state(q, system), 60, res, sweep.ClassificationThresholds.from_mapping({}),
                mesh_initial_state=rest_mesh_state(q, system)))
        base, other = results
        for name in ("poincare_d", "motion_class", "period", "lyapunov_spectrum",
                     "largest_lyapunov", "largest_lyapunov_err", "max_abs_d", "min_d",
                     "contact_loss_fraction", "mesh_final_state"):
            assert base[name] == other[name], (system, omega, name)
        assert base["poincare_x5"] != other["poincare_x5"]


def test_a_null_variant_taking_the_references_mesh_outcome_equals_it_run_from_scratch(case):
    """The reuse of the robustness study (replicate.results.variant_job): a null variant's point
    computed from its reference's mesh outcome, after the JSON round trip the workflow's files make,
    is the point the variant computes from scratch, every field bit for bit (its X5 is its own:
    it differs from the reference's)."""
    import json

    res = replace(RESOLUTION, equations="mesh")
    thresholds = sweep.ClassificationThresholds.from_mapping({})
    for system, omega in (("A", 0.878523), ("A", 1.11), ("A", 1.5), ("B", 2.0)):
        field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
        q = field.params.copy()
        q[I_COT_BETA], q[I_MU_P], q[I_E0] = 1.0 / math.tan(math.radians(25.0)), 0.4, 0.3
        variant = replace(field, params=q)
        outcomes = []
        reference = sweep.simulate_point_mesh(
            field, rest_state(field.params, system), 60, res, thresholds,
            mesh_initial_state=rest_mesh_state(field.params, system), outcomes=outcomes)
        recorded = json.loads(json.dumps(outcomes[0]))
        scratch = sweep.simulate_point_mesh(variant, rest_state(q, system), 60, res, thresholds,
                                            mesh_initial_state=rest_mesh_state(q, system))
        reused = sweep.simulate_point_mesh(variant, rest_state(q, system), 60, res, thresholds,
                                           outcome=recorded)
        assert reused == scratch, (system, omega)
        assert reused["poincare_x5"] != reference["poincare_x5"]


def test_equations_setting_is_validated_and_its_default_is_the_schemas(repo_root):
    with pytest.raises(ValueError, match=r"key `equations` has bad value 'x': must be one of 'full', 'mesh'"):
        sweep.SweepResolution.from_mapping(dict(equations="x"))
    schema = yaml.safe_load((repo_root / "workflow/schemas/config.schema.yaml").read_text())
    setting = schema["$defs"]["sweep_resolution"]["properties"]["equations"]
    assert setting["enum"] == list(sweep.EQUATIONS)
    assert setting["default"] == sweep.SweepResolution.from_mapping({}).equations == "mesh"



def test_marking_applies_only_where_the_field_is_smooth_across_the_boundaries(case):
    """``contact_crossings: mark_where_smooth`` marks the polynomial's crossings and still lands
    on System A's kinks and the smoothed dead zone's corner bands; ``land`` (the default) lands
    everywhere (``sweep.mesh_event_mode``)."""
    from replicate.physics import backlash_family as bf

    corners = {kind: cls.corner_at_contact for kind, cls in bf.KINDS.items()}
    assert corners == {"piecewise_linear": True, "smoothed_dead_zone": True,
                       "polynomial": False, "tabulated": False}
    assert RESOLUTION.contact_crossings == "land"
    marking = replace(RESOLUTION, contact_crossings="mark_where_smooth")
    for system, mode in (("A", "land"), ("B", "mark")):
        field = sweep.sweep_field(case, system, 1.0)
        assert sweep.mesh_event_mode(field, RESOLUTION) == "land"
        assert sweep.mesh_event_mode(field, marking) == mode
    with pytest.raises(ConfigError, match="contact_crossings"):
        sweep.SweepResolution.from_mapping({**CI_SWEEP_SETTINGS, "contact_crossings": "snap"})


@pytest.mark.parametrize("omega", [0.5, 1.11, 1.5, 2.0])
def test_marked_crossings_leave_system_bs_mesh_points_as_landed_ones(case, omega):
    """B's mesh points with the crossings of D = -/+ b marked against the same points with the
    steps landed on them: the same class and period, and D's samples, its extremes and the
    contact-loss fraction within the integration error (rtol 1e-6)."""
    res = replace(RESOLUTION, equations="mesh")
    landed = sweep.independent_point(case, "B", omega, res)
    marked = sweep.independent_point(case, "B", omega,
                                     replace(res, contact_crossings="mark_where_smooth"))
    assert marked["status"] == landed["status"] == 0
    assert (marked["motion_class"], marked["period"]) == (landed["motion_class"],
                                                          landed["period"])
    assert marked["motion_class"] == "periodic"
    np.testing.assert_allclose(marked["poincare_d"], landed["poincare_d"], rtol=0, atol=1e-5)
    for name in ("max_abs_d", "min_d", "contact_loss_fraction", "largest_lyapunov"):
        assert marked[name] == pytest.approx(landed[name], abs=1e-5), name
    assert marked["poincare_d"] != landed["poincare_d"]  # the steps did change
