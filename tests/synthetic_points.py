"""Constructed per-point sweep tables (the sweep schema, docs/sweep_schema.md) for unit tests of
the summary, the claims and the diagnostics point picking. Every expected number in those tests is
worked out by hand from the construction, not by the code under test."""

from __future__ import annotations

import numpy as np
import pandas as pd

PERIOD = {"periodic": None, "quasi-periodic": 0, "chaotic": 0, "unresolved": 0, "failed": 0}


def points(
    omega,
    classes,
    *,
    system="A",
    mode="independent",
    direction="none",
    envelope=None,
    contact_loss=None,
    lle=None,
    left_fit_domain=None,
):
    """A sweep table: ``classes`` is a list of labels ``'p1'``, ``'p5'`` (period n), ``'qp'``,
    ``'ch'``, ``'un'``, ``'fail'``, one per Omega."""
    omega = np.asarray(omega, dtype=float)
    n = omega.size
    assert len(classes) == n
    envelope = np.full(n, 2.0) if envelope is None else np.asarray(envelope, dtype=float)
    contact_loss = np.zeros(n) if contact_loss is None else np.asarray(contact_loss, dtype=float)
    left_fit_domain = np.zeros(n, bool) if left_fit_domain is None else np.asarray(left_fit_domain, bool)
    rows = []
    for i, (w, label) in enumerate(zip(omega, classes)):
        if label.startswith("p"):
            cls, period = "periodic", int(label[1:])
        else:
            cls = {"qp": "quasi-periodic", "ch": "chaotic", "un": "unresolved", "fail": "failed"}[label]
            period = 0
        default_lle = {"periodic": -0.02, "quasi-periodic": 0.0, "chaotic": 0.05}.get(cls, np.nan)
        value = default_lle if lle is None else float(lle[i])
        failed = cls == "failed"
        rows.append(
            dict(
                case="test",
                system=system,
                mode=mode,
                direction=direction,
                point_index=i,
                omega=float(w),
                status=1 if failed else 0,
                status_message="step size underflow" if failed else "",
                poincare_x5=[] if failed else [1.0] * 8,
                poincare_d=[] if failed else [1.0] * 8,
                maxima_x5=[] if failed else [float(envelope[i]), float(envelope[i]) - 0.5],
                final_state=[0.0] * 6,
                lyapunov_spectrum=[np.nan] * 6 if failed else [value] + [-0.02] * 5,
                largest_lyapunov=np.nan if failed else value,
                largest_lyapunov_err=np.nan if failed else 1e-3,
                max_abs_d=np.nan if failed else 2.0,
                contact_loss_fraction=np.nan if failed else float(contact_loss[i]),
                left_fit_domain=bool(left_fit_domain[i]),
                motion_class=cls,
                period=period,
            )
        )
    return pd.DataFrame(rows)
