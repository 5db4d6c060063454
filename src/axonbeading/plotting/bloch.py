"""Figures of the Bloch-Floquet analysis (``workflows.bloch``, ``workflows.balloon``): a state's ``lambda_min(theta)``
per azimuthal number, and the stability balloon in the (k, mu) plane."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["spectrum_figure", "balloon_figure"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def spectrum_figure(spectra: dict, summary: dict):
    """``lambda_min(theta)`` for each m (symlog axis; the phase mode excluded), negative directions marked."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    for m, specs in spectra.items():
        th = np.array([s.theta for s in specs])
        lam = np.array([s.min_eigenvalue for s in specs])
        line, = ax.plot(th / math.pi, lam, "o-", ms=3, label=f"m = {m}")
        bad = np.array([not s.stable for s in specs])
        if bad.any():
            ax.plot(th[bad] / math.pi, lam[bad], "x", color=line.get_color(), ms=8)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_yscale("symlog", linthresh=1e-2)
    ax.set_xlabel(r"Bloch phase $\theta/\pi$")
    ax.set_ylabel(r"$\lambda_{min}(\theta)$")
    ax.set_title(rf"$\rho$ = {summary['rho']:g}, k = {summary['k']:.4g}, $\mu$ = {summary.get('mu', float('nan')):.6g}"
                 + ("" if summary.get("stable", True) else " (unstable: x)"), fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def balloon_figure(rows, marginal, title: str, datar=None, bands=None):
    """The stability balloon: the straight axon's marginal curve ``mu(k)`` (``marginal = (k, mu)``), the analysed
    beaded states (filled: Bloch-stable; crosses: unstable, coloured by the Bloch phase of the most unstable
    direction), and the measured band of spacings (``datar = (mean, sd)`` in Ro) as wave numbers."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 4.4))
    ax.plot(marginal[0], marginal[1], "k-", lw=1.2, label=r"marginal curve $\mu(k)$ (straight axon)")
    k = np.array([r["k"] for r in rows], dtype=float)
    mu = np.array([r["mu"] for r in rows], dtype=float)
    stable = np.array([r["stable"] in (True, "True", "true", 1) for r in rows])
    if stable.any():
        ax.plot(k[stable], mu[stable], "o", color="tab:green", ms=4, label="beads, Bloch-stable")
    if (~stable).any():
        th = np.array([float(r["theta_min"]) if r["theta_min"] not in ("", None) else np.nan for r in rows])[~stable]
        sc = ax.scatter(k[~stable], mu[~stable], c=th / math.pi, cmap="viridis", vmin=0, vmax=1, marker="x", s=22,
                        label="beads, Bloch-unstable")
        fig.colorbar(sc, ax=ax, label=r"$\theta/\pi$ of the most unstable direction")
    if datar is not None:
        mean, sd = datar
        ax.axvspan(2 * math.pi / (mean + sd), 2 * math.pi / (mean - sd), color="tab:orange", alpha=0.2,
                   label=r"Datar et al.: $2\pi/(11.78 \pm 0.71)$")
    for mu_b, (k_lo, k_hi) in (bands or {}).items():
        if k_lo is not None:
            ax.plot([k_lo, k_hi], [mu_b, mu_b], "-", color="tab:green", lw=3, alpha=0.6)
    ax.set_yscale("log")
    if len(mu):
        ax.set_ylim(0.8 * np.nanmin(marginal[1]), 1.5 * mu.max())
    ax.set_xlabel(r"wave number $k$ ($1/R_o$)")
    ax.set_ylabel(r"$\mu = \mu_o/\mu_i$")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper center")
    fig.tight_layout()
    return fig
