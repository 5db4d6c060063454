"""Figures of the linear stability analysis (paper Figs. 3 and 4, mode shapes).

Each function takes result objects from ``linear`` and returns a matplotlib
figure; saving is left to ``io.save_figure``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..parameters import PARAMETERS  # noqa: E402

__all__ = ["plot_marginal_curves", "plot_critical_map", "plot_regime_map", "plot_mode_shape", "plot_azimuthal",
           "plot_criticality_phase_diagram"]


def plot_marginal_curves(panels, critical=None):
    """Fig. 3: one panel per ``rho``; ``panels`` maps a title to a list of ``MarginalCurve``.

    ``critical`` maps the same titles to lists of ``CriticalPoint`` (marked).
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=(5.5, 3.2 * len(panels)), squeeze=False, sharex=True)
    for ax, (title, curves) in zip(axes[:, 0], panels.items()):
        cmap = plt.get_cmap("viridis")
        for i, c in enumerate(curves):
            ax.plot(c.k, c.values, color=cmap(i / max(1, len(curves) - 1)), label=_strain_label(c.axon))
        for cp in (critical or {}).get(title, []):
            value = cp.gamma_cr if cp.gamma_cr is not None else cp.mu_cr
            if cp.k_cr is not None and value:
                if cp.k_cr == 0:  # long-wave: the threshold is the limit k -> 0
                    ax.axhline(value, color="tab:orange", ls=":", lw=1, label=r"long-wave limit ($k_{cr}=0$)")
                else:
                    ax.plot(cp.k_cr, value, "o", color="tab:orange", ms=4)
        gamma = bool(curves) and curves[0].solve_for == "gamma"
        ax.set_yscale("log")
        ax.set_ylabel(r"$\Gamma=\gamma/(\mu_i R_o)$" if gamma else r"$\mu=\mu_o/\mu_i$")
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel(r"$k$ (units of $1/R_o$)")
    fig.tight_layout()
    return fig


def _strain_label(axon):
    label = rf"$\lambda_a={axon.lambda_a:g}$" if axon.isotropic else rf"$\lambda_\theta={axon.lambda_theta:g}$, $\lambda_z={axon.lambda_z:g}$"
    return label + (rf", $\Gamma={axon.gamma:g}$" if axon.gamma else "")


def plot_critical_map(cmap_result):
    """Fig. 4: ``mu_cr`` (or ``Gamma_cr``), ``k_cr`` and the wavelength over the map's two axes (columns on x)."""
    if cmap_result.solve_for == "gamma":
        return plot_regime_map(cmap_result)
    (ny, y), (nx, x) = cmap_result.axes
    X, Y = np.meshgrid(x, y)
    with np.errstate(all="ignore"):
        fields = [
            (np.log10(cmap_result.value_cr), r"$\log_{10}\mu_{cr}$"),
            (cmap_result.k_cr, r"$k_{cr}$"),
            (cmap_result.wavelength, r"wavelength $2\pi/k_{cr}$ ($R_o$)"),
        ]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, (Fv, label) in zip(axes, fields):
        if len(y) > 1 and len(x) > 1 and np.isfinite(Fv).sum() > 3:
            cs = ax.contourf(X, Y, Fv, levels=20, cmap="viridis")
            ax.contour(X, Y, Fv, levels=10, colors="k", linewidths=0.4)
            fig.colorbar(cs, ax=ax)
        else:
            ax.scatter(X.ravel(), Y.ravel(), c=Fv.ravel(), cmap="viridis")
        ax.set_xlabel(PARAMETERS[nx].tex)
        ax.set_ylabel(PARAMETERS[ny].tex)
        ax.set_title(label)
    fig.tight_layout()
    return fig


def plot_regime_map(cmap_result):
    """Which mechanism sets the threshold: over the map's column axis (e.g. ``lambda_a``) at each row (e.g. ``rho``),
    the capillary threshold ``Gamma_cr`` (below: stable) coloured by regime, its long-wave value (``long_wave``), and
    ``k_cr``."""
    (ny, y), (nx, x) = cmap_result.axes
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    cmap = plt.get_cmap("viridis")
    for i, yv in enumerate(y):
        g, k = cmap_result.value_cr[i], cmap_result.k_cr[i]
        color = cmap(i / max(1, len(y) - 1))
        lab = f"{ny} = {yv:g}" if len(y) > 1 else None
        ax1.plot(x, g, "-", color=color, label=lab)
        ax1.plot(x, cmap_result.long_wave[i], ":", color=color)
        long = k == 0
        ax1.plot(x[long], g[long], "s", color=color, ms=4, mfc="white")
        ax1.plot(x[k > 0], g[k > 0], "o", color=color, ms=4)
        ax1.fill_between(x, 0, np.where(np.isfinite(g), g, np.nan), color=color, alpha=0.08)
        ax2.plot(x, np.where(k > 0, k, np.nan), "o-", color=color, ms=3, label=lab)
    ax1.set_yscale("log")
    bottom = ax1.get_ylim()[0]
    for i in range(len(y)):  # unstable without tension: Gamma_cr = 0, drawn on the axis
        zero = cmap_result.status[i] == "unstable_without_tension"
        ax1.plot(x[zero], np.full(zero.sum(), bottom), "v", color=cmap(i / max(1, len(y) - 1)), ms=5, clip_on=False)
    ax1.set_ylim(bottom, None)
    ax1.set_xlabel(PARAMETERS[nx].tex)
    ax1.set_ylabel(r"$\Gamma_{cr}$")
    fixed = ", ".join(f"{k} = {v:g}" for k, v in cmap_result.fixed.items())
    ax1.set_title(f"capillary threshold ({fixed}): stable below; o periodic beads, square long-wave\n"
                  "(k_cr = 0), v unstable without tension; dotted: long-wave limit", fontsize=8)
    ax2.set_xlabel(PARAMETERS[nx].tex)
    ax2.set_ylabel(r"$k_{cr}$ (finite-wavelength points)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
        if len(y) > 1:
            ax.legend(fontsize=7)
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


def plot_criticality_phase_diagram(rows, gamma_max: float, title: str = ""):
    """Where the onset of beading is continuous or abrupt over (lambda_a, Gamma): ``rows`` of ``tricritical_curve``
    (``lambda_a``, ``gamma_t``: the tricritical tension, None if none; ``gamma_end``: past it no cell has a threshold,
    None if beyond ``gamma_max``).  Supercritical below the tricritical curve, subcritical between it and the end."""
    la = np.array([r["lambda_a"] for r in rows], dtype=float)
    end = np.array([gamma_max if r["gamma_end"] is None else r["gamma_end"] for r in rows], dtype=float)
    tri = np.array([np.nan if r["gamma_t"] is None else r["gamma_t"] for r in rows], dtype=float)
    lower = np.where(np.isfinite(tri), tri, end)
    fig, ax = plt.subplots(figsize=(5.4, 4.2))
    ax.fill_between(la, 0, lower, color="tab:blue", alpha=0.18, label="supercritical: continuous onset")
    ax.fill_between(la, lower, end, color="tab:red", alpha=0.25, label="subcritical: abrupt onset (a fold below mu_c)")
    ax.fill_between(la, end, gamma_max, color="0.6", alpha=0.25, label="no threshold of a cell (capillary band)")
    ax.plot(la, tri, "o-", color="tab:red", ms=4, label=r"tricritical $\Gamma_t$")
    ax.plot(la, end, "s:", color="0.3", ms=3, label="end of the cell's threshold")
    ax.set_xlabel(PARAMETERS["lambda_a"].tex)
    ax.set_ylabel(PARAMETERS["gamma"].tex)
    ax.set_ylim(0, min(gamma_max, 1.3 * float(np.max(end))))
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
