"""Figures of a capillary run (``axonbeading capillary``): the branch in Gamma and the localised final state
against the phase-separation picture (Maxwell construction).  Draws a ``runfolder.Run``; no DOLFINx."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .postbuckling import AXOPLASM, CORTEX  # noqa: E402

__all__ = ["plot_capillary"]


def plot_capillary(run):
    """Left: ``Delta r`` against ``Gamma`` (stable solid, unstable crosses; linear onset and convexity threshold);
    right: the current outer surface and interface of the last state, with the Maxwell radii.  ``run``: a
    ``runfolder.Run`` continued in ``gamma``."""
    summary, b = run.summary, run.branch
    g, dr, stable = b["gamma"], b["delta_r"], b["stable"]
    outer, interface = run.outer[-1], run.interface[-1]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 3.8), gridspec_kw={"width_ratios": [1, 2]})
    ax1.plot(g, dr, "-", color="k", lw=1)
    ax1.plot(g[~stable], dr[~stable], "x", color="tab:red", ms=3, label="unstable")
    if summary.get("linear_onset_gamma"):
        ax1.axvline(summary["linear_onset_gamma"], color="tab:blue", ls="--", lw=0.8, label="linear onset")
    ax1.axvline(summary["convexity_threshold"], color="tab:green", ls=":", lw=0.8, label="e(lambda) loses convexity")
    ax1.set_xlabel(r"$\Gamma = \gamma/(\mu_i R_o)$")
    ax1.set_ylabel(r"$\Delta r = \max r - \min r$")
    ax1.legend(fontsize=7)
    ax1.grid(alpha=0.3)
    z = outer[:, 0]
    ax2.fill_between(z, 0, np.interp(z, interface[:, 0], interface[:, 1]), color=AXOPLASM, alpha=0.6, lw=0)
    ax2.fill_between(z, np.interp(z, interface[:, 0], interface[:, 1]), outer[:, 1], color=CORTEX, alpha=0.8, lw=0)
    m = summary.get("maxwell")
    if m:
        for key, label in (("radius_bulge", "Maxwell bulge"), ("radius_neck", "Maxwell neck")):
            ax2.axhline(m[key], color="k", ls="--", lw=0.8)
            ax2.text(z[-1], m[key], f" {label} {m[key]:.4f}", fontsize=7, va="center")
    ax2.set_xlabel("z (units of $R_o$)")
    ax2.set_ylabel("r")
    ax2.set_title(rf"$\Gamma = {summary['gamma_reached']:.4g}$: bulge {summary['radius_bulge']:.4f}, neck "
                  f"{summary['radius_neck']:.4f}", fontsize=9)
    ax2.set_ylim(0, None)
    fig.tight_layout()
    return fig
