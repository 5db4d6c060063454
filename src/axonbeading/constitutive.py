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
(``fem.forms``) all use this one expression.  ``Jet`` differentiates it twice along a one-parameter family of
deformations (forward mode, exact to rounding): the homogeneously stretched axon (``stretch``) takes its axial force
and stiffness from it, not from a hand derivation.
"""

from __future__ import annotations

__all__ = ["active_metric", "strain_energy", "network_energy", "lame_lambda", "tangent_moduli", "Jet", "AXOPLASM_METRIC", "AXOPLASM_MODULUS"]

#: The passive axoplasm: no active strain, and its shear modulus ``mu_i`` is the unit of moduli.
AXOPLASM_METRIC = (1.0, 1.0, 1.0)
AXOPLASM_MODULUS = 1.0


def active_metric(lambda_theta, lambda_z) -> tuple:
    """``(B_RR, B_TT, B_ZZ)``, the diagonal of ``Fa^-1 Fa^-T`` (eq. 8 generalised to an anisotropic Fa)."""
    return (lambda_theta * lambda_z) ** 2, lambda_theta**-2.0, lambda_z**-2.0


def strain_energy(F, B, mu):
    """``W = mu/2 (sum_a B_a sum_i F_ia^2 - 3)`` (eq. 2): ``F`` indexable as ``F[i, a]`` in (R, Theta, Z)."""
    return 0.5 * mu * (sum(B[a] * sum(F[i, a] ** 2 for i in range(3)) for a in range(3)) - 3)


def lame_lambda(poisson, mu_i=AXOPLASM_MODULUS):
    """``Lambda = 2 mu_i nu/(1 - 2 nu)``: the drained network's first Lame constant for its Poisson ratio ``nu``."""
    return 2.0 * mu_i * poisson / (1.0 - 2.0 * poisson)


def network_energy(F, J, Lambda, log, mu_i=AXOPLASM_MODULUS):
    """``W_net = mu_i/2 (I1 - 3 - 2 ln J) + Lambda/2 (ln J)^2``: the compressible network of the poroelastic axoplasm
    (docs/derivations.md, "The drained axoplasm"), stress-free at ``F = I``, Lame constants ``(Lambda, mu_i)`` there.
    ``log``: ``np.log``, ``sympy.log`` or ``ufl.ln``."""
    lnJ = log(J)
    return strain_energy(F, AXOPLASM_METRIC, mu_i) - mu_i * lnJ + 0.5 * Lambda * lnJ**2


def tangent_moduli(B, mu) -> tuple:
    """``(c, d_T, d_Z) = mu (B_RR, B_TT, B_ZZ)``: ``d^2 W / dF_ia^2`` at ``F = I`` (the only non-zero entries)."""
    return mu * B[0], mu * B[1], mu * B[2]


class Jet:
    """A value ``v`` with its first and second derivatives ``d1``, ``d2`` in one variable (numbers or numpy arrays):
    sums, products, quotients and real powers carry them exactly (forward-mode differentiation of second order).

    >>> x = Jet(2.0, 1.0)
    >>> import numpy as np
    >>> e = strain_energy(np.array([[x ** -0.5, 0, 0], [0, x ** -0.5, 0], [0, 0, x]], dtype=object), (1, 1, 1), 1.0)
    >>> e.v, e.d1, e.d2  # W = (2/x + x^2 - 3)/2 at x = 2: 1.0, -1/x^2 + x = 1.75, 2/x^3 + 1 = 1.25
    (1.0, 1.75, 1.25)
    """

    __slots__ = ("v", "d1", "d2")

    def __init__(self, v, d1=0.0, d2=0.0):
        self.v, self.d1, self.d2 = v, d1, d2

    @staticmethod
    def lift(x) -> "Jet":
        return x if isinstance(x, Jet) else Jet(x)

    def __add__(self, other):
        o = Jet.lift(other)
        return Jet(self.v + o.v, self.d1 + o.d1, self.d2 + o.d2)

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.v, -self.d1, -self.d2)

    def __sub__(self, other):
        return self + (-Jet.lift(other))

    def __rsub__(self, other):
        return Jet.lift(other) - self

    def __mul__(self, other):
        o = Jet.lift(other)
        return Jet(self.v * o.v, self.d1 * o.v + self.v * o.d1, self.d2 * o.v + 2 * self.d1 * o.d1 + self.v * o.d2)

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self * Jet.lift(other) ** -1.0

    def __rtruediv__(self, other):
        return Jet.lift(other) * self ** -1.0

    def __pow__(self, p):
        """A real power ``p`` (a number)."""
        return Jet(self.v ** p, p * self.v ** (p - 1) * self.d1, p * (p - 1) * self.v ** (p - 2) * self.d1 ** 2 + p * self.v ** (p - 1) * self.d2)
