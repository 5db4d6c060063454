"""Recipes for the figures of the linear analysis (Fig. 3, the critical modes, the non-axisymmetric check),
shared by ``axonbeading figures`` and ``reproduce``."""

from __future__ import annotations

import numpy as np

from .. import paper
from ..linear import critical_point, marginal_curve, mode_shape, neutral_mus
from ..model import Axon, Mode
from ..plotting.linear import plot_mode_shape

__all__ = ["marginal_panels", "mode_figures", "azimuthal_k", "azimuthal_roots", "azimuthal_stem"]


def _title(rho):
    return rf"$\rho={rho:g}$"


def marginal_panels(k) -> tuple:
    """Marginal curves and critical points of Fig. 3: ``({title: [MarginalCurve]}, {title: [CriticalPoint]})``."""
    panels, crit = {}, {}
    for rho in paper.FIGURE_RHOS:
        axons = paper.figure_axons(rho)
        panels[_title(rho)] = [marginal_curve(a, Mode(k)) for a in axons]
        crit[_title(rho)] = [critical_point(a) for a in axons]
    return panels, crit


def mode_figures() -> dict:
    """``{file stem: figure}`` of the critical modes of the finite-element axons."""
    return {f"mode_rho{rho:g}_la{paper.LAMBDA_FEM:g}": plot_mode_shape(mode_shape(paper.fem_axon(rho))) for rho in paper.FIGURE_RHOS}


def azimuthal_roots(axon: Axon, k, ms=(0, *paper.MODES_M)) -> dict:
    """All real neutral mu over ``k`` for each azimuthal number."""
    return {m: neutral_mus(axon, Mode(k, m)) for m in ms}


def azimuthal_stem(axon: Axon) -> str:
    """File stem of the non-axisymmetric figure of an axon."""
    return f"azimuthal_rho{axon.rho:g}_la{axon.lambda_a:g}"


def azimuthal_k(points: int) -> np.ndarray:
    """Wave numbers of the non-axisymmetric check."""
    return np.linspace(*paper.AZIMUTHAL_K, points)
