"""Floquet multipliers of a periodic orbit, stability, and the test functions of its
codimension-one bifurcations.

The multipliers of a period-n orbit are the eigenvalues of its monodromy matrix ``M``; the orbit
is asymptotically stable iff all of them lie inside the unit circle. Along a branch, a real
multiplier through ``+1`` (fold, or a branch point) changes the sign of ``det(M - I)``, one
through ``-1`` (period doubling) that of ``det(M + I)``, and a complex pair through the unit
circle (Neimark-Sacker) that of the bialternate product; for a planar map this is
``det(M) - 1`` while the pair is complex (Kuznetsov, *Elements of Applied Bifurcation Theory*,
3rd ed. 2004, sections 4.3-4.7 and 10.3).

The gear model's structure (docs/model.md): the mesh coordinate obeys a closed 1-DOF equation
and the axial coordinates a linear, damped, constant-coefficient system driven by the mesh
force. The 6x6 monodromy matrix is therefore block triangular: its multipliers are the two of
the mesh equation's 2x2 monodromy, plus ``exp(lambda_i n T)`` for the four eigenvalues
``lambda_i`` of the axial matrix (:func:`replicate.physics.model.axial_eigenvalues`), which are
inside the unit circle for any positive damping. Tests hold this against the 6x6 monodromy of the
general path.
"""

from __future__ import annotations

import numpy as np

from replicate.physics.model import axial_eigenvalues


def multipliers(monodromy) -> np.ndarray:
    """Eigenvalues of ``monodromy``, sorted by decreasing modulus."""
    mu = np.linalg.eigvals(np.asarray(monodromy, dtype=np.float64))
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def gear_multipliers(params, mesh_monodromy, duration: float) -> np.ndarray:
    """All six multipliers of a gear-model orbit of period ``duration`` (= n T): the two of the
    2x2 mesh monodromy and the four axial ``exp(lambda_i duration)``, by decreasing modulus."""
    mu = np.concatenate([np.linalg.eigvals(np.asarray(mesh_monodromy, dtype=np.float64)),
                         np.exp(axial_eigenvalues(params) * duration)])
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def is_stable(mu, margin: float = 0.0) -> bool:
    """All multipliers strictly inside the circle of radius ``1 - margin``."""
    return bool(np.max(np.abs(mu)) < 1.0 - margin)


def fold_test(monodromy) -> float:
    """``det(M - I)``: changes sign where a real multiplier passes through +1."""
    m = np.asarray(monodromy, dtype=np.float64)
    return float(np.linalg.det(m - np.eye(m.shape[0])))


def doubling_test(monodromy) -> float:
    """``det(M + I)``: changes sign where a real multiplier passes through -1."""
    m = np.asarray(monodromy, dtype=np.float64)
    return float(np.linalg.det(m + np.eye(m.shape[0])))


def complex_pair_modulus(mu) -> float:
    """Largest modulus of a non-real multiplier (NaN if all are real): a Neimark-Sacker point
    needs it to reach 1."""
    mu = np.asarray(mu)
    cplx = mu[np.abs(mu.imag) > 1e-12 * np.maximum(1.0, np.abs(mu))]
    return float(np.max(np.abs(cplx))) if cplx.size else float("nan")
