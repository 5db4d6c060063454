"""The homogeneously stretched axon and its phase separation (the capillary, Rayleigh-Plateau regime).

A solid bilayer cylinder stretched uniformly by ``lambda`` along its axis has, by incompressibility, ``r = R /
sqrt(lambda)`` in both layers: ``F = diag(lambda^-1/2, lambda^-1/2, lambda)``.  Its energy per radian and unit
reference length is (``constitutive.strain_energy`` in each layer, the tension on the current area)::

    e(lambda) = rho^2/2 W_i(F) + (1 - rho^2)/2 W_o(F) + Gamma lambda^(1/2),

and its axial force ``e'`` and stiffness ``e''`` are the derivatives of this one expression (``constitutive.Jet``);
in closed form ``e'' = rho^2/2 (1 + 2 lambda^-3) + (1 - rho^2)/2 mu ((B_RR + B_TT) lambda^-3 + B_ZZ) - Gamma
lambda^(-3/2) / 4`` (the tests check it).

* ``e''(1) = 0`` is the long-wave limit of the linear analysis (``linear.general.long_wave_gamma``).
* ``e`` loses convexity somewhere once ``Gamma > convexity_threshold`` = ``min_lambda 4 lambda^(3/2)
  e_el''(lambda)`` (``sqrt(32)`` for the homogeneous cylinder, Xuan & Biggins, PRE 95, 053106, 2017).
* Where ``e`` is not convex a long axon at fixed length (mean stretch 1) separates into two
  phases of stretches ``lambda_thick < 1 < lambda_thin`` given by the common tangent (Maxwell
  construction), ``e'(a) = e'(b) = T``, ``e(b) - e(a) = T (b - a)``, in reference-length fractions
  from ``f a + (1 - f) b = 1``: a bulge of radius ``a^-1/2`` and a neck of radius ``b^-1/2``,
  rather than periodic beads (``coexistence``; the finite elements in ``workflows.capillary``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .constitutive import AXOPLASM_METRIC, AXOPLASM_MODULUS, Jet, active_metric, strain_energy
from .model import Axon

__all__ = ["stretch_energy", "stretch_tension", "stretch_stiffness", "convexity_threshold", "Coexistence", "coexistence",
           "maxwell_tension"]


def _energy(axon: Axon, lam, gamma: float) -> Jet:
    """``e`` and its first two derivatives at the stretches ``lam``."""
    axon.require_undrained("the homogeneous stretch (r = R / sqrt(lambda))")
    x = Jet(np.asarray(lam, dtype=float), 1.0, 0.0)
    s = x ** -0.5
    F = np.array([[s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, x]], dtype=object)
    inner = strain_energy(F, AXOPLASM_METRIC, AXOPLASM_MODULUS)
    outer = strain_energy(F, active_metric(axon.lambda_theta, axon.lambda_z), axon.mu)
    return axon.rho**2 / 2 * inner + (1 - axon.rho**2) / 2 * outer + gamma * x**0.5


def stretch_energy(axon: Axon, lam, gamma: float | None = None):
    """``e(lambda)``: energy per radian and unit reference length of the homogeneously stretched axon."""
    return _energy(axon, lam, axon.gamma if gamma is None else gamma).v


def stretch_tension(axon: Axon, lam, gamma: float | None = None):
    """``e'(lambda)``, the axial force per radian of the stretched axon."""
    return _energy(axon, lam, axon.gamma if gamma is None else gamma).d1


def stretch_stiffness(axon: Axon, lam, gamma: float | None = None):
    """``e''(lambda)``."""
    return _energy(axon, lam, axon.gamma if gamma is None else gamma).d2


def convexity_threshold(axon: Axon) -> tuple:
    """``(Gamma_c, lambda_c)``: the smallest tension at which ``e`` loses convexity, and where (``sqrt(32)``, ``2^(1/3)`` homogeneous).

    ``e''`` is ``e_el'' - Gamma lambda^(-3/2) / 4``: convex for every ``lambda`` while ``Gamma <= 4 lambda^(3/2) e_el''``."""
    f = lambda x: 4.0 * math.exp(1.5 * x) * float(stretch_stiffness(axon, math.exp(x), 0.0))  # noqa: E731
    res = minimize_scalar(f, bounds=(-3.0, 3.0), method="bounded", options={"xatol": 1e-12})
    return float(res.fun), float(math.exp(res.x))


@dataclass(frozen=True)
class Coexistence:
    """The two phases of the Maxwell construction at ``gamma`` (stretches, radii, axial force, thick fraction at mean stretch 1)."""

    gamma: float
    lambda_thick: float
    lambda_thin: float
    tension: float
    radius_bulge: float
    radius_neck: float
    thick_fraction: float | None  # None: a mean stretch 1 lies outside the binodal (the straight axon is stable)

    def to_dict(self):
        return asdict(self)


def coexistence(axon: Axon, gamma: float | None = None) -> Coexistence | None:
    """The common tangent of ``e(lambda)`` at ``gamma`` (default the axon's), or ``None`` if ``e`` is convex.

    Spinodal points ``s1 < s2`` (``e'' = 0``, Brent on each side of the minimum of ``lambda^(3/2) e''``),
    then the axial force ``T`` in ``(e'(s2), e'(s1))`` at which the outer roots ``a(T) < s1``,
    ``b(T) > s2`` of ``e' = T`` bound equal areas, ``e(b) - e(a) = T (b - a)`` (Brent on ``T``).
    """
    gamma = axon.gamma if gamma is None else gamma
    g_c, lam_c = convexity_threshold(axon)
    if gamma <= g_c:
        return None
    x = lambda lam: math.log(lam)  # noqa: E731
    ess = lambda t: float(stretch_stiffness(axon, math.exp(t), gamma))  # noqa: E731
    s1 = math.exp(brentq(ess, x(lam_c) - 12.0, x(lam_c), xtol=1e-15))
    s2 = math.exp(brentq(ess, x(lam_c), x(lam_c) + 12.0, xtol=1e-15))
    tension = lambda lam: float(stretch_tension(axon, lam, gamma))  # noqa: E731

    def outer_roots(T):
        a = math.exp(brentq(lambda t: tension(math.exp(t)) - T, x(s1) - 20.0, x(s1), xtol=1e-15))
        b = math.exp(brentq(lambda t: tension(math.exp(t)) - T, x(s2), x(s2) + 20.0, xtol=1e-15))
        return a, b

    def area(T):
        a, b = outer_roots(T)
        return float(stretch_energy(axon, b, gamma) - stretch_energy(axon, a, gamma)) - T * (b - a)

    lo, hi = tension(s2), tension(s1)
    eps = 1e-12 * (hi - lo)
    T = brentq(area, lo + eps, hi - eps, xtol=1e-15 * max(1.0, abs(hi)), rtol=1e-15)
    a, b = outer_roots(T)
    f = (b - 1.0) / (b - a)
    return Coexistence(gamma, a, b, T, a**-0.5, b**-0.5, f if 0.0 < f < 1.0 else None)


def maxwell_tension(axon: Axon) -> float:
    """The tension ``Gamma_M`` at which the straight axon (``lambda = 1``) becomes one of the two phases of the Maxwell
    construction (its binodal): ``(lambda_thick - 1)(lambda_thin - 1)`` changes sign there (Brent, from the convexity
    threshold up).  Below it no two-phase state of mean stretch 1 exists; above it a long tethered axon can lower its
    energy by separating into a bulge and a neck: in the Maxwell picture the first-order transition of an infinitely long
    axon, the limit of the fold of its localised bulge as the length grows."""
    g_c, _ = convexity_threshold(axon)

    def inside(gamma):
        c = coexistence(axon, gamma)
        return (c.lambda_thick - 1.0) * (c.lambda_thin - 1.0)

    lo, hi = g_c * (1.0 + 1e-9), g_c * 1.01
    while inside(hi) > 0:
        lo, hi = hi, hi * 1.1
    return float(brentq(inside, lo, hi, xtol=1e-13 * hi, rtol=1e-14))
