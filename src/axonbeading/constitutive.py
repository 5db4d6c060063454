"""The constitutive law, written once for numpy, sympy and UFL (Riccobelli 2021, eqs. 1-2, 8).

Active strain: ``F = Fe Fa`` with ``Fa = diag(1/(lambda_theta lambda_z), lambda_theta,
lambda_z)`` in the cylindrical basis ``(R, Theta, Z)``, and the neo-Hookean energy of the
elastic part only::

    W(F) = mu/2 (tr(Fe^T Fe) - 3),    tr(Fe^T Fe) = sum_a B_a |F e_a|^2,    B_a = Fa_aa^-2,

so the active strain weights the columns of ``F``.  At the base state ``F = I``,
``Fe = Fa^-1`` and ``Fe Fe^T = diag(B_RR, B_TT, B_ZZ)`` (eq. 8); the tangent of ``mu F B``
there gives the moduli ``c = mu B_RR``, ``d_T = mu B_TT``, ``d_Z = mu B_ZZ`` of the incremental
problem (``linear.stroh``).  ``strain_energy`` takes any 3x3 indexable ``F`` (a numpy array, a
sympy matrix, a UFL matrix), so the analytic layer, the symbolic tests and the finite elements
(``fem.forms``) all use this one expression.
"""

from __future__ import annotations

__all__ = ["active_metric", "strain_energy", "tangent_moduli", "AXOPLASM_METRIC", "AXOPLASM_MODULUS"]

#: The passive axoplasm: no active strain, and its shear modulus ``mu_i`` is the unit of moduli.
AXOPLASM_METRIC = (1.0, 1.0, 1.0)
AXOPLASM_MODULUS = 1.0


def active_metric(lambda_theta, lambda_z) -> tuple:
    """``(B_RR, B_TT, B_ZZ)``, the diagonal of ``Fa^-1 Fa^-T`` (eq. 8 generalised to an anisotropic Fa)."""
    return (lambda_theta * lambda_z) ** 2, lambda_theta**-2.0, lambda_z**-2.0


def strain_energy(F, B, mu):
    """``W = mu/2 (sum_a B_a sum_i F_ia^2 - 3)`` (eq. 2): ``F`` indexable as ``F[i, a]`` in (R, Theta, Z)."""
    return 0.5 * mu * (sum(B[a] * sum(F[i, a] ** 2 for i in range(3)) for a in range(3)) - 3)


def tangent_moduli(B, mu) -> tuple:
    """``(c, d_T, d_Z) = mu (B_RR, B_TT, B_ZZ)``: ``d^2 W / dF_ia^2`` at ``F = I`` (the only non-zero entries)."""
    return mu * B[0], mu * B[1], mu * B[2]
