"""Consolidation of a long poroelastic cylinder (small strains, incompressible constituents): the exact Bessel series.

docs/derivations.md, "The poroelastic axoplasm in time", the check.  A homogeneous cylinder ``r <= 1`` (Lame
constants ``Lambda``, ``mu_i = 1``, permeability ``kappa``), axially constrained (plane strain), drained at ``r = 1``
(``p = 0``), under a radial pressure ``P0`` applied at ``t = 0``.  With ``M = Lambda + 2`` and ``c = kappa M``::

    p(r, t)/P0   = sum_n 2 M a_n (J0(a_n r) - J0(a_n)) exp(-c a_n^2 t) / (J1(a_n) (M a_n^2 + 4/M - 4)),
    u(1, t)/P0   = -1/(2 (M - 1)) + 2 sum_n exp(-c a_n^2 t) / (M a_n^2 + 4/M - 4),

``a_n`` the positive roots of ``M a J0(a) = 2 J1(a)``.  ``t = 0+``: the undrained response (``p = P0``, ``u = 0``);
``t -> infinity``: the drained one (``p = 0``, ``u(1) = -P0/(2 (Lambda + 1))``).

``osmotic_swelling``: the straight axon (core ``r <= rho`` in its cortex) after a small osmotic step ``dpi`` of the bath
at ``t = 0``, water crossing the interface at the rate ``ell (p - p_b)`` per unit area (docs/derivations.md, "An
osmotic bath"): its Laplace transform, inverted by Talbot's method (mpmath).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq
from scipy.special import j0, j1

__all__ = ["cylinder_displacement", "cylinder_pressure", "cylinder_roots", "osmotic_swelling", "osmotic_swelling_time"]


def cylinder_roots(Lambda: float, n: int = 400) -> np.ndarray:
    """The first ``n`` positive roots of ``M a J0(a) = 2 J1(a)`` (``M = Lambda + 2``), one in each interval between
    consecutive zeros of ``J1`` (bracketed on a grid of step 0.05)."""
    M = Lambda + 2.0
    f = lambda a: M * a * j0(a) - 2.0 * j1(a)
    grid = np.arange(0.05, np.pi * (n + 2), 0.05)
    values = f(grid)
    roots = [brentq(f, a, b, xtol=1e-14) for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0]
    return np.array(roots[:n])


def _decay(Lambda, kappa, t, roots):
    M = Lambda + 2.0
    a = cylinder_roots(Lambda) if roots is None else roots
    return M, a, np.exp(-kappa * M * np.outer(np.atleast_1d(t), a**2)), M * a**2 + 4.0 / M - 4.0


def cylinder_pressure(r, t, Lambda: float, kappa: float = 1.0, P0: float = 1.0, roots=None) -> np.ndarray:
    """``p(r, t)`` (array over ``t`` x ``r``) of the drained cylinder under the step load ``P0`` (see the module)."""
    M, a, decay, denominator = _decay(Lambda, kappa, t, roots)
    r = np.atleast_1d(np.asarray(r, dtype=float))
    shape = (j0(np.outer(r, a)) - j0(a)) * (2.0 * M * a / (j1(a) * denominator))  # r x n
    return P0 * decay @ shape.T


def cylinder_displacement(t, Lambda: float, kappa: float = 1.0, P0: float = 1.0, roots=None) -> np.ndarray:
    """``u(1, t)``: the radial displacement of the surface (see the module)."""
    M, _, decay, denominator = _decay(Lambda, kappa, t, roots)
    return P0 * (-0.5 / (M - 1.0) + decay @ (2.0 / denominator))


def osmotic_swelling(t, rho: float, Lambda: float, stiffness: float, kappa: float = 1.0, membrane: float = 1.0,
                     dpi: float = 1.0, dps: int = 30) -> np.ndarray:
    """``u(rho, t)``, the radial displacement of the interface of the straight axon after the osmotic step ``dpi``
    at ``t = 0`` (small strains about the base state; docs/derivations.md, "An osmotic bath").

    In the core ``M e - p = f(t)`` (``e = div u``, ``M = Lambda + 2``), ``de/dt = kappa Lap p``; at ``R = rho`` the
    membrane's flux ``-kappa dp/dR = ell (p - dpi)`` and the traction ``f = (2 M - k_s) u(rho)/rho``, ``k_s`` the
    swelling ``stiffness`` (``swelling.swelling_stiffness``: the cortex's and the network's).  With
    ``q^2 = s/(kappa M)`` and ``x = q rho``::

        u~(rho, s) = dpi ell rho I1(x)/x / (s [ell (M I0(x) - (2 M - k_s) I1(x)/x) + kappa M q I1(x)]),

    ``u(rho, 0+) = 0`` (undrained), ``u(rho, infinity) = rho dpi/k_s`` (the bath's equilibrium).  ``dps``: mpmath's
    decimal digits."""
    import mpmath as mp

    M, beta = Lambda + 2.0, 2.0 * (Lambda + 2.0) - stiffness
    with mp.workdps(dps):
        def transform(s):
            q = mp.sqrt(s / (kappa * M))
            x = q * rho
            ratio = mp.besseli(1, x) / x
            return dpi * membrane * rho * ratio / (s * (membrane * (M * mp.besseli(0, x) - beta * ratio)
                                                        + kappa * M * q * mp.besseli(1, x)))
        values = [float(mp.invertlaplace(transform, float(ti), method="talbot")) for ti in np.atleast_1d(t)]
    return np.array(values)


def osmotic_swelling_time(rho: float, Lambda: float, stiffness: float, kappa: float = 1.0, membrane: float = 1.0) -> float:
    """The slowest relaxation time ``1/|s_1|`` of ``osmotic_swelling``: its transform's pole nearest 0.  With
    ``q = i alpha/rho`` (``s = -kappa M alpha^2/rho^2``) the denominator vanishes where

        ell (M J0(alpha) - beta J1(alpha)/alpha) = kappa M alpha J1(alpha)/rho,      beta = 2 M - k_s,

    its first positive root (bracketed on a grid, geometric below 0.01 and of step 0.01 above, refined by Brent).  For a slow membrane
    (``ell rho/kappa -> 0``) it tends to ``rho/(ell k_s)``, the water's path through the membrane."""
    M = Lambda + 2.0
    beta = 2.0 * M - stiffness
    f = lambda a: membrane * (M * j0(a) - beta * j1(a) / a) - kappa * M * a * j1(a) / rho
    grid = np.concatenate([np.geomspace(1e-9, 0.01, 300, endpoint=False), np.arange(0.01, 20.0, 0.01)])
    values = f(grid)
    i = int(np.flatnonzero(values[:-1] * values[1:] < 0)[0])
    alpha = brentq(f, grid[i], grid[i + 1], xtol=1e-16, rtol=1e-14)
    return rho**2 / (kappa * M * alpha**2)
