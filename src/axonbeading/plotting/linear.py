"""Figures of the linear stability analysis (paper Figs. 3 and 4, mode shapes).

Each function takes result objects from ``linear`` and returns a matplotlib
figure; saving is left to ``io.save_figure``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_marginal_curves", "plot_critical_map", "plot_mode_shape", "plot_azimuthal"]


def plot_marginal_curves(panels, critical=None):
    """Fig. 3: one panel per ``rho``; ``panels`` maps a title to a list of ``MarginalCurve``.

    ``critical`` maps the same titles to lists of ``CriticalPoint`` (marked).
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=(5.5, 3.2 * len(panels)), squeeze=False, sharex=True)
    for ax, (title, curves) in zip(axes[:, 0], panels.items()):
        cmap = plt.get_cmap("viridis")
        for i, c in enumerate(curves):
            ax.plot(c.k, c.mu, color=cmap(i / max(1, len(curves) - 1)), label=_strain_label(c.axon))
        for cp in (critical or {}).get(title, []):
            if cp.k_cr is not None:
                ax.plot(cp.k_cr, cp.mu_cr, "o", color="tab:orange", ms=4)
        ax.set_yscale("log")
        ax.set_ylabel(r"$\mu=\mu_o/\mu_i$")
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel(r"$k$ (units of $1/R_o$)")
    fig.tight_layout()
    return fig


def _strain_label(axon):
    if axon.isotropic:
        return rf"$\lambda_a={axon.lambda_a:g}$"
    return rf"$\lambda_\theta={axon.lambda_theta:g}$, $\lambda_z={axon.lambda_z:g}$"


def plot_critical_map(cmap_result):
    """Fig. 4: ``mu_cr``, ``k_cr`` and the wavelength over ``(lambda_a, rho)``."""
    r, la = cmap_result.rho, cmap_result.lambda_a
    LA, RH = np.meshgrid(la, r)
    fields = [
        (np.log10(cmap_result.mu_cr), r"$\log_{10}\mu_{cr}$"),
        (cmap_result.k_cr, r"$k_{cr}$"),
        (cmap_result.wavelength, r"wavelength $2\pi/k_{cr}$ ($R_o$)"),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, (Fv, label) in zip(axes, fields):
        if len(r) > 1 and len(la) > 1:
            cs = ax.contourf(LA, RH, Fv, levels=20, cmap="viridis")
            ax.contour(LA, RH, Fv, levels=10, colors="k", linewidths=0.4)
            fig.colorbar(cs, ax=ax)
        else:
            ax.scatter(LA.ravel(), RH.ravel(), c=Fv.ravel(), cmap="viridis")
        ax.set_xlabel(r"$\lambda_a$")
        ax.set_ylabel(r"$\rho = R_i/R_o$")
        ax.set_title(label)
    fig.tight_layout()
    return fig


def plot_mode_shape(ms):
    """Critical mode: ``U(R), W(R)`` (and ``V`` for m >= 1) and the pressure ``P(R)``."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.5))
    ax1.plot(ms.R, ms.U, label="U")
    if ms.mode.m:
        ax1.plot(ms.R, ms.V, label="V")
    ax1.plot(ms.R, ms.W, label="W")
    ax2.plot(ms.R, ms.P, color="tab:red", label="P")
    for ax in (ax1, ax2):
        ax.axvline(ms.axon.rho, color="gray", ls="--", lw=0.8)
        ax.set_xlabel(r"$R/R_o$")
        ax.legend()
        ax.grid(alpha=0.3)
    ax1.set_title(rf"mode $k={ms.mode.k:.4f}$, $\mu={ms.mu:.4g}$ ($\rho={ms.axon.rho:g}$, {_strain_label(ms.axon)})", fontsize=9)
    ax2.set_title("incremental pressure", fontsize=9)
    fig.tight_layout()
    return fig


def plot_azimuthal(k, roots_by_m, axon):
    """Largest real neutral ``mu`` against ``k`` for each azimuthal number (stable where < 0)."""
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for m, roots in roots_by_m.items():
        with np.errstate(all="ignore"):
            top = np.nanmax(np.where(np.isnan(roots), -np.inf, roots), axis=-1)
        ax.plot(k, np.where(np.isfinite(top), top, np.nan), label=f"m = {m}")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel(r"$k$")
    ax.set_ylabel(r"largest real neutral $\mu$")
    ax.set_title(rf"neutral stiffness ratios, $\rho={axon.rho:g}$, {_strain_label(axon)}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
