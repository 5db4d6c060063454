"""Conditional impedance of the cortex by the Riccati equation (paper eqs. A5-A8).

The impedance ``Z(R)`` maps displacements to tractions, ``R S(R) = Z(R) U(R)``
(eq. A5), for the incremental solutions of the cortex that are traction-free at
``R = 1``.  From ``R eta' = N eta`` it solves the Riccati equation (A8)::

    R Z' = N3 - N1^T Z - Z N1 - Z N2 Z,     Z(1) = 0,

integrated from ``R = 1`` inwards to ``R = rho``.  With ``s = log R`` the
left-hand side is ``dZ/ds``; the cortex pressure is linear in ``s``.

Every cortex modulus is proportional to ``mu`` (see ``stroh``), hence
``Z(R; mu) = mu * Zhat(R)`` with ``Zhat`` the impedance for ``mu = 1``: one
integration per wave number serves every ``mu``.  This module integrates
``Zhat`` for a whole array of wave numbers at once with the Gragg-Bulirsch-Stoer
extrapolation method (fixed macro steps, order 2 * levels), which is accurate to
about 1e-13 at the default settings and works in complex arithmetic, so that
``d Zhat/dk`` follows by complex-step differentiation.
"""

from __future__ import annotations

import math

import numpy as np

from .stroh import cortex_moduli, stroh_blocks

__all__ = ["riccati_rhs", "gbs_integrate", "stiffness", "default_steps", "cortex_impedance"]


def _rhs_axisymmetric(t, Y, k, L, lambda_a):
    """``dZ/dt`` for m = 0, ``s = t L``, with ``Z = [[z1, z2], [z2, z3]]`` stored as ``Y = (z1, z2, z3)``."""
    s = t * L
    R = np.exp(s)
    c, d, p = cortex_moduli(R, lambda_a)
    x = k * R
    e = p * p / c - d
    f = c + d + 2.0 * p
    g = c + p
    Px = p / c * x
    z1, z2, z3 = Y
    out = np.empty_like(Y)
    out[0] = f - e * x * x + 2.0 * z1 - 2.0 * Px * z2 - z2 * z2 / c
    out[1] = g * x + x * z1 + z2 - Px * z3 - z2 * z3 / c
    out[2] = f * x * x + 2.0 * x * z2 - z3 * z3 / c
    return out * L


def riccati_rhs(s, Z, k, lambda_a, m: int):
    """Right-hand side of eq. (A8), ``dZ/ds = N3 - N1^T Z - Z N1 - Z N2 Z`` (mu = 1, ``s = log R``).

    ``Z`` has trailing shape ``(n, n)``; ``s``, ``k`` broadcast against its leading shape.
    """
    R = np.exp(s)
    c, d, p = cortex_moduli(R, lambda_a)
    N1, N2, N3 = stroh_blocks(R, k, m, c, d, p)
    G = Z @ N1
    return N3 - G - np.swapaxes(G, -1, -2) - (Z * np.diagonal(N2, axis1=-2, axis2=-1)[..., None, :]) @ Z


def gbs_integrate(f, y0, s0: float, s1: float, steps: int, levels: int = 6):
    """Integrate ``y' = f(s, y)`` from ``s0`` to ``s1`` by Gragg-Bulirsch-Stoer.

    ``steps`` macro steps, each the modified midpoint rule with ``2, 4, ...,
    2 levels`` substeps extrapolated to zero step by Aitken-Neville in ``h**2``.
    Vectorised: ``y0`` is any array; ``f`` must accept and return that shape.
    """
    H = (s1 - s0) / steps
    ns = [2 * (j + 1) for j in range(levels)]
    y = np.array(y0, copy=True)
    s = s0
    for _ in range(steps):
        f0 = f(s, y)
        T = []
        for n in ns:
            h = H / n
            z_prev = y
            z = y + h * f0
            for i in range(1, n):
                z_prev, z = z, z_prev + 2.0 * h * f(s + i * h, z)
            T.append(z)
        # Aitken-Neville extrapolation: T[j] <- T[j] + (T[j] - T[j-1]) / ((n_j / n_{j-l})**2 - 1)
        for lev in range(1, levels):
            for j in range(levels - 1, lev - 1, -1):
                ratio = (ns[j] / ns[j - lev]) ** 2 - 1.0
                T[j] = T[j] + (T[j] - T[j - 1]) / ratio
        y = T[-1]
        s = s0 + (_ + 1) * H
    return y


def stiffness(k, m: int, rho, lambda_a: float) -> float:
    """Largest decay rate of the Stroh system over the cortex, times its thickness in ``log R``.

    The cortex is strongly anisotropic (``d/c = lambda_a**-6``): its fast
    incremental solutions vary like ``exp(q R)`` with ``q ~ sqrt(m**2 + k**2 R**2)
    lambda_a**-3``.  This sets the step of the explicit integrator.
    """
    q = (1.0 + np.sqrt(m * m + np.abs(np.asarray(k)) ** 2)) * (1.0 + lambda_a**-3)
    return float(np.max(q * np.abs(np.log(rho)))) if np.size(q) else 1.0


#: Macro-step size (in units of the fastest decay length) giving ~1e-13 accuracy.
STEP_SCALE = 0.4


def default_steps(k, m: int, rho, lambda_a: float) -> int:
    """Number of GBS macro steps for ~1e-13 relative accuracy of the impedance."""
    return max(2, math.ceil(stiffness(k, m, rho, lambda_a) / STEP_SCALE))


def cortex_impedance(k, m: int, rho, lambda_a: float, steps: int | None = None, levels: int = 6):
    """``Zhat(rho)``: the cortex impedance at the interface for ``mu = 1``, eq. (A8).

    ``k`` and ``rho`` broadcast (``k`` real, or complex for complex-step
    differentiation); the result has shape ``broadcast(k, rho).shape + (n, n)``
    with ``n = 2`` for m = 0 (U, W) and 3 otherwise (U, V, W).  The impedance
    for ``mu`` is ``mu * Zhat``.  The Riccati equation is integrated in
    ``t = log R / log rho`` from 0 (``R = 1``, ``Z = 0``) to 1 (``R = rho``).
    """
    k, rho = np.broadcast_arrays(np.asarray(k), np.asarray(rho, dtype=float))
    if steps is None:
        steps = default_steps(k, m, rho, lambda_a)
    L = np.log(rho)
    dtype = np.result_type(k.dtype, float)
    if m == 0:
        Y0 = np.zeros((3,) + k.shape, dtype=dtype)
        Y = gbs_integrate(lambda t, Y: _rhs_axisymmetric(t, Y, k, L, lambda_a), Y0, 0.0, 1.0, steps, levels)
        return np.stack([np.stack([Y[0], Y[1]], -1), np.stack([Y[1], Y[2]], -1)], -2)
    Y0 = np.zeros(k.shape + (3, 3), dtype=dtype)
    Lz = L[..., None, None]

    def rhs(t, Y):
        return riccati_rhs(t * L, Y, k, lambda_a, m) * Lz

    return gbs_integrate(rhs, Y0, 0.0, 1.0, steps, levels)
