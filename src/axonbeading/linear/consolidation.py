"""Consolidation of a long poroelastic cylinder (small strains, incompressible constituents): the exact Bessel series.

docs/derivations.md, "The poroelastic axoplasm in time", the check.  A homogeneous cylinder ``r <= 1`` (Lame
constants ``Lambda``, ``mu_i = 1``, permeability ``kappa``), axially constrained (plane strain), drained at ``r = 1``
(``p = 0``), under a radial pressure ``P0`` applied at ``t = 0``.  With ``M = Lambda + 2`` and ``c = kappa M``::

    p(r, t)/P0   = sum_n 2 M a_n (J0(a_n r) - J0(a_n)) exp(-c a_n^2 t) / (J1(a_n) (M a_n^2 + 4/M - 4)),
    u(1, t)/P0   = -1/(2 (M - 1)) + 2 sum_n exp(-c a_n^2 t) / (M a_n^2 + 4/M - 4),

``a_n`` the positive roots of ``M a J0(a) = 2 J1(a)``.  ``t = 0+``: the undrained response (``p = P0``, ``u = 0``);
``t -> infinity``: the drained one (``p = 0``, ``u(1) = -P0/(2 (Lambda + 1))``).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq
from scipy.special import j0, j1

__all__ = ["cylinder_displacement", "cylinder_pressure", "cylinder_roots"]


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
