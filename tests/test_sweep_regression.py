"""Regression baseline of a small sweep of each system (24 points, Omega in [0.5, 1.7]).

The baseline was recorded only after the same test had checked the sweep against an independent
solver: at the periodic end points of the range, the recorded stroboscopic samples of D equal those
of scipy's DOP853 at rtol 1e-12 on the same vector field (to 1e-6). The check runs every time,
before the comparison with the stored baseline, so a baseline can never be regenerated from a
sweep that disagrees with the reference. Classes and periods are pinned for every point; numbers
for the periodic points only (a chaotic trajectory is not reproducible across integrator changes
beyond its predictability horizon; its points must stay chaotic with a positive exponent).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from replicate import sweep
from replicate.config import load_case
from replicate.model import relative_displacement

POINTS = 24
RESOLUTION = sweep.SweepResolution(
    points=POINTS, chunks=1, modes=("independent",), transient_periods=10,
    transient_min_time=600.0, record_periods=32, record_min_periods=32, record_time=1.0,
    lyapunov_periods=10, lyapunov_min_time=300.0, lyapunov_periodic_time=150.0,
    lyapunov_periodic_blocks=3, lyapunov_blocks=5, rtol=1e-8, atol=1e-10,
)


@pytest.fixture(scope="module")
def small_case(repo_root):
    data = load_case(repo_root / "data/cases/paper.yaml").as_dict()
    data["sweep"]["omega"] = {"start": 0.5, "stop": 1.7}
    return load_case(repo_root / "data/cases/paper.yaml", data=data, name="paper")


def scipy_d_samples(case, system, omega, n_transient, n_record):
    field = sweep._at_omega(sweep.sweep_field(case, system, 1.0), omega)
    p = field.params
    dydt = np.empty(6)

    def f(t, y):
        field.rhs(t, np.ascontiguousarray(y), p, dydt)
        return dydt.copy()

    times = field.period * np.arange(n_transient + 1, n_transient + n_record + 1)
    y0 = sweep.initial_state(case, field, system)
    sol = solve_ivp(f, (0.0, times[-1]), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=times)
    assert sol.success, sol.message
    return relative_displacement(times, sol.y.T, p)


@pytest.mark.parametrize("system", ["A", "B"])
def test_small_sweep_baseline(small_case, system, num_regression, data_regression):
    frame = sweep.run_points(small_case, system, range(POINTS), RESOLUTION)
    assert (frame["status"] == 0).all()
    # independent check first, at the two periodic end points of the range
    for index in (0, POINTS - 1):
        row = frame.iloc[index]
        assert row["motion_class"] == "periodic"
        n_tr = sweep.transient_periods(row["omega"], RESOLUTION.transient_periods,
                                       RESOLUTION.transient_min_time)
        ref = scipy_d_samples(small_case, system, row["omega"], n_tr, RESOLUTION.record_periods)
        np.testing.assert_allclose(row["poincare_d"], ref, rtol=0, atol=1e-6)
    data_regression.check({
        "omega": [round(float(w), 12) for w in frame["omega"]],
        "motion_class": frame["motion_class"].tolist(),
        "period": [int(p) for p in frame["period"]],
    })
    # Numbers are pinned for the periodic points only: an attractor's values do not depend on the
    # integration path (to the tolerance), whereas a chaotic trajectory, and a finite-time
    # exponent along it, changes with any change of the integrator's steps.
    periodic = frame[frame["motion_class"] == "periodic"]
    num_regression.check(
        {
            "omega": periodic["omega"].to_numpy(),
            "largest_lyapunov": periodic["largest_lyapunov"].to_numpy(),
            "max_abs_d": periodic["max_abs_d"].to_numpy(),
            "contact_loss_fraction": periodic["contact_loss_fraction"].to_numpy(),
            "last_poincare_d": np.array([s[-1] for s in periodic["poincare_d"]]),
        },
        default_tolerance={"atol": 1e-5, "rtol": 0},
        tolerances={"largest_lyapunov": {"atol": 1e-3}},
    )
    chaotic = frame[frame["motion_class"] == "chaotic"]
    assert (chaotic["largest_lyapunov"] > 0.01).all()
