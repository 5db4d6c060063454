"""Recipes for the figures of the linear analysis (Fig. 3, the critical modes, the non-axisymmetric check),
shared by ``axonbeading figures`` and ``reproduce``."""

from __future__ import annotations

import numpy as np

from .. import paper
from ..linear import critical_point, marginal_curve, mode_shape, neutral_mus
from ..linear.general import neutral_table
from ..model import Axon, Mode
from ..plotting.linear import plot_mode_shape

__all__ = ["marginal_panels", "mode_figures", "azimuthal_k", "azimuthal_roots", "azimuthal_stem"]


def _title(rho):
    return rf"$\rho={rho:g}$"


def marginal_panels(k, **variant) -> tuple:
    """Marginal curves and critical points of Fig. 3: ``({title: [MarginalCurve]}, {title: [CriticalPoint]})``.

    ``variant``: ``gamma`` and at most one fixed stretch (``paper.figure_axons``)."""
    panels, crit = {}, {}
    for rho in paper.FIGURE_RHOS:
        axons = paper.figure_axons(rho, **variant)
        panels[_title(rho)] = [marginal_curve(a, Mode(k)) for a in axons]
        crit[_title(rho)] = [critical_point(a) for a in axons]
    return panels, crit


def _stem(axon: Axon) -> str:
    strain = f"la{axon.lambda_a:g}" if axon.isotropic else f"lt{axon.lambda_theta:g}_lz{axon.lambda_z:g}"
    return f"rho{axon.rho:g}_{strain}" + (f"_gamma{axon.gamma:g}" if axon.gamma else "")


def mode_figures(**variant) -> dict:
    """``{file stem: figure}`` of the critical modes of the finite-element axons."""
    axons = [paper.fem_axon(rho, **variant) for rho in paper.FIGURE_RHOS]
    return {f"mode_{_stem(a)}": plot_mode_shape(mode_shape(a)) for a in axons}


def azimuthal_roots(axon: Axon, k, ms=(0, *paper.MODES_M)) -> dict:
    """All real neutral mu over ``k`` for each azimuthal number (the positive ones by the general path if ``gamma > 0``)."""
    if axon.affine_in("mu"):
        return {m: neutral_mus(axon, Mode(k, m)) for m in ms}
    return {m: neutral_table(axon, Mode(np.asarray(k), m), "mu", (1e-3, 1e8)) for m in ms}


def azimuthal_stem(axon: Axon) -> str:
    """File stem of the non-axisymmetric figure of an axon."""
    return f"azimuthal_{_stem(axon)}"


def azimuthal_k(points: int) -> np.ndarray:
    """Wave numbers of the non-axisymmetric check."""
    return np.linspace(*paper.AZIMUTHAL_K, points)
