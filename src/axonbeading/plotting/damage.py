"""Figures of a damage run (``axonbeading damage``): the kymograph of the outer radius, the bead spacing along the
axon, the revolved view of the whole axon at chosen points (as Fig. 8) and the animation of beads forming.  Draws a
``runfolder.Run`` of a damage folder with what the workflow (``workflows.damage``) gives: the local stiffness ratio
``mu(z)``, the beads, the critical wavelength; no DOLFINx."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..parameters import PARAMETERS  # noqa: E402
from .postbuckling import draw_revolved, frames_of, revolved_image  # noqa: E402

__all__ = ["plot_kymograph", "plot_spacing", "plot_revolved_points", "animation"]


def _label(run) -> str:
    return PARAMETERS[run.name].tex


def plot_kymograph(run):
    """Outer radius ``r(z)`` in colour against the continuation parameter, as experimentalists show beads forming."""
    summary, values, outer = run.summary, run.values, run.outer
    z = np.linspace(0.0, summary["length"], 800)
    r = np.array([np.interp(z, o[:, 0], o[:, 1]) for o in outer])
    fig, ax = plt.subplots(figsize=(9, 4))
    mesh = ax.pcolormesh(z, values, r, shading="nearest", cmap="magma", rasterized=True)  # a PDF of one image, not of quads
    fig.colorbar(mesh, ax=ax, label=r"outer radius $r/R_o$")
    if summary.get("onset"):
        ax.axhline(summary["onset"], color="w", ls="--", lw=0.8)
    if PARAMETERS[run.name].scale == "log":
        ax.set_yscale("log")
    ax.set_xlabel(r"$z$ (units of $R_o$; growth cone at $z = L$)")
    ax.set_ylabel(_label(run))
    ax.set_title(f"{summary['profile']} damage, rho = {summary['rho']:g}: dashed, the onset", fontsize=9)
    fig.tight_layout()
    return fig


def plot_spacing(run, beads, wavelength, z, mu):
    """Bead spacing against the position along the axon at the last point (``beads``, ``damage.Beads``), with the
    critical wavelength ``2 pi / k_cr`` (None: none) and the local ``mu(z)`` (arrays ``z``, ``mu``) beneath."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax1.plot(beads.spacing_positions, beads.spacings, "o-", color="k", label="bead spacing")
    if wavelength:
        ax1.axhline(wavelength, color="tab:orange", ls="--", label=r"$2\pi/k_{cr}$ (homogeneous)")
    ax1.set_ylabel(r"spacing ($R_o$)")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.plot(z, mu, color="tab:blue")
    ax2.set_ylabel(r"$\mu(z)$")
    ax2.set_xlabel(r"$z$ ($R_o$)")
    ax2.grid(alpha=0.3)
    ax1.set_title(f"{_label(run)} = {run.values[-1]:.4g}: {beads.count} beads", fontsize=9)
    fig.tight_layout()
    return fig


def plot_revolved_points(run, points, beads):
    """The whole axon revolved about its axis (the view of Fig. 8) at the run's ``points`` (indices), one strip per
    point, with a common colour scale of the radius; ``beads`` (one ``damage.Beads`` per point) are marked."""
    outer = run.outer
    rmax = float(np.max(outer[points][:, :, 1]))
    r_range = (float(np.min(outer[points][:, :, 1])), rmax)
    strip = 11.5 * 2.1 * rmax / run.summary["length"]  # height (inches) of an unstretched strip 11.5 inches long
    fig, axes = plt.subplots(len(points), 1, figsize=(12, 0.7 + len(points) * (strip + 0.45)), squeeze=False, sharex=True)
    for ax, i, b in zip(axes[:, 0], points, beads):
        z, r = outer[i][:, 0], outer[i][:, 1]
        draw_revolved(ax, z, r, rmax, ny=160, r_range=r_range)
        ax.plot(b.positions, np.full(b.count, -1.1 * rmax), "^", color="tab:red", ms=3, clip_on=False)
        ax.set_yticks([])
        ax.set_title(f"{_label(run)} = {run.values[i]:.4g}: {b.count} beads (triangles)", fontsize=8, loc="left")
    axes[-1, 0].set_xlabel(r"$z$ ($R_o$; growth cone at the right)")
    fig.subplots_adjust(left=0.02, right=0.99, bottom=0.5 / fig.get_figheight(), top=1 - 0.3 / fig.get_figheight(),
                        hspace=0.45 / (strip + 0.05))
    return fig


def animation(run, z, mu, frames: int = 60):
    """The revolved axon along the run (the beads forming as the damage deepens or the front advances), with the
    profile ``mu(z)`` of each point beneath (``mu``: one row per point, on the grid ``z``): a ``FuncAnimation``."""
    from matplotlib.animation import FuncAnimation

    outer, values = run.outer, run.values
    rmax = float(np.max(outer[:, :, 1]))
    r_range = (float(np.min(outer[:, :, 1])), rmax)
    mu_max = float(np.max(mu))
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 3.2), gridspec_kw={"height_ratios": [1.3, 1]}, sharex=True)
    image = draw_revolved(ax1, outer[0][:, 0], outer[0][:, 1], rmax, ny=160, r_range=r_range)
    ax1.set_yticks([])
    title = ax1.set_title("", fontsize=9)
    (line,) = ax2.plot(z, mu[0], color="tab:blue")
    ax2.set_ylim(0.0, 1.05 * mu_max)
    ax2.set_ylabel(r"$\mu(z)$")
    ax2.set_xlabel(r"$z$ ($R_o$)")
    fig.tight_layout()

    def draw(i):  # the axes are drawn once; a frame changes the picture, the profile and the title
        img, extent = revolved_image(outer[i][:, 0], outer[i][:, 1], rmax, ny=160, r_range=r_range)
        image.set_data(img)
        image.set_extent(extent)
        line.set_ydata(mu[i])
        title.set_text(f"{_label(run)} = {values[i]:.4g}")

    return FuncAnimation(fig, draw, frames=frames_of(len(values), frames))
