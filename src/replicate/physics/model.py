"""The non-dimensional 3-DOF helical-gear model: parameter vector, vector field, Jacobian, events.

States ``y = (X1, X2, X3, X4, X5, X6)`` = axial pinion displacement and velocity, axial gear
displacement and velocity, relative torsional displacement and velocity, all over the half
backlash ``b_c``; time ``tau = omega_n t``. With ``c = 1/tan(beta)``,

    E  = e_0 + e_a cos(Omega tau),          E' = -e_a Omega sin(Omega tau)
    D  = X5 - c X1 + c X3 - E,              D' = X6 - c X2 + c X4 - E'
    P  = 2 xi33 D' + k33 (1 + k cos(Omega tau + phi)) f(D)
    F  = f_m + f_a cos(omega_a_ratio Omega tau)
    X2' = -2 xi11 X2 - k11 X1 - mu_p (P + f_z)
    X4' = -2 xi22 X4 - k22 X3 + mu_g (P + f_z)
    X6' = c X2' - c X4' + F - P

with ``f = f_PL`` (System A) or an odd polynomial (System B). The derivation from the paper's
three equations of motion, and the structural properties (the closed 1-DOF equation for ``D``,
the four axial Lyapunov exponents, the constant divergence), are in ``docs/model.md``.

All compiled kernels take one flat float64 parameter vector ``p``: the scalars laid out by the
``I_*`` constants below (the one source of truth for the layout), then, from ``I_BACKLASH`` on,
the backlash function's block ``[kind code, n, data]`` (``replicate.physics.backlash_family``);
``pack_parameters`` builds it from a validated :class:`~replicate.settings.case.Case` and a
backlash function. One vector carries everything a kernel needs, for every function of the
family: System A is ``piecewise_linear`` with contact stiffness 1, System B a ``polynomial``
(any order); each kind has its own compiled fields (``FAMILY_FIELDS``); docs/model.md, section 7.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Mapping

import numpy as np

from replicate._numba import jit
from replicate.ode import VectorField, no_events
from replicate.physics.backlash import _root_of_case
from replicate.physics.backlash_family import (
    BLOCK_KIND,
    CODES as backlash_codes,
    KIND_PIECEWISE_LINEAR,
    KIND_POLYNOMIAL,
    KIND_SMOOTHED_DEAD_ZONE,
    KIND_TABULATED,
    BacklashFunction,
    PiecewiseLinear,
    Polynomial,
    family_events,
    from_block,
    from_mapping as backlash_from_mapping,
    piecewise_linear_slope,
    piecewise_linear_value,
    polynomial_slope,
    polynomial_value,
    smoothed_dead_zone_slope,
    smoothed_dead_zone_value,
    tabulated_slope,
    tabulated_value,
)

#: Names of the scalar entries of the parameter vector, in order. Case-file names where they
#: exist; ``omega`` is the excitation frequency Omega, ``cot_beta`` = 1/tan(beta) (what enters
#: the equations), ``cos_phi``/``sin_phi`` derived from ``phi``; the backlash block follows.
#: Build it with ``pack_parameters`` only.
PARAMETER_NAMES = (
    "omega",
    "xi11",
    "xi22",
    "xi33",
    "k11",
    "k22",
    "k33",
    "k",
    "mu_p",
    "mu_g",
    "cot_beta",
    "b",
    "e_0",
    "e_a",
    "f_m",
    "f_a",
    "omega_a_ratio",
    "phi",
    "f_z",
    "cos_phi",
    "sin_phi",
)
I_OMEGA = 0
I_XI11 = 1
I_XI22 = 2
I_XI33 = 3
I_K11 = 4
I_K22 = 5
I_K33 = 6
I_K = 7
I_MU_P = 8
I_MU_G = 9
I_COT_BETA = 10
I_B = 11
I_E0 = 12
I_EA = 13
I_FM = 14
I_FA = 15
I_OMEGA_A_RATIO = 16
I_PHI = 17
I_FZ = 18
#: cos(phi) and sin(phi), derived from ``phi`` by ``pack_parameters``: the kernels expand
#: cos(Omega t + phi) so that one cos/sin pair of Omega t serves every term of the field.
I_COS_PHI = 19
I_SIN_PHI = 20
#: Where the backlash function's block ``[kind code, n, data]`` starts
#: (``replicate.physics.backlash_family``).
I_BACKLASH = 21

N_STATE = 6
STATE_NAMES = ("X1", "X2", "X3", "X4", "X5", "X6")
#: Observables reported by the integrator (running max/min over the recorded window):
#: ``OBS_D`` = the relative mesh displacement D.
OBS_D = 0
N_OBSERVABLES = 1
#: The contact boundaries D = b and D = -b (System A's kinks; for the smooth functions they
#: only mark contact loss): the sweep's event functions (:func:`contact_events`).
N_EVENTS_A = 2
#: ``inside_signs`` for ``integrate_periods``: inside the backlash when D - b < 0 and D + b > 0.
CONTACT_LOSS_SIGNS = (-1.0, 1.0)

#: Name -> index in the parameter vector.
PARAMETER_INDEX = {name: i for i, name in enumerate(PARAMETER_NAMES)}
# The indices are literal module constants because numba freezes globals at compile time; this
# ties them to the names at import.
assert [I_OMEGA, I_XI11, I_XI22, I_XI33, I_K11, I_K22, I_K33, I_K, I_MU_P, I_MU_G, I_COT_BETA,
        I_B, I_E0, I_EA, I_FM, I_FA, I_OMEGA_A_RATIO, I_PHI, I_FZ, I_COS_PHI, I_SIN_PHI] == \
    list(range(21))
assert I_BACKLASH == len(PARAMETER_NAMES)


# --------------------------------------------------------------------------------------------
# compiled kernels


@jit
def relative_displacement_kernel(t, y, p):
    """Relative mesh displacement ``D = X5 - X1/tan(beta) + X3/tan(beta) - E(t)``."""
    return _displacement(y, p, math.cos(p[I_OMEGA] * t))


@jit
def _displacement(y, p, cos_wt):
    cot = p[I_COT_BETA]
    return y[4] - cot * y[0] + cot * y[2] - (p[I_E0] + p[I_EA] * cos_wt)


@jit
def _stiffness(p, cos_wt, sin_wt):
    """k33 (1 + k cos(Omega t + phi)), expanded with the stored cos(phi), sin(phi)."""
    return p[I_K33] * (1.0 + p[I_K] * (cos_wt * p[I_COS_PHI] - sin_wt * p[I_SIN_PHI]))


@jit
def _field(t, y, p, cos_wt, sin_wt, f, dydt):
    """Fill ``dydt`` given cos/sin of Omega t and the backlash force ``f = f(D)``."""
    omega = p[I_OMEGA]
    cot = p[I_COT_BETA]
    e_rate = -p[I_EA] * omega * sin_wt
    d_rate = y[5] - cot * y[1] + cot * y[3] - e_rate
    mesh = 2.0 * p[I_XI33] * d_rate + _stiffness(p, cos_wt, sin_wt) * f
    force = p[I_FM]
    if p[I_FA] != 0.0:  # skip a cos when the force fluctuation is off (the paper case)
        force += p[I_FA] * math.cos(p[I_OMEGA_A_RATIO] * omega * t)
    a_pinion = -2.0 * p[I_XI11] * y[1] - p[I_K11] * y[0] - p[I_MU_P] * (mesh + p[I_FZ])
    a_gear = -2.0 * p[I_XI22] * y[3] - p[I_K22] * y[2] + p[I_MU_G] * (mesh + p[I_FZ])
    dydt[0] = y[1]
    dydt[1] = a_pinion
    dydt[2] = y[3]
    dydt[3] = a_gear
    dydt[4] = y[5]
    dydt[5] = cot * a_pinion - cot * a_gear + force - mesh


@jit
def _jacobian(p, cos_wt, sin_wt, slope, jac):
    """Fill the 6x6 ``jac`` given cos/sin of Omega t and the backlash slope ``f'(D)``."""
    cot = p[I_COT_BETA]
    xi33 = p[I_XI33]
    ks = _stiffness(p, cos_wt, sin_wt) * slope
    # gradient of the mesh force P with respect to (X1, ..., X6)
    g0 = -cot * ks
    g1 = -2.0 * xi33 * cot
    g2 = cot * ks
    g3 = 2.0 * xi33 * cot
    g4 = ks
    g5 = 2.0 * xi33
    mu_p = p[I_MU_P]
    mu_g = p[I_MU_G]
    for i in range(6):
        for j in range(6):
            jac[i, j] = 0.0
    jac[0, 1] = 1.0
    jac[2, 3] = 1.0
    jac[4, 5] = 1.0
    jac[1, 0] = -p[I_K11] - mu_p * g0
    jac[1, 1] = -2.0 * p[I_XI11] - mu_p * g1
    jac[1, 2] = -mu_p * g2
    jac[1, 3] = -mu_p * g3
    jac[1, 4] = -mu_p * g4
    jac[1, 5] = -mu_p * g5
    jac[3, 0] = mu_g * g0
    jac[3, 1] = mu_g * g1
    jac[3, 2] = -p[I_K22] + mu_g * g2
    jac[3, 3] = -2.0 * p[I_XI22] + mu_g * g3
    jac[3, 4] = mu_g * g4
    jac[3, 5] = mu_g * g5
    jac[5, 0] = cot * jac[1, 0] - cot * jac[3, 0] - g0
    jac[5, 1] = cot * jac[1, 1] - cot * jac[3, 1] - g1
    jac[5, 2] = cot * jac[1, 2] - cot * jac[3, 2] - g2
    jac[5, 3] = cot * jac[1, 3] - cot * jac[3, 3] - g3
    jac[5, 4] = cot * jac[1, 4] - cot * jac[3, 4] - g4
    jac[5, 5] = cot * jac[1, 5] - cot * jac[3, 5] - g5


@jit
def contact_events(t, y, p, g):
    """The contact boundaries ``g[0] = D - b``, ``g[1] = D + b`` (``p[I_B]``) of the 6-state field,
    whatever its backlash function: System A's kinks, which the integrator must not step across;
    for the smooth functions they only make the time inside the backlash exact."""
    d = relative_displacement_kernel(t, y, p)
    g[0] = d - p[I_B]
    g[1] = d + p[I_B]


# The fields of the backlash family: one compiled field per kind, each calling its kind's kernels
# on the block at p[I_BACKLASH:]. Not one field that dispatches on the kind code: that cost
# 2.0-2.9 times a kind's own field per evaluation, 1.3-1.4 times per sweep integration
# (benchmarks/bench_backlash_family.py, measured against the paper's own System A and B fields,
# which these replaced bitwise: ``piecewise_linear`` with k = 1 is System A, ``polynomial``
# System B).


@jit
def _phase(t, y, p):
    """cos and sin of Omega t and D at (t, y): what every kind's field needs first."""
    wt = p[I_OMEGA] * t
    cos_wt = math.cos(wt)
    return cos_wt, math.sin(wt), _displacement(y, p, cos_wt)


@jit
def rhs_piecewise_linear(t, y, p, dydt):
    """Vector field with a ``piecewise_linear`` block (half backlash b, contact stiffness k) at ``p[I_BACKLASH:]``."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _field(t, y, p, cos_wt, sin_wt, piecewise_linear_value(d, p, I_BACKLASH), dydt)


@jit
def jac_piecewise_linear(t, y, p, jac):
    """Jacobian of :func:`rhs_piecewise_linear`."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _jacobian(p, cos_wt, sin_wt, piecewise_linear_slope(d, p, I_BACKLASH), jac)


@jit
def events_piecewise_linear(t, y, p, g):
    """The kinks of a ``piecewise_linear`` block, ``g = (D - b, D + b)`` as :func:`contact_events`."""
    family_events(relative_displacement_kernel(t, y, p), p, I_BACKLASH, g)


@jit
def rhs_polynomial(t, y, p, dydt):
    """Vector field with a ``polynomial`` block (odd polynomial) at ``p[I_BACKLASH:]``."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _field(t, y, p, cos_wt, sin_wt, polynomial_value(d, p, I_BACKLASH), dydt)


@jit
def jac_polynomial(t, y, p, jac):
    """Jacobian of :func:`rhs_polynomial`."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _jacobian(p, cos_wt, sin_wt, polynomial_slope(d, p, I_BACKLASH), jac)


@jit
def rhs_smoothed_dead_zone(t, y, p, dydt):
    """Vector field with a ``smoothed_dead_zone`` block (f_PL with C-infinity corners) at ``p[I_BACKLASH:]``."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _field(t, y, p, cos_wt, sin_wt, smoothed_dead_zone_value(d, p, I_BACKLASH), dydt)


@jit
def jac_smoothed_dead_zone(t, y, p, jac):
    """Jacobian of :func:`rhs_smoothed_dead_zone`."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _jacobian(p, cos_wt, sin_wt, smoothed_dead_zone_slope(d, p, I_BACKLASH), jac)


@jit
def rhs_tabulated(t, y, p, dydt):
    """Vector field with a ``tabulated`` block (monotone cubic Hermite table) at ``p[I_BACKLASH:]``."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _field(t, y, p, cos_wt, sin_wt, tabulated_value(d, p, I_BACKLASH), dydt)


@jit
def jac_tabulated(t, y, p, jac):
    """Jacobian of :func:`rhs_tabulated`."""
    cos_wt, sin_wt, d = _phase(t, y, p)
    _jacobian(p, cos_wt, sin_wt, tabulated_slope(d, p, I_BACKLASH), jac)


@jit
def observables(t, y, p, out):
    """Observables for the integrator's recorder: ``out[OBS_D] = D`` (contact loss when
    ``|D| < b``; System B outside its fit domain when ``|D| > B``)."""
    out[OBS_D] = relative_displacement_kernel(t, y, p)


@jit
def _relative_displacement_series(t, y, p, out):
    for i in range(t.shape[0]):
        out[i] = relative_displacement_kernel(t[i], y[i], p)


# --------------------------------------------------------------------------------------------
# the reduced mesh equation (docs/model.md, section "A closed equation for D")
#
# D'' = X6' - c X2' + c X4' - E'' = F(tau) - P + e_a Omega^2 cos(Omega tau), with
# P = 2 xi33 D' + s(tau) f(D): the mesh coordinate obeys a closed, periodically forced 1-DOF
# equation in which neither the helix angle nor the mass ratios nor e_0 appear. State
# ``z = (D, D')``; the kernels read the same parameter vector ``p`` as the 6-state field.

N_MESH_STATE = 2
MESH_STATE_NAMES = ("D", "D'")


@jit
def _mesh_field(t, z, p, f, dzdt):
    """Fill ``dzdt`` of the mesh equation given the backlash force ``f = f(D)``."""
    omega = p[I_OMEGA]
    wt = omega * t
    cos_wt = math.cos(wt)
    force = p[I_FM] + p[I_EA] * omega * omega * cos_wt
    if p[I_FA] != 0.0:
        force += p[I_FA] * math.cos(p[I_OMEGA_A_RATIO] * wt)
    dzdt[0] = z[1]
    dzdt[1] = force - 2.0 * p[I_XI33] * z[1] - _stiffness(p, cos_wt, math.sin(wt)) * f


@jit
def _mesh_jacobian(t, p, slope, jac):
    wt = p[I_OMEGA] * t
    jac[0, 0] = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -_stiffness(p, math.cos(wt), math.sin(wt)) * slope
    jac[1, 1] = -2.0 * p[I_XI33]


@jit
def mesh_rhs_piecewise_linear(t, z, p, dzdt):
    _mesh_field(t, z, p, piecewise_linear_value(z[0], p, I_BACKLASH), dzdt)


@jit
def mesh_jac_piecewise_linear(t, z, p, jac):
    _mesh_jacobian(t, p, piecewise_linear_slope(z[0], p, I_BACKLASH), jac)


@jit
def mesh_rhs_polynomial(t, z, p, dzdt):
    _mesh_field(t, z, p, polynomial_value(z[0], p, I_BACKLASH), dzdt)


@jit
def mesh_jac_polynomial(t, z, p, jac):
    _mesh_jacobian(t, p, polynomial_slope(z[0], p, I_BACKLASH), jac)


@jit
def mesh_rhs_smoothed_dead_zone(t, z, p, dzdt):
    _mesh_field(t, z, p, smoothed_dead_zone_value(z[0], p, I_BACKLASH), dzdt)


@jit
def mesh_jac_smoothed_dead_zone(t, z, p, jac):
    _mesh_jacobian(t, p, smoothed_dead_zone_slope(z[0], p, I_BACKLASH), jac)


@jit
def mesh_rhs_tabulated(t, z, p, dzdt):
    _mesh_field(t, z, p, tabulated_value(z[0], p, I_BACKLASH), dzdt)


@jit
def mesh_jac_tabulated(t, z, p, jac):
    _mesh_jacobian(t, p, tabulated_slope(z[0], p, I_BACKLASH), jac)


@jit
def mesh_events(t, z, p, g):
    """The contact boundaries ``D = b`` and ``D = -b``: System A's kinks; for the smooth functions
    they only mark where contact is lost, so crossings can be counted (grazing detection)."""
    g[0] = z[0] - p[I_B]
    g[1] = z[0] + p[I_B]


@jit
def mesh_observables(t, z, p, out):
    """``out[OBS_D] = D``, as for the 6-state field."""
    out[OBS_D] = z[0]


# --------------------------------------------------------------------------------------------
# the mesh equation with the forcing frequency as a third state, Omega' = 0 (the continuation's
# dG/dOmega from the variational equations: their third column is (dz/dOmega, 1), issue 24)
#
# At fixed t the mesh equation depends on Omega through its forcing alone:
#   d/dOmega [F_m + e_a Omega^2 cos(Omega t) + F_a cos(r Omega t)]
#       = e_a Omega (2 cos(Omega t) - Omega t sin(Omega t)) - F_a r t sin(r Omega t),
#   d/dOmega [k33 (1 + k cos(Omega t + phi))] = -k33 k t sin(Omega t + phi),
# so the Jacobian's column of Omega is (0, that forcing derivative - (stiffness derivative) f(D)).
# The kinks D = -/+ b do not move with Omega and the field is continuous across them, so the
# saltation matrix of the augmented field is the identity there as well (the jump of the field,
# which every saltation term multiplies, is zero): the Omega column passes a kink unchanged.

N_MESH_OMEGA_STATE = 3
MESH_OMEGA_STATE_NAMES = ("D", "D'", "Omega")


@jit
def _mesh_omega_column(t, p, f, jac):
    """The Omega column of the augmented Jacobian given the backlash force ``f = f(D)`` (the
    2 x 2 mesh block is the kind's own Jacobian; the Omega row is zero)."""
    omega = p[I_OMEGA]
    wt = omega * t
    cos_wt = math.cos(wt)
    sin_wt = math.sin(wt)
    d_force = p[I_EA] * omega * (2.0 * cos_wt - wt * sin_wt)
    if p[I_FA] != 0.0:
        d_force -= p[I_FA] * p[I_OMEGA_A_RATIO] * t * math.sin(p[I_OMEGA_A_RATIO] * wt)
    d_stiffness = -p[I_K33] * p[I_K] * t * (sin_wt * p[I_COS_PHI] + cos_wt * p[I_SIN_PHI])
    jac[0, 2] = 0.0
    jac[1, 2] = d_force - d_stiffness * f
    jac[2, 0] = 0.0
    jac[2, 1] = 0.0
    jac[2, 2] = 0.0


@jit
def mesh_omega_rhs_piecewise_linear(t, z, p, dzdt):
    mesh_rhs_piecewise_linear(t, z, p, dzdt)
    dzdt[2] = 0.0


@jit
def mesh_omega_jac_piecewise_linear(t, z, p, jac):
    mesh_jac_piecewise_linear(t, z, p, jac)
    _mesh_omega_column(t, p, piecewise_linear_value(z[0], p, I_BACKLASH), jac)


@jit
def mesh_omega_rhs_polynomial(t, z, p, dzdt):
    mesh_rhs_polynomial(t, z, p, dzdt)
    dzdt[2] = 0.0


@jit
def mesh_omega_jac_polynomial(t, z, p, jac):
    mesh_jac_polynomial(t, z, p, jac)
    _mesh_omega_column(t, p, polynomial_value(z[0], p, I_BACKLASH), jac)


@jit
def mesh_omega_rhs_smoothed_dead_zone(t, z, p, dzdt):
    mesh_rhs_smoothed_dead_zone(t, z, p, dzdt)
    dzdt[2] = 0.0


@jit
def mesh_omega_jac_smoothed_dead_zone(t, z, p, jac):
    mesh_jac_smoothed_dead_zone(t, z, p, jac)
    _mesh_omega_column(t, p, smoothed_dead_zone_value(z[0], p, I_BACKLASH), jac)


@jit
def mesh_omega_rhs_tabulated(t, z, p, dzdt):
    mesh_rhs_tabulated(t, z, p, dzdt)
    dzdt[2] = 0.0


@jit
def mesh_omega_jac_tabulated(t, z, p, jac):
    mesh_jac_tabulated(t, z, p, jac)
    _mesh_omega_column(t, p, tabulated_value(z[0], p, I_BACKLASH), jac)


#: mesh rhs -> (rhs, jac) of the same field with Omega as its third state
MESH_OMEGA_FIELDS = {
    mesh_rhs_piecewise_linear: (mesh_omega_rhs_piecewise_linear,
                                mesh_omega_jac_piecewise_linear),
    mesh_rhs_polynomial: (mesh_omega_rhs_polynomial, mesh_omega_jac_polynomial),
    mesh_rhs_smoothed_dead_zone: (mesh_omega_rhs_smoothed_dead_zone,
                                  mesh_omega_jac_smoothed_dead_zone),
    mesh_rhs_tabulated: (mesh_omega_rhs_tabulated, mesh_omega_jac_tabulated),
}


#: kind code -> (rhs, jac, mesh rhs, mesh jac) of the backlash family's compiled fields
FAMILY_FIELDS = {
    KIND_PIECEWISE_LINEAR: (rhs_piecewise_linear, jac_piecewise_linear,
                            mesh_rhs_piecewise_linear, mesh_jac_piecewise_linear),
    KIND_POLYNOMIAL: (rhs_polynomial, jac_polynomial, mesh_rhs_polynomial, mesh_jac_polynomial),
    KIND_SMOOTHED_DEAD_ZONE: (rhs_smoothed_dead_zone, jac_smoothed_dead_zone,
                              mesh_rhs_smoothed_dead_zone, mesh_jac_smoothed_dead_zone),
    KIND_TABULATED: (rhs_tabulated, jac_tabulated, mesh_rhs_tabulated, mesh_jac_tabulated),
}


# --------------------------------------------------------------------------------------------
# parameter vector


def pack_scalars(case, omega: float) -> np.ndarray:
    """The scalars of the parameter vector of ``case`` at excitation frequency ``omega``
    (``PARAMETER_NAMES``; no backlash block: for what reads only the scalars, such as the axial
    closed forms)."""
    omega = _check_omega(omega)
    params = case.parameters
    values = dict(params)
    values["omega"] = omega
    values["cot_beta"] = 1.0 / math.tan(math.radians(params["beta_deg"]))
    values["cos_phi"] = math.cos(params["phi"])
    values["sin_phi"] = math.sin(params["phi"])
    missing = [name for name in PARAMETER_NAMES if name not in values]
    if missing:
        raise ValueError(f"`case` lacks model parameter(s) {missing}; allowed case: {case!r}")
    return np.array([float(values[name]) for name in PARAMETER_NAMES], dtype=np.float64)


def with_omega(p: np.ndarray, omega: float) -> np.ndarray:
    """A copy of the parameter vector ``p`` at another excitation frequency."""
    q = np.array(p, dtype=np.float64, copy=True)
    q[I_OMEGA] = _check_omega(omega)
    return q


def pack_parameters(case, omega: float, backlash: BacklashFunction) -> np.ndarray:
    """The parameter vector of ``case`` at ``omega`` with the backlash function ``backlash``: the
    scalars (:func:`pack_scalars`), then ``backlash.block()`` from ``I_BACKLASH``."""
    if not isinstance(backlash, BacklashFunction):
        raise ValueError(
            "`backlash` must be a replicate.physics.backlash_family spec (PiecewiseLinear, "
            f"Polynomial, SmoothedDeadZone, Tabulated), got {backlash!r}"
        )
    b_case = float(case.parameters["b"])
    b_own = getattr(backlash, "b", b_case)
    if b_own != b_case:
        # the contact-loss events, contact_loss and the mesh events read the case's b (p[I_B])
        raise ValueError(
            f"the {backlash.kind} backlash function's half backlash `b` = {b_own!r} must equal "
            f"case {case.name!r}'s parameters.b = {b_case!r}"
        )
    return np.concatenate((pack_scalars(case, omega), backlash.block()))


def backlash_of(p: np.ndarray) -> BacklashFunction:
    """The backlash function whose block the parameter vector ``p`` carries."""
    return from_block(p[I_BACKLASH:])


def events_are_kinks(p: np.ndarray) -> bool:
    """Whether the field of ``p`` has kinks on ``D = -/+ b`` (piecewise_linear, System A), so an
    event landing that gives up has stepped the field across a kink. For the smooth functions
    the events ``D = -/+ b`` only mark contact loss."""
    return int(p[I_BACKLASH + BLOCK_KIND]) == KIND_PIECEWISE_LINEAR


def lands_on_contact(p: np.ndarray) -> bool:
    """Whether an integration of the field of ``p`` ends its steps on the crossings of the
    contact boundaries ``D = -/+ b`` (``IntegratorOptions(event_mode="land")``): where its
    backlash function turns a corner there (``BacklashFunction.corner_at_contact``: System A's
    kinks, the smoothed dead zone's corner bands). Elsewhere the slope is continuous across
    them (the polynomial is smooth; a table's PCHIP interpolant is C1, its curvature jumping at
    its knots, one of which may lie at -/+ b), and the crossings can be only marked."""
    return backlash_codes[int(p[I_BACKLASH + BLOCK_KIND])].corner_at_contact


def _check_omega(omega) -> float:
    try:
        value = float(omega)
    except (TypeError, ValueError):
        raise ValueError(f"`omega` must be a number > 0, got {omega!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"`omega` must be a finite number > 0, got {omega!r}")
    return value


# --------------------------------------------------------------------------------------------
# the model object


def gear_model(
    case,
    system: str,
    omega: float,
    *,
    coefficients: np.ndarray | None = None,
    fit_results=None,
    root: str | Path | None = None,
) -> VectorField:
    """The helical-gear vector field of ``case`` for its system ``system`` at ``omega``.

    Returns a :class:`~replicate.ode.VectorField` with ``period = 2 pi / omega``, one
    observable (``D``, index ``OBS_D``) and the parameter vector ``params``: the field of the
    system's backlash function (``case.system(system)``, :func:`backlash_model`); for System A
    (``piecewise_linear``) its event functions are the kinks ``D -/+ b`` (for the contact-loss
    fraction pass ``inside_signs=CONTACT_LOSS_SIGNS`` to the integrator). ``coefficients``
    replace a ``polynomial``'s published, fitted or listed coefficients; ``fit_results`` (path of
    ``table1_fit_coefficients.csv`` or {order: coefficients}) is required for a fitted
    polynomial; ``root`` is the workflow directory holding ``data/published`` and the tables.
    """
    omega = _check_omega(omega)
    function = case.system(system)["backlash"]
    if root is None:
        root = _root_of_case(case)
    if coefficients is None:
        backlash = backlash_from_mapping(function, b=case.parameters["b"], root=root,
                                         fit_results=fit_results)
    elif function["kind"] == "polynomial":
        values = np.asarray(coefficients, dtype=np.float64)
        if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
            raise ValueError(f"`coefficients` must be a non-empty 1-D array of finite numbers "
                             f"(powers 1, 3, 5, ...), got {coefficients!r}")
        backlash = Polynomial(coefficients=tuple(values),
                              linear_beyond=function.get("linear_beyond", 0.0))
    else:
        raise ValueError(f"`coefficients` must be None for system {system!r} "
                         f"({function['kind']}), got {coefficients!r}")
    return dataclasses.replace(backlash_model(case, backlash, omega),
                               name=f"{case.name}:{system}")


def mesh_model(
    case,
    system: str,
    omega: float,
    *,
    coefficients: np.ndarray | None = None,
    fit_results=None,
    root: str | Path | None = None,
) -> VectorField:
    """The reduced mesh equation ``z = (D, D')`` of ``case`` for ``system`` at ``omega``.

    Same arguments as :func:`gear_model` and the same parameter vector. Both systems carry the
    two event functions ``D -/+ b`` (System A's kinks; for System B crossing markers only).
    """
    full = gear_model(case, system, omega, coefficients=coefficients, fit_results=fit_results,
                      root=root)
    return mesh_field_from(full)


def backlash_model(case, backlash: BacklashFunction, omega: float) -> VectorField:
    """The helical-gear vector field of ``case`` at ``omega`` with any backlash function of
    ``replicate.physics.backlash_family`` (its parameter vector: :func:`pack_parameters`).

    The compiled field is that of the function's kind (``FAMILY_FIELDS``: ``rhs_<kind>``,
    ``jac_<kind>``); its event functions are the function's declared kinks (``backlash.kinks``:
    ``D - b``, ``D + b`` for piecewise_linear, :func:`events_piecewise_linear`; none otherwise).
    A kind with its own ``b`` must have the case's ``b``.
    """
    omega = _check_omega(omega)
    p = pack_parameters(case, omega, backlash)
    rhs, jac = FAMILY_FIELDS[backlash.code][:2]
    return VectorField(
        rhs=rhs,
        jac=jac,
        events=events_piecewise_linear if backlash.kinks else no_events,
        n_events=len(backlash.kinks),
        observables=observables,
        n_observables=N_OBSERVABLES,
        n_state=N_STATE,
        params=p,
        period=mesh_period(omega),
        name=f"{case.name}:{backlash.kind}",
        state_names=STATE_NAMES,
    )


def mesh_field_from(full: VectorField) -> VectorField:
    """The mesh equation with the parameter vector (and so the system) of a 6-state field."""
    rhs, jac = FAMILY_FIELDS[int(full.params[I_BACKLASH + BLOCK_KIND])][2:]
    return VectorField(
        rhs=rhs,
        jac=jac,
        events=mesh_events,
        n_events=N_EVENTS_A,
        observables=mesh_observables,
        n_observables=N_OBSERVABLES,
        n_state=N_MESH_STATE,
        params=full.params,
        period=full.period,
        name=f"{full.name}:mesh",
        state_names=MESH_STATE_NAMES,
        # integrated many times per job: its own 2-state kernel, one per backlash kind
        specialise=True,
    )


def mesh_omega_field(mesh: VectorField) -> VectorField:
    """The mesh equation ``mesh`` with the forcing frequency as a third state of rate 0,
    ``(D, D', Omega)``: its variational equations carry ``d(D, D')/dOmega`` at fixed time in
    their third column (the kernels read Omega from the parameter vector; the state only
    carries the column). Same events (the kinks do not move with Omega), observables, period."""
    if mesh.rhs not in MESH_OMEGA_FIELDS:
        raise ValueError(f"`mesh` must be a mesh equation of this model (mesh_field_from), got "
                         f"the field {mesh.name!r}")
    rhs, jac = MESH_OMEGA_FIELDS[mesh.rhs]
    return dataclasses.replace(mesh, rhs=rhs, jac=jac, n_state=N_MESH_OMEGA_STATE,
                               name=f"{mesh.name}:omega", state_names=MESH_OMEGA_STATE_NAMES)


def mesh_state(t: float, y, p: np.ndarray) -> np.ndarray:
    """``(D, D')`` of the 6-state ``y`` at time ``t``."""
    y = np.asarray(y, dtype=np.float64)
    cot = p[I_COT_BETA]
    omega = p[I_OMEGA]
    e_rate = -p[I_EA] * omega * math.sin(omega * t)
    d = float(relative_displacement_kernel(float(t), y, p))
    return np.array([d, y[5] - cot * y[1] + cot * y[3] - e_rate])


def full_state(t: float, z, axial, p: np.ndarray) -> np.ndarray:
    """The 6-state with mesh state ``z = (D, D')`` and axial state ``axial = (X1..X4)`` at ``t``."""
    x1, x2, x3, x4 = (float(v) for v in axial)
    cot = p[I_COT_BETA]
    omega = p[I_OMEGA]
    e = p[I_E0] + p[I_EA] * math.cos(omega * t)
    e_rate = -p[I_EA] * omega * math.sin(omega * t)
    return np.array([x1, x2, x3, x4, z[0] + cot * x1 - cot * x3 + e,
                     z[1] + cot * x2 - cot * x4 + e_rate])


def axial_matrix(p: np.ndarray) -> np.ndarray:
    """The constant 4x4 matrix ``A`` of the homogeneous axial system ``a' = A a`` (a = X1..X4):
    the mesh force drives it but does not depend on it, so it carries the four axial Floquet
    multipliers ``eig(expm(A n T))`` of every periodic orbit."""
    a = np.zeros((4, 4))
    a[0, 1] = a[2, 3] = 1.0
    a[1, 0], a[1, 1] = -p[I_K11], -2.0 * p[I_XI11]
    a[3, 2], a[3, 3] = -p[I_K22], -2.0 * p[I_XI22]
    return a


def axial_eigenvalues(p: np.ndarray) -> np.ndarray:
    """The four eigenvalues of :func:`axial_matrix` in closed form, ``-xi +/- sqrt(xi^2 - k)``
    per axial mode (complex when underdamped)."""
    out = []
    for xi, stiff in ((p[I_XI11], p[I_K11]), (p[I_XI22], p[I_K22])):
        root = np.sqrt(complex(xi * xi - stiff))
        out += [-xi + root, -xi - root]
    return np.array(out, dtype=np.complex128)


def axial_transition(p: np.ndarray, t: float) -> np.ndarray:
    """``expm(A t)`` of :func:`axial_matrix`, per axial mode in closed form: the block
    ``[[0, 1], [-k, -2 xi]]`` has the eigenvectors ``(1, lambda)``, so its exponential is
    ``V diag(exp(lambda t)) V^-1`` with ``V = [[1, 1], [lambda_1, lambda_2]]``. A critically
    damped mode (``lambda_1 = lambda_2``, not diagonalisable) takes scipy's ``expm``. About 100
    times cheaper than ``expm`` of the 4x4 matrix, which the continuation needs at every point."""
    lam = axial_eigenvalues(p)
    out = np.zeros((4, 4))
    for block in (0, 1):
        l1, l2 = lam[2 * block], lam[2 * block + 1]
        if abs(l1 - l2) <= 1e-8 * max(1.0, abs(l1)):
            from scipy.linalg import expm

            i = 2 * block
            out[i:i + 2, i:i + 2] = expm(axial_matrix(p)[i:i + 2, i:i + 2] * t)
            continue
        e1, e2 = np.exp(l1 * t), np.exp(l2 * t)
        # V diag(e) V^-1 with V^-1 = [[l2, -1], [-l1, 1]] / (l2 - l1)
        phi = np.array([[l2 * e1 - l1 * e2, e2 - e1],
                        [l1 * l2 * (e1 - e2), l2 * e2 - l1 * e1]]) / (l2 - l1)
        out[2 * block:2 * block + 2, 2 * block:2 * block + 2] = phi.real
    return out


# --------------------------------------------------------------------------------------------
# derived quantities the sweeps need


def relative_displacement(t, y, p: np.ndarray) -> np.ndarray | float:
    """``D`` at time(s) ``t`` and state(s) ``y`` (shape (6,) or (n, 6))."""
    y = np.asarray(y, dtype=np.float64)
    if y.ndim == 1:
        return float(relative_displacement_kernel(float(t), y, p))
    t = np.broadcast_to(np.asarray(t, dtype=np.float64), (y.shape[0],)).copy()
    out = np.empty(y.shape[0])
    _relative_displacement_series(t, np.ascontiguousarray(y), p, out)
    return out


def contact_loss(t, y, p: np.ndarray):
    """Whether the teeth are separated, ``|D| < b`` (inside the backlash), at ``(t, y)``."""
    return np.abs(relative_displacement(t, y, p)) < p[I_B]


def divergence(p: np.ndarray) -> float:
    """Divergence of the vector field, constant: ``-2 (xi11 + xi22 + xi33)`` (docs/model.md)."""
    return -2.0 * (float(p[I_XI11]) + float(p[I_XI22]) + float(p[I_XI33]))


def axial_exponents(p: np.ndarray) -> np.ndarray:
    """The four Lyapunov exponents of the linear axial block (real parts of its eigenvalues).

    ``-xi, -xi`` per axial mode when underdamped (``k_ii > xi_ii**2``), otherwise
    ``-xi +/- sqrt(xi**2 - k_ii)``. Sorted in descending order.
    """
    return np.sort(axial_eigenvalues(p).real)[::-1].copy()


def mesh_period(omega: float) -> float:
    """Period ``2 pi / Omega`` of the mesh excitation (non-dimensional time)."""
    return 2.0 * math.pi / _check_omega(omega)


def rest_state(p: np.ndarray, system: str) -> np.ndarray:
    """The loaded static equilibrium without excitation (``E = e_0``, ``k = 0``, ``f_a = 0``).

    Statics: ``k33 f(D*) = f_m``, ``k11 X1 = -mu_p (f_m + f_z)``, ``k22 X3 = mu_g (f_m + f_z)``,
    ``X5 = D* + e_0 + c X1 - c X3``. System A: ``D* = b + f_m/k33`` (``-b + ...`` if
    ``f_m < 0``, ``0`` if ``f_m = 0``). System B: the root of ``f_h(D) = f_m/k33`` on the
    branch of positive slope nearest System A's ``D*``. A convenient initial condition in
    contact.
    """
    d_star = rest_displacement(p, system)
    cot = p[I_COT_BETA]
    x1 = -p[I_MU_P] * (p[I_FM] + p[I_FZ]) / p[I_K11]
    x3 = p[I_MU_G] * (p[I_FM] + p[I_FZ]) / p[I_K22]
    return np.array([x1, 0.0, x3, 0.0, d_star + p[I_E0] + cot * x1 - cot * x3, 0.0])


def rest_mesh_state(p: np.ndarray, system: str) -> np.ndarray:
    """``(D, D')`` of :func:`rest_state` at ``t = 0``, from the mesh quantities alone:
    ``(D* - e_a, 0)`` (``E(0) = e_0 + e_a``, ``E'(0) = 0``). Computed directly rather than through
    :func:`mesh_state` so that it does not carry the rounding of ``X5 - c X1 + c X3``, which
    depends on the helix angle and the mass ratios although ``D`` does not."""
    return np.array([rest_displacement(p, system) - p[I_EA], 0.0])


def rest_displacement(p: np.ndarray, system: str) -> float:
    """``D*`` of the loaded static equilibrium, ``k33 f(D*) = f_m`` (see :func:`rest_state`).

    The vector carries its backlash function, and ``system`` is not read: piecewise_linear
    ``D* = b sign(f_m) + f_m / (k33 k)``
    (System A's for ``k = 1``); polynomial as System B; the smoothed dead zone System A's ``D*``
    when that lies beyond the corner band, else the root of ``f(D) = f_m / k33`` in it; a table
    the root of ``f(D) = f_m / k33`` (``f`` is non-decreasing) nearest System A's ``D*``.
    """
    load = p[I_FM] / p[I_K33]
    d_a = p[I_B] * np.sign(load) + load
    d_star = _rest_displacement_of(backlash_of(p), load, d_a)
    return float(d_star)


def polynomial_rest_displacement(coefficients, parameters: Mapping) -> float:
    """``D*`` of a polynomial function with a case's ``parameters`` (names as in
    ``case.parameters``): what :func:`rest_displacement` gives for it, before any vector."""
    return float(_polynomial_rest(np.asarray(coefficients, dtype=float), *_load_and_start(parameters)))


def _polynomial_rest(coefficients, load: float, d_a: float) -> float:
    """The root of ``f_h(D) = load`` with positive slope nearest ``d_a``."""
    poly = np.zeros(2 * len(coefficients) + 1)
    poly[1::2] = coefficients
    roots = np.polynomial.Polynomial(poly - np.eye(1, poly.size)[0] * load).roots()
    slope = np.polynomial.Polynomial(poly).deriv()
    real = [r.real for r in roots if abs(r.imag) < 1e-9 and slope(r.real) > 0]
    if not real:
        raise ValueError(f"the polynomial has no static equilibrium of positive slope, "
                         f"f(D*) = f_m / k33 = {load!r} with f'(D*) > 0")
    return min(real, key=lambda r: abs(r - d_a))


def static_rest_displacement(backlash: BacklashFunction, parameters: Mapping) -> float:
    """``D*`` of ``backlash`` with a case's ``parameters`` (names as in ``case.parameters``):
    what :func:`rest_displacement` gives for it, before any vector; ValueError naming why there is
    none (the function never reaches the load, or no root has positive slope)."""
    return float(_rest_displacement_of(backlash, *_load_and_start(parameters)))


def _load_and_start(parameters: Mapping) -> tuple[float, float]:
    """``f_m / k33`` and System A's ``D*`` (where the search for ``D*`` starts) of a case's
    ``parameters``."""
    load = parameters["f_m"] / parameters["k33"]
    return load, parameters["b"] * np.sign(load) + load


def _rest_displacement_of(backlash: BacklashFunction, load: float, d_a: float) -> float:
    if isinstance(backlash, Polynomial):
        d_star = _polynomial_rest(np.array(backlash.coefficients), load, d_a)
        if 0.0 < backlash.linear_beyond < abs(d_star):
            raise ValueError(
                f"the rest displacement D* = {d_star!r} of the polynomial lies beyond its "
                f"`linear_beyond` = {backlash.linear_beyond!r}, where the function is no longer "
                "the polynomial: choose linear_beyond > |D*|"
            )
        return d_star
    if isinstance(backlash, PiecewiseLinear):
        return backlash.b * np.sign(load) + load / backlash.k
    if abs(load) >= 0.5 * getattr(backlash, "epsilon", math.inf):
        return d_a  # the smoothed dead zone is f_PL beyond its corner band
    return _monotone_root(backlash, load, d_a)


def _monotone_root(backlash: BacklashFunction, load: float, start: float) -> float:
    """A root of ``f(D) = load`` for a non-decreasing ``f``, bracketed outward from ``start``."""
    from scipy.optimize import brentq

    def residual(d):
        return float(backlash.evaluate(np.array([d]))[0]) - load

    if residual(start) == 0.0:
        return start
    width = 1.0
    for _ in range(60):
        lo, hi = start - width, start + width
        if residual(lo) <= 0.0 <= residual(hi):
            return brentq(residual, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        width *= 2.0
    raise ValueError(
        f"the {backlash.kind} backlash function never reaches f_m / k33 = {load!r}: no static "
        "equilibrium (a table whose end slope is 0 is bounded)"
    )
