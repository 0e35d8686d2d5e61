"""The Runge-Kutta pairs' data against Butcher's order conditions (Hairer, Norsett & Wanner 1993,
II.2): for every rooted tree ``t`` of order ``|t| <= p``, the elementary weight
``sum_i b_i Phi_i(t)`` equals ``1 / gamma(t)``. The trees are enumerated here (200 up to order
8), so a mistyped coefficient of the transcribed tableaux shows up as a violated condition, and
so does a wrong combination of them in the error estimators or in the dense outputs, whose
weights ``b(theta)`` must satisfy ``theta^|t| / gamma(t)`` (continuous extension).

The weights of the dense outputs are rebuilt from Hairer's formulas for ``rcont`` (DOPRI5 and
DOP853) in terms of the stages, independently of the compiled evaluation (which the closed-form
tests of ``test_integrate.py`` check on trajectories).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from replicate.ode import (DOP853_A, DOP853_B, DOP853_C, DOP853_DENSE, DOP853_E3, DOP853_E5,
                           DOPRI_A, DOPRI_B, DOPRI_C, DOPRI_DENSE, DOPRI_E)


def rooted_trees(max_order):
    """``[(order, gamma, children)]``: every rooted tree up to ``max_order`` once, its children
    given as indices of smaller trees in the list (a tree is the multiset of its subtrees)."""
    trees = [(1, 1, ())]
    for order in range(2, max_order + 1):
        def forests(remaining, smallest):
            # multisets of subtrees (indices >= smallest) with orders summing to ``remaining``
            if remaining == 0:
                yield ()
                return
            for index in range(smallest, len(trees)):
                size = trees[index][0]
                if size <= remaining and size < order:
                    for rest in forests(remaining - size, index):
                        yield (index, *rest)

        for children in list(forests(order - 1, 0)):
            gamma = order * math.prod(trees[c][1] for c in children)
            trees.append((order, gamma, children))
    return trees


TREES = rooted_trees(8)


def test_tree_enumeration_counts_the_rooted_trees():
    # number of rooted trees of order 1..8 (OEIS A000081)
    counts = [sum(1 for t in TREES if t[0] == q) for q in range(1, 9)]
    assert counts == [1, 1, 2, 4, 9, 20, 48, 115]


def violations(a, weights, order, scale=lambda q: 1.0):
    """Largest ``|b . Phi(t) - scale(|t|) / gamma(t)|`` over the trees of each order up to
    ``order`` (a list indexed by order - 1)."""
    phi = []
    worst = [0.0] * order
    for size, gamma, children in TREES:
        if size > order:
            break
        g = np.ones(a.shape[0])
        for c in children:
            g = g * (a @ phi[c])
        phi.append(g)
        worst[size - 1] = max(worst[size - 1], abs(weights @ g - scale(size) / gamma))
    return worst


def padded(weights, size):
    out = np.zeros(size)
    out[: len(weights)] = weights
    return out


@pytest.mark.parametrize("a, c", [(DOPRI_A, DOPRI_C), (DOP853_A, DOP853_C)])
def test_stage_points_are_the_row_sums(a, c):
    np.testing.assert_allclose(a.sum(axis=1), c, rtol=0, atol=1e-14)


def test_dopri5_has_order_5_and_an_order_4_embedded_solution():
    assert max(violations(DOPRI_A, DOPRI_B, 5)) < 1e-15
    # DOPRI_E = b5 - b4
    assert max(violations(DOPRI_A, DOPRI_B - DOPRI_E, 4)) < 1e-15
    assert violations(DOPRI_A, DOPRI_B - DOPRI_E, 5)[4] > 1e-4  # and only order 4
    assert violations(DOPRI_A, DOPRI_B, 6)[5] > 1e-4


def test_dop853_has_order_8_and_embedded_solutions_of_orders_5_and_3():
    a = DOP853_A[:13, :13]  # the step's stages; row 12 (FSAL) = the weights
    b = padded(DOP853_B, 13)
    np.testing.assert_array_equal(a[12, :12], DOP853_B)
    assert max(violations(a, b, 8)) < 1e-13, violations(a, b, 8)
    # the estimators are b - b5 and b - b3
    fifth = b - padded(DOP853_E5, 13)
    third = b - padded(DOP853_E3, 13)
    assert max(violations(a, fifth, 5)) < 1e-13
    assert violations(a, fifth, 6)[5] > 1e-6
    assert max(violations(a, third, 3)) < 1e-13
    assert violations(a, third, 4)[3] > 1e-6


def dopri5_dense_weights(theta):
    """Weights ``b(theta)`` of DOPRI5's dense output (Hairer's ``rcont1..5``, ``rcont1 = y``)."""
    e0, e6 = np.eye(7)[0], np.eye(7)[6]
    w1 = DOPRI_B
    w2 = e0 - w1
    w3 = w1 - e6 - w2
    w4 = DOPRI_DENSE
    th1 = 1.0 - theta
    return theta * (w1 + th1 * (w2 + theta * (w3 + th1 * w4)))


def dop853_dense_weights(theta):
    """Weights ``b(theta)`` over the 16 stages of DOP853's dense output (``rcont1..8``)."""
    eye = np.eye(16)
    w = [None, padded(DOP853_B, 16)]
    w.append(eye[0] - w[1])
    w.append(w[1] - eye[12] - w[2])
    w.extend(DOP853_DENSE)
    th1 = 1.0 - theta
    acc = w[7]
    for j in range(6, 0, -1):
        acc = w[j] + (theta if j % 2 == 0 else th1) * acc
    return theta * acc


THETAS = (0.1, 0.37, 0.5, 0.81, 1.0)


@pytest.mark.parametrize("theta", THETAS)
def test_dopri5_dense_output_has_order_4(theta):
    worst = violations(DOPRI_A, dopri5_dense_weights(theta), 4, lambda q: theta**q)
    assert max(worst) < 1e-15, worst


@pytest.mark.parametrize("theta", THETAS)
def test_dop853_dense_output_has_order_7(theta):
    weights = dop853_dense_weights(theta)
    worst = violations(DOP853_A, weights, 7, lambda q: theta**q)
    assert max(worst) < 1e-12, worst
    if theta < 1.0:
        # order 7, not 8, inside the step
        assert violations(DOP853_A, weights, 8, lambda q: theta**q)[7] > 1e-9


def test_dop853_dense_output_ends_on_the_step_solution():
    np.testing.assert_allclose(dop853_dense_weights(1.0), padded(DOP853_B, 16), atol=1e-13)
    np.testing.assert_allclose(dop853_dense_weights(0.0), 0.0, atol=0)
