"""Recipes for the figures of the linear analysis (Fig. 3, the critical modes, the non-axisymmetric check),
shared by ``axonbeading figures`` and ``reproduce``, and the outputs of the ``figures``, ``marginal`` and ``map``
commands."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import paper
from ..linear import critical_point, marginal_curve, mode_shape, neutral_mus
from ..linear.general import neutral_table
from ..model import Axon, Mode
from ..plotting.linear import plot_mode_shape

__all__ = ["marginal_panels", "mode_figures", "azimuthal_k", "azimuthal_roots", "azimuthal_stem", "linear_figures",
           "marginal_outputs", "map_outputs"]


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


def _save(figures: dict, out: Path) -> list[Path]:
    """Each figure as PNG and PDF into ``out``, closed once saved."""
    import matplotlib.pyplot as plt

    from ..io import save_figure

    files = [save_figure(fig, Path(out) / f"{stem}.{ext}") for stem, fig in figures.items() for ext in ("png", "pdf")]
    for fig in figures.values():
        plt.close(fig)
    return files


def linear_figures(out, gamma: float = 0.0, lambda_theta=None, lambda_z=None) -> list[Path]:
    """The ``figures`` command: Fig. 3, the critical mode shapes and the non-axisymmetric check of the paper's axons
    (with a tension ``gamma``, or one stretch fixed: the figures' ``lambda_a`` values become the other) into ``out``."""
    from ..linear.marginal import DEFAULT_K
    from ..model import ParameterError
    from ..plotting.linear import plot_azimuthal, plot_marginal_curves

    if lambda_theta is not None and lambda_z is not None:
        raise ParameterError("figures: fix at most one of --lambda-theta, --lambda-z (the other takes the figures' lambda_a values)")
    fixed = {"gamma": gamma, "lambda_theta": lambda_theta, "lambda_z": lambda_z}
    figures = {"fig3_marginal_curves": plot_marginal_curves(*marginal_panels(DEFAULT_K, **fixed)), **mode_figures(**fixed)}
    axon, kk = paper.fem_axon(0.8, **fixed), azimuthal_k(150)
    figures[azimuthal_stem(axon)] = plot_azimuthal(kk, azimuthal_roots(axon, kk), axon)
    return _save(figures, out)


def marginal_outputs(axon: Axon, m: int, mu_min: float, solve_for: str, out) -> tuple:
    """The ``marginal`` command without ``--k``: the marginal curve on ``DEFAULT_K``, its critical point, the figure, the
    JSON and the critical mode shape into ``out``; returns ``(curve, critical point, files)``."""
    from ..io import write_json
    from ..linear.marginal import DEFAULT_K
    from ..plotting.linear import plot_marginal_curves

    curve = marginal_curve(axon, Mode(DEFAULT_K, m), mu_min, solve_for=solve_for)
    cp = critical_point(axon, m, mu_min, solve_for=solve_for)
    strain = "_".join(f"{key.replace('lambda_', 'l')}{val:g}" for key, val in axon.parameters().items() if key != "rho")
    stem = f"marginal_{solve_for}_rho{axon.rho:g}_{strain}_m{m}" if solve_for == "gamma" or axon.gamma or not axon.isotropic \
        else f"marginal_rho{axon.rho:g}_la{axon.lambda_a:g}_m{m}"
    title = rf"$\rho={axon.rho:g}$, m = {m}"
    files = _save({stem: plot_marginal_curves({title: [curve]}, {title: [cp]})}, out)
    files.append(write_json(Path(out) / f"{stem}.json", {**curve.to_dict(), "critical": cp.to_dict()}))
    if cp.mode is not None:
        tense = axon.replace(gamma=cp.gamma_cr) if solve_for == "gamma" else axon
        files += _save({f"mode_{stem[9:]}": plot_mode_shape(mode_shape(tense, cp.mode, cp.mu_cr))}, out)
    return curve, cp, files


def map_outputs(result, out) -> list[Path]:
    """``critical_map.csv`` and the map's figure (Fig. 4 for ``rho x lambda_a`` in ``mu``) of a ``CriticalMap`` into ``out``."""
    from ..io import write_csv
    from ..plotting.linear import plot_critical_map

    (rows, _), (cols, _) = result.axes
    files = [write_csv(Path(out) / "critical_map.csv", result.rows(), result.columns)]
    stem = "fig4_critical_map" if (rows, cols) == ("rho", "lambda_a") and result.solve_for == "mu" else \
        f"map_{result.solve_for}_{rows}_{cols}"
    return files + _save({stem: plot_critical_map(result)}, out)
