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

__all__ = ["riccati_rhs", "gbs_nodes", "gbs_integrate", "stiffness", "stroh_rate", "default_steps", "StiffnessError", "cortex_impedance"]


def riccati_rhs(s, Z, k, lambda_a, m: int):
    """Right-hand side of eq. (A8), ``dZ/ds = N3 - N1^T Z - Z N1 - Z N2 Z`` (mu = 1, ``s = log R``).

    ``Z`` has trailing shape ``(n, n)``; ``s``, ``k`` broadcast against its leading shape.
    """
    R = np.exp(s)
    c, d, p = cortex_moduli(R, lambda_a)
    N1, N2, N3 = stroh_blocks(R, k, m, c, d, p)
    G = Z @ N1
    return N3 - G - np.swapaxes(G, -1, -2) - (Z * np.diagonal(N2, axis1=-2, axis2=-1)[..., None, :]) @ Z


def gbs_nodes(t0: float, t1: float, steps: int, levels: int = 6) -> np.ndarray:
    """The abscissae at which ``gbs_integrate`` evaluates the right-hand side, in call order."""
    H = (t1 - t0) / steps
    out = []
    for st in range(steps):
        s = t0 + st * H
        out.append(s)
        for n in range(2, 2 * levels + 1, 2):
            out.extend(s + i * H / n for i in range(1, n))
    return np.array(out)


def gbs_integrate(f, y0, t0: float, t1: float, steps: int, levels: int = 6):
    """Integrate ``y' = f(j, y)`` from ``t0`` to ``t1`` by Gragg-Bulirsch-Stoer.

    ``steps`` macro steps, each the modified midpoint rule with ``2, 4, ...,
    2 levels`` substeps extrapolated to zero step by Aitken-Neville in ``h**2``
    (Hairer, Norsett & Wanner, *Solving ODEs I*, II.9).  ``f`` receives the
    index ``j`` of its abscissa in ``gbs_nodes(t0, t1, steps, levels)``, so that
    coefficients can be tabulated once.  Vectorised: ``y0`` is any array.
    """
    H = (t1 - t0) / steps
    ns = [2 * (j + 1) for j in range(levels)]
    y = np.array(y0, copy=True)
    j = 0
    for _ in range(steps):
        f0 = f(j, y)
        j += 1
        T = []
        for n in ns:
            h = H / n
            z_prev, z = y, y + h * f0
            for _i in range(1, n):
                z_prev, z = z, z_prev + (2.0 * h) * f(j, z)
                j += 1
            T.append(z)
        for lev in range(1, levels):
            for i in range(levels - 1, lev - 1, -1):
                T[i] = T[i] + (T[i] - T[i - 1]) / ((ns[i] / ns[i - lev]) ** 2 - 1.0)
        y = T[-1]
    return y


def _axisymmetric_rhs(t, k, rho, lambda_a):
    """``dY/dt`` for m = 0 with ``Z = [[z1, z2], [z2, z3]]`` stored as ``Y = (z1, z2, z3)``.

    ``t = log R / log rho``; the coefficients are tabulated at all abscissae ``t``.
    Written out from eq. (A8) with the blocks of ``stroh``::

        z1' = N3_11 + 2 z1 - 2 (p/c) x z2 - z2**2/c
        z2' = N3_12 + x z1 + z2 - (p/c) x z3 - z2 z3/c
        z3' = N3_22 + 2 x z2 - z3**2/c,          x = k R,  (') = d/ds.
    """
    L = np.log(rho)
    R = np.exp(np.multiply.outer(t, L))  # (nodes, ...)
    c, d, p = cortex_moduli(R, lambda_a)
    c = np.full_like(R, c)
    x = k * R
    e = p * p / c - d
    f = c + d + 2.0 * p
    a1, a2, a3 = L * (f - e * x * x), L * (c + p) * x, L * f * x * x
    bx = 2.0 * L * (p / c) * x
    Lx, gam = L * x, L / c
    L2, Lx2 = 2.0 * L, 2.0 * Lx
    L = L * np.ones(k.shape)

    def rhs(j, Y):
        z1, z2, z3 = Y
        g = gam[j]
        return np.stack(
            [
                a1[j] + L2 * z1 - bx[j] * z2 - g * (z2 * z2),
                a2[j] + Lx[j] * z1 + L * z2 - 0.5 * bx[j] * z3 - g * (z2 * z3),
                a3[j] + Lx2[j] * z2 - g * (z3 * z3),
            ]
        )

    return rhs


def stiffness(k, m: int, rho, lambda_a: float) -> float:
    """Largest decay rate of the Stroh system over the cortex, times its thickness in ``log R``.

    The cortex is strongly anisotropic (``d/c = lambda_a**-6``): its fast
    incremental solutions vary like ``exp(q R)`` with ``q ~ sqrt(m**2 + k**2 R**2)
    lambda_a**-3``.  This sets the step of the explicit integrator.
    """
    with np.errstate(over="ignore"):
        q = (1.0 + np.sqrt(m * m + np.abs(np.asarray(k, dtype=complex)) ** 2)) * (1.0 + float(lambda_a) ** -3.0 if lambda_a > 1e-100 else np.inf)
    return float(np.max(q * np.abs(np.log(rho)))) if np.size(q) else 1.0


#: Extrapolation levels of the GBS integrator (order 2 * LEVELS) and macro-step
#: size in units of the fastest decay length; chosen in benchmarks/calibrate_riccati.py.
LEVELS = 5
STEP_SCALE = 1.0


#: Macro steps per unit of the largest real part of the Stroh eigenvalues times |log rho|, for m >= 1:
#: the m >= 1 Riccati equation needs ~8x more than its eigenvalues suggest for a stable explicit
#: integration (measured), the m = 0 one less than the estimate above.
M_STEP_FACTOR = 10.0

#: Largest (number of wave numbers) x (abscissae) tabulated at once (~26 arrays of this size).
TABLE_BUDGET = 2_000_000

#: Above this many macro steps the parameters are too stiff for this integrator (an error, not a hang).
MAX_STEPS = 20000


def stroh_rate(k, m: int, rho, lambda_a: float) -> float:
    """Largest |Re| of the Stroh eigenvalues at ``R = rho`` and ``R = 1`` (largest ``k``, ``rho``)."""
    from .stroh import stroh_matrix

    kmax = float(np.max(np.abs(np.asarray(k)))) if np.size(k) else 1.0
    rmin = float(np.min(rho))
    rate = 0.0
    for R in (rmin, 1.0):
        N = stroh_matrix(R, kmax, m, *cortex_moduli(R, lambda_a))
        rate = max(rate, float(np.max(np.abs(np.linalg.eigvals(N).real))))
    return rate * abs(math.log(rmin))


def default_steps(k, m: int, rho, lambda_a: float) -> int:
    """Number of GBS macro steps for ~1e-12 relative accuracy of the impedance."""
    steps = stiffness(k, m, rho, lambda_a) / STEP_SCALE
    if m:
        steps = max(steps, M_STEP_FACTOR * stroh_rate(k, m, rho, lambda_a))
    if not math.isfinite(steps) or steps > MAX_STEPS:
        raise StiffnessError(f"the cortex is too stiff for the Riccati integrator at lambda_a = {lambda_a:g}, "
                             f"k up to {float(np.max(np.abs(k))):g} (more than {MAX_STEPS} steps)")
    return max(2, math.ceil(steps))


class StiffnessError(ValueError):
    """Parameters (very small lambda_a, very large k) beyond the integrator's budget."""


def cortex_impedance(k, m: int, rho, lambda_a: float, steps: int | None = None, levels: int | None = None):
    """``Zhat(rho)``: the cortex impedance at the interface for ``mu = 1``, eq. (A8).

    ``k`` and ``rho`` broadcast (``k`` real, or complex for complex-step
    differentiation); the result has shape ``broadcast(k, rho).shape + (n, n)``
    with ``n = 2`` for m = 0 (U, W) and 3 otherwise (U, V, W).  The impedance
    for ``mu`` is ``mu * Zhat``.  The Riccati equation is integrated in
    ``t = log R / log rho`` from 0 (``R = 1``, ``Z = 0``) to 1 (``R = rho``).
    """
    k, rho = np.broadcast_arrays(np.asarray(k), np.asarray(rho, dtype=float))
    levels = LEVELS if levels is None else levels
    if steps is None:
        steps = default_steps(k, m, rho, lambda_a)
    t = gbs_nodes(0.0, 1.0, steps, levels)
    if k.size > 1 and k.size * t.size > TABLE_BUDGET:  # bound the memory of the coefficient tables
        flat_k, flat_r = k.reshape(-1), rho.reshape(-1)
        n = max(1, TABLE_BUDGET // t.size)
        parts = [cortex_impedance(flat_k[j:j + n], m, flat_r[j:j + n], lambda_a, steps, levels) for j in range(0, flat_k.size, n)]
        return np.concatenate(parts).reshape(k.shape + parts[0].shape[1:])
    dtype = np.result_type(k.dtype, float)
    if m == 0:
        rhs = _axisymmetric_rhs(t, k, rho, lambda_a)
        Y = gbs_integrate(rhs, np.zeros((3,) + k.shape, dtype=dtype), 0.0, 1.0, steps, levels)
        return np.stack([np.stack([Y[0], Y[1]], -1), np.stack([Y[1], Y[2]], -1)], -2)
    L = np.log(rho)
    Lz = L[..., None, None]

    def rhs(j, Y):
        return riccati_rhs(t[j] * L, Y, k, lambda_a, m) * Lz

    return gbs_integrate(rhs, np.zeros(k.shape + (3, 3), dtype=dtype), 0.0, 1.0, steps, levels)
