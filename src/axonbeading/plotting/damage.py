"""Figures of a damage run (``axonbeading damage``): the kymograph of the outer radius, the bead spacing along the
axon, the revolved view of the whole axon at chosen points (as Fig. 8) and the animation of beads forming.  Reads the
run folder (``profiles.npz``, ``summary.json``); no DOLFINx."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..workflows.damage import PARAMETER  # noqa: E402

__all__ = ["view_points", "plot_kymograph", "plot_spacing", "plot_revolved_points", "animate_damage"]

LABELS = {"mu_damaged": r"damaged level $\mu_d$", "front": r"front position $Z_f$ ($R_o$)"}


def _load(run_dir):
    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    name = PARAMETER[summary["continue"]]
    with np.load(run_dir / "profiles.npz") as d:
        return summary, name, d[name], d["outer"]


def _profile(run_dir, summary, name, value):
    """The damage profile of a run at the value ``value`` of its continuation parameter (a given shape from the
    samples in ``damage_shape.npz``)."""
    from ..damage import DamageProfile

    mu_d = summary["mu_damaged"] if name == "front" else value
    if summary["profile"] == "custom":
        with np.load(Path(run_dir) / "damage_shape.npz") as d:
            z, H = d["z"], d["H"]
        return DamageProfile(summary["length"], summary["mu"], mu_d, shape=lambda x: np.interp(x, z, H))
    return DamageProfile(summary["length"], summary["mu"], mu_d, summary["profile"],
                         position=value if name == "front" else summary["position"], width=summary["width"], end=summary["end"])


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
    from ..damage import find_beads
    from ..linear import critical_point
    from ..workflows.damage import run_axon

    summary, name, values, outer = _load(run_dir)
    cp = critical_point(run_axon(summary))
    profile = _profile(run_dir, summary, name, float(values[-1]))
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


def view_points(values, onset, count: int = 3, at=None) -> list[int]:
    """Indices of the points to draw: the first point at or past each value of ``at``; by default ``count`` points
    evenly spaced in the parameter (logarithmically for ``mu_d``) from the onset (the start if there is none) to the
    last point, the first a ``count``-th of the way: the beads have grown visibly by then."""
    values = np.asarray(values, dtype=float)
    increasing = values[-1] >= values[0]
    if at is None:
        first = values[0] if onset is None else onset
        log = increasing and first > 0
        scale, back = (np.log, np.exp) if log else (lambda x: x, lambda x: x)
        at = back(scale(first) + (scale(values[-1]) - scale(first)) * np.arange(1, count + 1) / count)
    past = [np.flatnonzero(values >= v * (1 - 1e-12) if increasing else values <= v * (1 + 1e-12)) for v in at]
    return sorted({int(p[0]) if p.size else len(values) - 1 for p in past})


def plot_revolved_points(run_dir, at=None, count: int = 3):
    """The whole axon revolved about its axis (the view of Fig. 8) at chosen points of the run, one strip per point,
    with a common colour scale of the radius; the beads found (``damage.find_beads``) are marked."""
    from ..damage import find_beads
    from .postbuckling import draw_revolved

    summary, name, values, outer = _load(run_dir)
    idx = view_points(values, summary.get("onset"), count, at)
    rmax = float(np.max(outer[idx][:, :, 1]))
    r_range = (float(np.min(outer[idx][:, :, 1])), rmax)
    strip = 11.5 * 2.1 * rmax / summary["length"]  # height (inches) of an unstretched strip 11.5 inches long
    fig, axes = plt.subplots(len(idx), 1, figsize=(12, 0.7 + len(idx) * (strip + 0.45)), squeeze=False, sharex=True)
    for ax, i in zip(axes[:, 0], idx):
        z, r = outer[i][:, 0], outer[i][:, 1]
        draw_revolved(ax, z, r, rmax, ny=160, r_range=r_range)
        beads = find_beads(z, r)
        ax.plot(beads.positions, np.full(beads.count, -1.1 * rmax), "^", color="tab:red", ms=3, clip_on=False)
        ax.set_yticks([])
        ax.set_title(f"{LABELS[name]} = {values[i]:.4g}: {beads.count} beads (triangles)", fontsize=8, loc="left")
    axes[-1, 0].set_xlabel(r"$z$ ($R_o$; growth cone at the right)")
    fig.subplots_adjust(left=0.02, right=0.99, bottom=0.5 / fig.get_figheight(), top=1 - 0.3 / fig.get_figheight(),
                        hspace=0.45 / (strip + 0.05))
    return fig


def animate_damage(run_dir, path, frames: int = 60, fps: int = 10):
    """Animated GIF of the revolved axon along the run (the beads forming as the damage deepens or the front advances),
    with the profile ``mu(z)`` of each frame beneath."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    from ..io import atomic_path
    from .postbuckling import draw_revolved

    summary, name, values, outer = _load(run_dir)
    idx = np.unique(np.linspace(0, len(values) - 1, min(frames, len(values))).astype(int))
    rmax = float(np.max(outer[:, :, 1]))
    r_range = (float(np.min(outer[:, :, 1])), rmax)
    profiles = [_profile(run_dir, summary, name, v) for v in values]
    z_all = np.linspace(0.0, summary["length"], 400)
    mu_max = max(float(np.max(p.mu(z_all))) for p in profiles)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 3.2), gridspec_kw={"height_ratios": [1.3, 1]}, sharex=True)

    def draw(i):
        ax1.clear()
        ax2.clear()
        draw_revolved(ax1, outer[i][:, 0], outer[i][:, 1], rmax, ny=160, r_range=r_range)
        ax1.set_yticks([])
        ax1.set_title(f"{LABELS[name]} = {values[i]:.4g}", fontsize=9)
        ax2.plot(z_all, profiles[i].mu(z_all), color="tab:blue")
        ax2.set_ylim(0.0, 1.05 * mu_max)
        ax2.set_ylabel(r"$\mu(z)$")
        ax2.set_xlabel(r"$z$ ($R_o$)")

    anim = FuncAnimation(fig, draw, frames=idx)
    with atomic_path(path) as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return Path(path)
