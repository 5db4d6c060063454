"""The paper's parameters and printed statements (Riccobelli, Phys. Rev. E 2021), in one place.

Used by the figure recipes (``workflows.figures``), the reproduction (``workflows.reproduce``)
and its report (``workflows.report``).
"""

from __future__ import annotations

from .model import Axon

__all__ = ["FIGURE_RHOS", "FIGURE_LAMBDAS", "LAMBDA_FEM", "K_RANGE", "WAVELENGTH_RANGE", "DATAR_WAVELENGTH", "AZIMUTHAL_K",
           "MODES_M", "PAPER_H", "figure_axons", "fem_axon"]

#: Figs. 3, 5-8: aspect ratios and active stretches.
FIGURE_RHOS = (0.8, 0.9)
FIGURE_LAMBDAS = (0.2, 0.3, 0.4, 0.5, 0.6)
#: The active stretch of the finite-element runs (Sec. IV) and of the mode shapes.
LAMBDA_FEM = 0.5
#: Printed ranges of the critical wave number and wavelength (units Ro) for the figures' parameters.
K_RANGE = (0.5, 0.76)
WAVELENGTH_RANGE = (8.37, 12.56)
#: PC12 neurites, Datar et al. 2019: bead spacing in units of Ro (mean, spread).
DATAR_WAVELENGTH = (11.7761, 0.7060)
#: The paper's finite-element mesh (largest cell diameter, Sec. IV); this package's default is ``parameters.DEFAULT_H``.
PAPER_H = 0.0354
#: Wave numbers and azimuthal numbers of the non-axisymmetric check.
AZIMUTHAL_K = (0.02, 3.0)
MODES_M = (1, 2, 3)


def _axon(rho: float, la: float, gamma: float = 0.0, lambda_theta=None, lambda_z=None) -> Axon:
    """The paper's axon at ``(rho, la)``; with one stretch fixed, ``la`` is the other (anisotropic variants)."""
    if lambda_theta is not None:
        return Axon(rho, lambda_theta=lambda_theta, lambda_z=la, gamma=gamma)
    if lambda_z is not None:
        return Axon(rho, lambda_theta=la, lambda_z=lambda_z, gamma=gamma)
    return Axon(rho, la, gamma=gamma)


def figure_axons(rho: float, **variant) -> list:
    """The axons of one panel of Fig. 3: ``rho`` at every ``FIGURE_LAMBDAS`` (``variant``: ``gamma``, one fixed stretch)."""
    return [_axon(rho, la, **variant) for la in FIGURE_LAMBDAS]


def fem_axon(rho: float, **variant) -> Axon:
    """The axon of the finite-element figures (``lambda_a = LAMBDA_FEM``; ``variant`` as ``figure_axons``)."""
    return _axon(rho, LAMBDA_FEM, **variant)
