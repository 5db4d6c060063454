"""The straight axon in an osmotic bath: its homogeneous swelling (issue 23; docs/derivations.md, "An osmotic bath").

A poroelastic axoplasm (``Axon.poisson``) whose water exchanges with a bath through the membrane reaches, at long
times, the bath's water potential: its pore pressure becomes ``p_b = p_w + dpi``, ``p_w`` the closed axon's
(``BaseState.pore_pressure``) and ``dpi`` the osmotic step (the bath's potential less the axon's at the start;
``dpi > 0`` a hypo-osmotic bath, water flows in).  At a fixed length the straight axon then swells homogeneously: the
core ``F = diag(a, a, 1)``, the incompressible cortex ``r^2 = R^2 + (a^2 - 1) rho^2``.  ``a`` solves the continuity of
the radial Cauchy stress at the interface ``r = a rho``::

    (a^2 - 1 + 2 Lambda ln a)/a^2 - p_b = sigma_rr(a rho),
    sigma_rr(a rho) = -Gamma/r_o - mu int_rho^1 (B_TT r^2/R^2 - B_RR R^2/r^2) R/r^2 dR,     r_o^2 = 1 + (a^2 - 1) rho^2,

the core's network stress less the bath's pressure on the left (``mu_i = 1``), the cortex's radial equilibrium
``d sigma_rr/dr = (sigma_TT - sigma_rr)/r`` integrated from its outer surface on the right.  At ``dpi = 0``: ``a = 1``.
Linearised, ``a - 1 = dpi/k_s`` with the swelling stiffness ``k_s = 2 + 2 Lambda + 2 (1 - rho^2) mu B_RR - Gamma rho^2``
(``swelling_stiffness``: the long-wave Hessian's ``H_aa/rho^2``, ``general.long_wave_hessian``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

from .basestate import BaseState
from .constitutive import lame_lambda
from .model import Axon

__all__ = ["cortex_radial_stress", "long_wave_step", "osmotic_maximum", "osmotic_step", "slice_gradient", "slice_hessian",
           "swelling_stiffness", "swollen_radii", "swollen_stretch"]


def _state(axon: Axon, mu) -> BaseState:
    if axon.poisson is None:
        raise ValueError("an osmotic bath needs the poroelastic axoplasm (poisson)")
    return BaseState.of(axon, mu)


def cortex_radial_stress(axon: Axon, a: float, mu=None, R: float | None = None) -> float:
    """``sigma_rr`` of the cortex at the reference radius ``R`` (default its inner surface ``rho``, ``r = a rho``) when
    the core has swollen by ``a`` (see the module): the cortex's radial equilibrium, integrated from its free outer
    surface (tension ``Gamma``)."""
    base = _state(axon, mu)
    rho, (B_RR, B_TT, _), s = base.rho, base.metric, (a * a - 1.0) * base.rho**2
    R = rho if R is None else R

    def integrand(R):
        r2 = R * R + s
        return (B_TT * r2 / (R * R) - B_RR * R * R / r2) * R / r2

    integral = quad(integrand, R, 1.0, epsabs=1e-14, epsrel=1e-12, limit=200)[0] if R < 1.0 else 0.0
    return -base.gamma / math.sqrt(1.0 + s) - base.mu * integral


def swelling_stiffness(axon: Axon, mu=None) -> float:
    """``k_s = d dpi/da`` at ``a = 1``: ``2 + 2 Lambda + 2 (1 - rho^2) mu B_RR - Gamma rho^2`` (the module)."""
    base = _state(axon, mu)
    return (2.0 + 2.0 * lame_lambda(axon.poisson) + 2.0 * (1.0 - base.rho**2) * base.mu * base.metric[0]
            - base.gamma * base.rho**2)


def osmotic_step(axon: Axon, a: float, mu=None) -> float:
    """``dpi(a)``: the osmotic step that holds the straight axon swollen by ``a`` (the module's balance solved for the
    bath's pressure, explicit in ``a``)."""
    base = _state(axon, mu)
    Lambda = lame_lambda(axon.poisson)
    network = (a * a - 1.0 + 2.0 * Lambda * math.log(a)) / (a * a)
    return network - float(base.pore_pressure()) - cortex_radial_stress(axon, a, mu)


def osmotic_maximum(axon: Axon, mu=None) -> tuple:
    """``(a_max, dpi_max)``: the largest osmotic step a straight axon holds, and its swelling there (the maximum of
    ``osmotic_step`` over ``a > 1``; the cortex's and the network's stresses saturate as ``a`` grows, so
    ``dpi(a)`` falls back towards ``1 + mu B_RR log(1/rho) - Gamma`` as ``a -> infinity``).  Past it no swollen straight state exists:
    it is the fold at which the homogeneous swelling runs away (the ``k -> 0`` limit of the beading modes)."""
    res = minimize_scalar(lambda x: -osmotic_step(axon, math.exp(x), mu), bounds=(0.0, math.log(50.0)), method="bounded",
                          options={"xatol": 1e-12})
    return math.exp(res.x), -float(res.fun)


def swollen_stretch(axon: Axon, dpi: float, mu=None) -> float:
    """The core's in-plane stretch ``a`` of the straight axon in equilibrium with a bath ``dpi`` above its initial
    water potential (the module; ``a > 1``: swollen, ``a < 1``: shrunk), on the branch from ``a = 1`` (below
    ``osmotic_maximum``).  ``ValueError`` (naming ``osmotic`` and its range here) above that maximum."""
    if dpi == 0.0:
        return 1.0
    f = lambda a: osmotic_step(axon, a, mu) - dpi
    if dpi > 0:
        a_max, dpi_max = osmotic_maximum(axon, mu)
        if dpi > dpi_max:
            raise ValueError(f"osmotic must be at most {dpi_max:.6g} here (the largest step the straight axon holds, at "
                             f"a swelling of {a_max:.4g}; past it the axon swells without bound), got {dpi:g}")
        lo, hi = 1.0, a_max
    else:
        lo, hi = 1e-3, 1.0
        if f(lo) > 0:
            raise ValueError(f"osmotic must be at least {osmotic_step(axon, lo, mu):.6g} here, got {dpi:g}")
    return brentq(f, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)


def swollen_radii(axon: Axon, dpi: float, mu=None) -> dict:
    """The swollen straight axon: ``a``, the interface radius ``a rho``, the outer radius ``r_o`` and the water taken up
    per radian and unit length, ``rho^2 (a^2 - 1)/2`` (``int (J - 1) R dR`` over the core)."""
    a = swollen_stretch(axon, dpi, mu)
    return {"a": a, "interface": a * axon.rho, "outer": math.sqrt(1.0 + (a * a - 1.0) * axon.rho**2),
            "water": 0.5 * axon.rho**2 * (a * a - 1.0)}


def slice_gradient(axon: Axon, a: float, lam: float, dpi: float, mu=None) -> np.ndarray:
    """``(dG/da, dG/dlambda)`` of the grand potential of a slice (per radian and unit reference length) homogeneously
    deformed, the core ``F = diag(a, a, lambda)`` at the bath's pressure ``p_b = p_w + dpi``, the cortex
    ``r^2 = a^2 rho^2 + (R^2 - rho^2)/lambda``::

        G(a, lambda) = rho^2/2 (W_net - p_b (a^2 lambda - 1)) + int_rho^1 W_cortex R dR + Gamma r_o lambda

    (docs/derivations.md, "An osmotic bath": the long waves).  ``dG/da = 0`` is the balance of the module;
    ``dG/dlambda`` the axial force."""
    base = _state(axon, mu)
    rho, (B_RR, B_TT, B_ZZ), m_o = base.rho, base.metric, base.mu
    Lambda, p_b = lame_lambda(axon.poisson), float(base.pore_pressure()) + dpi
    lnJ = math.log(a * a * lam)
    core_a = rho**2 * (a - 1.0 / a + Lambda * lnJ / a - p_b * a * lam)
    core_l = rho**2 / 2 * (lam - 1.0 / lam + Lambda * lnJ / lam - p_b * a * a)

    def dW_dr2(R):
        r2 = a * a * rho**2 + (R * R - rho**2) / lam
        return m_o / 2 * (-B_RR * R * R / (r2 * r2 * lam * lam) + B_TT / (R * R)), r2

    def cortex_a(R):
        return dW_dr2(R)[0] * 2 * a * rho**2 * R

    def cortex_l(R):
        d, r2 = dW_dr2(R)
        return (-d * (R * R - rho**2) / lam**2 + m_o * (-B_RR * R * R / (r2 * lam**3) + B_ZZ * lam)) * R

    opts = {"epsabs": 1e-14, "epsrel": 1e-12, "limit": 200}
    r_o = math.sqrt(a * a * rho**2 + (1.0 - rho**2) / lam)
    g_a = core_a + quad(cortex_a, rho, 1.0, **opts)[0] + base.gamma * lam * a * rho**2 / r_o
    g_l = core_l + quad(cortex_l, rho, 1.0, **opts)[0] + base.gamma * (r_o - (1.0 - rho**2) / (2 * lam * r_o))
    return np.array([g_a, g_l])


def slice_hessian(axon: Axon, dpi: float, mu=None, a: float | None = None, step: float = 1e-5) -> np.ndarray:
    """The Hessian of ``G`` (``slice_gradient``) in ``(a, lambda)`` at the swollen straight axon (``lambda = 1``, ``a``
    default ``swollen_stretch``), by central differences of the exact gradient.  At ``dpi = 0`` it is the closed
    axon's ``general.long_wave_hessian``."""
    a = swollen_stretch(axon, dpi, mu) if a is None else a
    cols = [(slice_gradient(axon, a + e[0], 1.0 + e[1], dpi, mu) - slice_gradient(axon, a - e[0], 1.0 - e[1], dpi, mu))
            / (2 * step) for e in ((step, 0.0), (0.0, step))]
    H = np.array(cols).T
    return 0.5 * (H + H.T)


def long_wave_step(axon: Axon, mu=None) -> float | None:
    """The smallest osmotic step ``0 < dpi < osmotic_maximum`` at which the swollen axon turns unstable at long waves:
    ``det`` of ``slice_hessian`` vanishes (a slice may then swell and stretch at the bath's pressure, the length held on
    average: the ``k -> 0`` limit of the beading modes, localised bulging).  None if it stays positive up to the fold
    (where ``H_aa = 0`` and ``det H`` is ``-H_al^2 <= 0``)."""
    a_max, dpi_max = osmotic_maximum(axon, mu)
    det = lambda d: float(np.linalg.det(slice_hessian(axon, d, mu, a=a_max if d == dpi_max else None)))
    grid = np.linspace(0.0, dpi_max, 41)  # the last point is the fold itself (a = a_max)
    values = [det(d) for d in grid]
    if values[0] <= 0:
        return 0.0
    for d0, d1, v0, v1 in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if v0 * v1 < 0:
            return brentq(det, d0, d1 * (1 - 1e-12) if d1 == dpi_max else d1, xtol=1e-12)
    return None
