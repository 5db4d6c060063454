"""Figures of a damage run (``axonbeading damage``): the kymograph of the outer radius and the bead spacing along the
axon.  Reads the run folder (``profiles.npz``, ``beads.csv``, ``summary.json``); no DOLFINx."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_kymograph", "plot_spacing"]

LABELS = {"mu_damaged": r"damaged level $\mu_d$", "front": r"front position $Z_f$ ($R_o$)"}


def _load(run_dir):
    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    name = "mu_damaged" if summary["continue"] == "deepen" else "front"
    with np.load(run_dir / "profiles.npz") as d:
        return summary, name, d[name], d["outer"]


def plot_kymograph(run_dir):
    """Outer radius ``r(z)`` in colour against the continuation parameter, as experimentalists show beads forming."""
    summary, name, values, outer = _load(run_dir)
    L = summary["length"]
    z = np.linspace(0.0, L, 800)
    r = np.array([np.interp(z, o[:, 0], o[:, 1]) for o in outer])
    fig, ax = plt.subplots(figsize=(9, 4))
    mesh = ax.pcolormesh(z, values, r, shading="nearest", cmap="magma")
    fig.colorbar(mesh, ax=ax, label=r"outer radius $r/R_o$")
    if summary.get("onset"):
        ax.axhline(summary["onset"], color="w", ls="--", lw=0.8)
    if name == "mu_damaged":
        ax.set_yscale("log")
    ax.set_xlabel(r"$z$ (units of $R_o$; growth cone at $z = L$)")
    ax.set_ylabel(LABELS[name])
    ax.set_title(f"{summary['profile']} damage, rho = {summary['rho']:g}: dashed, the onset", fontsize=9)
    fig.tight_layout()
    return fig


def plot_spacing(run_dir):
    """Bead spacing against the position along the axon at the last point, with ``2 pi / k_cr`` and ``mu(z)`` beneath."""
    from ..damage import DamageProfile, find_beads
    from ..linear import critical_point
    from ..model import Axon

    summary, name, values, outer = _load(run_dir)
    strain = {k: summary[k] for k in ("lambda_a", "lambda_theta", "lambda_z") if k in summary}
    cp = critical_point(Axon(summary["rho"], strain.get("lambda_a"), lambda_theta=strain.get("lambda_theta"),
                             lambda_z=strain.get("lambda_z")))
    profile = DamageProfile(summary["length"], summary["mu"], summary["mu_damaged"] if name == "front" else float(values[-1]),
                            summary["profile"], position=float(values[-1]) if name == "front" else summary["position"],
                            width=summary["width"], end=summary["end"])
    beads = find_beads(outer[-1][:, 0], outer[-1][:, 1])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax1.plot(beads.spacing_positions, beads.spacings, "o-", color="k", label="bead spacing")
    if cp.k_cr:
        ax1.axhline(2 * math.pi / cp.k_cr, color="tab:orange", ls="--", label=r"$2\pi/k_{cr}$ (homogeneous)")
    ax1.set_ylabel(r"spacing ($R_o$)")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    z = np.linspace(0.0, summary["length"], 600)
    ax2.plot(z, profile.mu(z), color="tab:blue")
    ax2.set_ylabel(r"$\mu(z)$")
    ax2.set_xlabel(r"$z$ ($R_o$)")
    ax2.grid(alpha=0.3)
    ax1.set_title(f"{LABELS[name]} = {values[-1]:.4g}: {beads.count} beads", fontsize=9)
    fig.tight_layout()
    return fig
