"""Conditional impedance of the cortex by the Riccati equation (paper eqs. A5-A8).

The impedance ``Z(R)`` maps displacements to tractions, ``R S(R) = Z(R) U(R)`` (eq. A5),
for the incremental solutions of the cortex that are traction-free at ``R = 1``.  From
``R eta' = N eta`` it solves the Riccati equation (A8)::

    R Z' = N3 - N1^T Z - Z N1 - Z N2 Z,     Z(1) = 0,

integrated from ``R = 1`` inwards to ``R = rho``.  With ``s = log R`` the left-hand side is
``dZ/ds``; the cortex pressure is linear in ``s``.  The coefficients come from a
``BaseState`` (one axon, or a batch with array ``rho``): for ``gamma = 0`` every cortex
modulus is proportional to ``mu``, so ``Z(R; mu) = mu Zhat(R)`` with ``Zhat`` the impedance
at ``mu = 1`` (the fast path of ``condition.pencil``); in general the state's own ``mu`` is
integrated.

The integrator is Gragg-Bulirsch-Stoer extrapolation (fixed macro steps, order ``2 levels``)
for a whole array of wave numbers at once, accurate to about 1e-13 at the default
``RiccatiSettings``; it works in complex arithmetic, so that ``d Z/dk`` follows by complex-step
differentiation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..basestate import BaseState
from .stroh import stroh_blocks, stroh_matrix

__all__ = ["RiccatiSettings", "DEFAULT_RICCATI", "StiffnessError", "surface_matrix", "surface_impedance", "riccati_rhs", "gbs_nodes", "gbs_integrate",
           "stiffness", "stroh_rate", "tension_rate", "default_steps", "cortex_impedance"]


@dataclass(frozen=True)
class RiccatiSettings:
    """Settings of the Riccati integrator (chosen in benchmarks/calibrate_riccati.py).

    ``levels``: extrapolation levels (order ``2 levels``); ``step_scale``: macro-step size in
    units of the fastest decay length; ``m_step_factor``: macro steps per unit of the largest
    real part of the Stroh eigenvalues times ``|log rho|`` for m >= 1 (the m >= 1 equation needs
    ~8x more than its eigenvalues suggest, measured); ``tension_step_factor``: macro steps per
    unit of ``1 + tension_rate`` when ``Gamma > 0``; ``table_budget``: largest (wave numbers)
    x (abscissae) tabulated at once; ``max_steps``: above this the parameters are too stiff for
    this integrator (``StiffnessError``, not a hang).
    """

    levels: int = 5
    step_scale: float = 1.0
    m_step_factor: float = 10.0
    tension_step_factor: float = 4.0
    table_budget: int = 2_000_000
    max_steps: int = 20000


DEFAULT_RICCATI = RiccatiSettings()


class StiffnessError(ValueError):
    """Parameters (very small active stretch, very large k) beyond the integrator's step budget."""


def surface_matrix(k, m: int) -> np.ndarray:
    """``M(k, m)``: the second variation of the area of the unit cylinder, ``S(1) = -Gamma M U(1)``.

    For ``x = X + u`` on ``R = 1`` the area density to second order is (docs/derivations.md)::

        a2 = u_R u_Z,Z + (u_T,T u_Z,Z - u_T,Z u_Z,T) + (u_R,T - u_T)^2 / 2 + u_R,Z^2 / 2,

    the bracket a null Lagrangian; its Euler-Lagrange operator on the mode ``(U, V, W)`` is::

        M = [[m^2 + k^2, m, k],
             [m,         1, 0],
             [k,         0, 0]]          ((U, W) block for m = 0),

    symmetric (a Hessian).  ``k`` may be an array (or complex); the result has shape ``k.shape + (n, n)``.
    """
    k = np.asarray(k)
    one, zero = np.ones_like(k), np.zeros_like(k)
    if m == 0:
        rows = [[k * k, k], [k, zero]]
    else:
        rows = [[m * m + k * k, m * one, k], [m * one, one, zero], [k, zero, zero]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def surface_impedance(state: BaseState, k, m: int, dtype=float) -> np.ndarray:
    """``Z(1) = -Gamma M(k, m)``, the start value of eq. (A8) at the outer surface ``R = 1``.

    The outer surface carries the tension ``Gamma`` on its current area: the nominal traction
    there is ``P E_R = -Gamma kappa n (da/dA)``, whose linearisation about the unit cylinder is
    ``S(1) = -Gamma M U(1)`` (``surface_matrix``).  A free surface (``Gamma = 0``) gives ``Z(1) = 0``.
    ``Gamma`` may be an array broadcasting against ``k`` (or complex, for a complex step).
    """
    n = 2 if m == 0 else 3
    gamma = np.asarray(state.gamma)
    if not np.any(gamma):
        return np.zeros(np.broadcast_shapes(np.shape(k), gamma.shape) + (n, n), dtype=dtype)
    return (-gamma[..., None, None] * surface_matrix(k, m)).astype(np.result_type(dtype, gamma.dtype, np.asarray(k).dtype))


def riccati_rhs(state: BaseState, k, m: int, s, Z):
    """Right-hand side of eq. (A8), ``dZ/ds = N3 - N1^T Z - Z N1 - Z N2 Z`` at ``s = log R``.

    ``Z`` has trailing shape ``(n, n)``; ``s``, ``k`` and the state's arrays broadcast against its leading shape.
    """
    R = np.exp(s)
    N1, N2, N3 = stroh_blocks(R, k, m, state.cortex_moduli(R))
    return _riccati(N1, np.diagonal(N2, axis1=-2, axis2=-1)[..., None, :], N3, Z)


def _riccati(N1, n2, N3, Z):
    """``N3 - N1^T Z - Z N1 - Z N2 Z`` (``Z`` symmetric; ``n2`` the diagonal of ``N2`` as a row)."""
    G = Z @ N1
    return N3 - G - np.swapaxes(G, -1, -2) - (Z * n2) @ Z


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

    ``steps`` macro steps, each the modified midpoint rule with ``2, 4, ..., 2 levels``
    substeps extrapolated to zero step by Aitken-Neville in ``h**2`` (Hairer, Norsett & Wanner,
    *Solving ODEs I*, II.9).  ``f`` receives the index ``j`` of its abscissa in
    ``gbs_nodes(t0, t1, steps, levels)``, so that coefficients can be tabulated once.
    Vectorised: ``y0`` is any array.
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


def _axisymmetric_rhs(state: BaseState, t, k):
    """``dY/dt`` for m = 0 with ``Z = [[z1, z2], [z2, z3]]`` stored as ``Y = (z1, z2, z3)``.

    ``t = log R / log rho``; the coefficients are tabulated at all abscissae ``t``.  Written
    out from eq. (A8) with the blocks of ``stroh``::

        z1' = N3_11 + 2 z1 - 2 (p/c) x z2 - z2**2/c
        z2' = N3_12 + x z1 + z2 - (p/c) x z3 - z2 z3/c
        z3' = N3_22 + 2 x z2 - z3**2/c,          x = k R,  (') = d/ds.
    """
    L = np.log(state.rho)
    R = np.exp(np.multiply.outer(t, L))  # (nodes, ...)
    c, d_t, d_z, p = state.cortex_moduli(R)
    c = np.broadcast_to(c, R.shape)
    x = k * R
    e_z = p * p / c - d_z
    f_t, f_z = c + d_t + 2.0 * p, c + d_z + 2.0 * p
    a1, a2, a3 = L * (f_t - e_z * x * x), L * (c + p) * x, L * f_z * x * x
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


def stiffness(state: BaseState, k, m: int) -> float:
    """Largest decay rate of the Stroh system over the cortex, times its thickness in ``log R``.

    The cortex is strongly anisotropic (``d_T/c``, ``d_Z/c`` up to ``lambda_a**-6``): its fast
    incremental solutions vary like ``exp(q R)`` with ``q ~ sqrt(m**2 + k**2 R**2)
    sqrt(max(d_T, d_Z)/c)``.  This sets the step of the explicit integrator.
    """
    B_rr, B_tt, B_zz = (np.asarray(b, dtype=float) for b in state.metric)
    with np.errstate(over="ignore", divide="ignore"):
        ratio = np.sqrt(np.maximum(B_tt, B_zz) / B_rr)
        q = (1.0 + np.sqrt(m * m + np.abs(np.asarray(k, dtype=complex)) ** 2)) * (1.0 + ratio)
    return float(np.max(q * np.abs(np.log(state.rho)))) if np.size(q) else 1.0


def stroh_rate(state: BaseState, k, m: int) -> float:
    """Largest |Re| of the Stroh eigenvalues at ``R = rho`` and ``R = 1`` (largest ``k``, smallest ``rho``), times ``|log rho|``."""
    kmax = float(np.max(np.abs(np.asarray(k)))) if np.size(k) else 1.0
    rmin = float(np.min(state.rho))
    rate = 0.0
    for R in (rmin, 1.0):
        N = stroh_matrix(R, kmax, m, state.cortex_moduli(R))
        rate = max(rate, float(np.max(np.abs(np.linalg.eigvals(N).real))))
    return rate * abs(math.log(rmin))


def tension_rate(state: BaseState, k, m: int) -> float:
    """``sqrt(Gamma / c) (1 + |k| + m) |log rho|``: how fast the impedance leaves its start value ``-Gamma M``.

    The quadratic term ``Z N2 Z`` of eq. (A8) with ``Z ~ Gamma M`` and ``N2 ~ 1/c``; the square
    root fits the steps needed for a 1e-13 impedance over rho in [0.5, 0.95], lambda_a in
    [0.3, 1], Gamma/mu up to 100 (measured; benchmarks/calibrate_riccati.py covers Gamma = 0).
    """
    with np.errstate(all="ignore"):
        c = np.abs(np.asarray(state.mu) * np.asarray(state.metric[0]))
        q = np.sqrt(np.abs(np.asarray(state.gamma)) / c) * (1.0 + np.abs(np.asarray(k)) + m) * np.abs(np.log(state.rho))
    return float(np.max(q)) if np.size(q) else 0.0


def default_steps(state: BaseState, k, m: int, settings: RiccatiSettings = DEFAULT_RICCATI) -> int:
    """Number of GBS macro steps for ~1e-12 relative accuracy of the impedance (``StiffnessError`` beyond the budget)."""
    steps = stiffness(state, k, m) / settings.step_scale
    if m:
        steps = max(steps, settings.m_step_factor * stroh_rate(state, k, m))
    if np.any(np.asarray(state.gamma) != 0):
        steps = max(steps, settings.tension_step_factor * (1.0 + tension_rate(state, k, m)))
    if not math.isfinite(steps) or steps > settings.max_steps:
        lt, lz = float(np.min(state.metric[1])) ** -0.5, float(np.min(state.metric[2])) ** -0.5
        strain = f"lambda_a = {lt:.4g}" if math.isclose(lt, lz) else f"lambda_theta = {lt:.4g}, lambda_z = {lz:.4g}"
        raise StiffnessError(f"the cortex is too stiff for the Riccati integrator at {strain}, k up to "
                             f"{float(np.max(np.abs(k))):g} (more than {settings.max_steps} steps)")
    return max(2, math.ceil(steps))


def cortex_impedance(state: BaseState, k, m: int, settings: RiccatiSettings = DEFAULT_RICCATI, steps: int | None = None):
    """``Z(rho)``: the cortex impedance at the interface for the state's ``mu``, eq. (A8).

    ``k`` and the state's ``rho`` broadcast (``k`` real, or complex for complex-step
    differentiation); the result has shape ``broadcast(k, rho).shape + (n, n)`` with ``n = 2``
    for m = 0 (U, W) and 3 otherwise (U, V, W).  The Riccati equation is integrated in
    ``t = log R / log rho`` from 0 (``R = 1``, ``Z = surface_impedance``) to 1 (``R = rho``).
    """
    k, rho = np.broadcast_arrays(np.asarray(k), np.asarray(state.rho, dtype=float))
    state = state.with_rho(rho)
    levels = settings.levels
    if steps is None:
        steps = default_steps(state, k, m, settings)
    t = gbs_nodes(0.0, 1.0, steps, levels)
    budget = settings.table_budget if m == 0 else settings.table_budget // 4  # m >= 1 tabulates 3 blocks of 3 x 3
    if k.size > 1 and k.size * t.size > budget:  # bound the memory of the coefficient tables
        flat_k, flat = k.reshape(-1), state.flattened(k.shape)
        n = max(1, budget // t.size)
        parts = [cortex_impedance(flat.take(slice(j, j + n)), flat_k[j:j + n], m, settings, steps) for j in range(0, flat_k.size, n)]
        return np.concatenate(parts).reshape(k.shape + parts[0].shape[1:])
    Z1 = surface_impedance(state, k, m, np.result_type(k.dtype, float))
    if m == 0:
        rhs = _axisymmetric_rhs(state, t, k)
        Y = gbs_integrate(rhs, np.stack([Z1[..., 0, 0], Z1[..., 0, 1], Z1[..., 1, 1]]), 0.0, 1.0, steps, levels)
        return np.stack([np.stack([Y[0], Y[1]], -1), np.stack([Y[1], Y[2]], -1)], -2)
    rhs = _general_rhs(state, t, k, m)
    return gbs_integrate(rhs, Z1, 0.0, 1.0, steps, levels)


def _general_rhs(state: BaseState, t, k, m: int):
    """``dZ/dt`` of eq. (A8) for any ``m`` (``riccati_rhs`` times ``d s/d t = log rho``) with the Stroh blocks
    tabulated once at all abscissae ``t`` (as ``_axisymmetric_rhs``)."""
    L = np.log(state.rho)
    Lz = L[..., None, None]
    R = np.exp(np.multiply.outer(t, L))  # (nodes, ...): R at s = t log rho
    N1, N2, N3 = stroh_blocks(R, k, m, state.cortex_moduli(R))
    n2 = np.diagonal(N2, axis1=-2, axis2=-1)[..., None, :]

    def rhs(j, Z):
        return _riccati(N1[j], n2[j], N3[j], Z) * Lz

    return rhs
