"""The axon model of Riccobelli (2021), Sec. II, and its exact base state.

An incompressible neo-Hookean bilayer cylinder, made dimensionless with the
outer radius ``Ro = 1`` and the axoplasm's shear modulus ``mu_i = 1``:

* axoplasm ``0 <= R < rho``: passive, shear modulus 1, ``Fa = I``;
* cortex ``rho <= R < 1``: shear modulus ``mu = mu_o / mu_i`` and active strain
  ``Fa = diag(1/lambda_a**2, lambda_a, lambda_a)`` in the cylindrical basis
  (R, Theta, Z), eq. (1).

The reference configuration (``F = I``) is an equilibrium for every ``mu``;
the residual stress it carries is what destabilises the axon.  In the cortex
``Fe = Fa^-1`` so that ``Fe Fe^T = B = diag(lambda_a**4, lambda_a**-2,
lambda_a**-2)``, and the nominal stress is ``P = mu B - p I``, eq. (8).

Everything here is a pure function of plain floats or numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ParameterError",
    "Axon",
    "check_rho",
    "check_lambda_a",
    "check_mu",
    "check_k",
    "check_m",
    "active_stretches",
    "pressure_slope",
    "C1",
    "C2",
    "base_pressure",
    "nominal_stress",
    "energy_density",
    "reference_energy",
]


class ParameterError(ValueError):
    """A model parameter outside its physical range (one-line message)."""


def _finite(name: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return x


def check_rho(rho) -> float:
    """Validate the aspect ratio ``rho = Ri/Ro`` in the open interval (0, 1)."""
    x = _finite("rho", rho)
    if not 0.0 < x < 1.0:
        raise ParameterError(f"rho must be in (0, 1), got {x:g}")
    return x


def check_lambda_a(lambda_a) -> float:
    """Validate the active stretch ``lambda_a`` in (0, 1]."""
    x = _finite("lambda_a", lambda_a)
    if not 0.0 < x <= 1.0:
        raise ParameterError(f"lambda_a must be in (0, 1], got {x:g}")
    return x


def check_mu(mu) -> float:
    """Validate the stiffness ratio ``mu = mu_o/mu_i > 0``."""
    x = _finite("mu", mu)
    if not x > 0.0:
        raise ParameterError(f"mu must be > 0, got {x:g}")
    return x


def check_k(k) -> np.ndarray:
    """Validate wave numbers ``k > 0`` (units of 1/Ro); returns a float array."""
    try:
        arr = np.asarray(k, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"k must be numbers, got {k!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError("k must be finite")
    if not np.all(arr > 0.0):
        raise ParameterError(f"k must be > 0, got {float(arr.min()):g}")
    return arr


def check_m(m) -> int:
    """Validate the azimuthal number, an integer ``m >= 0``."""
    try:
        ok = float(m) == int(m)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or int(m) < 0:
        raise ParameterError(f"m must be an integer >= 0, got {m!r}")
    return int(m)


@dataclass(frozen=True)
class Axon:
    """Geometry and activity of the bilayer: ``rho = Ri/Ro``, ``lambda_a``."""

    rho: float
    lambda_a: float

    def __post_init__(self):
        object.__setattr__(self, "rho", check_rho(self.rho))
        object.__setattr__(self, "lambda_a", check_lambda_a(self.lambda_a))


def active_stretches(lambda_a: float) -> tuple[float, float]:
    """Diagonal of ``B = Fa^-1 Fa^-T`` in the cortex: ``(B_RR, B_TT = B_ZZ)``."""
    return lambda_a**4, lambda_a**-2


def pressure_slope(lambda_a: float) -> float:
    """``A = (lambda_a**6 - 1)/lambda_a**2``: the cortex pressure is ``mu A log R + C2``, eq. (9)."""
    return (lambda_a**6 - 1.0) / lambda_a**2


def C2(lambda_a: float, mu: float) -> float:
    """Cortex pressure constant from the free outer surface ``P_RR(1) = 0`` (Ro = 1)."""
    return mu * lambda_a**4


def C1(rho: float, lambda_a: float, mu: float) -> float:
    """Axoplasm pressure from the continuity of ``P_RR`` at ``R = rho``.

    ``C1 = 1 + mu (lambda_a**6 - 1) log(rho) / lambda_a**2`` (paper, after eq. 9).
    """
    return 1.0 + mu * pressure_slope(lambda_a) * math.log(rho)


def base_pressure(R, rho: float, lambda_a: float, mu: float):
    """Lagrange multiplier ``p(R)`` of the base state, eq. (9)."""
    R = np.asarray(R, dtype=float)
    cortex = mu * pressure_slope(lambda_a) * np.log(np.where(R > 0, R, 1.0)) + C2(lambda_a, mu)
    return np.where(R < rho, C1(rho, lambda_a, mu), cortex)


def nominal_stress(R, rho: float, lambda_a: float, mu: float):
    """Diagonal nominal stress ``(P_RR, P_TT, P_ZZ)`` of the base state, eq. (8)."""
    R = np.asarray(R, dtype=float)
    p = base_pressure(R, rho, lambda_a, mu)
    b_rr, b_tt = active_stretches(lambda_a)
    inner = R < rho
    P_RR = np.where(inner, 1.0, mu * b_rr) - p
    P_TT = np.where(inner, 1.0, mu * b_tt) - p
    return P_RR, P_TT, P_TT.copy()


def energy_density(R, rho: float, lambda_a: float, mu: float):
    """Strain energy density of the base state, eq. (2) with ``Fe = Fa^-1``."""
    R = np.asarray(R, dtype=float)
    b_rr, b_tt = active_stretches(lambda_a)
    psi_cortex = 0.5 * mu * (b_rr + 2.0 * b_tt - 3.0)
    return np.where(R < rho, 0.0, psi_cortex)


def reference_energy(rho: float, lambda_a: float, mu: float, length: float) -> float:
    """Exact energy ``E_th`` of the undeformed axon of the given length (axisymmetric, per radian).

    ``E_th = int_0^L int_rho^1 Psi R dR dZ = Psi_o (1 - rho**2) L / 2``; multiply
    by ``2 pi`` for the whole cylinder.
    """
    b_rr, b_tt = active_stretches(lambda_a)
    return 0.5 * mu * (b_rr + 2.0 * b_tt - 3.0) * 0.5 * (1.0 - rho**2) * length
