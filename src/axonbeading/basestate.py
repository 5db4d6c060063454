"""The exact base state of the straight axon (Riccobelli 2021, Sec. II, eqs. 8-9).

The reference configuration ``F = I`` is an equilibrium for every parameter: in the cortex
``Fe = Fa^-1``, ``P = mu B - p I`` with ``B = diag(B_RR, B_TT, B_ZZ)`` (``constitutive``),
in the axoplasm ``P = I - p I``.  Radial equilibrium ``dP_RR/dR + (P_RR - P_TT)/R = 0``
gives, with ``A = B_RR - B_TT`` (``(lambda_a^6 - 1)/lambda_a^2`` when isotropic)::

    cortex:    p(R) = mu (A log R + B_RR) + Gamma      (free surface P_RR(1) = -Gamma),
    axoplasm:  p    = C1 = 1 + mu A log(rho) + Gamma   (continuity of P_RR at R = rho; 1 = mu_i),

where ``Gamma >= 0`` is the surface tension of the outer surface (its normal traction on the
unit cylinder is ``-Gamma``; 0 in the paper).  For ``Gamma = 0`` these are eq. (9) and the
constants after it.  The axial and hoop stresses need no condition: the axon's length is
fixed (periodic cell, or tethered ends).

The drained axon (a poroelastic axoplasm whose water has redistributed, ``Axon.poisson``; issue 23)
has this same base state: ``F = I`` everywhere, the network stress-free, and the total stress of the
core the uniform ``-(C1 - mu_i) I`` carried by the pore pressure ``C1 - mu_i = mu A log(rho) + Gamma``
(``pore_pressure``; docs/derivations.md, "The drained axoplasm").  ``poisson`` only changes the core's
incremental moduli (``axoplasm_lame``).

``BaseState`` evaluates these for one axon or, with array-valued ``rho`` (and ``mu``), for a
batch: the vectorised kernels of ``linear`` take it.  ``mu`` may also be a UFL expression
and ``log`` ``ufl.ln``: the finite elements build their base-pressure split from the same
formulas (``fem.forms``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .constitutive import AXOPLASM_METRIC, AXOPLASM_MODULUS, active_metric, lame_lambda, strain_energy, tangent_moduli
from .model import Axon

__all__ = ["BaseState", "AXOPLASM_TANGENT"]

#: ``(c, d_T, d_Z)`` of the passive axoplasm (all 1 in units of mu_i).
AXOPLASM_TANGENT = tangent_moduli(AXOPLASM_METRIC, AXOPLASM_MODULUS)


def _is_zero(gamma) -> bool:
    """``gamma`` is the number 0 (arrays and UFL expressions are added as they are)."""
    return isinstance(gamma, (int, float)) and gamma == 0.0


@dataclass(frozen=True)
class BaseState:
    """The straight axon: ``rho`` (float or array), cortex metric ``B``, ``mu``, ``gamma``; ``poisson``: the drained
    Poisson ratio of the axoplasm (``None``: undrained, incompressible)."""

    rho: float | np.ndarray
    metric: tuple
    mu: object = 1.0
    gamma: float = 0.0
    poisson: float | None = None

    @classmethod
    def of(cls, axon: Axon, mu=None) -> "BaseState":
        """The base state of ``axon`` at ``mu`` (default ``axon.mu``)."""
        mu = axon.mu if mu is None else mu
        if mu is None:
            raise ValueError("the base state needs mu: set Axon.mu or pass mu")
        return cls(axon.rho, active_metric(axon.lambda_theta, axon.lambda_z), mu, axon.gamma, axon.poisson)

    @classmethod
    def batch(cls, axons, mu=1.0) -> "BaseState":
        """Axons that differ only in ``rho``, as one state with an array ``rho`` (for vectorised kernels)."""
        axons = list(axons)
        first = axons[0]
        if any((a.lambda_theta, a.lambda_z, a.gamma, a.poisson) != (first.lambda_theta, first.lambda_z, first.gamma, first.poisson)
               for a in axons):
            raise ValueError("a batch of axons must share the active strain, the surface tension and the Poisson ratio")
        return cls(np.array([a.rho for a in axons]), active_metric(first.lambda_theta, first.lambda_z), mu, first.gamma,
                   first.poisson)

    def with_mu(self, mu) -> "BaseState":
        return dataclasses.replace(self, mu=mu)

    def with_rho(self, rho) -> "BaseState":
        return dataclasses.replace(self, rho=rho)

    def flattened(self, shape) -> "BaseState":
        """Every array field broadcast to ``shape`` and flattened (scalars kept), to be cut by ``take``."""
        def flat(v):
            return np.broadcast_to(v, shape).reshape(-1) if np.ndim(v) else v
        return BaseState(flat(self.rho), tuple(flat(b) for b in self.metric), flat(self.mu), flat(self.gamma), self.poisson)

    def take(self, index) -> "BaseState":
        """The points ``index`` of a state whose array fields share one (flat) shape."""
        def cut(v):
            return v[index] if np.ndim(v) else v
        return BaseState(cut(self.rho), tuple(cut(b) for b in self.metric), cut(self.mu), cut(self.gamma), self.poisson)

    @property
    def pressure_slope(self):
        """``A = B_RR - B_TT``: ``p = mu A log R + const`` in the cortex."""
        return self.metric[0] - self.metric[1]

    def cortex_pressure(self, R, log=np.log):
        """``p(R) = mu (A log R + B_RR) + Gamma`` (``rho <= R <= 1``)."""
        p = self.mu * (self.pressure_slope * log(R) + self.metric[0])
        return p if _is_zero(self.gamma) else p + self.gamma

    @property
    def axoplasm_pressure_slope(self):
        """``dC1/dmu = A log(rho)``: the axoplasm pressure is affine in ``mu``."""
        return self.pressure_slope * np.log(self.rho)

    def axoplasm_pressure(self, modulus=AXOPLASM_MODULUS):
        """``C1 = mu_i + mu A log(rho) + Gamma`` in ``R < rho`` (``mu_i = 1``, uniform, unless ``modulus`` is given).

        An axoplasm modulus that varies along the axon, ``mu_i(Z)`` (a damaged stretch, ``damage``), keeps
        the straight axon an exact equilibrium: the axoplasm stress is ``(mu_i(Z) - p) I``, and
        ``p = mu_i(Z) + mu A log(rho) + Gamma`` makes it the uniform ``-(mu A log(rho) + Gamma) I``, which
        satisfies ``Div P = 0`` and the continuity of ``P_RR`` at ``rho`` at every ``Z``.
        """
        p = modulus + self.mu * self.axoplasm_pressure_slope
        return p if _is_zero(self.gamma) else p + self.gamma

    def pore_pressure(self):
        """The drained axoplasm's pore pressure ``C1 - mu_i = mu A log(rho) + Gamma``: the network is stress-free at
        ``F = I``, so the water carries the core's whole (uniform) stress ``-(C1 - mu_i) I``."""
        return self.axoplasm_pressure() - AXOPLASM_MODULUS

    @property
    def axoplasm_lame(self):
        """``(Lambda, mu_i)`` of the drained network's linear elasticity, ``Lambda = 2 mu_i nu/(1 - 2 nu)``
        (``ValueError`` for the undrained axoplasm, ``poisson = None``)."""
        if self.poisson is None:
            raise ValueError("the undrained axoplasm is incompressible: it has no Lame constant Lambda (set poisson)")
        return lame_lambda(self.poisson), AXOPLASM_MODULUS

    def pressure(self, R):
        """The Lagrange multiplier ``p(R)`` of the base state, eq. (9)."""
        R = np.asarray(R, dtype=float)
        cortex = self.cortex_pressure(np.where(R > 0, R, 1.0))
        return np.where(R < self.rho, self.axoplasm_pressure(), cortex)

    def nominal_stress(self, R):
        """Diagonal nominal stress ``(P_RR, P_TT, P_ZZ)`` at ``R``, eq. (8)."""
        R = np.asarray(R, dtype=float)
        p = self.pressure(R)
        inner = R < self.rho
        c, d_t, d_z = tangent_moduli(self.metric, self.mu)
        return tuple(np.where(inner, a, m) - p for a, m in zip(AXOPLASM_TANGENT, (c, d_t, d_z)))

    def axial_force(self):
        """Net axial force per radian ``N = int_0^1 P_ZZ R dR + Gamma`` (the membrane's tension at ``R = 1`` included).

        ``P_ZZ = 1 - C1`` in the axoplasm, ``mu (B_ZZ - A log R - B_RR) - Gamma`` in the cortex, with
        ``int_rho^1 R log R dR = -(1 - rho^2)/4 - rho^2 log(rho)/2``.  ``N > 0``: the straight axon
        pulls on its tethers (isotropic contraction); ``N < 0``: it is compressed and, at fixed length,
        prone to Euler (m = 1, long-wave) buckling, as under a hoop-dominated contraction.
        """
        rho, mu = self.rho, self.mu
        B_rr, _, B_zz = self.metric
        gamma = 0.0 if _is_zero(self.gamma) else self.gamma
        core = rho**2 / 2 * (AXOPLASM_TANGENT[2] - self.axoplasm_pressure())
        log_moment = -(1 - rho**2) / 4 - rho**2 * np.log(rho) / 2
        cortex = (1 - rho**2) / 2 * (mu * (B_zz - B_rr) - gamma) - mu * self.pressure_slope * log_moment
        return core + cortex + gamma

    def energy_density(self, R):
        """Strain energy density ``W(I)`` at ``R``: 0 in the axoplasm, ``mu/2 (tr B - 3)`` in the cortex."""
        R = np.asarray(R, dtype=float)
        identity = np.eye(3)
        cortex = strain_energy(identity, self.metric, self.mu)
        return np.where(R < self.rho, strain_energy(identity, AXOPLASM_METRIC, AXOPLASM_MODULUS), cortex)

    def reference_energy(self, length: float):
        """Exact energy ``E_th`` of a straight axon of this length, per radian: elastic
        ``int_0^L int_rho^1 W R dR dZ = W_cortex (1 - rho^2) L / 2``, plus the surface energy ``Gamma L``
        of the unit outer radius (times ``2 pi`` for the whole cylinder)."""
        elastic = strain_energy(np.eye(3), self.metric, self.mu) * 0.5 * (1.0 - self.rho**2) * length
        return elastic if _is_zero(self.gamma) else elastic + self.gamma * length

    def cortex_moduli(self, R):
        """``(c, d_T, d_Z, p)`` of the cortex at ``R``: the coefficients of the Stroh matrix."""
        c, d_t, d_z = tangent_moduli(self.metric, self.mu)
        return c, d_t, d_z, self.cortex_pressure(R)

    def axoplasm_moduli(self):
        """``(c, d_T, d_Z, p) = (1, 1, 1, C1)`` of the passive axoplasm."""
        return (*AXOPLASM_TANGENT, self.axoplasm_pressure())
