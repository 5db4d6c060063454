"""Stroh formulation of the incremental problem (paper App. A, extended to any m).

Incremental fields about the base state, with ``Ro = 1``::

    u_R = U(R) cos(m T) cos(k Z),   u_T = V(R) sin(m T) cos(k Z),
    u_Z = W(R) cos(m T) sin(k Z),   dp  = P(R) cos(m T) cos(k Z),

and the tractions on ``R = const`` ``S_RR, S_RT, S_RZ`` with the same angular and
axial factors as ``U, V, W``.  Linearising ``P = mu F B - p F^-T`` at ``F = I``
gives the incremental first Piola stress ``dP = mu Gamma B + p Gamma^T - dp I``
(``Gamma = Grad du``, ``B = diag(B_RR, B_TT, B_TT)``).  With the layer moduli

    c = mu B_RR,   d = mu B_TT,   p = base pressure,

incompressibility, the three equilibrium equations and the constitutive
relations for the tractions become ``R eta' = N eta`` with
``eta = [U, V, W, R S_RR, R S_RT, R S_RZ]`` and the Hamiltonian block form
``N = [[N1, N2], [N3, -N1^T]]``, ``N2, N3`` symmetric (eq. A3 for m = 0)::

    N1 = [[-1,       -m,  -kR],
          [p m/c,  p/c,    0],
          [p kR/c,    0,    0]],      N2 = diag(0, 1/c, 1/c),

    N3 = [[f - e (m^2 + k^2R^2),  m (f - e),                 g kR        ],
          [m (f - e),              m^2 f + k^2R^2 d - e,     m kR (g + p)],
          [g kR,                   m kR (g + p),             d m^2 + f k^2R^2]]

with ``e = p^2/c - d``, ``f = c + d + 2p``, ``g = c + p``.  For ``m = 0`` the
torsional unknowns (V, R S_RT) decouple and the 4x4 matrix of the paper in
``eta = [U, W, R S_RR, R S_RZ]`` remains; it agrees with the printed N1, N2,
N3 (eq. A3).  The pressure is recovered from ``P = (c + p) U' - S_RR``.

In the cortex ``c, d, p`` are all proportional to ``mu``, so ``N1`` does not
depend on ``mu`` while ``N2 ~ 1/mu`` and ``N3 ~ mu``: the cortex impedance is
``mu`` times that of the cortex with ``mu = 1``.
"""

from __future__ import annotations

import numpy as np

from .model import C1, active_stretches, pressure_slope

__all__ = ["cortex_moduli", "axoplasm_moduli", "stroh_blocks", "stroh_matrix", "traction_to_pressure"]


def cortex_moduli(R, lambda_a: float, mu: float = 1.0):
    """Layer moduli ``(c, d, p)`` of the cortex at radius ``R`` (``p`` from eq. 9)."""
    b_rr, b_tt = active_stretches(lambda_a)
    R = np.asarray(R)
    p = mu * (pressure_slope(lambda_a) * np.log(R) + b_rr)
    return mu * b_rr, mu * b_tt, p


def axoplasm_moduli(rho: float, lambda_a: float, mu: float):
    """Layer moduli ``(c, d, p)`` of the axoplasm: ``c = d = 1``, ``p = C1``."""
    return 1.0, 1.0, C1(rho, lambda_a, mu)


def stroh_blocks(R, k, m: int, c, d, p, full: bool = False):
    """The blocks ``N1, N2, N3`` at radius ``R`` (arrays broadcast, last two axes n x n).

    ``n = 2`` (unknowns U, W) for ``m = 0`` and ``n = 3`` (U, V, W) otherwise;
    ``full=True`` keeps the decoupled torsional row and column for ``m = 0``.
    """
    R, k, c, d, p = np.broadcast_arrays(*(np.asarray(v) for v in (R, k, c, d, p)))
    x = k * R
    e = p * p / c - d
    f = c + d + 2.0 * p
    g = c + p
    P = p / c
    zero = np.zeros_like(x)
    one = np.ones_like(x)

    def mat(*rows):
        return np.stack([np.stack(r, -1) for r in rows], -2)

    N1 = mat([-one, -m * one, -x], [P * m, P, zero], [P * x, zero, zero])
    N2 = mat([zero, zero, zero], [zero, 1.0 / c, zero], [zero, zero, 1.0 / c])
    n12 = m * (f - e)
    n13 = g * x
    n23 = m * x * (g + p)
    N3 = mat(
        [f - e * (m * m + x * x), n12, n13],
        [n12, m * m * f + x * x * d - e, n23],
        [n13, n23, d * m * m + f * x * x],
    )
    if m == 0 and not full:
        sel = np.ix_([0, 2], [0, 2])
        return tuple(N[..., sel[0], sel[1]] for N in (N1, N2, N3))
    return N1, N2, N3


def stroh_matrix(R, k, m: int, c, d, p, full: bool = False):
    """The Stroh matrix ``N`` (4x4 for m = 0, 6x6 otherwise or if ``full``), ``R eta' = N eta``."""
    N1, N2, N3 = stroh_blocks(R, k, m, c, d, p, full)
    top = np.concatenate([N1, N2], -1)
    bottom = np.concatenate([N3, -np.swapaxes(N1, -1, -2)], -1)
    return np.concatenate([top, bottom], -2)


def traction_to_pressure(R, k, m: int, c, p, U, V, W, S_RR):
    """Incremental pressure ``P = (c + p) U' - S_RR`` with ``U'`` from incompressibility."""
    dU = -(U + m * V) / R - k * W
    return (c + p) * dU - S_RR
