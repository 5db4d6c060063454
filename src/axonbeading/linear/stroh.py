"""Stroh formulation of the incremental problem (paper App. A, extended to any m and to an anisotropic Fa).

Incremental fields about the base state, with ``Ro = 1``::

    u_R = U(R) cos(m T) cos(k Z),   u_T = V(R) sin(m T) cos(k Z),
    u_Z = W(R) cos(m T) sin(k Z),   dp  = P(R) cos(m T) cos(k Z),

and the tractions on ``R = const`` ``S_RR, S_RT, S_RZ`` with the same angular and axial
factors as ``U, V, W``.  Linearising ``P = mu F B - p F^-T`` at ``F = I`` gives the
incremental first Piola stress ``dP = mu Gamma B + p Gamma^T - dp I`` (``Gamma = Grad du``,
``B = diag(B_RR, B_TT, B_ZZ)``).  With the layer moduli (``BaseState.cortex_moduli``)

    c = mu B_RR,   d_T = mu B_TT,   d_Z = mu B_ZZ,   p = base pressure,

incompressibility, the three equilibrium equations and the constitutive relations for the
tractions become ``R eta' = N eta`` with ``eta = [U, V, W, R S_RR, R S_RT, R S_RZ]`` and the
Hamiltonian block form ``N = [[N1, N2], [N3, -N1^T]]``, ``N2, N3`` symmetric (eq. A3 for
m = 0; derivation in docs/derivations.md)::

    N1 = [[-1,       -m,  -x],
          [p m/c,  p/c,    0],
          [p x/c,    0,    0]],      N2 = diag(0, 1/c, 1/c),        x = k R,

    N3 = [[f_T - m^2 e_T - x^2 e_Z,  m (f_T - e_T),               g x          ],
          [m (f_T - e_T),            m^2 f_T + x^2 d_Z - e_T,     m x (g + p)  ],
          [g x,                      m x (g + p),                 m^2 d_T + x^2 f_Z]]

with ``e_a = p^2/c - d_a``, ``f_a = c + d_a + 2p``, ``g = c + p``.  The tractions involve
``c`` only; ``d_T`` enters through the hoop stresses and ``d_Z`` through the axial ones.  For
``m = 0`` the torsional unknowns (V, R S_RT) decouple and the 4x4 matrix of the paper in
``eta = [U, W, R S_RR, R S_RZ]`` remains; it agrees with the printed N1, N2, N3 (eq. A3).
The pressure is recovered from ``P = (c + p) U' - S_RR``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["stroh_blocks", "stroh_matrix", "traction_to_pressure"]


def _mat(*rows):
    return np.stack([np.stack(r, -1) for r in rows], -2)


def stroh_blocks(R, k, m: int, moduli, full: bool = False):
    """The blocks ``N1, N2, N3`` at radius ``R`` for the moduli ``(c, d_T, d_Z, p)`` (arrays broadcast).

    ``n = 2`` (unknowns U, W) for ``m = 0`` and ``n = 3`` (U, V, W) otherwise;
    ``full=True`` keeps the decoupled torsional row and column for ``m = 0``.
    """
    R, k, c, d_t, d_z, p = np.broadcast_arrays(*(np.asarray(v) for v in (R, k, *moduli)))
    x = k * R
    pc = p / c
    e_t, e_z = p * p / c - d_t, p * p / c - d_z
    f_t, f_z = c + d_t + 2.0 * p, c + d_z + 2.0 * p
    g = c + p
    zero = np.zeros_like(x)
    one = np.ones_like(x)
    N1 = _mat([-one, -m * one, -x], [pc * m, pc, zero], [pc * x, zero, zero])
    N2 = _mat([zero, zero, zero], [zero, 1.0 / c, zero], [zero, zero, 1.0 / c])
    n12 = m * (f_t - e_t)
    n13 = g * x
    n23 = m * x * (g + p)
    N3 = _mat(
        [f_t - e_t * m * m - e_z * x * x, n12, n13],
        [n12, m * m * f_t + x * x * d_z - e_t, n23],
        [n13, n23, d_t * m * m + f_z * x * x],
    )
    if m == 0 and not full:
        sel = np.ix_([0, 2], [0, 2])
        return tuple(N[..., sel[0], sel[1]] for N in (N1, N2, N3))
    return N1, N2, N3


def stroh_matrix(R, k, m: int, moduli, full: bool = False):
    """The Stroh matrix ``N`` (4x4 for m = 0, 6x6 otherwise or if ``full``), ``R eta' = N eta``."""
    N1, N2, N3 = stroh_blocks(R, k, m, moduli, full)
    top = np.concatenate([N1, N2], -1)
    bottom = np.concatenate([N3, -np.swapaxes(N1, -1, -2)], -1)
    return np.concatenate([top, bottom], -2)


def traction_to_pressure(R, k, m: int, c, p, U, V, W, S_RR):
    """Incremental pressure ``P = (c + p) U' - S_RR`` with ``U'`` from incompressibility."""
    dU = -(U + m * V) / R - k * W
    return (c + p) * dU - S_RR
