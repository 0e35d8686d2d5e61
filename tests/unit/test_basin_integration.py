"""The basins' integration of a smooth field (replicate.analysis.orbits.run_case_basins): without
its events D = -/+ b (which only mark contact loss there, and from which a basin records nothing)
and with DOP853, against the general path (events located, DOPRI5): the same label in every
cell. The reference is the general path's own result, not a recorded one."""

from __future__ import annotations

import numpy as np
import pytest

from replicate.analysis.orbits.basins import OTHER, basin_options, basins
from replicate.analysis.orbits.floquet import multipliers
from replicate.analysis.orbits.shooting import find_periodic_orbit
from replicate.analysis.orbits.tracing import GearOrbitStudy, OrbitStudySettings
from replicate.ode import integrate_periods
from replicate.physics import model
from replicate.physics.case_loading import load_case

#: the workflow's basin tolerances (config schema, `basins`)
OPTIONS = basin_options(1e-8, 1e-10)
SMOOTH_OPTIONS = basin_options(1e-8, 1e-10, "dop853")


@pytest.fixture(scope="module")
def system_b(repo_root):
    case = load_case(repo_root / "data" / "cases" / "paper.yaml")
    omega = 2.0
    study = GearOrbitStudy(case, "B", OrbitStudySettings.from_mapping({"seed_from_sweeps": False}),
                           omega_range=(omega - 0.1, omega + 0.1))
    field_ = study.mesh_field(omega)
    start = integrate_periods(field_, model.rest_mesh_state(study.p0, "B"), n_transient=300,
                              n_record=1, options=study.settings.options).final_state
    orbit = find_periodic_orbit(field_, start, 1, settings=study.shooting)
    assert orbit.ok and np.max(np.abs(multipliers(orbit.monodromy))) < 1.0
    return field_, orbit.state


def test_a_smooth_fields_basins_need_neither_its_events_nor_dopri5(system_b):
    field_, state = system_b
    assert not model.events_are_kinks(field_.params) and field_.n_events > 0
    d = np.linspace(state[0] - 2.0, state[0] + 2.0, 9)
    rate = np.linspace(-2.0, 2.0, 7)
    general = basins(field_, d, rate, [state.reshape(1, 2)], max_periods=80, options=OPTIONS)
    smooth = basins(field_, d, rate, [state.reshape(1, 2)], max_periods=80,
                    options=SMOOTH_OPTIONS, locate_events=False)
    assert (general == 0).sum() > 0  # the test has cells that settle
    assert set(np.unique(general)) <= {0, OTHER}
    assert smooth.tolist() == general.tolist()
