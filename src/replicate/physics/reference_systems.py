"""Reference vector fields with published or closed-form behaviour, for validating the engine.

Each factory returns a :class:`~replicate.ode.VectorField` built on the same contract as the
gear model, so the tests and benchmarks exercise the very code paths the sweeps use.

* :func:`lorenz`: ``x' = sigma (y - x)``, ``y' = x (rho - z) - y``, ``z' = x y - beta z``
  (Lorenz 1963). Divergence ``-(sigma + 1 + beta)``, constant.
* :func:`rossler`: ``x' = -y - z``, ``y' = x + a y``, ``z' = b + z (x - c)`` (Rossler 1976).
  Divergence ``a + x - c``, varies along the orbit.
* :func:`ueda`: ``x'' + k x' + x^3 = B cos t`` (Ueda's oscillator, the chaotic "Japanese
  attractor" at ``k = 0.05``, ``B = 7.5``). Period ``2 pi``, divergence ``-k``.
* :func:`forced_linear_oscillator`: ``x'' + 2 zeta x' + x = F cos(Omega t)``. Both Lyapunov
  exponents equal ``-zeta`` (underdamped), and the periodic response is known in closed form.
* :func:`gear_oscillator`: the single-degree-of-freedom gear-pair oscillator with a dead-zone
  (piecewise-linear, continuous) backlash force, ``x'' + 2 zeta x' + f_PL(x) = f_m +
  f_a cos(Omega t)``, ``f_PL(x) = x - b`` (x > b), ``0`` (|x| <= b), ``x + b`` (x < -b), with
  events ``x - b`` and ``x + b``. Undamped and unforced, its motion alternates free flight
  through the gap and half periods ``pi`` in contact, so crossing times, maxima and the time
  spent inside the gap are known in closed form; damped and forced, it is chaotic in places
  (Kahraman & Singh, J. Sound Vib. 142, 49-75, 1990).
* :func:`forced_duffing`: ``x'' + delta x' + x + gamma x^3 = F cos(Omega t)``, the hardening
  Duffing oscillator. Its frequency response folds for ``F`` above a threshold; in
  ``(Omega, F)`` the two fold curves meet at a cusp, which first-order harmonic balance
  (``x = a cos(Omega t - theta)``) places in closed form (:func:`duffing_cusp_harmonic_balance`;
  Nayfeh & Mook, *Nonlinear Oscillations* 1979, section 4.1).
* :func:`floquet_normal_form`: a linear, periodically forced planar system built so that its
  monodromy matrix and Lyapunov exponents are known exactly and move with the forcing frequency
  as chosen: ``z = R(nu t) w``, ``w' = diag(l1, l2) w``, i.e. ``z' = (nu J + R(nu t) diag(l1, l2)
  R(nu t)^T) z + (F cos(Omega t), 0)`` with ``l1 = g (Omega - Omega_c)``, ``l2 = l1 + d`` and
  ``nu = w0 + k Omega / 2``. Over one forcing period ``T = 2 pi / Omega`` the monodromy is
  ``R(nu T) diag(exp(l1 T), exp(l2 T))`` (:func:`floquet_normal_form_monodromy`): with ``d = 0``
  a complex pair ``exp(l1 T +/- i nu T)`` that crosses the unit circle at ``Omega_c`` (a
  Neimark-Sacker point of the forced system; the gear model's complex pair cannot reach it), with
  ``w0 = 0``, ``k = 1`` the real pair ``-exp(l1 T)``, ``-exp(l2 T)`` whose first crosses -1 at
  ``Omega_c`` (a period doubling). Its Lyapunov exponents are ``l1`` and ``l2`` exactly: from
  ``t0 = 0`` each QR interval's tangent matrix has orthogonal columns of lengths
  ``exp(l_i Delta)``, so a renormalisation time that is off by a fraction shifts each estimate by
  that fraction of a known value.

Parameter vectors are laid out by the ``*_PARAMETERS`` tuples. The published parameters and
largest exponents of Lorenz, Rossler and Ueda live in
``data/published/reference_lyapunov_exponents.yaml``; :func:`published_reference` reads them and
:func:`reference_system` builds the field with them.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import yaml

from replicate._numba import jit
from replicate.ode import VectorField
from replicate.physics.backlash import piecewise_linear, piecewise_linear_derivative
from replicate.settings.paths import workflow_root

LORENZ_PARAMETERS = ("sigma", "rho", "beta")
ROSSLER_PARAMETERS = ("a", "b", "c")
UEDA_PARAMETERS = ("damping", "forcing")
LINEAR_OSCILLATOR_PARAMETERS = ("zeta", "forcing", "omega")
GEAR_OSCILLATOR_PARAMETERS = ("zeta", "f_m", "f_a", "omega", "b")
DUFFING_PARAMETERS = ("delta", "gamma", "forcing", "omega")
FLOQUET_NORMAL_FORM_PARAMETERS = ("growth", "omega_c", "detuning", "rotation", "half_turns",
                                  "forcing", "omega")


# --------------------------------------------------------------------------------------------
# Lorenz


@jit
def lorenz_rhs(t, y, p, dydt):
    dydt[0] = p[0] * (y[1] - y[0])
    dydt[1] = y[0] * (p[1] - y[2]) - y[1]
    dydt[2] = y[0] * y[1] - p[2] * y[2]


@jit
def lorenz_jac(t, y, p, jac):
    jac[0, 0] = -p[0]
    jac[0, 1] = p[0]
    jac[0, 2] = 0.0
    jac[1, 0] = p[1] - y[2]
    jac[1, 1] = -1.0
    jac[1, 2] = -y[0]
    jac[2, 0] = y[1]
    jac[2, 1] = y[0]
    jac[2, 2] = -p[2]


def lorenz(sigma: float, rho: float, beta: float) -> VectorField:
    """The Lorenz system."""
    return VectorField(rhs=lorenz_rhs, jac=lorenz_jac, n_state=3,
                       params=np.array([sigma, rho, beta]), name="lorenz",
                       state_names=("x", "y", "z"))


# --------------------------------------------------------------------------------------------
# Rossler


@jit
def rossler_rhs(t, y, p, dydt):
    dydt[0] = -y[1] - y[2]
    dydt[1] = y[0] + p[0] * y[1]
    dydt[2] = p[1] + y[2] * (y[0] - p[2])


@jit
def rossler_jac(t, y, p, jac):
    jac[0, 0] = 0.0
    jac[0, 1] = -1.0
    jac[0, 2] = -1.0
    jac[1, 0] = 1.0
    jac[1, 1] = p[0]
    jac[1, 2] = 0.0
    jac[2, 0] = y[2]
    jac[2, 1] = 0.0
    jac[2, 2] = y[0] - p[2]


def rossler(a: float, b: float, c: float) -> VectorField:
    """The Rossler system."""
    return VectorField(rhs=rossler_rhs, jac=rossler_jac, n_state=3, params=np.array([a, b, c]),
                       name="rossler", state_names=("x", "y", "z"))


# --------------------------------------------------------------------------------------------
# Ueda (Duffing without linear stiffness)


@jit
def ueda_rhs(t, y, p, dydt):
    dydt[0] = y[1]
    dydt[1] = -p[0] * y[1] - y[0] * y[0] * y[0] + p[1] * math.cos(t)


@jit
def ueda_jac(t, y, p, jac):
    jac[0, 0] = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -3.0 * y[0] * y[0]
    jac[1, 1] = -p[0]


def ueda(damping: float, forcing: float) -> VectorField:
    """Ueda's oscillator ``x'' + k x' + x^3 = B cos t`` (period ``2 pi``)."""
    return VectorField(rhs=ueda_rhs, jac=ueda_jac, n_state=2,
                       params=np.array([damping, forcing]), period=2.0 * math.pi, name="ueda",
                       state_names=("x", "v"))


# --------------------------------------------------------------------------------------------
# forced linear oscillator


@jit
def linear_oscillator_rhs(t, y, p, dydt):
    dydt[0] = y[1]
    dydt[1] = -2.0 * p[0] * y[1] - y[0] + p[1] * math.cos(p[2] * t)


@jit
def linear_oscillator_jac(t, y, p, jac):
    jac[0, 0] = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -1.0
    jac[1, 1] = -2.0 * p[0]


def forced_linear_oscillator(zeta: float, forcing: float, omega: float) -> VectorField:
    """``x'' + 2 zeta x' + x = F cos(Omega t)`` (period ``2 pi / Omega``)."""
    return VectorField(rhs=linear_oscillator_rhs, jac=linear_oscillator_jac, n_state=2,
                       params=np.array([zeta, forcing, omega]), period=2.0 * math.pi / omega,
                       name="forced_linear_oscillator", state_names=("x", "v"))


def linear_oscillator_response(zeta: float, forcing: float, omega: float, t) -> np.ndarray:
    """Closed-form steady state ``(x, v)`` of :func:`forced_linear_oscillator` at times ``t``."""
    t = np.asarray(t, dtype=np.float64)
    denom = (1.0 - omega**2) ** 2 + (2.0 * zeta * omega) ** 2
    a = forcing * (1.0 - omega**2) / denom  # cos coefficient
    b = forcing * 2.0 * zeta * omega / denom  # sin coefficient
    x = a * np.cos(omega * t) + b * np.sin(omega * t)
    v = omega * (-a * np.sin(omega * t) + b * np.cos(omega * t))
    return np.stack([x, v], axis=-1)


# --------------------------------------------------------------------------------------------
# single-DOF gear oscillator with dead-zone backlash (kinked, continuous force)


@jit
def gear_oscillator_rhs(t, y, p, dydt):
    dydt[0] = y[1]
    dydt[1] = -2.0 * p[0] * y[1] - piecewise_linear(y[0], p[4]) + p[1] + p[2] * math.cos(p[3] * t)


@jit
def gear_oscillator_jac(t, y, p, jac):
    jac[0, 0] = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -piecewise_linear_derivative(y[0], p[4])
    jac[1, 1] = -2.0 * p[0]


@jit
def gear_oscillator_events(t, y, p, g):
    g[0] = y[0] - p[4]
    g[1] = y[0] + p[4]


@jit
def gear_oscillator_observables(t, y, p, out):
    out[0] = piecewise_linear(y[0], p[4])


def gear_oscillator(zeta: float, f_m: float, f_a: float, omega: float, b: float) -> VectorField:
    """``x'' + 2 zeta x' + f_PL(x) = f_m + f_a cos(Omega t)``; events ``x - b``, ``x + b``;
    observable: the contact force ``f_PL(x)``. ``omega = 0`` gives an unforced field (no period)."""
    period = 2.0 * math.pi / omega if omega > 0 else None
    return VectorField(rhs=gear_oscillator_rhs, jac=gear_oscillator_jac,
                       events=gear_oscillator_events, n_events=2,
                       observables=gear_oscillator_observables, n_observables=1, n_state=2,
                       params=np.array([zeta, f_m, f_a, omega, b]), period=period,
                       name="gear_oscillator", state_names=("x", "v"))


# --------------------------------------------------------------------------------------------
# forced Duffing oscillator (hardening)


@jit
def duffing_rhs(t, y, p, dydt):
    dydt[0] = y[1]
    dydt[1] = -p[0] * y[1] - y[0] - p[1] * y[0] ** 3 + p[2] * math.cos(p[3] * t)


@jit
def duffing_jac(t, y, p, jac):
    jac[0, 0] = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -1.0 - 3.0 * p[1] * y[0] * y[0]
    jac[1, 1] = -p[0]


def forced_duffing(delta: float, gamma: float, forcing: float, omega: float) -> VectorField:
    """``x'' + delta x' + x + gamma x^3 = F cos(Omega t)`` (period ``2 pi / Omega``)."""
    return VectorField(rhs=duffing_rhs, jac=duffing_jac, n_state=2,
                       params=np.array([delta, gamma, forcing, omega]),
                       period=2.0 * math.pi / omega, name="forced_duffing", state_names=("x", "v"))


def duffing_cusp_harmonic_balance(delta: float, gamma: float) -> tuple[float, float]:
    """``(Omega_c, F_c)``: the cusp of the fold curves of :func:`forced_duffing` by first-order
    harmonic balance. With ``A = a^2``, ``s = 1 - Omega^2``, ``k = 3 gamma / 4`` the response
    is ``A ((s + k A)^2 + delta^2 Omega^2) = F^2``; its folds at fixed ``F`` (``d/dA = 0``) are
    the roots ``y = s + k A`` of ``3 y^2 - 2 s y + delta^2 Omega^2 = 0``, which coincide where
    ``s^2 = 3 delta^2 Omega^2``: ``Omega_c^2 - sqrt(3) delta Omega_c - 1 = 0``, and there
    ``A = -2 s / (3 k)``, ``F_c^2 = -8 s^3 / (27 k)``."""
    omega_c = 0.5 * (math.sqrt(3.0) * delta + math.sqrt(3.0 * delta**2 + 4.0))
    s = 1.0 - omega_c**2
    k = 0.75 * gamma
    return omega_c, math.sqrt(-8.0 * s**3 / (27.0 * k))


# --------------------------------------------------------------------------------------------
# a forced linear system with chosen Floquet multipliers


@jit
def _normal_form_rates(p):
    """``(l1, l2, nu)`` of :func:`floquet_normal_form` at its ``omega = p[6]``."""
    l1 = p[0] * (p[6] - p[1])
    return l1, l1 + p[2], p[3] + 0.5 * p[4] * p[6]


@jit
def floquet_normal_form_jac(t, y, p, jac):
    l1, l2, nu = _normal_form_rates(p)
    s, c = math.sin(nu * t), math.cos(nu * t)
    d = l2 - l1
    jac[0, 0] = l1 + d * s * s
    jac[0, 1] = -nu - d * s * c
    jac[1, 0] = nu - d * s * c
    jac[1, 1] = l1 + d * c * c


@jit
def floquet_normal_form_rhs(t, y, p, dydt):
    l1, l2, nu = _normal_form_rates(p)
    s, c = math.sin(nu * t), math.cos(nu * t)
    d = l2 - l1
    dydt[0] = (l1 + d * s * s) * y[0] + (-nu - d * s * c) * y[1] + p[5] * math.cos(p[6] * t)
    dydt[1] = (nu - d * s * c) * y[0] + (l1 + d * c * c) * y[1]


def floquet_normal_form(growth: float, omega_c: float, detuning: float, rotation: float,
                        half_turns: int, forcing: float, omega: float) -> VectorField:
    """``z' = (nu J + R(nu t) diag(l1, l2) R(nu t)^T) z + (F cos(Omega t), 0)``, ``l1 = growth
    (Omega - omega_c)``, ``l2 = l1 + detuning``, ``nu = rotation + half_turns Omega / 2`` (period
    ``2 pi / Omega``). The coefficients have that period for ``detuning = 0`` (they are
    constant) or ``rotation = 0`` with an integer ``half_turns``, and only then."""
    if isinstance(half_turns, bool) or int(half_turns) != half_turns:
        raise ValueError(f"`half_turns` must be an integer, got {half_turns!r}")
    if detuning != 0.0 and rotation != 0.0:
        raise ValueError(f"`rotation` must be 0 when `detuning` is not (the field would not have "
                         f"the forcing period), got rotation {rotation!r}, detuning {detuning!r}")
    if not omega > 0:
        raise ValueError(f"`omega` must be > 0, got {omega!r}")
    return VectorField(rhs=floquet_normal_form_rhs, jac=floquet_normal_form_jac, n_state=2,
                       params=np.array([growth, omega_c, detuning, rotation, half_turns, forcing,
                                        omega], dtype=np.float64),
                       period=2.0 * math.pi / omega, name="floquet_normal_form",
                       state_names=("x", "y"))


def floquet_normal_form_exponents(growth: float, omega_c: float, detuning: float,
                                  omega: float) -> tuple[float, float]:
    """The exact Lyapunov exponents ``(l1, l2)`` of :func:`floquet_normal_form`."""
    l1 = growth * (omega - omega_c)
    return l1, l1 + detuning


def floquet_normal_form_monodromy(growth: float, omega_c: float, detuning: float,
                                  rotation: float, half_turns: int, omega: float) -> np.ndarray:
    """The exact monodromy ``R(nu T) diag(exp(l1 T), exp(l2 T))`` of :func:`floquet_normal_form`
    over one forcing period from ``t0 = 0``."""
    period = 2.0 * math.pi / omega
    l1, l2 = floquet_normal_form_exponents(growth, omega_c, detuning, omega)
    angle = (rotation + 0.5 * half_turns * omega) * period
    turn = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    return turn @ np.diag([math.exp(l1 * period), math.exp(l2 * period)])


# --------------------------------------------------------------------------------------------
# published references

REFERENCE_FILE = Path("data") / "published" / "reference_lyapunov_exponents.yaml"
_FACTORIES = {"lorenz": lorenz, "rossler": rossler, "ueda": ueda}


def published_reference(name: str, root: str | Path | None = None) -> dict:
    """The entry of ``name`` ('lorenz', 'rossler', 'ueda') in the published reference file, with
    its ``parameters`` converted from exact fractions to floats."""
    if name not in _FACTORIES:
        raise ValueError(f"`name` must be one of {sorted(_FACTORIES)}, got {name!r}")
    path = workflow_root(root) / REFERENCE_FILE
    with open(path) as fh:
        entry = dict(yaml.safe_load(fh)["systems"][name])
    entry["parameters"] = {k: float(Fraction(str(v))) for k, v in entry["parameters"].items()}
    return entry


def reference_system(name: str, root: str | Path | None = None) -> VectorField:
    """The reference field ``name`` with its published parameters."""
    return _FACTORIES[name](**published_reference(name, root)["parameters"])
